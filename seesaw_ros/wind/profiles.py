r"""Wind experiment profiles: the U(t) an experiment asks for, turned into a WindSchedule.

Every profile is a frozen record with ``schedule(t0, u_now)``, ``duration``, ``to_dict()``
and ``summary()``. Times are nondimensional tau. A schedule starts at the experiment start
``t0`` with the wind currently applied, ``u_now``; the profile body follows from
``t0 + ramp_in`` (a linear lead-in from ``u_now`` when ``ramp_in > 0``, a step otherwise).

Plateau legs compare each plateau's wind with the previous plateau's (the first with
``u_now``): 'up', 'down' or 'flat'. A non-zero ``kick`` is a psi' impulse at the start of
each plateau (once at the start of the body for a profile without plateaus). A
``turbulence`` adds seeded gusts (:mod:`seesaw_ros.wind.turbulence`).

Profiles are plug-ins: a class derived from :class:`ProfileBase`, decorated with
:func:`register`, declares its ``kind`` and its :class:`~seesaw_ros.wind.fields.Key`\ s
(from which the checks of :func:`profile_from_dict` and the JSON Schema follow), and may
override :meth:`ProfileBase.from_dict`. The csv profile is in
:mod:`seesaw_ros.wind.csv_profile`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import KW_ONLY, dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.assemble import (
    after_settled,
    assemble,
    check_common,
    extras,
    fmt,
    levels_schedule,
    settle_dict,
    turbulence_dict,
)
from seesaw_ros.wind.fields import (  # noqa: F401 - the limits are re-exported
    INTERVAL_OR_ZERO_SCHEMA,
    INTERVAL_SCHEMA,
    KICK,
    KICK_MAX,
    MAX_CSV_BYTES,
    MAX_DURATION,
    MAX_LEVELS,
    MIN_INTERVAL,
    MIN_STEP,
    RAMP_IN,
    TURBULENCE,
    U_MAX,
    WIND_SCHEMA,
    FieldError,
    Key,
    check_interval,
    check_kick,
    check_number,
    check_sequence,
    check_total,
    check_wind,
    grid,
    set_field,
    show,
)
from seesaw_ros.wind.registry import (
    PROFILE_TYPES,
    Context,
    Profile,
    ProfileBase,
    allowed_keys,
    register,
)
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.settle import SettleRule
from seesaw_ros.wind.turbulence import Turbulence

STEP_SCHEMA = {"type": "number", "minimum": MIN_STEP}
RANGE_KEYS = ("u_start", "u_stop", "step")
DWELL = Key("dwell", INTERVAL_SCHEMA, "plateau time of each level, tau; with settle the longest",
            required=True)
TRANSITION = Key("transition", INTERVAL_OR_ZERO_SCHEMA,
                 "ramp time between levels, tau, not counted in dwell; 0 = a step", default=0.0)
SETTLE = Key("settle", {"$ref": "#/$defs/settle"},
             "end each level once settled (dwell is then the longest); absent = fixed dwell")



@register
@dataclass(frozen=True)
class Constant(ProfileBase):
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
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "constant"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("u", WIND_SCHEMA, "the wind", required=True), KICK, RAMP_IN, TURBULENCE)

    def __post_init__(self) -> None:
        set_field(self, "u", check_wind(self.kind, "u", self.u))
        check_common(self, "kick", "turbulence", "ramp_in")

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau."""
        return math.inf

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        return assemble(t0, u_now, ramp_in=self.ramp_in, points=[(0.0, self.u)],
                         plateaus=[(0.0, math.inf, self.u)], kick=self.kick,
                        turbulence=self.turbulence)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u": self.u, "kick": self.kick, "ramp_in": self.ramp_in,
                **turbulence_dict(self.turbulence)}

    def summary(self) -> str:
        """One-line human description."""
        more = extras(self.kick, self.ramp_in, turbulence=self.turbulence)
        return f"constant U={fmt(self.u)}{more}"


