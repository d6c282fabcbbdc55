"""Wind experiment profiles: the U(t) an experiment asks for, turned into a WindSchedule.

Every profile is a frozen record with ``schedule(t0, u_now)``, ``duration``, ``to_dict()``
and ``summary()``. Times are nondimensional tau. A schedule starts at the experiment start
``t0`` with the wind currently applied, ``u_now``; the profile body follows from
``t0 + ramp_in`` (a linear lead-in from ``u_now`` when ``ramp_in > 0``, a step otherwise).

Plateau legs compare each plateau's wind with the previous plateau's (the first with
``u_now``): 'up', 'down' or 'flat'. A non-zero ``kick`` is a psi' impulse at the start of
each plateau (once at the start of the body for a profile without plateaus).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import KW_ONLY, dataclass, field
from decimal import Decimal, localcontext
from pathlib import Path
from typing import Any, ClassVar

from seesaw_ros.errors import WindSpecError
from seesaw_ros.textfile import read_text_file
from seesaw_ros.wind.schedule import Kick, Plateau, WindSchedule
from seesaw_ros.wind.settle import SettleRule, settle_from_dict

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


class _FieldError(WindSpecError):
    """A bad field; :func:`profile_from_dict` re-labels it with the dict path."""

    def __init__(self, owner: str, key: str | None, problem: str, *, row: int | None = None):
        self.key = key
        self.problem = problem
        self.row = row
        super().__init__(f"{owner}.{key} {problem}" if key else f"{owner}: {problem}")


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def _number(owner: str, key: str, value: Any) -> float:
    x = math.nan
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        try:
            x = float(value)
        except OverflowError:
            pass
    if not math.isfinite(x):
        msg = f"must be a finite number, got {_show(value)}"
        raise _FieldError(owner, key, msg)
    return x


def _wind(owner: str, key: str, value: Any) -> float:
    u = _number(owner, key, value)
    if u < 0.0:
        raise _FieldError(owner, key, f"must be >= 0 (wind cannot be negative), got {u!r}")
    if u > U_MAX:
        raise _FieldError(owner, key, f"must be <= U_MAX = {U_MAX:g}, got {u!r}")
    return u


def _interval(owner: str, key: str, value: Any, *, zero_ok: bool = False) -> float:
    t = _number(owner, key, value)
    if zero_ok and t == 0.0:
        return t
    low = ">= 0" if zero_ok else "> 0"
    if t <= 0.0:
        raise _FieldError(owner, key, f"must be {low} tau, got {t!r}")
    if t < MIN_INTERVAL:
        extra = " (or 0)" if zero_ok else ""
        msg = f"must be >= MIN_INTERVAL = {MIN_INTERVAL:g} tau{extra}, got {t!r}"
        raise _FieldError(owner, key, msg)
    if t > MAX_DURATION:
        msg = f"must be <= MAX_DURATION = {MAX_DURATION:g} tau, got {t!r}"
        raise _FieldError(owner, key, msg)
    return t


def _kick(owner: str, value: Any) -> float:
    k = _number(owner, "kick", value)
    if abs(k) > KICK_MAX:
        msg = f"must satisfy |kick| <= KICK_MAX = {KICK_MAX:g}, got {k!r}"
        raise _FieldError(owner, "kick", msg)
    return k


def _total(owner: str, total: float) -> float:
    if total > MAX_DURATION:
        msg = f"total duration {total:g} tau exceeds MAX_DURATION = {MAX_DURATION:g} tau"
        raise _FieldError(owner, None, msg)
    return total


def _sequence(owner: str, key: str, value: Any) -> Sequence[Any]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
        raise _FieldError(owner, key, f"must be a list, got {_show(value)}")
    return value


def _set(obj: object, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _grid(owner: str, keys: tuple[str, str], start: Any, stop: Any, step: Any
          ) -> tuple[float, ...]:
    """Levels start, start +- step, ..., stop, exact and reproducible.

    Level i is the decimal start + i*step computed exactly from the shortest decimal
    forms of ``start`` and ``step`` and rounded once to a double, so 0.5 + 3*0.1 is the
    double 0.8, not 0.8000000000000000444. The last level is ``stop`` itself.
    """
    lo = _wind(owner, keys[0], start)
    hi = _wind(owner, keys[1], stop)
    s = _number(owner, "step", step)
    if s < MIN_STEP:
        raise _FieldError(owner, "step", f"must be >= MIN_STEP = {MIN_STEP:g}, got {s!r}")
    ratio = abs(hi - lo) / s
    if ratio + 1.0 > MAX_LEVELS:
        msg = (f"= {s!r} makes {math.floor(ratio) + 1} levels from {lo!r} to {hi!r}, "
               f"more than MAX_LEVELS = {MAX_LEVELS}")
        raise _FieldError(owner, "step", msg)
    n = round(ratio)
    if abs(ratio - n) > _DIVIDE_TOL * max(1.0, ratio):
        msg = (f"= {s!r} does not divide the range {lo!r}..{hi!r} into whole steps "
               f"(|{hi!r} - {lo!r}| / {s!r} = {ratio!r})")
        raise _FieldError(owner, "step", msg)
    with localcontext() as ctx:
        ctx.prec = 60
        d0 = Decimal(repr(lo))
        ds = Decimal(repr(s)) if hi >= lo else -Decimal(repr(s))
        return (*(float(d0 + i * ds) for i in range(n)), hi)


def _legs(plateaus: Sequence[tuple[float, float, float]], u_now: float) -> list[str]:
    legs, prev = [], u_now
    for _, _, u in plateaus:
        legs.append("up" if u > prev else "down" if u < prev else "flat")
        prev = u
    return legs


def _assemble(t0: float, u_now: float, *, ramp_in: float, points: Sequence[tuple[float, float]],
              plateaus: Sequence[tuple[float, float, float]], kick: float,
              settle: SettleRule | None = None) -> WindSchedule:
    """Schedule from body-relative breakpoints and plateaus; the body starts at t0 + ramp_in."""
    t0 = _number("schedule", "t0", t0)
    if t0 < 0.0:
        raise _FieldError("schedule", "t0", f"must be >= 0, got {t0!r}")
    u_now = _number("schedule", "u_now", u_now)
    if u_now < 0.0:
        raise _FieldError("schedule", "u_now", f"must be >= 0, got {u_now!r}")

    def at(dt: float) -> float:
        # One expression for every time, so plateau ends, kicks and breakpoints coincide.
        return t0 + (ramp_in + dt)

    pts: list[tuple[float, float]] = []
    for p in [(t0, u_now), *((at(dt), u) for dt, u in points)]:
        if len(pts) >= 2 and pts[-2][0] == pts[-1][0] == p[0]:
            # A run of equal times is one step: keep only the values before and after it.
            pts.pop()
        if not pts or p != pts[-1]:
            pts.append(p)
    legs = _legs(plateaus, u_now)
    plats = tuple(Plateau(at(a), at(b), u, leg, settle)
                  for (a, b, u), leg in zip(plateaus, legs))
    kicks: tuple[Kick, ...] = ()
    if kick != 0.0:
        starts = [p.t0 for p in plats] or [at(0.0)]
        kicks = tuple(Kick(t, kick) for t in starts)
    return WindSchedule(tuple(t for t, _ in pts), tuple(u for _, u in pts),
                        kicks=kicks, plateaus=plats)


def _stairs(levels: Sequence[float], dwell: float, transition: float
            ) -> tuple[list[tuple[float, float]], list[tuple[float, float, float]]]:
    period = dwell + transition
    points, plateaus = [], []
    for i, u in enumerate(levels):
        start = i * period
        end = start + dwell if transition > 0.0 else (i + 1) * period
        points += [(start, u), (end, u)]
        plateaus.append((start, end, u))
    return points, plateaus


def _settle(owner: str, value: Any) -> SettleRule | None:
    if value is None or isinstance(value, SettleRule):
        return value
    try:
        return settle_from_dict(value, where="settle")
    except WindSpecError as exc:
        key, _, problem = str(exc).partition(" ")
        raise _FieldError(owner, key, problem) from None


def _levels_schedule(prof: Staircase | Sweep, t0: float, u_now: float, first: int
                     ) -> WindSchedule:
    """Schedule of ``prof``'s levels from ``first`` on, started at ``t0`` from ``u_now``.

    ``first`` > 0 is the rest of an experiment after a level settled: the next level is
    entered by the profile's transition, as it would have been at the full dwell.
    """
    points, plateaus = _stairs(prof.levels[first:], prof.dwell, prof.transition)
    ramp_in = prof.ramp_in if first == 0 else prof.transition
    return _assemble(t0, u_now, ramp_in=ramp_in, points=points, plateaus=plateaus,
                     kick=prof.kick, settle=prof.settle)


def after_settled(schedule: WindSchedule, profile: Any, t0: float, at: float
                  ) -> WindSchedule | None:
    """``schedule`` with its settling level started at ``t0`` ended at ``at``, or None.

    None when ``profile`` has no levels to settle, the schedule holds no settling level
    starting at ``t0``, or that level already ends at or before ``at`` (a repeated report).
    """
    i = schedule.settle_plateau(t0)
    if i is None or not hasattr(profile, "rest") or schedule.plateaus[i].t1 <= at:
        return None
    return schedule.end_plateau(i, at, profile.rest(i, at))


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _settle_dict(rule: SettleRule | None) -> dict[str, Any]:
    return {} if rule is None else {"settle": rule.to_dict()}


def _extras(kick: float, ramp_in: float, transition: float = 0.0,
            settle: SettleRule | None = None) -> str:
    parts = []
    if settle is not None:
        parts.append(f", settling (|sigma| <= {settle.tol:.3g}/tau, every "
                     f"{_fmt(settle.every)} tau from {_fmt(settle.min_dwell)} tau)")
    if transition:
        parts.append(f", transition {_fmt(transition)} tau")
    if kick:
        parts.append(f", kick {_fmt(kick)}")
    if ramp_in:
        parts.append(f", ramp-in {_fmt(ramp_in)} tau")
    return "".join(parts)


@dataclass(frozen=True)
class Constant:
    """Wind held at ``u`` for ever (``duration`` is inf).

    Attributes:
        u: the wind.
        kick: psi' impulse at the start of the plateau; 0 = none.
        ramp_in: lead-in ramp time from the current wind; 0 = step.
    """

    u: float
    _: KW_ONLY
    kick: float = 0.0
    ramp_in: float = 0.0
    kind: ClassVar[str] = "constant"

    def __post_init__(self) -> None:
        _set(self, "u", _wind(self.kind, "u", self.u))
        _set(self, "kick", _kick(self.kind, self.kick))
        _set(self, "ramp_in", _interval(self.kind, "ramp_in", self.ramp_in, zero_ok=True))

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau."""
        return math.inf

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        return _assemble(t0, u_now, ramp_in=self.ramp_in, points=[(0.0, self.u)],
                         plateaus=[(0.0, math.inf, self.u)], kick=self.kick)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u": self.u, "kick": self.kick, "ramp_in": self.ramp_in}

    def summary(self) -> str:
        """One-line human description."""
        return f"constant U={_fmt(self.u)}{_extras(self.kick, self.ramp_in)}"


