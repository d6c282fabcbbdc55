"""Safe envelope expansion: a staircase that steps up only while the predicted margin allows.

The ``envelope`` profile is a staircase ``u_start, u_start + step, ..., u_max`` whose
levels are entered one by one as the analysis allows, the flight-test practice of
clearing a speed envelope without entering the instability. :class:`EnvelopeLoop` holds
the decisions; the wind node (or any driver, such as :func:`run_envelope` for the pure
core) keeps the simulator before :meth:`EnvelopeLoop.gate` and hands it every prediction.

The rule, for level j (index from 0): levels 0 and 1 are cleared at the start. Level j
>= 2 is decided by the prediction made after level j - 2 (the one after j - 1 arrives only
once the simulator is past it): it is cleared if that prediction's status is 'ok' and
U_j <= ``fraction`` * the lower end of its 95 % interval (the predicted U if lower), if
its status is 'no_crossing' (the trend reaches no
instability), or if it is 'insufficient' while fewer than ``MIN_PLATEAUS`` plateaus lie
below; otherwise ('unstable', 'nonlinear', too close, or still no prediction) the wind
stops at level j - 1: it holds it for ``hold`` tau, or ramps down to ``u_start`` over
``hold`` tau (``after``), and the experiment ends there.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import KW_ONLY, dataclass
from typing import Any, ClassVar

from seesaw_ros.analysis.prediction import MIN_PLATEAUS
from seesaw_ros.wind.assemble import extras, fmt, turbulence_dict
from seesaw_ros.wind.fields import (
    INTERVAL_SCHEMA,
    KICK,
    TURBULENCE,
    WIND_SCHEMA,
    FieldError,
    Key,
    check_number,
    check_wind,
    set_field,
)
from seesaw_ros.wind.profiles import STEP_SCHEMA, Staircase
from seesaw_ros.wind.registry import ProfileBase, register
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.turbulence import Turbulence

AFTER = ("hold", "ramp_down")
#: The simulator waits this long (tau, whole: the wind node's horizon is on whole tau)
#: before the end of the last cleared level.
GATE_LEAD = 1.0
#: Shortest level: the analysis identifies plateaus of 400 tau and more.
MIN_DWELL = 500.0


@register
@dataclass(frozen=True)
class Envelope(ProfileBase):
    """Staircase u_start .. u_max in ``step``, entered level by level as predictions allow.

    Attributes:
        u_start: first level.
        u_max: no level lies above it (> u_start; the levels are u_start + k * step).
        step: level spacing.
        dwell: plateau time of each level, tau (>= MIN_DWELL).
        kick: psi' impulse at the start of each level; 0 = none.
        fraction: a level is entered only up to this fraction of the predicted critical
            wind, in (0, 1].
        after: what the wind does once it stops: 'hold' the last cleared level for
            ``hold`` tau, or 'ramp_down' to ``u_start`` over ``hold`` tau.
        hold: duration of that, tau (> 0).
        turbulence: gusts and buffeting, as for a staircase; None = smooth wind.
    """

    u_start: float
    u_max: float
    step: float
    dwell: float
    _: KW_ONLY
    kick: float = 0.0
    fraction: float = 0.97
    after: str = "hold"
    hold: float = 1000.0
    turbulence: Turbulence | None = None
    kind: ClassVar[str] = "envelope"
    keys: ClassVar[tuple[Key, ...]] = (
        Key("u_start", WIND_SCHEMA, "first level", required=True),
        Key("u_max", WIND_SCHEMA, "no level above it; > u_start", required=True),
        Key("step", STEP_SCHEMA, "level spacing", required=True),
        Key("dwell", {"type": "number", "minimum": MIN_DWELL},
            "plateau time of each level, tau (>= 500: the analysis identifies plateaus of "
            "400 tau and more)", required=True),
        KICK,
        Key("fraction", {"type": "number", "exclusiveMinimum": 0, "maximum": 1},
            "a level is entered only up to this fraction of the predicted critical U",
            default=0.97),
        Key("after", {"enum": list(AFTER)}, "once stopped: hold the last cleared level, or "
            "ramp down to u_start", default="hold"),
        Key("hold", INTERVAL_SCHEMA, "duration of the hold or the ramp down, tau",
            default=1000.0),
        TURBULENCE)

    def __post_init__(self) -> None:
        for key in ("u_start", "u_max"):
            set_field(self, key, check_wind(self.kind, key, getattr(self, key)))
        for key in ("fraction", "hold", "dwell", "step"):
            set_field(self, key, check_number(self.kind, key, getattr(self, key)))
        if not 0.0 < self.fraction <= 1.0:
            raise FieldError(self.kind, "fraction", f"must be in (0, 1], got {self.fraction!r}")
        if self.after not in AFTER:
            msg = f"must be one of {', '.join(AFTER)}, got {self.after!r}"
            raise FieldError(self.kind, "after", msg)
        if self.hold <= 0.0:
            raise FieldError(self.kind, "hold", f"must be > 0 tau, got {self.hold!r}")
        if self.dwell < MIN_DWELL:
            msg = (f"must be >= {MIN_DWELL:g} tau (the analysis identifies plateaus of 400 "
                   f"tau and more), got {self.dwell!r}")
            raise FieldError(self.kind, "dwell", msg)
        if not self.u_max > self.u_start:
            msg = f"= {self.u_max!r} must be > u_start = {self.u_start!r}"
            raise FieldError(self.kind, "u_max", msg)
        if not self.step > 0.0:
            raise FieldError(self.kind, "step", f"must be > 0, got {self.step!r}")
        # The highest level on the grid at or below u_max.
        n = math.floor((self.u_max - self.u_start) / self.step + 1e-9)
        if n < 1:
            msg = (f"= {self.step!r} leaves no level above u_start = {self.u_start!r} up to "
                   f"u_max = {self.u_max!r}")
            raise FieldError(self.kind, "step", msg)
        top = float(f"{self.u_start + n * self.step:.12g}")
        stairs = Staircase.from_range(self.u_start, top, self.step, self.dwell,
                                      kick=self.kick, turbulence=self.turbulence)
        set_field(self, "kick", stairs.kick)
        set_field(self, "turbulence", stairs.turbulence)
        object.__setattr__(self, "_stairs", stairs)

    @property
    def settle(self) -> None:
        """Levels never end early by settling (a stop is the envelope's own decision)."""
        return None

    @property
    def levels(self) -> tuple[float, ...]:
        """Every level the envelope may reach."""
        levels: tuple[float, ...] = self._stairs.levels  # type: ignore[attr-defined]
        return levels

    @property
    def duration(self) -> float:
        """Duration with every level cleared (a stop ends it earlier, or ``hold`` later)."""
        duration: float = self._stairs.duration  # type: ignore[attr-defined]
        return duration

    def schedule(self, t0: float, u_now: float) -> WindSchedule:
        """Every level, as if all were cleared; the wind node gates it (:class:`EnvelopeLoop`)."""
        schedule: WindSchedule = self._stairs.schedule(t0, u_now)  # type: ignore[attr-defined]
        return schedule

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`~seesaw_ros.wind.profiles.profile_from_dict` inverts it."""
        return {"type": self.kind, "u_start": self.u_start, "u_max": self.u_max,
                "step": self.step, "dwell": self.dwell, "kick": self.kick,
                "fraction": self.fraction, "after": self.after, "hold": self.hold,
                **turbulence_dict(self.turbulence)}

    def summary(self) -> str:
        """One-line human description."""
        return (f"envelope U={fmt(self.u_start)} .. at most {fmt(self.u_max)} step "
                f"{fmt(self.step)}, dwell {fmt(self.dwell)} tau, up to {self.fraction:.3g} of "
                f"the predicted critical U, then {self.after} {fmt(self.hold)} tau"
                f"{extras(self.kick, 0.0, 0.0, None, self.turbulence)}")


@dataclass
class Decision:
    """What a prediction decided: level ``level`` cleared or the envelope stopped before it."""

    level: int
    cleared: bool
    u: float
    predicted_u: float | None
    status: str


class EnvelopeLoop:
    """The decisions of one running envelope experiment.

    Args:
        profile: the envelope.
        schedule: its schedule (every level), as published.
    """

    def __init__(self, profile: Envelope, schedule: WindSchedule) -> None:
        self.profile = profile
        self.schedule = schedule
        self.plateaus = schedule.plateaus
        self.cleared = min(2, len(self.plateaus))
        self.stopped: Decision | None = None
        self.decisions: list[Decision] = []

    def gate(self) -> float:
        """Time the simulator may not pass: ``GATE_LEAD`` before the end of the last cleared
        level (inf: none). The sample at a level's end already has the next level's wind,
        so waiting there would enter the level before it is decided."""
        if self.stopped is not None or self.cleared >= len(self.plateaus):
            return math.inf
        return self.plateaus[self.cleared - 1].t1 - GATE_LEAD

    def _level_of(self, after_u: float, t: float) -> int | None:
        for i, p in enumerate(self.plateaus):
            if p.u == after_u and p.t0 <= t <= p.t1 + 1e-9:
                return i
        return None

    def update(self, prediction: dict[str, Any]) -> Decision | None:
        """Take one ``analysis/prediction`` payload; the decision it makes, if any."""
        if prediction.get("type") != "prediction" or self.stopped is not None:
            return None
        k = self._level_of(prediction.get("after_u", math.nan), prediction.get("t", math.nan))
        if k is None or k + 2 != self.cleared or self.cleared >= len(self.plateaus):
            return None
        j = k + 2
        u = self.plateaus[j].u
        status = prediction.get("status")
        pu = prediction.get("predicted_u")
        low = prediction.get("low")
        if status == "ok" and pu is not None:
            # The lower end of the interval where there is one: clear with the bound.
            bound = min(pu, low) if isinstance(low, (int, float)) else pu
            ok = u <= self.profile.fraction * bound
        else:
            ok = status == "no_crossing" or (status == "insufficient" and k + 1 < MIN_PLATEAUS)
        d = Decision(level=j, cleared=ok, u=u, predicted_u=pu, status=str(status))
        self.decisions.append(d)
        if ok:
            self.cleared = j + 1
        else:
            self.stopped = d
            self.schedule = self._stop_schedule(j)
        return d

    def _stop_schedule(self, j: int) -> WindSchedule:
        last = self.plateaus[j - 1]
        g = last.t1
        end = g + self.profile.hold
        if self.profile.after == "hold":
            rest = WindSchedule((g, end), (last.u, last.u))
            plats = (*self.plateaus[:j - 1], dataclasses.replace(last, t1=end))
        else:
            rest = WindSchedule((g, end), (last.u, self.profile.u_start))
            plats = self.plateaus[:j]
        cut = self.schedule.splice(rest, g)
        # The experiment goes on through the hold: its gusts continue, from their origin.
        gusts = tuple(s for s in self.schedule.gusts if s.t < g)
        return dataclasses.replace(cut, plateaus=plats, gusts=gusts)