@register
@dataclass(frozen=True)
class Step(ProfileBase):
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
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "step"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("u0", {"anyOf": [WIND_SCHEMA, {"type": "null"}]},
            "wind before the step; null = the wind applied when the experiment starts"),
        Key("u1", WIND_SCHEMA, "wind after the step", required=True),
        Key("t_step", INTERVAL_SCHEMA, "time of the step after the body start, tau",
            required=True),
        KICK, RAMP_IN, TURBULENCE)

    def __post_init__(self) -> None:
        if self.u0 is not None:
            set_field(self, "u0", check_wind(self.kind, "u0", self.u0))
        set_field(self, "u1", check_wind(self.kind, "u1", self.u1))
        set_field(self, "t_step", check_interval(self.kind, "t_step", self.t_step))
        check_common(self, "kick", "turbulence", "ramp_in")
        check_total(self.kind, self.ramp_in + self.t_step)

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau (inf: ``u1`` is held for ever)."""
        return math.inf

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        u0 = check_number("schedule", "u_now", u_now) if self.u0 is None else self.u0
        points = [(0.0, u0), (self.t_step, u0), (self.t_step, self.u1)]
        plateaus = [(0.0, self.t_step, u0), (self.t_step, math.inf, self.u1)]
        return assemble(t0, u_now, ramp_in=self.ramp_in, points=points,
                        plateaus=plateaus, kick=self.kick, turbulence=self.turbulence)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u0": self.u0, "u1": self.u1, "t_step": self.t_step,
                "kick": self.kick, "ramp_in": self.ramp_in,
                **turbulence_dict(self.turbulence)}

    def summary(self) -> str:
        """One-line human description."""
        u0 = "current" if self.u0 is None else fmt(self.u0)
        return (f"step U={u0} -> {fmt(self.u1)} at {fmt(self.t_step)} tau"
                f"{extras(self.kick, self.ramp_in, turbulence=self.turbulence)}")


@register
@dataclass(frozen=True)
class Ramp(ProfileBase):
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
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "ramp"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("u0", {"anyOf": [WIND_SCHEMA, {"type": "null"}]},
            "wind at the ramp start; null = the wind applied when the experiment starts"),
        Key("u1", WIND_SCHEMA, "wind at the ramp end, held afterwards", required=True),
        Key("duration", INTERVAL_SCHEMA, "ramp time, tau", required=True),
        KICK, TURBULENCE)

    def __post_init__(self) -> None:
        if self.u0 is not None:
            set_field(self, "u0", check_wind(self.kind, "u0", self.u0))
        set_field(self, "u1", check_wind(self.kind, "u1", self.u1))
        set_field(self, "duration", check_interval(self.kind, "duration", self.duration))
        check_common(self, "kick", "turbulence")

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        u0 = check_number("schedule", "u_now", u_now) if self.u0 is None else self.u0
        return assemble(t0, u_now, ramp_in=0.0, points=[(0.0, u0), (self.duration, self.u1)],
                        plateaus=[], kick=self.kick, turbulence=self.turbulence)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u0": self.u0, "u1": self.u1, "duration": self.duration,
                "kick": self.kick, **turbulence_dict(self.turbulence)}

    def summary(self) -> str:
        """One-line human description."""
        u0 = "current" if self.u0 is None else fmt(self.u0)
        return (f"ramp U={u0} -> {fmt(self.u1)} over {fmt(self.duration)} tau"
                f"{extras(self.kick, 0.0, turbulence=self.turbulence)}")


@register
@dataclass(frozen=True)
class Staircase(ProfileBase):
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
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "staircase"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("levels", {"type": "array", "items": WIND_SCHEMA, "minItems": 1,
                       "maxItems": MAX_LEVELS}, "the winds, in order (or u_start, u_stop, step)"),
        Key("u_start", WIND_SCHEMA, "first level of the range form"),
        Key("u_stop", WIND_SCHEMA, "last level of the range form (either direction)"),
        Key("step", STEP_SCHEMA, "level spacing of the range form; must divide the range"),
        DWELL, KICK, TRANSITION, RAMP_IN, SETTLE, TURBULENCE)
    one_of: ClassVar[tuple[tuple[str, ...], ...]] = (("levels",), RANGE_KEYS)

    def __post_init__(self) -> None:
        levels = check_sequence(self.kind, "levels", self.levels)
        if not levels:
            raise FieldError(self.kind, "levels", "must hold at least one level, got []")
        if len(levels) > MAX_LEVELS:
            msg = f"has {len(levels)} levels, more than MAX_LEVELS = {MAX_LEVELS}"
            raise FieldError(self.kind, "levels", msg)
        set_field(self, "levels", tuple(check_wind(self.kind, f"levels[{i}]", u)
                                   for i, u in enumerate(levels)))
        check_common(self, "dwell", "kick", "turbulence", "transition", "ramp_in", "settle")
        check_total(self.kind, self.duration)

    @classmethod
    def from_dict(cls, args: Mapping[str, Any], ctx: Context) -> Staircase:
        """The staircase of its levels or of its range form (not both)."""
        opts = {k: args[k] for k in ("kick", "transition", "ramp_in", "settle", "turbulence")
                if k in args}
        given = [k for k in RANGE_KEYS if k in args]
        if "levels" in args and given:
            msg = (f"{ctx.path(given[0])} cannot be combined with levels "
                   "(give either levels or u_start, u_stop and step)")
            raise WindSpecError(msg)
        if "levels" in args:
            return cls(tuple(check_sequence(cls.kind, "levels", args["levels"])), args["dwell"],
                       **opts)
        missing = [k for k in RANGE_KEYS if k not in args]
        if missing:
            msg = (f"{ctx.path(missing[0])} is required for a 'staircase' profile "
                   "without levels (give either levels or u_start, u_stop and step)")
            raise WindSpecError(msg)
        return cls.from_range(args["u_start"], args["u_stop"], args["step"], args["dwell"],
                              **opts)

    @classmethod
    def from_range(cls, u_start: float, u_stop: float, step: float, dwell: float, *,
                   kick: float = 0.0, transition: float = 0.0, ramp_in: float = 0.0,
                   settle: SettleRule | None = None, turbulence: Turbulence | None = None
                   ) -> Staircase:
        """Levels u_start, u_start +- step, ..., u_stop (either direction), exact decimals."""
        levels = grid(cls.kind, ("u_start", "u_stop"), u_start, u_stop, step)
        return cls(levels, dwell, kick=kick, transition=transition, ramp_in=ramp_in,
                   settle=settle, turbulence=turbulence)

    @property
    def duration(self) -> float:
        """Length of the experiment from its start, tau."""
        n = len(self.levels)
        return self.ramp_in + n * self.dwell + (n - 1) * self.transition

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Schedule of this profile started at ``t0`` while the wind is ``u_now``."""
        return levels_schedule(self, t0, u_now, 0)

    def rest(self, index: int, t0: float) -> WindSchedule:
        """Levels after ``index`` from ``t0``, once level ``index`` settled at ``t0``."""
        return levels_schedule(self, t0, self.levels[index], index + 1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "levels": list(self.levels), "dwell": self.dwell,
                "kick": self.kick, "transition": self.transition, "ramp_in": self.ramp_in,
                **settle_dict(self.settle), **turbulence_dict(self.turbulence)}

    def summary(self) -> str:
        """One-line human description."""
        lv = self.levels
        span = fmt(lv[0]) if len(lv) == 1 else f"{fmt(lv[0])} .. {fmt(lv[-1])}"
        return (f"staircase {len(lv)} level{'s' if len(lv) > 1 else ''} U={span}, dwell "
                f"{fmt(self.dwell)} tau"
                f"{extras(self.kick, self.ramp_in, self.transition, self.settle, self.turbulence)}"
                ", "
                f"total {'at most ' if self.settle else ''}{fmt(self.duration)} tau")


