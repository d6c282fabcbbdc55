"""Field checks and key declarations shared by the wind profiles and commands.

Every check raises :class:`FieldError` naming the owner, the key and the value;
:func:`~seesaw_ros.wind.profiles.profile_from_dict` re-labels it with the key's path in
the enclosing document. A :class:`Key` declares one key of a profile or command: its
JSON Schema fragment and its meaning, from which the schema document is generated.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from decimal import Decimal, localcontext
from typing import Any

from seesaw_ros.errors import WindSpecError

#: Largest wind accepted. With the paper's eps = 1.33e-3, beta1 = 1.285, c1 = -3 the
#: aerodynamic stiffness eps*beta1^2*U^2/|c1| is 1.83 at U = 50, larger than the unit
#: structural stiffness, so the premise that wind forces are O(eps) is void. The paper's
#: largest wind is about 12; a value above 50 is a unit error (e.g. m/s), not an experiment.
U_MAX = 50.0
#: Most levels (staircase, sweep: both legs) or rows (csv) one profile may have. The
#: schedule goes to the simulator as one message; 10000 levels are ~20000 breakpoints.
MAX_LEVELS = 10_000
#: Longest finite profile, tau. The largest planned experiment (57-level sweep, dwell
#: 2000) is 1.1e5 tau; 1e7 tau (~1.6e6 periods) is a runaway or a unit error.
MAX_DURATION = 1e7
#: Shortest positive interval (dwell, duration, t_step, transition, ramp_in, csv spacing),
#: tau. Far below any useful integration step (a period is 2*pi); shorter is a unit error.
MIN_INTERVAL = 1e-3
#: Smallest level spacing of a generated staircase or sweep.
MIN_STEP = 1e-6
#: Largest |kick| (psi' impulse, rad/tau). With unit natural frequency a kick dpsi gives
#: amplitude ~|dpsi| rad; above 1 rad (57 deg) the cubic C_N model is far out of range.
KICK_MAX = 1.0
#: Largest csv file read, bytes (10000 rows of "t,U" fit in a few hundred kB).
MAX_CSV_BYTES = 2_000_000

#: Relative slack when checking that ``step`` divides a level range.
_DIVIDE_TOL = 1e-9


class FieldError(WindSpecError):
    """A bad field; :func:`~seesaw_ros.wind.profiles.profile_from_dict` re-labels it."""

    def __init__(self, owner: str, key: str | None, problem: str, *, row: int | None = None):
        self.key = key
        self.problem = problem
        self.row = row
        super().__init__(f"{owner}.{key} {problem}" if key else f"{owner}: {problem}")


def show(value: Any) -> str:
    """``repr(value)``, cut to 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def check_number(owner: str, key: str, value: Any) -> float:
    x = math.nan
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        try:
            x = float(value)
        except OverflowError:
            pass
    if not math.isfinite(x):
        msg = f"must be a finite number, got {show(value)}"
        raise FieldError(owner, key, msg)
    return x


def check_wind(owner: str, key: str, value: Any) -> float:
    u = check_number(owner, key, value)
    if u < 0.0:
        raise FieldError(owner, key, f"must be >= 0 (wind cannot be negative), got {u!r}")
    if u > U_MAX:
        raise FieldError(owner, key, f"must be <= U_MAX = {U_MAX:g}, got {u!r}")
    return u


def check_interval(owner: str, key: str, value: Any, *, zero_ok: bool = False) -> float:
    t = check_number(owner, key, value)
    if zero_ok and t == 0.0:
        return t
    low = ">= 0" if zero_ok else "> 0"
    if t <= 0.0:
        raise FieldError(owner, key, f"must be {low} tau, got {t!r}")
    if t < MIN_INTERVAL:
        extra = " (or 0)" if zero_ok else ""
        msg = f"must be >= MIN_INTERVAL = {MIN_INTERVAL:g} tau{extra}, got {t!r}"
        raise FieldError(owner, key, msg)
    if t > MAX_DURATION:
        msg = f"must be <= MAX_DURATION = {MAX_DURATION:g} tau, got {t!r}"
        raise FieldError(owner, key, msg)
    return t


