"""Command ids: accepted on start and stop, validated, round-tripped, found in bad text."""

from __future__ import annotations

import json

import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.commands import (
    MAX_ID_CHARS,
    command_id,
    command_to_json,
    parse_command,
)

CONSTANT = {"type": "constant", "u": 1.0}


def test_start_and_stop_carry_their_id_through_a_round_trip():
    start = parse_command(json.dumps({"action": "start", "id": "c-1", "profile": CONSTANT}))
    stop = parse_command('{"action": "stop", "id": "c-2"}')
    assert (start.id, stop.id) == ("c-1", "c-2")
    assert parse_command(command_to_json(start)) == start
    assert parse_command('{"action": "stop"}').id == ""


@pytest.mark.parametrize("bad", [3, None, True, "x" * (MAX_ID_CHARS + 1), "a\nb", 'a"b',
                                 "a\\b"])
def test_a_bad_id_is_rejected_naming_the_key(bad):
    with pytest.raises(WindSpecError, match=r"wind command: id must be"):
        parse_command(json.dumps({"action": "stop", "id": bad}))


@pytest.mark.parametrize(("text", "cid"), [
    ('{"action": "stop", "id": "a-1"}', "a-1"),
    ('{"action": "nope", "id": "a-2"}', "a-2"),            # valid JSON, invalid command
    ('{"id": "a-3", "action": "start", "profile": ', "a-3"),  # not JSON: leading id
    ('  {  "id" : "a-4"}', "a-4"),
    ('{"action": "start", "id": "a-5", ', None),            # not JSON, id not first
    ('[{"id": "a-6"}]', None),
    ('{"id": 7}', None),
    ('{"id": ""}', None),
    ("", None),
    ("garbage", None),
])
def test_command_id_finds_the_id_even_in_a_rejected_command(text, cid):
    assert command_id(text) == cid
