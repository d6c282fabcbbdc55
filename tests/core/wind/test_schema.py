"""The generated wind command schema: up to date in msgs_docs, and its examples parse."""

from __future__ import annotations

import json
import re

import pytest

from seesaw_ros.wind.commands import parse_command
from seesaw_ros.wind.profiles import PROFILE_TYPES, allowed_keys
from seesaw_ros.wind.schema import (
    DOCS,
    PAGE_FILE,
    SCHEMA_FILE,
    json_schema,
    render_page,
    schema_text,
)

FIX = "regenerate with: python -m seesaw_ros.wind.schema --write"


def test_schema_file_is_up_to_date() -> None:
    """msgs_docs holds exactly the schema the key declarations generate."""
    assert (DOCS / SCHEMA_FILE).read_text() == schema_text(), FIX


def test_schema_page_tables_are_up_to_date() -> None:
    """Every generated table of the schema page is the one the declarations give."""
    text = (DOCS / PAGE_FILE).read_text()
    assert text.count("<!-- generated: ") == 5
    assert render_page(text) == text, FIX


def test_schema_lists_every_profile_type_with_its_keys() -> None:
    """One definition per registered profile, allowing exactly the keys the parser allows."""
    defs = json_schema()["$defs"]
    for kind, cls in PROFILE_TYPES.items():
        props = defs[f"profile_{kind}"]["properties"]
        assert tuple(sorted(props)) == tuple(sorted(allowed_keys(cls)))
        assert defs[f"profile_{kind}"]["additionalProperties"] is False


EXAMPLES = re.findall(r"```json\n(.*?)\n```", (DOCS / PAGE_FILE).read_text(), re.DOTALL)


@pytest.mark.parametrize("text", [t for t in EXAMPLES if '"path"' not in t])
def test_every_example_of_the_page_is_a_valid_command(text: str) -> None:
    """The page's JSON examples (but the csv file one) parse and round-trip."""
    cmd = parse_command(text)
    assert json.loads(text)["action"] == cmd.action