def check_kick(owner: str, value: Any) -> float:
    k = check_number(owner, "kick", value)
    if abs(k) > KICK_MAX:
        msg = f"must satisfy |kick| <= KICK_MAX = {KICK_MAX:g}, got {k!r}"
        raise FieldError(owner, "kick", msg)
    return k


def check_total(owner: str, total: float) -> float:
    if total > MAX_DURATION:
        msg = f"total duration {total:g} tau exceeds MAX_DURATION = {MAX_DURATION:g} tau"
        raise FieldError(owner, None, msg)
    return total


def check_sequence(owner: str, key: str, value: Any) -> Sequence[Any]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
        raise FieldError(owner, key, f"must be a list, got {show(value)}")
    return value


def set_field(obj: object, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def grid(owner: str, keys: tuple[str, str], start: Any, stop: Any, step: Any
          ) -> tuple[float, ...]:
    """Levels start, start +- step, ..., stop, exact and reproducible.

    Level i is the decimal start + i*step computed exactly from the shortest decimal
    forms of ``start`` and ``step`` and rounded once to a double, so 0.5 + 3*0.1 is the
    double 0.8, not 0.8000000000000000444. The last level is ``stop`` itself.
    """
    lo = check_wind(owner, keys[0], start)
    hi = check_wind(owner, keys[1], stop)
    s = check_number(owner, "step", step)
    if s < MIN_STEP:
        raise FieldError(owner, "step", f"must be >= MIN_STEP = {MIN_STEP:g}, got {s!r}")
    ratio = abs(hi - lo) / s
    if ratio + 1.0 > MAX_LEVELS:
        msg = (f"= {s!r} makes {math.floor(ratio) + 1} levels from {lo!r} to {hi!r}, "
               f"more than MAX_LEVELS = {MAX_LEVELS}")
        raise FieldError(owner, "step", msg)
    n = round(ratio)
    if abs(ratio - n) > _DIVIDE_TOL * max(1.0, ratio):
        msg = (f"= {s!r} does not divide the range {lo!r}..{hi!r} into whole steps "
               f"(|{hi!r} - {lo!r}| / {s!r} = {ratio!r})")
        raise FieldError(owner, "step", msg)
    with localcontext() as ctx:
        ctx.prec = 60
        d0 = Decimal(repr(lo))
        ds = Decimal(repr(s)) if hi >= lo else -Decimal(repr(s))
        return (*(float(d0 + i * ds) for i in range(n)), hi)




@dataclass(frozen=True)
class Key:
    """One key of a profile, a command or a sub-object.

    Attributes:
        name: the key.
        schema: its JSON Schema fragment (type and limits).
        doc: what it means, one sentence or two (goes into the schema's description).
        required: whether it must be given.
        default: the value when left out (informational; None = no default).
    """

    name: str
    schema: Mapping[str, Any]
    doc: str
    required: bool = False
    default: Any = None
    extra: Mapping[str, Any] = field(default_factory=dict)


#: JSON Schema fragments of the checks above.
WIND_SCHEMA = {"type": "number", "minimum": 0.0, "maximum": U_MAX}
INTERVAL_SCHEMA = {"type": "number", "minimum": MIN_INTERVAL, "maximum": MAX_DURATION}
INTERVAL_OR_ZERO_SCHEMA = {"anyOf": [{"const": 0}, INTERVAL_SCHEMA]}
KICK_SCHEMA = {"type": "number", "minimum": -KICK_MAX, "maximum": KICK_MAX}

KICK = Key("kick", KICK_SCHEMA, "psi' impulse, rad/tau, at the start of each plateau (of the "
           "body if the profile has none); 0 = none", default=0.0)
RAMP_IN = Key("ramp_in", INTERVAL_OR_ZERO_SCHEMA, "lead-in ramp time from the current wind "
              "to the body's first wind, tau; 0 = a step", default=0.0)
TURBULENCE = Key("turbulence", {"$ref": "#/$defs/turbulence"},
                 "gusts U = Ubar (1 + I_u xi) and an optional buffeting load, from a seed; "
                 "absent = smooth wind")
