"""The wind command's JSON Schema and key tables, generated from the key declarations.

The checks themselves stay hand-written (their messages name the key path, the value,
the limit and the fix; bench/validation.py measured a pydantic model against them).
What a key is, its JSON type and limits are declared once, as
:class:`~seesaw_ros.wind.fields.Key`\\ s of the profile classes, the commands, the
settle rule and the turbulence; this module turns them into
``msgs_docs/wind_command.schema.json`` and the key tables of
``msgs_docs/wind_command_schema.md``. Regenerate both with
``python -m seesaw_ros.wind.schema --write`` (a test checks they are up to date).
"""

from __future__ import annotations

import argparse
import json
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from seesaw_ros.wind.commands import COMMAND_KEYS, SCHEMA_VERSION
from seesaw_ros.wind.fields import Key
from seesaw_ros.wind.profiles import PROFILE_TYPES, allowed_keys
from seesaw_ros.wind.settle import SETTLE_KEYS
from seesaw_ros.wind.turbulence import BUFFETING_KEYS, TURBULENCE_KEYS

DOCS = Path(__file__).resolve().parents[2] / "msgs_docs"
SCHEMA_FILE = "wind_command.schema.json"
PAGE_FILE = "wind_command_schema.md"
_BLOCK = re.compile(r"(<!-- generated: (?P<name>[a-z-]+) -->\n).*?(<!-- end generated -->)",
                    re.DOTALL)


