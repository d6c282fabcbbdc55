"""Message validators: what the nodes drop instead of crashing on."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from seesaw_ros.errors import MessageError
from seesaw_ros.validate import (
    MAX_JSON_CHARS,
    clock_seconds,
    estimate_row,
    finite_number,
    json_object,
    state_rows,
)

STATUS = {"state": "running", "t": 1.5, "u": 0.5, "variant": "full", "sent": {}}


def test_a_valid_status_passes_with_every_key():
    text = json.dumps({**STATUS, "extra": [1]})
    assert json_object("simulator/status", text) == {**STATUS, "extra": [1]}


@pytest.mark.parametrize(("text", "why"), [
    ("", "not valid JSON"),
    ("garbage", "not valid JSON"),
    ("[]", "expected a JSON object, got array"),
    ('"x"', "expected a JSON object, got str"),
    ("null", "expected a JSON object, got NoneType"),
    ('{"t": NaN}', "not valid JSON"),
    ("[" * 100000, "not valid JSON"),
    (json.dumps({**STATUS, "t": "1"}), "key 't' must be a JSON number, got str"),
    (json.dumps({**STATUS, "t": True}), "key 't' must be a JSON number, got bool"),
    (json.dumps({**STATUS, "t": 1e400}), "not valid JSON"),
    (json.dumps({k: v for k, v in STATUS.items() if k != "state"}),
     "'state' must be a JSON string, got missing"),
    (json.dumps({**STATUS, "sent": []}), "'sent' must be a JSON object"),
])
def test_malformed_json_is_refused_naming_the_topic(text, why):
    with pytest.raises(MessageError, match="simulator/status: .*" + re.escape(why)):
        json_object("simulator/status", text)


def test_huge_text_is_refused_before_parsing():
    with pytest.raises(MessageError, match="more than MAX_JSON_CHARS"):
        json_object("wind/schedule", " " * (MAX_JSON_CHARS + 1))
    with pytest.raises(MessageError, match="expected JSON text, got bytes"):
        json_object("wind/schedule", b"{}")


def test_state_rows_accepts_blocks_and_the_end_marker():
    rows = np.arange(12, dtype=float).reshape(2, 6)
    assert np.array_equal(state_rows("state", rows.ravel(), [2, 6]), rows)
    assert state_rows("state", [], [0, 6]).shape == (0, 6)


@pytest.mark.parametrize(("data", "sizes", "why"), [
    (np.zeros(6), [7, 6], r"dims \[7, 6\] do not describe 6 values"),
    (np.zeros(12), [2, 5], "do not describe"),
    (np.zeros(12), [12], "do not describe"),
    (np.zeros(12), [], "do not describe"),
    (np.r_[0.0, 1, 2, 3, 4, 5, 1, math.nan, 0, 0, 0, 0], [2, 6], "row 1 holds a non-finite"),
    (np.r_[1.0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0], [2, 6], "not strictly increasing"),
])
def test_state_rows_refuse_a_layout_that_disagrees_with_the_data(data, sizes, why):
    with pytest.raises(MessageError, match=why):
        state_rows("state", data, sizes)


def test_numbers_clock_and_estimates():
    assert finite_number("wind/applied", 1.5, low=0, high=50) == 1.5
    for bad in (math.nan, math.inf, -1.0, 51.0, "x"):
        with pytest.raises(MessageError, match="wind/applied"):
            finite_number("wind/applied", bad, low=0, high=50)
    assert clock_seconds("/clock", 2, 500_000_000) == 2.5
    for sec, ns in ((-1, 0), (0, 1_000_000_000), (0, -1)):
        with pytest.raises(MessageError, match="not a valid time"):
            clock_seconds("/clock", sec, ns)
    assert estimate_row("analysis/estimate", [1, 2, math.nan, 1, 0, 0])["t"] == 1
    for bad in ([1, 2, 3], [1, 2, 0, 0, 0, 0.5], [1, 2, 0, 0, 0, 99], [math.nan, 0, 0, 0, 0, 0]):
        with pytest.raises(MessageError, match="analysis/estimate"):
            estimate_row("analysis/estimate", bad)


def test_a_schedule_must_be_a_valid_wind_schedule():
    from seesaw_ros.wind.schedule import WindSchedule

    good = json.dumps(WindSchedule.constant(1.0).to_dict())
    assert json_object("wind/schedule", good) == json.loads(good)
    for bad in ("{}", '{"times": [0, 1], "values": [0]}', '{"times": [0], "values": [1e999]}'):
        with pytest.raises(MessageError, match="wind/schedule: "):
            json_object("wind/schedule", bad)
