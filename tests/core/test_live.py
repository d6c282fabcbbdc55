"""The live views' pure core: decimation to a display rate and the typed rows."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from seesaw_ros import live
from seesaw_ros.errors import ParameterError


def _state(t0: float, n: int, rate: float = 8.0) -> np.ndarray:
    t = t0 + np.arange(1, n + 1) / rate
    return np.column_stack([t, np.sin(t), np.cos(t), 0.1 * np.sin(t), 0.1 * np.cos(t),
                            np.full(n, 5.8)])


def test_one_row_per_bin_whatever_the_blocks() -> None:
    """The kept rows are the first sample of each 1/display_rate bin, however the samples
    come in blocks (one sample, uneven sizes, a whole run)."""
    state = _state(0.0, 801)
    whole = live.Decimator(2.0, 1e9).select(state, 0.0)
    assert len(whole) == 201 and whole[0, 0] == 0.125 and whole[1, 0] == 0.5
    assert np.all(np.diff(whole[1:, 0]) == 0.5)
    rng = np.random.default_rng(1)
    cuts = np.sort(rng.choice(np.arange(1, 800), 40, replace=False))
    d = live.Decimator(2.0, 1e9)
    pieces = [d.select(block, 0.0) for block in np.split(state, cuts)]
    np.testing.assert_array_equal(np.vstack(pieces), whole)
    assert d.select(state[:0], 0.0).shape == (0, 6)


def test_wall_clock_budget_thins_evenly_and_counts_the_rest() -> None:
    """At most max_rate rows per wall second (one second of burst), spread over the block."""
    d = live.Decimator(8.0, 10.0)
    first = d.select(_state(0.0, 100), wall_s=100.0)
    assert len(first) == 10 and d.dropped == 90
    assert first[0, 0] == 0.125 and first[-1, 0] == 12.5  # the block's ends are kept
    assert len(d.select(_state(12.5, 100), wall_s=100.0)) == 0 and d.dropped == 190
    assert len(d.select(_state(25.0, 100), wall_s=100.5)) == 5 and d.dropped == 285
    assert len(d.select(_state(37.5, 4), wall_s=200.0)) == 4 and d.dropped == 285


def test_bad_rates_are_refused() -> None:
    for bad in (0, -1.0, math.nan, math.inf, True, "2"):
        with pytest.raises(ParameterError, match="display_rate must be a finite number > 0"):
            live.Decimator(bad)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="max_rate"):
        live.Decimator(2.0, 0.0)


def _check(row: dict, schema: dict) -> None:
    """Every row has exactly its schema's keys, with values of the declared JSON types."""
    kinds = {"number": (int, float), "integer": (int,), "string": (str,), "null": (type(None),)}
    assert set(schema["required"]) <= set(row)
    if not schema["additionalProperties"]:
        assert set(row) == set(schema["properties"])
    for key, spec in schema["properties"].items():
        types = spec["type"] if isinstance(spec["type"], list) else [spec["type"]]
        assert isinstance(row[key], tuple(t for k in types for t in kinds[k])), (key, row)
        assert "enum" not in spec or row[key] in spec["enum"]
    json.loads(json.dumps(row, allow_nan=False))  # plain JSON: no NaN


def test_rows_fit_their_schemas() -> None:
    state = _state(0.0, 16)
    rows = live.state_rows(state)
    assert rows[3] == {"t": 0.5, "psi": state[3, 1], "w": state[3, 3], "u": 5.8}
    for row in rows:
        _check(row, live.STATE_SCHEMA)
    fresh = live.estimate_row({"t": 1024.0, "u": 4.5, "amplitude": math.nan,
                               "frequency": math.nan, "growth_rate": math.nan, "state": 0.0})
    assert fresh == {"t": 1024.0, "u": 4.5, "amplitude": None, "frequency": None,
                     "growth_rate": None, "state": "quiet", "state_code": 0}
    galloping = live.estimate_row({"t": 6000.0, "u": 6.5, "amplitude": 0.369,
                                   "frequency": 1.0156, "growth_rate": 1.4e-4, "state": 2.0})
    assert galloping["state"] == "galloping" and galloping["amplitude"] == 0.369
    for row in (fresh, galloping):
        _check(row, live.ESTIMATE_SCHEMA)
    transition = {"kind": "growing", "previous": "quiet", "t": 2443.84, "u": 5.8,
                  "amplitude": 0.02, "type": "transition"}
    boundary = {"u": 5.4728, "direction": "up", "kind": "onset", "u_lo": 5.0, "u_hi": 5.8,
                "sigma_lo": None, "method": "plateau_sigma_interp", "t": 3200.0,
                "type": "boundary"}
    assert live.event_row(transition)["text"] == "quiet -> growing at U = 5.8"
    assert live.event_row(boundary)["text"] == "onset boundary U = 5.473 (up leg)"
    for event in (transition, boundary):
        row = live.event_row(event)
        assert {k: v for k, v in row.items() if k != "text"} == event
        _check(row, live.EVENT_SCHEMA)
    assert live.channel_topic("/", "live/state") == "/live/state"
    assert live.channel_topic("/rig1", "live/wind") == "/rig1/live/wind"
    assert live.time_ns(2443.84) == 2_443_840_000_000


def test_shipped_foxglove_layout_is_the_generated_one() -> None:
    """seesaw_ros/foxglove_layout.json is live_layout.layout() (regenerate with
    ``python -m seesaw_ros.live_layout > seesaw_ros/foxglove_layout.json``), and every
    path it plots is a field of a live channel's schema."""
    from seesaw_ros import live_layout

    assert live_layout.LAYOUT_FILE.read_text() == live_layout.layout_json()
    text = live_layout.layout_json("/rig1")
    paths = [p for p in json.loads(text)["content"]["items"] for p in _paths(p["content"])]
    assert len(paths) == 7
    for path in paths:
        topic, _, field = path.partition(".")
        name = topic.removeprefix("/rig1/")
        assert field in live.CHANNELS[name]["properties"], path


def _paths(panel: dict) -> list[str]:
    config = panel["config"]
    return [s["value"] for s in config.get("paths", [])] + (
        [f"{config['topicPath']}.text"] if "topicPath" in config else [])
