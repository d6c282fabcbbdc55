"""Wind commands: the JSON a wind node receives (std_msgs/String or a start-up parameter).

A 'start' command carries a profile and replaces any running experiment (unless
``replace`` is false, then it is refused while one runs). A 'stop' command ends the
experiment and holds the current wind, or goes to ``u`` (optionally over ``ramp_in``).
The schema, its limits and every rejection reason are in msgs_docs/wind_command_schema.md.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import KW_ONLY, dataclass
from pathlib import Path
from typing import Any

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.profiles import (
    PROFILE_TYPES,
    Profile,
    _assemble,
    _FieldError,
    _interval,
    _show,
    _wind,
    profile_from_dict,
)
from seesaw_ros.wind.schedule import WindSchedule

#: Version of the command schema; a command may state it as ``"version": 1``.
SCHEMA_VERSION = 1
#: Longest command text accepted, characters (a 10000-row csv profile is ~0.3 MB).
MAX_COMMAND_CHARS = 1_000_000
#: Longest experiment name (it ends up in logs, bag metadata and file names).
MAX_NAME_CHARS = 128
ACTIONS = ("start", "stop")

_KEYS = {
    "start": ("version", "action", "name", "profile", "replace"),
    "stop": ("version", "action", "name", "u", "ramp_in"),
}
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
    """

    action: str
    _: KW_ONLY
    profile: Profile | None = None
    name: str = ""
    replace: bool = True
    u: float | None = None
    ramp_in: float = 0.0

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            msg = f"{_WHERE}: action must be one of 'start', 'stop', got {_show(self.action)}"
            raise WindSpecError(msg)
        _check_name(self.name)
        if not isinstance(self.replace, bool):
            msg = f"{_WHERE}: replace must be true or false, got {_show(self.replace)}"
            raise WindSpecError(msg)
        if self.action == "start":
            if not isinstance(self.profile, tuple(PROFILE_TYPES.values())):
                msg = f"{_WHERE}: a 'start' needs a profile, got {_show(self.profile)}"
                raise WindSpecError(msg)
            if self.u is not None or self.ramp_in != 0.0:
                msg = f"{_WHERE}: u and ramp_in belong to 'stop', not 'start'"
                raise WindSpecError(msg)
            return
        if self.profile is not None:
            msg = f"{_WHERE}: a 'stop' takes no profile"
            raise WindSpecError(msg)
        if not self.replace:
            msg = f"{_WHERE}: replace belongs to 'start', not 'stop'"
            raise WindSpecError(msg)
        try:
            if self.u is not None:
                object.__setattr__(self, "u", _wind("stop", "u", self.u))
            ramp = _interval("stop", "ramp_in", self.ramp_in, zero_ok=True)
        except _FieldError as exc:
            msg = f"{_WHERE}: {exc.key} {exc.problem}"
            raise WindSpecError(msg) from None
        if ramp != 0.0 and self.u is None:
            msg = f"{_WHERE}: ramp_in = {ramp!r} needs u (the wind to ramp to)"
            raise WindSpecError(msg)
        object.__setattr__(self, "ramp_in", ramp)


def _check_name(name: Any) -> None:
    if not isinstance(name, str):
        msg = f"{_WHERE}: name must be a string, got {_show(name)}"
        raise WindSpecError(msg)
    if len(name) > MAX_NAME_CHARS:
        msg = (f"{_WHERE}: name is {len(name)} characters, more than MAX_NAME_CHARS = "
               f"{MAX_NAME_CHARS}: {_show(name)}")
        raise WindSpecError(msg)
    if not name.isprintable():
        msg = f"{_WHERE}: name must not hold control characters, got {_show(name)}"
        raise WindSpecError(msg)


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
        msg = f"{_WHERE} must be a JSON object, got {kind}: {_show(d)}"
        raise WindSpecError(msg)
    if "action" not in d:
        msg = f"{_WHERE}: action is required ('start' or 'stop')"
        raise WindSpecError(msg)
    action = d["action"]
    if not isinstance(action, str) or action not in ACTIONS:
        msg = f"{_WHERE}: action must be one of 'start', 'stop', got {_show(action)}"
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
            msg = f"{_WHERE}: version must be {SCHEMA_VERSION}, got {_show(v)}"
            raise WindSpecError(msg)
    name = d.get("name", "")
    if action == "stop":
        return WindCommand("stop", name=name, u=d.get("u"), ramp_in=d.get("ramp_in", 0.0))
    if "profile" not in d:
        msg = f"{_WHERE}: profile is required for 'start'"
        raise WindSpecError(msg)
    try:
        profile = profile_from_dict(d["profile"], where="profile", base_dir=base_dir,
                                    csv_dir=csv_dir)
    except WindSpecError as exc:
        msg = f"{_WHERE}: {exc}"
        raise WindSpecError(msg) from None
    return WindCommand("start", profile=profile, name=name, replace=d.get("replace", True))


def command_to_dict(cmd: WindCommand) -> dict[str, Any]:
    """JSON-ready form; :func:`command_from_dict` inverts it."""
    d: dict[str, Any] = {"version": SCHEMA_VERSION, "action": cmd.action}
    if cmd.name:
        d["name"] = cmd.name
    if cmd.action == "start":
        assert cmd.profile is not None  # noqa: S101 - guaranteed by WindCommand
        d["profile"] = cmd.profile.to_dict()
        d["replace"] = cmd.replace
    else:
        if cmd.u is not None:
            d["u"] = cmd.u
            d["ramp_in"] = cmd.ramp_in
    return d


def command_to_json(cmd: WindCommand) -> str:
    """JSON text that :func:`parse_command` turns back into an equal command."""
    return json.dumps(command_to_dict(cmd), allow_nan=False)


def describe(cmd: WindCommand) -> str:
    """One-line human summary, e.g. for a log line or a status message."""
    who = f" {cmd.name!r}" if cmd.name else ""
    if cmd.action == "start":
        assert cmd.profile is not None  # noqa: S101 - guaranteed by WindCommand
        how = "replaces a running experiment" if cmd.replace else "refused while one runs"
        return f"start{who}: {cmd.profile.summary()} ({how})"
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
        assert cmd.profile is not None  # noqa: S101 - guaranteed by WindCommand
        if running is not None and not cmd.replace:
            label = repr(running) if running else "(unnamed)"
            who = f" {cmd.name!r}" if cmd.name else ""
            msg = f"{_WHERE}: start{who} has replace=false but experiment {label} is running"
            raise WindSpecError(msg)
        return cmd.profile.schedule(t0, u_now)
    points = [] if cmd.u is None else [(cmd.ramp_in, cmd.u)]
    return _assemble(t0, u_now, ramp_in=0.0, points=points, plateaus=[], kick=0.0)
