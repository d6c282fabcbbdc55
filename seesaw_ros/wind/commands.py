"""Wind commands: the JSON a wind node receives (std_msgs/String or a start-up parameter).

A 'start' command carries a profile and replaces any running experiment (unless
``replace`` is false, then it is refused while one runs). A 'stop' command ends the
experiment and holds the current wind, or goes to ``u`` (optionally over ``ramp_in``).
The schema, its limits and every rejection reason are in msgs_docs/wind_command_schema.md.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from collections.abc import Mapping
from dataclasses import KW_ONLY, dataclass
from pathlib import Path
from typing import Any

from seesaw_ros.errors import WindSpecError
from seesaw_ros.model.options import STATE_KEYS
from seesaw_ros.wind.assemble import assemble
from seesaw_ros.wind.fields import (
    INTERVAL_OR_ZERO_SCHEMA,
    WIND_SCHEMA,
    FieldError,
    Key,
    check_interval,
    check_wind,
    show,
)
from seesaw_ros.wind.profiles import PROFILE_TYPES, Profile, profile_from_dict
from seesaw_ros.wind.schedule import StateSet, WindSchedule

#: Version of the command schema; a command may state it as ``"version": 1``.
SCHEMA_VERSION = 1
#: Longest command text accepted, characters (a 10000-row csv profile is ~0.3 MB).
MAX_COMMAND_CHARS = 1_000_000
#: Longest experiment name (it ends up in logs, bag metadata and file names).
MAX_NAME_CHARS = 128
#: Longest command id (echoed in every answer and progress event of the command).
MAX_ID_CHARS = 128
ACTIONS = ("start", "stop")
#: Largest |component| of an initial state: psi, psi' as for a kick (the cubic C_N model is
#: far out of range beyond 1 rad); w, w' as the divergence bound psi_max (absorber cycles
#: reach |w| ~ 17 |psi| near resonance).
INITIAL_MAX = {"psi": 1.0, "dpsi": 1.0, "w": 20.0, "dw": 20.0}

_VERSION = Key("version", {"const": SCHEMA_VERSION}, "schema version; only 1 is accepted",
               default=SCHEMA_VERSION)
_ID = Key("id", {"type": "string", "maxLength": MAX_ID_CHARS,
                 "pattern": r'^[^"\\\x00-\x1f\x7f]*$'},
          "the sender's id of this command, echoed in its answer and in every progress event "
          "of the experiment it starts (default: one made by the node)")
_NAME = Key("name", {"type": "string", "maxLength": MAX_NAME_CHARS,
                     "pattern": r"^[^\x00-\x1f\x7f]*$"},
            "experiment id, no control characters; '' = unnamed", default="")
#: The keys of each action, declared (the schema document is generated from them).
COMMAND_KEYS: dict[str, tuple[Key, ...]] = {
    "start": (
        _VERSION, _ID, Key("action", {"const": "start"}, "start an experiment", required=True),
        _NAME, Key("profile", {"$ref": "#/$defs/profile"}, "the wind profile", required=True),
        Key("replace", {"type": "boolean"}, "true: replace a running experiment; false: be "
            "refused while one runs", default=True),
        Key("initial", {"type": "object", "minProperties": 1, "additionalProperties": False,
                        "properties": {k: {"type": "number", "minimum": -m, "maximum": m}
                                       for k, m in INITIAL_MAX.items()}},
            "state set when the experiment starts, before its first kick: any of psi, dpsi, "
            "w, dw (the rest 0), |psi|, |dpsi| <= 1, |w|, |dw| <= 20 (INITIAL_MAX); absent = "
            "keep the state")),
    "stop": (
        _VERSION, _ID, Key("action", {"const": "stop"}, "end the experiment", required=True),
        _NAME, Key("u", {"anyOf": [WIND_SCHEMA, {"type": "null"}]},
                   "wind to go to; null = hold the current wind"),
        Key("ramp_in", INTERVAL_OR_ZERO_SCHEMA, "with u: ramp time to u, tau; 0 = a step",
            default=0.0)),
}
_KEYS = {action: tuple(k.name for k in keys) for action, keys in COMMAND_KEYS.items()}
_WHERE = "wind command"


@dataclass(frozen=True)
class WindCommand:
    """A validated wind command.

    Attributes:
        action: 'start' or 'stop'.
        profile: the experiment's profile ('start' only).
        name: experiment id, free text without control characters; '' = unnamed.
        replace: 'start' only: replace a running experiment (True) or be refused (False).
        u: 'stop' only: wind to go to; None = hold the current wind.
        ramp_in: 'stop' only, with ``u``: ramp time to ``u``, tau; 0 = step.
        id: the sender's id of this command, echoed in its answer and progress events;
            '' = none given (the wind node then makes one).
        initial: 'start' only: (psi, psi', w, w') set when the experiment starts (for
            example on a galloping branch); None = keep the current state.
    """

    action: str
    _: KW_ONLY
    profile: Profile | None = None
    name: str = ""
    replace: bool = True
    u: float | None = None
    ramp_in: float = 0.0
    id: str = ""
    initial: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            msg = f"{_WHERE}: action must be one of 'start', 'stop', got {show(self.action)}"
            raise WindSpecError(msg)
        _check_name(self.name)
        _check_id(self.id)
        if not isinstance(self.replace, bool):
            msg = f"{_WHERE}: replace must be true or false, got {show(self.replace)}"
            raise WindSpecError(msg)
        if self.action == "start":
            if not isinstance(self.profile, tuple(PROFILE_TYPES.values())):
                msg = f"{_WHERE}: a 'start' needs a profile, got {show(self.profile)}"
                raise WindSpecError(msg)
            if self.u is not None or self.ramp_in != 0.0:
                msg = f"{_WHERE}: u and ramp_in belong to 'stop', not 'start'"
                raise WindSpecError(msg)
            if self.initial is not None:
                object.__setattr__(self, "initial", parse_initial(self.initial))
            return
        if self.initial is not None:
            msg = f"{_WHERE}: initial belongs to 'start', not 'stop'"
            raise WindSpecError(msg)
        if self.profile is not None:
            msg = f"{_WHERE}: a 'stop' takes no profile"
            raise WindSpecError(msg)
        if not self.replace:
            msg = f"{_WHERE}: replace belongs to 'start', not 'stop'"
            raise WindSpecError(msg)
        try:
            if self.u is not None:
                object.__setattr__(self, "u", check_wind("stop", "u", self.u))
            ramp = check_interval("stop", "ramp_in", self.ramp_in, zero_ok=True)
        except FieldError as exc:
            msg = f"{_WHERE}: {exc.key} {exc.problem}"
            raise WindSpecError(msg) from None
        if ramp != 0.0 and self.u is None:
            msg = f"{_WHERE}: ramp_in = {ramp!r} needs u (the wind to ramp to)"
            raise WindSpecError(msg)
        object.__setattr__(self, "ramp_in", ramp)


def parse_initial(value: Any, *, where: str = f"{_WHERE}: initial"
                  ) -> tuple[float, float, float, float]:
    """(psi, psi', w, w') from a mapping of some of psi, dpsi, w, dw (the rest 0).

    A 4-sequence in that order is accepted too (the form :func:`command_to_dict` keeps).

    Raises:
        WindSpecError: not a mapping, an unknown key, or a value that is not a finite
            number within +-INITIAL_MAX; named with ``where``.
    """
    if isinstance(value, (list, tuple)) and len(value) == len(STATE_KEYS):
        value = dict(zip(STATE_KEYS, value, strict=True))
    if not isinstance(value, Mapping) or not value:
        msg = (f"{where} must be a mapping of {', '.join(STATE_KEYS)} (for example "
               f"{{psi: 0.4}}), got {show(value)}")
        raise WindSpecError(msg)
    state = [0.0, 0.0, 0.0, 0.0]
    for key, v in value.items():
        if key not in STATE_KEYS:
            msg = f"{where}.{key} is not a state component (allowed: {', '.join(STATE_KEYS)})"
            raise WindSpecError(msg)
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
        if not ok or abs(v) > INITIAL_MAX[key]:
            msg = (f"{where}.{key} must be a finite number with |{key}| <= "
                   f"INITIAL_MAX[{key!r}] = {INITIAL_MAX[key]:g}, got {show(v)}")
            raise WindSpecError(msg)
        state[STATE_KEYS.index(key)] = float(v)
    return (state[0], state[1], state[2], state[3])


def _check_name(name: Any) -> None:
    if not isinstance(name, str):
        msg = f"{_WHERE}: name must be a string, got {show(name)}"
        raise WindSpecError(msg)
    if len(name) > MAX_NAME_CHARS:
        msg = (f"{_WHERE}: name is {len(name)} characters, more than MAX_NAME_CHARS = "
               f"{MAX_NAME_CHARS}: {show(name)}")
        raise WindSpecError(msg)
    if not name.isprintable():
        msg = f"{_WHERE}: name must not hold control characters, got {show(name)}"
        raise WindSpecError(msg)


def _check_id(cid: Any) -> None:
    if not isinstance(cid, str):
        msg = f"{_WHERE}: id must be a string, got {show(cid)}"
        raise WindSpecError(msg)
    if len(cid) > MAX_ID_CHARS or not cid.isprintable() or '"' in cid or "\\" in cid:
        msg = (f"{_WHERE}: id must be at most MAX_ID_CHARS = {MAX_ID_CHARS} printable "
               f"characters without quotes or backslashes, got {show(cid)}")
        raise WindSpecError(msg)


# An id as the first key: recoverable even when the rest of the text is not valid JSON.
_LEADING_ID = re.compile(r'\s*\{\s*"id"\s*:\s*"([^"\\]*)"')


def command_id(text: Any) -> str | None:
    """The id a command's text carries, if any, even when the command is invalid.

    The ``id`` of a JSON object (when it is a valid id), else an id given as the first
    key of text that is not valid JSON (``{"id": "...", ...``). None when there is none.
    """
    if not isinstance(text, str) or len(text) > MAX_COMMAND_CHARS:
        return None
    try:
        data = json.loads(text)
    except (ValueError, RecursionError):
        m = _LEADING_ID.match(text)
        data = {"id": m.group(1)} if m else None
    cid = data.get("id") if isinstance(data, dict) else None
    try:
        _check_id(cid)
    except WindSpecError:
        return None
    return cid or None


class _NonFinite:
    """A NaN/Infinity token or an overflowing literal, kept so the key check can name it."""

    __slots__ = ("token",)

    def __init__(self, token: str) -> None:
        self.token = token

    def __repr__(self) -> str:
        return self.token


def _parse_float(text: str) -> float | _NonFinite:
    x = float(text)
    return x if math.isfinite(x) else _NonFinite(text)


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            msg = f"{_WHERE}: duplicate key {key!r}"
            raise WindSpecError(msg)
        out[key] = value
    return out


def parse_command(text: Any, *, base_dir: str | Path | None = None,
                  csv_dir: str | Path | None = None) -> WindCommand:
    """Validated command from JSON text.

    Python's json accepts NaN and Infinity tokens and turns 1e400 into inf; here they
    are rejected, naming the key. Duplicate keys are rejected too.

    Args:
        text: the JSON (for example std_msgs/String.data).
        base_dir: directory a relative csv ``path`` is resolved against (default: cwd).
        csv_dir: the only directory a csv ``path`` may name a file in (see
            :func:`~seesaw_ros.wind.profiles.profile_from_dict`).

    Raises:
        WindSpecError: naming the offending key and value.
    """
    if not isinstance(text, str):
        msg = f"{_WHERE} must be JSON text, got {type(text).__name__}"
        raise WindSpecError(msg)
    if len(text) > MAX_COMMAND_CHARS:
        msg = (f"{_WHERE} is {len(text)} characters, more than MAX_COMMAND_CHARS = "
               f"{MAX_COMMAND_CHARS}")
        raise WindSpecError(msg)
    try:
        data = json.loads(text, parse_constant=_NonFinite, parse_float=_parse_float,
                          object_pairs_hook=_unique_keys)
    except WindSpecError:
        raise
    except (ValueError, RecursionError) as exc:
        msg = f"{_WHERE} is not valid JSON: {exc}"
        raise WindSpecError(msg) from None
    return command_from_dict(data, base_dir=base_dir, csv_dir=csv_dir)


def command_from_dict(d: Any, *, base_dir: str | Path | None = None,
                      csv_dir: str | Path | None = None) -> WindCommand:
    """Validated command from its dict form (parsed JSON, a parameter, an experiment file).

    Raises:
        WindSpecError: naming the offending key and value.
    """
    if not isinstance(d, Mapping):
        kind = "array" if isinstance(d, list) else type(d).__name__
        msg = f"{_WHERE} must be a JSON object, got {kind}: {show(d)}"
        raise WindSpecError(msg)
    if "action" not in d:
        msg = f"{_WHERE}: action is required ('start' or 'stop')"
        raise WindSpecError(msg)
    action = d["action"]
    if not isinstance(action, str) or action not in ACTIONS:
        msg = f"{_WHERE}: action must be one of 'start', 'stop', got {show(action)}"
        raise WindSpecError(msg)
    allowed = _KEYS[action]
    for key in d:
        if key not in allowed:
            msg = (f"{_WHERE}: {key!r} is not a key of a {action!r} command "
                   f"(allowed: {', '.join(allowed)})")
            raise WindSpecError(msg)
    if "version" in d:
        v = d["version"]
        if isinstance(v, bool) or v != SCHEMA_VERSION:
            msg = f"{_WHERE}: version must be {SCHEMA_VERSION}, got {show(v)}"
            raise WindSpecError(msg)
    name = d.get("name", "")
    cid = d.get("id", "")
    if action == "stop":
        return WindCommand("stop", name=name, u=d.get("u"), ramp_in=d.get("ramp_in", 0.0),
                           id=cid)
    if "profile" not in d:
        msg = f"{_WHERE}: profile is required for 'start'"
        raise WindSpecError(msg)
    try:
        profile = profile_from_dict(d["profile"], where="profile", base_dir=base_dir,
                                    csv_dir=csv_dir)
    except WindSpecError as exc:
        msg = f"{_WHERE}: {exc}"
        raise WindSpecError(msg) from None
    return WindCommand("start", profile=profile, name=name, replace=d.get("replace", True),
                       id=cid, initial=d.get("initial"))


def command_to_dict(cmd: WindCommand) -> dict[str, Any]:
    """JSON-ready form; :func:`command_from_dict` inverts it."""
    d: dict[str, Any] = {"version": SCHEMA_VERSION, "action": cmd.action}
    if cmd.id:
        d["id"] = cmd.id
    if cmd.name:
        d["name"] = cmd.name
    if cmd.action == "start":
        assert cmd.profile is not None
        d["profile"] = cmd.profile.to_dict()
        d["replace"] = cmd.replace
        if cmd.initial is not None:
            d["initial"] = dict(zip(STATE_KEYS, cmd.initial, strict=True))
    else:
        if cmd.u is not None:
            d["u"] = cmd.u
            d["ramp_in"] = cmd.ramp_in
    return d


def command_to_json(cmd: WindCommand) -> str:
    """JSON text that :func:`parse_command` turns back into an equal command."""
    return json.dumps(command_to_dict(cmd), allow_nan=False)


def describe(cmd: WindCommand, *, running: bool = True) -> str:
    """One-line human summary, e.g. for a log line or a status message.

    ``running``: an experiment runs as ``cmd`` arrives; only then does a start say whether
    it replaces it.
    """
    who = f" {cmd.name!r}" if cmd.name else ""
    if cmd.action == "start":
        assert cmd.profile is not None
        how = "replaces a running experiment" if cmd.replace else "refused while one runs"
        init = ("" if cmd.initial is None else ", from state " + ", ".join(
            f"{k}={v:.6g}" for k, v in zip(STATE_KEYS, cmd.initial, strict=True) if v))
        return f"start{who}: {cmd.profile.summary()}{init}" + (f" ({how})" if running else "")
    if cmd.u is None:
        return f"stop{who}: hold the current wind"
    if cmd.ramp_in:
        return f"stop{who}: ramp to U={cmd.u:.6g} over {cmd.ramp_in:.6g} tau, then hold"
    return f"stop{who}: step to U={cmd.u:.6g} and hold"


def command_schedule(cmd: WindCommand, *, t0: float, u_now: float,
                     running: str | None = None) -> WindSchedule:
    """The schedule a wind node publishes for ``cmd`` arriving at sim time ``t0``.

    Args:
        cmd: the command.
        t0: current sim time, tau; the experiment starts here.
        u_now: wind applied at ``t0``.
        running: name of the running experiment ('' if unnamed), None if none runs.

    Raises:
        WindSpecError: a 'start' with replace=false while an experiment runs, or bad t0/u_now.
    """
    if cmd.action == "start":
        assert cmd.profile is not None
        if running is not None and not cmd.replace:
            label = repr(running) if running else "(unnamed)"
            who = f" {cmd.name!r}" if cmd.name else ""
            msg = f"{_WHERE}: start{who} has replace=false but experiment {label} is running"
            raise WindSpecError(msg)
        schedule = cmd.profile.schedule(t0, u_now)
        if cmd.initial is not None:
            schedule = dataclasses.replace(schedule, states=(StateSet(t0, cmd.initial),))
        return schedule
    points = [] if cmd.u is None else [(cmd.ramp_in, cmd.u)]
    return assemble(t0, u_now, ramp_in=0.0, points=points, plateaus=[], kick=0.0)