@dataclass(frozen=True)
class Step:
    """Hold ``u0`` for ``t_step``, then step to ``u1`` and hold it for ever.

    Attributes:
        u0: wind before the step; None = the wind applied when the experiment starts.
        u1: wind after the step.
        t_step: time of the step after the body start, tau.
        kick: psi' impulse at the start of each of the two plateaus; 0 = none.
        ramp_in: lead-in ramp time from the current wind to ``u0``; 0 = step.
    """

    u0: float | None
    u1: float
    t_step: float
    _: KW_ONLY
    kick: float = 0.0
    ramp_in: float = 0.0
    kind: ClassVar[str] = "step"

    def __post_init__(self) -> None:
        if self.u0 is not None:
            _set(self, "u0", _wind(self.kind, "u0", self.u0))
        _set(self, "u1", _wind(self.kind, "u1", self.u1))
        _set(self, "t_step", _interval(self.kind, "t_step", self.t_step))
        _set(self, "kick", _kick(self.kind, self.kick))
        _set(self, "ramp_in", _interval(self.kind, "ramp_in", self.ramp_in, zero_ok=True))
        _total(self.kind, self.ramp_in + self.t_step)

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau (inf: ``u1`` is held for ever)."""
        return math.inf

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        u0 = _number("schedule", "u_now", u_now) if self.u0 is None else self.u0
        points = [(0.0, u0), (self.t_step, u0), (self.t_step, self.u1)]
        plateaus = [(0.0, self.t_step, u0), (self.t_step, math.inf, self.u1)]
        return _assemble(t0, u_now, ramp_in=self.ramp_in, points=points,
                         plateaus=plateaus, kick=self.kick)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u0": self.u0, "u1": self.u1, "t_step": self.t_step,
                "kick": self.kick, "ramp_in": self.ramp_in}

    def summary(self) -> str:
        """One-line human description."""
        u0 = "current" if self.u0 is None else _fmt(self.u0)
        return (f"step U={u0} -> {_fmt(self.u1)} at {_fmt(self.t_step)} tau"
                f"{_extras(self.kick, self.ramp_in)}")


@dataclass(frozen=True)
class Ramp:
    """Linear ramp from ``u0`` to ``u1`` over ``duration``; ``u1`` holds afterwards.

    A ramp has no ``ramp_in``: leave ``u0`` out (None) to ramp from the current wind.

    Attributes:
        u0: wind at the start; None = the wind applied when the experiment starts.
        u1: wind at the end.
        duration: ramp time, tau.
        kick: psi' impulse at the start of the ramp; 0 = none.
    """

    u0: float | None
    u1: float
    duration: float
    _: KW_ONLY
    kick: float = 0.0
    kind: ClassVar[str] = "ramp"

    def __post_init__(self) -> None:
        if self.u0 is not None:
            _set(self, "u0", _wind(self.kind, "u0", self.u0))
        _set(self, "u1", _wind(self.kind, "u1", self.u1))
        _set(self, "duration", _interval(self.kind, "duration", self.duration))
        _set(self, "kick", _kick(self.kind, self.kick))

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        u0 = _number("schedule", "u_now", u_now) if self.u0 is None else self.u0
        return _assemble(t0, u_now, ramp_in=0.0, points=[(0.0, u0), (self.duration, self.u1)],
                         plateaus=[], kick=self.kick)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u0": self.u0, "u1": self.u1, "duration": self.duration,
                "kick": self.kick}

    def summary(self) -> str:
        """One-line human description."""
        u0 = "current" if self.u0 is None else _fmt(self.u0)
        return (f"ramp U={u0} -> {_fmt(self.u1)} over {_fmt(self.duration)} tau"
                f"{_extras(self.kick, 0.0)}")


@dataclass(frozen=True)
class Staircase:
    """Wind levels held ``dwell`` each, entered by a step or a ramp of ``transition``.

    Attributes:
        levels: the winds, in order (see :meth:`from_range` for an exact grid).
        dwell: plateau time of each level, tau.
        kick: psi' impulse at the start of each level; 0 = none.
        transition: ramp time between levels; 0 = step.
        ramp_in: lead-in ramp time from the current wind to the first level; 0 = step.
        settle: end each level once settled (``dwell`` is then the longest); None = off.
    """

    levels: tuple[float, ...]
    dwell: float
    _: KW_ONLY
    kick: float = 0.0
    transition: float = 0.0
    ramp_in: float = 0.0
    settle: SettleRule | None = None
    kind: ClassVar[str] = "staircase"

    def __post_init__(self) -> None:
        levels = _sequence(self.kind, "levels", self.levels)
        if not levels:
            raise _FieldError(self.kind, "levels", "must hold at least one level, got []")
        if len(levels) > MAX_LEVELS:
            msg = f"has {len(levels)} levels, more than MAX_LEVELS = {MAX_LEVELS}"
            raise _FieldError(self.kind, "levels", msg)
        _set(self, "levels", tuple(_wind(self.kind, f"levels[{i}]", u)
                                   for i, u in enumerate(levels)))
        _set(self, "dwell", _interval(self.kind, "dwell", self.dwell))
        _set(self, "kick", _kick(self.kind, self.kick))
        _set(self, "transition", _interval(self.kind, "transition", self.transition, zero_ok=True))
        _set(self, "ramp_in", _interval(self.kind, "ramp_in", self.ramp_in, zero_ok=True))
        _set(self, "settle", _settle(self.kind, self.settle))
        _total(self.kind, self.duration)

    @classmethod
    def from_range(cls, u_start: float, u_stop: float, step: float, dwell: float, *,
                   kick: float = 0.0, transition: float = 0.0, ramp_in: float = 0.0,
                   settle: SettleRule | None = None) -> Staircase:
        """Levels u_start, u_start +- step, ..., u_stop (either direction), exact decimals."""
        levels = _grid(cls.kind, ("u_start", "u_stop"), u_start, u_stop, step)
        return cls(levels, dwell, kick=kick, transition=transition, ramp_in=ramp_in,
                   settle=settle)

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau."""
        n = len(self.levels)
        return self.ramp_in + n * self.dwell + (n - 1) * self.transition

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        return _levels_schedule(self, t0, u_now, 0)

    def rest(self, index: int, t0: float) -> WindSchedule:
        """Levels after ``index`` from ``t0``, once level ``index`` settled at ``t0``."""
        return _levels_schedule(self, t0, self.levels[index], index + 1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "levels": list(self.levels), "dwell": self.dwell,
                "kick": self.kick, "transition": self.transition, "ramp_in": self.ramp_in,
                **_settle_dict(self.settle)}

    def summary(self) -> str:
        """One-line human description."""
        lv = self.levels
        span = _fmt(lv[0]) if len(lv) == 1 else f"{_fmt(lv[0])} .. {_fmt(lv[-1])}"
        return (f"staircase {len(lv)} level{'s' if len(lv) > 1 else ''} U={span}, dwell "
                f"{_fmt(self.dwell)} tau"
                f"{_extras(self.kick, self.ramp_in, self.transition, self.settle)}, "
                f"total {'at most ' if self.settle else ''}{_fmt(self.duration)} tau")


