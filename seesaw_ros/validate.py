"""Pure validators of the messages the rig's nodes and client receive (no rclpy).

Each takes what a subscription callback gets (a String's text, a state block's data and
layout sizes) and returns the checked value, or raises
:class:`~seesaw_ros.errors.MessageError` naming the topic, what is wrong and what was
expected. The node shells run them before a callback sees a message
(``seesaw_ros.nodes.common.Inputs``), so one bad message is dropped, never fatal.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from seesaw_ros.errors import MessageError, SeesawError
from seesaw_ros.topics import ESTIMATE_COLUMNS, STATE_COLUMNS

if TYPE_CHECKING:
    from seesaw_ros.wind.schedule import WindSchedule

#: Longest JSON text accepted on a rig topic, characters (a schedule from a 1 MB command
#: with a 10000-row csv profile is well below it).
MAX_JSON_CHARS = 8_000_000

_NUMBER = "number"
_KINDS: dict[str, tuple[type, ...]] = {
    "string": (str,), "number": (int, float), "boolean": (bool,), "object": (dict,),
}

#: The keys a receiver relies on, per JSON topic: key -> JSON kind. Other keys are not
#: checked (the pages document them).
JSON_FIELDS: dict[str, dict[str, str]] = {
    "simulator/status": {"state": "string", "t": _NUMBER, "u": _NUMBER, "variant": "string",
                         "sent": "object"},
    "wind/status": {"accepted": "boolean", "t": _NUMBER},
    "wind/progress": {"event": "string", "t": _NUMBER},
    "analysis/events": {"type": "string", "t": _NUMBER},
    "analysis/plateaus": {"type": "string", "u": _NUMBER},
    "analysis/prediction": {"type": "string", "t": _NUMBER},
    "recorder/status": {"received": "object"},
}

_T = TypeVar("_T")


def _show(text: str, limit: int = 60) -> str:
    return repr(text[:limit]) + ("..." if len(text) > limit else "")


def _constant(token: str) -> None:
    msg = f"non-finite number {token}"
    raise ValueError(msg)


def _finite_float(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        _constant(text)
    return x


def _schedule(data: dict[str, Any]) -> WindSchedule:
    from seesaw_ros.wind.schedule import WindSchedule

    return WindSchedule.from_dict(data)


def _sim_status(data: dict[str, Any]) -> None:
    settled = data.get("settled")
    if settled is None:
        return
    if (not isinstance(settled, list) or len(settled) != 2
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                       and math.isfinite(x) for x in settled)):
        msg = f"'settled' must be [t0, t] (two finite numbers), got {_show(repr(settled))}"
        raise ValueError(msg)


def _prediction(data: dict[str, Any]) -> None:
    if data["type"] == "identification":
        return
    if data["type"] != "prediction":
        msg = f"'type' must be 'identification' or 'prediction', got {_show(repr(data['type']))}"
        raise ValueError(msg)
    if not isinstance(data.get("status"), str):
        msg = f"'status' must be a string, got {_show(repr(data.get('status')))}"
        raise TypeError(msg)
    for key in ("after_u", "predicted_u", "low", "high"):
        x = data.get(key)
        if x is not None and (isinstance(x, bool) or not isinstance(x, (int, float))
                              or x < 0):
            msg = f"{key!r} must be a number >= 0 or null, got {_show(repr(x))}"
            raise ValueError(msg)
    if data["status"] == "ok" and data.get("predicted_u") is None:
        msg = "'predicted_u' must be a number when 'status' is 'ok'"
        raise ValueError(msg)


#: Whole-payload checks beyond the keys, per topic: raise on a bad payload.
_PAYLOAD_CHECKS: dict[str, Callable[[dict[str, Any]], Any]] = {
    "wind/schedule": _schedule, "simulator/status": _sim_status,
    "analysis/prediction": _prediction}


def json_object(topic: str, text: Any) -> dict[str, Any]:
    """The JSON object a String on ``topic`` carries, with the keys :data:`JSON_FIELDS` names.

    Raises:
        MessageError: not text, longer than :data:`MAX_JSON_CHARS`, not strict JSON (NaN,
            Infinity and overflowing numbers are refused), not an object, a relied-on key
            missing or of the wrong kind, or (``wind/schedule``) not a valid schedule.
    """
    data = _fields(topic, text)
    check = _PAYLOAD_CHECKS.get(topic)
    if check is not None:
        _payload(topic, check, data)
    return data


def wind_schedule(text: Any) -> WindSchedule:
    """The schedule a ``wind/schedule`` String carries, checked as :func:`json_object`
    checks it, built once.

    Raises:
        MessageError: as :func:`json_object`.
    """
    return _payload("wind/schedule", _schedule, _fields("wind/schedule", text))


def _payload(topic: str, check: Callable[[dict[str, Any]], _T], data: dict[str, Any]) -> _T:
    try:
        return check(data)
    except (SeesawError, ValueError, TypeError) as exc:
        msg = f"{topic}: {exc}"
        raise MessageError(msg) from None


def _fields(topic: str, text: Any) -> dict[str, Any]:
    """The JSON object of ``text`` with the keys :data:`JSON_FIELDS` names checked."""
    if not isinstance(text, str):
        msg = f"{topic}: expected JSON text, got {type(text).__name__}"
        raise MessageError(msg)
    if len(text) > MAX_JSON_CHARS:
        msg = (f"{topic}: message is {len(text)} characters, more than MAX_JSON_CHARS = "
               f"{MAX_JSON_CHARS}")
        raise MessageError(msg)
    try:
        data = json.loads(text, parse_constant=_constant, parse_float=_finite_float)
    except (ValueError, RecursionError) as exc:
        msg = f"{topic}: not valid JSON ({exc}): {_show(text)}"
        raise MessageError(msg) from None
    if not isinstance(data, dict):
        kind = "array" if isinstance(data, list) else type(data).__name__
        msg = f"{topic}: expected a JSON object, got {kind}: {_show(text)}"
        raise MessageError(msg)
    for key, kind in JSON_FIELDS.get(topic, {}).items():
        value = data.get(key)
        ok = isinstance(value, _KINDS[kind]) and not (kind == _NUMBER and isinstance(value, bool))
        if not ok:
            got = "missing" if key not in data else f"{type(value).__name__} {value!r:.40}"
            msg = f"{topic}: key {key!r} must be a JSON {kind}, got {got}"
            raise MessageError(msg)
    return data


def finite_number(topic: str, value: Any, *, low: float = -math.inf,
                  high: float = math.inf) -> float:
    """``value`` as a float in [low, high].

    Raises:
        MessageError: not a number, not finite or out of range.
    """
    try:
        x = float(value)
    except (TypeError, ValueError):
        msg = f"{topic}: expected a number, got {value!r:.40}"
        raise MessageError(msg) from None
    if not (math.isfinite(x) and low <= x <= high):
        msg = f"{topic}: value {x!r} is not finite or not in [{low:g}, {high:g}]"
        raise MessageError(msg)
    return x


def clock_seconds(topic: str, sec: int, nanosec: int) -> float:
    """A builtin_interfaces/Time as seconds.

    Raises:
        MessageError: negative seconds or nanoseconds outside 0 .. 10^9 - 1.
    """
    if sec < 0 or not 0 <= nanosec < 1_000_000_000:
        msg = (f"{topic}: time sec={sec}, nanosec={nanosec} is not a valid time "
               "(sec >= 0, 0 <= nanosec < 10^9)")
        raise MessageError(msg)
    return ns_to_tau(sec * 1_000_000_000 + nanosec)


def ns_to_tau(ns: int) -> float:
    """Integer nanoseconds as tau, correctly rounded: ``ns * 1e-9`` rounds twice, and put
    a sim time of 30000 tau at 30000.000000000004, off the sample grid."""
    return ns / 1e9


def state_rows(topic: str, data: Any, sizes: Sequence[int],
               columns: int = len(STATE_COLUMNS)) -> np.ndarray:
    """Rows of a state block from its flat data and its layout's dim sizes.

    The layout must be (rows, ``columns``) and hold exactly the data; every value must be
    finite and the times strictly increasing. An empty block (rows 0) is the simulator's
    end-of-schedule marker.

    Raises:
        MessageError: naming the layout and the data length, or the first bad value.
    """
    flat = np.asarray(data, dtype=np.float64) if not isinstance(data, np.ndarray) else data
    if flat.ndim != 1:
        flat = flat.reshape(-1)
    sizes = [int(s) for s in sizes]
    if len(sizes) != 2 or sizes[1] != columns or sizes[0] * columns != flat.size:
        msg = (f"{topic}: layout dims {sizes} do not describe {flat.size} values as "
               f"(rows, {columns}) rows")
        raise MessageError(msg)
    rows = flat.reshape(sizes[0], columns)
    if not np.all(np.isfinite(rows)):
        bad = int(np.argwhere(~np.isfinite(rows))[0][0])
        msg = f"{topic}: row {bad} holds a non-finite value"
        raise MessageError(msg)
    if len(rows) > 1 and not np.all(np.diff(rows[:, 0]) > 0):
        msg = f"{topic}: sample times are not strictly increasing"
        raise MessageError(msg)
    return rows


def estimate_row(topic: str, data: Any) -> dict[str, float]:
    """An analysis estimate (one row of ESTIMATE_COLUMNS) as a mapping.

    Raises:
        MessageError: not exactly one row, or a non-finite t, u or onset-state code.
    """
    values = [float(x) for x in data]
    if len(values) != len(ESTIMATE_COLUMNS):
        msg = f"{topic}: expected {len(ESTIMATE_COLUMNS)} values, got {len(values)}"
        raise MessageError(msg)
    row = dict(zip(ESTIMATE_COLUMNS, values))
    for key in ("t", "u", "state"):
        if not math.isfinite(row[key]):
            msg = f"{topic}: {key} = {row[key]!r} must be finite"
            raise MessageError(msg)
    from seesaw_ros.analysis import OnsetState

    if row["state"] != int(row["state"]) or not 0 <= row["state"] < len(OnsetState):
        msg = f"{topic}: state = {row['state']!r} is not an onset-state code"
        raise MessageError(msg)
    return row