def _object(keys: Iterable[Key], *, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    keys = tuple(keys)
    props = {}
    for k in keys:
        prop = {**k.schema, "description": k.doc}
        if k.default is not None:
            prop["default"] = k.default
        props[k.name] = prop
    out: dict[str, Any] = {"type": "object", "properties": props,
                           "required": [k.name for k in keys if k.required],
                           "additionalProperties": False}
    return {**out, **(extra or {})}


def json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a wind command, profiles included."""
    defs: dict[str, Any] = {}
    for kind, cls in PROFILE_TYPES.items():
        type_key = Key("type", {"const": kind}, f"profile type {kind!r}", required=True)
        extra: dict[str, Any] = {"description": (cls.__doc__ or "").split("\n")[0]}
        if cls.one_of:
            extra["oneOf"] = [{"required": list(group)} for group in cls.one_of]
        defs[f"profile_{kind}"] = _object((type_key, *cls.keys), extra=extra)
    defs["profile"] = {"oneOf": [{"$ref": f"#/$defs/profile_{k}"} for k in PROFILE_TYPES]}
    defs["settle"] = _object(SETTLE_KEYS)
    defs["turbulence"] = _object(TURBULENCE_KEYS, extra={"oneOf": [
        {"properties": {"model": {"const": "white"}}, "required": ["model"],
         "not": {"anyOf": [{"required": ["time_scale"]}, {"required": ["length_scale"]}]}},
        {"required": ["time_scale"], "not": {"required": ["length_scale"]}},
        {"required": ["length_scale"], "not": {"required": ["time_scale"]}}]})
    defs["buffeting"] = _object(BUFFETING_KEYS)
    for action, keys in COMMAND_KEYS.items():
        defs[f"command_{action}"] = _object(keys)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": f"seesaw_ros wind command, version {SCHEMA_VERSION}",
        "description": ("The JSON of a std_msgs/String on wind/command, the wind node's "
                        "experiment parameter and an experiment file's wind.profile. "
                        "Generated from the key declarations; the parser also checks "
                        "what a schema cannot say (exact level grids, csv rules, totals)."),
        "oneOf": [{"$ref": f"#/$defs/command_{a}"} for a in COMMAND_KEYS],
        "$defs": defs,
    }


def _type(schema: Mapping[str, Any]) -> str:
    """Short text of a schema fragment's type and range."""
    if "$ref" in schema:
        return f"object ({schema['$ref'].rsplit('/', 1)[-1]})"
    if "anyOf" in schema:
        return " or ".join(_type(s) for s in schema["anyOf"])
    if "const" in schema:
        return json.dumps(schema["const"])
    if "enum" in schema:
        return " \\| ".join(json.dumps(v) for v in schema["enum"])
    kind = schema.get("type", "any")
    if kind == "array":
        items = schema.get("items", {})
        inner = "[t, U] pairs" if items.get("type") == "array" else f"({_type(items)})"
        return f"list of {inner}"
    lo = schema.get("minimum", schema.get("exclusiveMinimum"))
    hi = schema.get("maximum")
    low = "> " if "exclusiveMinimum" in schema else ">= "
    if lo is None and hi is None:
        return str(kind)
    if hi is None:
        return f"{kind} {low}{_num(lo)}"
    left = "(" if "exclusiveMinimum" in schema else "["
    return f"{kind} in {left}{_num(lo)}, {_num(hi)}]"


def _num(x: Any) -> str:
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def _default(k: Key) -> str:
    if k.required:
        return "required"
    return "absent" if k.default is None else f"`{json.dumps(k.default)}`"


def _table(rows: Iterable[tuple[str, ...]], header: tuple[str, ...]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") if i != 1 else cell
                                for i, cell in enumerate(row)) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _keys_table(keys: Iterable[Key]) -> str:
    return _table(((f"`{k.name}`", _type(k.schema), _default(k), k.doc) for k in keys),
                  ("key", "type", "default", "meaning"))


def _commands_table() -> str:
    seen: dict[str, tuple[Key, list[str]]] = {}
    for action, keys in COMMAND_KEYS.items():
        for k in keys:
            seen.setdefault(k.name, (k, []))[1].append(action)
    rows = []
    for name, (k, actions) in seen.items():
        used = "all" if len(actions) == len(COMMAND_KEYS) else ", ".join(actions)
        doc = "`\"start\"` or `\"stop\"`" if name == "action" else k.doc
        kind = "string" if name == "action" else _type(k.schema)
        rows.append((f"`{name}`", kind, used, _default(k), doc))
    return _table(rows, ("key", "type", "used by", "default", "meaning"))


def _profiles_table() -> str:
    seen: dict[str, list[tuple[str, Key]]] = {}
    for kind, cls in PROFILE_TYPES.items():
        for name in allowed_keys(cls)[1:]:
            key = next(k for k in cls.keys if k.name == name)
            seen.setdefault(name, []).append((kind, key))
    rows = [("`type`", "string", "all", "required", ", ".join(f"`{k}`" for k in PROFILE_TYPES))]
    for name, uses in seen.items():
        kinds = [kind for kind, _ in uses]
        used = "all" if len(kinds) == len(PROFILE_TYPES) else ", ".join(kinds)
        key = uses[0][1]
        req = sorted({_default(k) for _, k in uses})
        rows.append((f"`{name}`", _type(key.schema), used, " / ".join(req), key.doc))
    return _table(rows, ("key", "type", "profiles", "default", "meaning"))


def tables() -> dict[str, str]:
    """The generated blocks of the schema page, by name."""
    return {"commands": _commands_table(), "profiles": _profiles_table(),
            "settle": _keys_table(SETTLE_KEYS), "turbulence": _keys_table(TURBULENCE_KEYS),
            "buffeting": _keys_table(BUFFETING_KEYS)}


def render_page(text: str) -> str:
    """``text`` (the schema page) with every generated block replaced by its table."""
    blocks = tables()

    def fill(m: re.Match[str]) -> str:
        return m.group(1) + blocks[m.group("name")] + m.group(3)

    return _BLOCK.sub(fill, text)


def schema_text() -> str:
    """The JSON Schema file's text."""
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m seesaw_ros.wind.schema [--write]``: print or regenerate the documents."""
    ap = argparse.ArgumentParser(prog="python -m seesaw_ros.wind.schema",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true",
                    help=f"rewrite msgs_docs/{SCHEMA_FILE} and the tables of {PAGE_FILE}")
    args = ap.parse_args(argv)
    if not args.write:
        print(schema_text(), end="")
        return 0
    (DOCS / SCHEMA_FILE).write_text(schema_text())
    page = DOCS / PAGE_FILE
    page.write_text(render_page(page.read_text()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