@register
@dataclass(frozen=True)
class Sweep(ProfileBase):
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
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "sweep"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("u_lo", WIND_SCHEMA, "lowest level, first and last", required=True),
        Key("u_hi", WIND_SCHEMA, "highest level, > u_lo, visited once", required=True),
        Key("step", STEP_SCHEMA, "level spacing; must divide u_hi - u_lo", required=True),
        DWELL, KICK, TRANSITION, RAMP_IN, SETTLE, TURBULENCE)
    _levels: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lo = check_wind(self.kind, "u_lo", self.u_lo)
        hi = check_wind(self.kind, "u_hi", self.u_hi)
        if hi <= lo:
            raise FieldError(self.kind, "u_hi", f"must be > u_lo = {lo!r}, got {hi!r}")
        up = grid(self.kind, ("u_lo", "u_hi"), lo, hi, self.step)
        if 2 * len(up) - 1 > MAX_LEVELS:
            msg = (f"= {self.step!r} makes {2 * len(up) - 1} levels up and down, more than "
                   f"MAX_LEVELS = {MAX_LEVELS}")
            raise FieldError(self.kind, "step", msg)
        set_field(self, "u_lo", lo)
        set_field(self, "u_hi", hi)
        set_field(self, "step", float(self.step))
        set_field(self, "_levels", up + up[-2::-1])
        check_common(self, "dwell", "kick", "turbulence", "transition", "ramp_in", "settle")
        check_total(self.kind, self.duration)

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
        return levels_schedule(self, t0, u_now, 0)

    def rest(self, index: int, t0: float) -> WindSchedule:
        """Levels after ``index`` from ``t0``, once level ``index`` settled at ``t0``."""
        return levels_schedule(self, t0, self.levels[index], index + 1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`profile_from_dict` inverts it."""
        return {"type": self.kind, "u_lo": self.u_lo, "u_hi": self.u_hi, "step": self.step,
                "dwell": self.dwell, "kick": self.kick, "transition": self.transition,
                "ramp_in": self.ramp_in, **settle_dict(self.settle),
                **turbulence_dict(self.turbulence)}

    def summary(self) -> str:
        """One-line human description."""
        return (f"sweep U={fmt(self.u_lo)} -> {fmt(self.u_hi)} -> {fmt(self.u_lo)} step "
                f"{fmt(self.step)} ({len(self._levels)} levels), dwell {fmt(self.dwell)} tau"
                f"{extras(self.kick, self.ramp_in, self.transition, self.settle, self.turbulence)}"
                ", "
                f"total {'at most ' if self.settle else ''}{fmt(self.duration)} tau")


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
    ctx = Context(where, base_dir, csv_dir)
    if not isinstance(d, Mapping):
        msg = f"{where} must be an object, got {show(d)}"
        raise WindSpecError(msg)
    if "type" not in d:
        msg = f"{ctx.path('type')} is required (one of {', '.join(PROFILE_TYPES)})"
        raise WindSpecError(msg)
    kind = d["type"]
    if not isinstance(kind, str) or kind not in PROFILE_TYPES:
        msg = (f"{ctx.path('type')} must be one of {', '.join(PROFILE_TYPES)}, "
               f"got {show(kind)}")
        raise WindSpecError(msg)
    cls = PROFILE_TYPES[kind]
    allowed = allowed_keys(cls)
    for key in d:
        if key not in allowed:
            msg = (f"{ctx.path(str(key))} is not a key of a {kind!r} profile "
                   f"(allowed: {', '.join(allowed)})")
            raise WindSpecError(msg)
    for k in cls.keys:
        if k.required and k.name not in d:
            msg = f"{ctx.path(k.name)} is required for a {kind!r} profile"
            raise WindSpecError(msg)
    args = {k: v for k, v in d.items() if k != "type"}
    try:
        return cls.from_dict(args, ctx)  # type: ignore[return-value]
    except FieldError as exc:
        label = ctx.path(exc.key) if exc.key else where
        msg = f"{label} {exc.problem}" if exc.key else f"{label}: {exc.problem}"
        raise WindSpecError(msg) from None

# Registered after the five above, so the type list reads in their order whichever module
# is imported first: csv here, and the envelope, which imports this module, once complete
# (imported first, it is still incomplete here: hence the module, not its name).
from seesaw_ros.wind.csv_profile import CsvProfile, confined_path  # noqa: E402 - see above

register(CsvProfile)
import seesaw_ros.wind.envelope  # noqa: E402, F401 - see above

__all__ = ["PROFILE_TYPES", "Constant", "Context", "CsvProfile", "Profile",
           "ProfileBase",
           "Ramp", "Staircase", "Step", "Sweep", "after_settled", "allowed_keys",
           "confined_path", "profile_from_dict", "register"]