@dataclass(frozen=True)
class Sweep:
    """Up-then-down staircase u_lo .. u_hi .. u_lo on an exact grid, the top level once.

    The down leg reuses the up leg's level values, so every level is bit-identical on
    both legs (hysteresis is compared at the same U).

    Attributes:
        u_lo: lowest level (first and last).
        u_hi: highest level, > ``u_lo``.
        step: level spacing; must divide u_hi - u_lo.
        dwell: plateau time of each level, tau.
        kick: psi' impulse at the start of each level; 0 = none.
        transition: ramp time between levels; 0 = step.
        ramp_in: lead-in ramp time from the current wind to ``u_lo``; 0 = step.
        settle: end each level once settled (``dwell`` is then the longest); None = off.
    """

    u_lo: float
    u_hi: float
    step: float
    dwell: float
    _: KW_ONLY
    kick: float = 0.0
    transition: float = 0.0
    ramp_in: float = 0.0
    settle: SettleRule | None = None
    kind: ClassVar[str] = "sweep"
    _levels: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lo = _wind(self.kind, "u_lo", self.u_lo)
        hi = _wind(self.kind, "u_hi", self.u_hi)
        if hi <= lo:
            raise _FieldError(self.kind, "u_hi", f"must be > u_lo = {lo!r}, got {hi!r}")
        up = _grid(self.kind, ("u_lo", "u_hi"), lo, hi, self.step)
        if 2 * len(up) - 1 > MAX_LEVELS:
            msg = (f"= {self.step!r} makes {2 * len(up) - 1} levels up and down, more than "
                   f"MAX_LEVELS = {MAX_LEVELS}")
            raise _FieldError(self.kind, "step", msg)
        _set(self, "u_lo", lo)
        _set(self, "u_hi", hi)
        _set(self, "step", float(self.step))
        _set(self, "_levels", up + up[-2::-1])
        _set(self, "dwell", _interval(self.kind, "dwell", self.dwell))
        _set(self, "kick", _kick(self.kind, self.kick))
        _set(self, "transition", _interval(self.kind, "transition", self.transition, zero_ok=True))
        _set(self, "ramp_in", _interval(self.kind, "ramp_in", self.ramp_in, zero_ok=True))
        _set(self, "settle", _settle(self.kind, self.settle))
        _total(self.kind, self.duration)

    @property
    def levels(self) -> tuple[float, ...]:
        """All levels in order: up leg including u_hi, then the down leg back to u_lo."""
        return self._levels

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau."""
        n = len(self._levels)
        return self.ramp_in + n * self.dwell + (n - 1) * self.transition

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        return _levels_schedule(self, t0, u_now, 0)

    def rest(self, index: int, t0: float) -> WindSchedule:
        """Levels after ``index`` from ``t0``, once level ``index`` settled at ``t0``."""
        return _levels_schedule(self, t0, self.levels[index], index + 1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u_lo": self.u_lo, "u_hi": self.u_hi, "step": self.step,
                "dwell": self.dwell, "kick": self.kick, "transition": self.transition,
                "ramp_in": self.ramp_in, **_settle_dict(self.settle)}

    def summary(self) -> str:
        """One-line human description."""
        return (f"sweep U={_fmt(self.u_lo)} -> {_fmt(self.u_hi)} -> {_fmt(self.u_lo)} step "
                f"{_fmt(self.step)} ({len(self._levels)} levels), dwell {_fmt(self.dwell)} tau"
                f"{_extras(self.kick, self.ramp_in, self.transition, self.settle)}, "
                f"total {'at most ' if self.settle else ''}{_fmt(self.duration)} tau")


_CSV_T = ("t", "tau")
_CSV_U = ("u",)


@dataclass(frozen=True)
class CsvProfile:
    """Tabulated wind: rows (t, U), t relative to the body start, linear in between.

    Times start at 0, never decrease, and are either equal (a step; at most two rows
    per time) or at least MIN_INTERVAL apart. Runs of rows with equal U and rising t
    are plateaus. ``u1`` of the last row holds after the end.

    Attributes:
        rows: (t, U) pairs, at least two, the last time > 0.
        kick: psi' impulse at the start of each plateau (or of the body if none); 0 = none.
        ramp_in: lead-in ramp time from the current wind to the first row; 0 = step.
        source: where the rows came from (informational).
    """

    rows: tuple[tuple[float, float], ...]
    _: KW_ONLY
    kick: float = 0.0
    ramp_in: float = 0.0
    source: str = ""
    kind: ClassVar[str] = "csv"

    def __post_init__(self) -> None:
        rows = _sequence(self.kind, "rows", self.rows)
        if len(rows) < 2:
            raise _FieldError(self.kind, "rows", f"must hold at least two rows, got {len(rows)}")
        if len(rows) > MAX_LEVELS:
            msg = f"has {len(rows)} rows, more than MAX_LEVELS = {MAX_LEVELS}"
            raise _FieldError(self.kind, "rows", msg)
        clean: list[tuple[float, float]] = []
        for i, row in enumerate(rows):
            key = f"rows[{i}]"
            if (isinstance(row, (str, bytes, Mapping)) or not isinstance(row, Sequence)
                    or len(row) != 2):
                raise _FieldError(self.kind, key, f"must be a [t, U] pair, got {_show(row)}",
                                  row=i)
            try:
                t = _number(self.kind, f"{key}.t", row[0])
                u = _wind(self.kind, f"{key}.U", row[1])
            except _FieldError as exc:
                raise _FieldError(self.kind, exc.key, exc.problem, row=i) from None
            self._check_time(i, t, clean)
            clean.append((t, u))
        if clean[-1][0] == 0.0:
            last = len(clean) - 1
            msg = "= 0.0 ends the profile where it starts; the last time must be > 0"
            raise _FieldError(self.kind, f"rows[{last}].t", msg, row=last)
        _set(self, "rows", tuple(clean))
        _set(self, "kick", _kick(self.kind, self.kick))
        _set(self, "ramp_in", _interval(self.kind, "ramp_in", self.ramp_in, zero_ok=True))
        if not isinstance(self.source, str):
            raise _FieldError(self.kind, "source", f"must be a string, got {_show(self.source)}")
        _total(self.kind, self.duration)

    def _check_time(self, i: int, t: float, prev: list[tuple[float, float]]) -> None:
        key = f"rows[{i}].t"
        if i == 0 and t != 0.0:
            msg = f"must be 0 (times are relative to the start), got {t!r}"
            raise _FieldError(self.kind, key, msg, row=i)
        if t > MAX_DURATION:
            msg = f"must be <= MAX_DURATION = {MAX_DURATION:g} tau, got {t!r}"
            raise _FieldError(self.kind, key, msg, row=i)
        if not prev:
            return
        gap = t - prev[-1][0]
        if gap < 0.0:
            msg = f"= {t!r} is before the previous time {prev[-1][0]!r} (times must not decrease)"
            raise _FieldError(self.kind, key, msg, row=i)
        if 0.0 < gap < MIN_INTERVAL:
            msg = (f"= {t!r} is {gap:.3g} tau after the previous time; it must be equal "
                   f"(a step) or at least MIN_INTERVAL = {MIN_INTERVAL:g} tau later")
            raise _FieldError(self.kind, key, msg, row=i)
        if gap == 0.0 and len(prev) >= 2 and prev[-2][0] == t:
            msg = f"= {t!r} is the third row at that time (a step takes two rows)"
            raise _FieldError(self.kind, key, msg, row=i)

    @classmethod
    def from_text(cls, text: str, *, source: str = "", kick: float = 0.0, ramp_in: float = 0.0
                  ) -> CsvProfile:
        """Parse CSV text: columns t,U (header optional, either order with a header).

        Blank lines and lines starting with '#' are skipped.
        """
        where = source or "csv"
        order = (0, 1)
        rows: list[tuple[float, float]] = []
        lines: list[int] = []
        first = True
        for lineno, line in enumerate(text.splitlines(), start=1):
            stripped = line.strip()
            if not stripped or stripped.startswith("#"):
                continue
            fields = [f.strip() for f in stripped.split(",")]
            if len(fields) != 2:
                msg = f"{where} line {lineno}: expected 2 columns t,U, got {len(fields)}"
                raise WindSpecError(msg)
            try:
                values = (float(fields[0]), float(fields[1]))
            except ValueError:
                if not first:
                    msg = f"{where} line {lineno}: not a pair of numbers t,U"
                    raise WindSpecError(msg) from None
                order = cls._header(where, lineno, fields)
                first = False
                continue
            first = False
            rows.append((values[order[0]], values[order[1]]))
            lines.append(lineno)
            if len(rows) > MAX_LEVELS:
                msg = f"{where} line {lineno}: more than MAX_LEVELS = {MAX_LEVELS} rows"
                raise WindSpecError(msg)
        if not rows:
            msg = f"{where}: no data rows"
            raise WindSpecError(msg)
        try:
            return cls(tuple(rows), kick=kick, ramp_in=ramp_in, source=source)
        except _FieldError as exc:
            if exc.row is None:
                raise
            msg = f"{where} line {lines[exc.row]}: {(exc.key or '').split('.')[-1]} {exc.problem}"
            raise WindSpecError(msg) from None

    @staticmethod
    def _header(where: str, lineno: int, fields: list[str]) -> tuple[int, int]:
        names = [f.lower() for f in fields]
        if names[0] in _CSV_T and names[1] in _CSV_U:
            return (0, 1)
        if names[0] in _CSV_U and names[1] in _CSV_T:
            return (1, 0)
        msg = f"{where} line {lineno}: header must name columns t and U"
        raise WindSpecError(msg)

    @classmethod
    def from_path(cls, path: str | Path, *, kick: float = 0.0, ramp_in: float = 0.0
                  ) -> CsvProfile:
        """Read a CSV file (see :meth:`from_text`); ``source`` records the path."""
        p = Path(path)
        text = read_text_file(p, what="csv file", error=WindSpecError, limit=MAX_CSV_BYTES)
        return cls.from_text(text, source=str(p), kick=kick, ramp_in=ramp_in)

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau."""
        return self.ramp_in + self.rows[-1][0]

    def _plateaus(self) -> list[tuple[float, float, float]]:
        out: list[tuple[float, float, float]] = []
        i, n = 0, len(self.rows)
        while i < n - 1:
            j = i
            while j + 1 < n and self.rows[j + 1][1] == self.rows[i][1]:
                j += 1
            if self.rows[j][0] > self.rows[i][0]:
                out.append((self.rows[i][0], self.rows[j][0], self.rows[i][1]))
            i = max(j, i + 1)
        return out

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        return _assemble(t0, u_now, ramp_in=self.ramp_in, points=list(self.rows),
                         plateaus=self._plateaus(), kick=self.kick)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (the rows themselves, so a record does not depend on the file)."""
        d: dict[str, Any] = {"type": self.kind, "rows": [list(r) for r in self.rows],
                             "kick": self.kick, "ramp_in": self.ramp_in}
        if self.source:
            d["source"] = self.source
        return d

    def summary(self) -> str:
        """One-line human description."""
        us = [u for _, u in self.rows]
        src = f" from {self.source!r}" if self.source else ""
        return (f"csv {len(self.rows)} rows{src}, U={_fmt(min(us))} .. {_fmt(max(us))}, "
                f"{_fmt(self.rows[-1][0])} tau{_extras(self.kick, self.ramp_in)}")


Profile = Constant | Step | Ramp | Staircase | Sweep | CsvProfile

#: Profile classes by their ``type`` name.
PROFILE_TYPES: dict[str, type] = {c.kind: c for c in
                                  (Constant, Step, Ramp, Staircase, Sweep, CsvProfile)}

_REQUIRED = {
    "constant": ("u",),
    "step": ("u1", "t_step"),
    "ramp": ("u1", "duration"),
    "staircase": ("dwell",),
    "sweep": ("u_lo", "u_hi", "step", "dwell"),
    "csv": (),
}
_OPTIONAL = {
    "constant": ("kick", "ramp_in"),
    "step": ("u0", "kick", "ramp_in"),
    "ramp": ("u0", "kick"),
    "staircase": ("levels", "u_start", "u_stop", "step", "kick", "transition", "ramp_in",
                  "settle"),
    "sweep": ("kick", "transition", "ramp_in", "settle"),
    "csv": ("path", "rows", "source", "kick", "ramp_in"),
}
_RANGE_KEYS = ("u_start", "u_stop", "step")


def _path(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def profile_from_dict(d: Any, *, where: str = "profile", base_dir: str | Path | None = None,
                      csv_dir: str | Path | None = None) -> Profile:
    """Validated profile from its dict form (JSON command, experiment file, ``to_dict``).

    Args:
        d: mapping with a ``type`` key and that type's fields (see the schema document).
        where: path of ``d`` in the enclosing document, used in error messages.
        base_dir: directory a relative csv ``path`` is resolved against (default: cwd).
        csv_dir: if given, the only directory a csv ``path`` may name a file in (after
            resolving symlinks and ``..``); relative paths resolve against it. The wind
            node sets it: a command must not read arbitrary files of the node's host.

    Raises:
        WindSpecError: naming the offending key and value.
    """
    if not isinstance(d, Mapping):
        msg = f"{where} must be an object, got {_show(d)}"
        raise WindSpecError(msg)
    if "type" not in d:
        msg = f"{_path(where, 'type')} is required (one of {', '.join(PROFILE_TYPES)})"
        raise WindSpecError(msg)
    kind = d["type"]
    if not isinstance(kind, str) or kind not in PROFILE_TYPES:
        msg = (f"{_path(where, 'type')} must be one of {', '.join(PROFILE_TYPES)}, "
               f"got {_show(kind)}")
        raise WindSpecError(msg)
    allowed = ("type", *_REQUIRED[kind], *_OPTIONAL[kind])
    for key in d:
        if key not in allowed:
            msg = (f"{_path(where, str(key))} is not a key of a {kind!r} profile "
                   f"(allowed: {', '.join(allowed)})")
            raise WindSpecError(msg)
    for key in _REQUIRED[kind]:
        if key not in d:
            msg = f"{_path(where, key)} is required for a {kind!r} profile"
            raise WindSpecError(msg)
    args = {k: v for k, v in d.items() if k != "type"}
    try:
        return _build(kind, args, where, base_dir, csv_dir)
    except _FieldError as exc:
        label = _path(where, exc.key) if exc.key else where
        msg = f"{label} {exc.problem}" if exc.key else f"{label}: {exc.problem}"
        raise WindSpecError(msg) from None


def _build(kind: str, a: dict[str, Any], where: str, base_dir: str | Path | None,
           csv_dir: str | Path | None = None) -> Profile:
    if kind == "constant":
        return Constant(a["u"], **_opts(a, "kick", "ramp_in"))
    if kind == "step":
        return Step(a.get("u0"), a["u1"], a["t_step"], **_opts(a, "kick", "ramp_in"))
    if kind == "ramp":
        return Ramp(a.get("u0"), a["u1"], a["duration"], **_opts(a, "kick"))
    if kind == "sweep":
        return Sweep(a["u_lo"], a["u_hi"], a["step"], a["dwell"],
                     **_opts(a, "kick", "transition", "ramp_in", "settle"))
    if kind == "staircase":
        opts = _opts(a, "kick", "transition", "ramp_in", "settle")
        given = [k for k in _RANGE_KEYS if k in a]
        if "levels" in a and given:
            msg = (f"{_path(where, given[0])} cannot be combined with levels "
                   "(give either levels or u_start, u_stop and step)")
            raise WindSpecError(msg)
        if "levels" in a:
            return Staircase(tuple(_sequence(kind, "levels", a["levels"])), a["dwell"], **opts)
        missing = [k for k in _RANGE_KEYS if k not in a]
        if missing:
            msg = (f"{_path(where, missing[0])} is required for a 'staircase' profile "
                   "without levels (give either levels or u_start, u_stop and step)")
            raise WindSpecError(msg)
        return Staircase.from_range(a["u_start"], a["u_stop"], a["step"], a["dwell"], **opts)
    opts = _opts(a, "kick", "ramp_in")
    if ("path" in a) == ("rows" in a):
        msg = f"{where} of type 'csv' needs exactly one of path or rows"
        raise WindSpecError(msg)
    if "path" in a:
        if "source" in a:
            msg = f"{_path(where, 'source')} is set from path; give it only with rows"
            raise WindSpecError(msg)
        path = a["path"]
        if not isinstance(path, str) or not path:
            msg = f"{_path(where, 'path')} must be a non-empty string, got {_show(path)}"
            raise WindSpecError(msg)
        if csv_dir is not None:
            p = confined_path(path, csv_dir, key=_path(where, "path"))
        else:
            p = Path(path)
            if base_dir is not None and not p.is_absolute():
                p = Path(base_dir) / p
        return CsvProfile.from_path(p, **opts)
    rows = _sequence(kind, "rows", a["rows"])
    return CsvProfile(tuple(rows), source=a.get("source", ""), **opts)


def confined_path(path: str, directory: str | Path, *, key: str = "path") -> Path:
    """``path`` (relative to ``directory`` unless absolute) resolved, if it lies in it.

    Symlinks and ``..`` are resolved first, so neither leads out of ``directory``.

    Raises:
        WindSpecError: the resolved path is outside ``directory``.
    """
    root = Path(directory).resolve()
    p = Path(path)
    resolved = (p if p.is_absolute() else root / p).resolve()
    if not resolved.is_relative_to(root):
        msg = (f"{key} {path!r} is outside the csv directory {str(root)!r}; put the file "
               "there (wind node parameter csv_dir)")
        raise WindSpecError(msg)
    return resolved


def _opts(a: Mapping[str, Any], *keys: str) -> dict[str, Any]:
    return {k: a[k] for k in keys if k in a}
