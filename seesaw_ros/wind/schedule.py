"""Piecewise-linear wind schedule: breakpoints (t, U), kicks, and how far it is known."""

from __future__ import annotations

import dataclasses
import math
from typing import Any
from dataclasses import dataclass, field

import numpy as np

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.settle import SettleRule, settle_from_dict
from seesaw_ros.wind.turbulence import Turbulence, turbulence_from_dict


@dataclass(frozen=True)
class Kick:
    """A velocity impulse: psi' jumps by ``dpsi`` at time ``t`` (nondimensional tau)."""

    t: float
    dpsi: float


@dataclass(frozen=True)
class StateSet:
    """The state is set to (psi, psi', w, w') = ``state`` at time ``t`` (before any kick)."""

    t: float
    state: tuple[float, float, float, float]


@dataclass(frozen=True)
class GustSegment:
    """From time ``t`` on, the turbulence ``spec`` (None: smooth wind) at time scale T_L.

    ``origin`` is the start of the experiment the gusts belong to: the series is counted
    from there (:mod:`seesaw_ros.model.gust`), so segments with the same spec and origin
    continue one series (a length_scale experiment changes T_L at each plateau).
    """

    t: float
    spec: Turbulence | None
    origin: float
    time_scale: float = 0.0

    def to_list(self) -> list[Any]:
        """JSON-ready form: [t, spec or null, origin, time_scale]."""
        return [self.t, None if self.spec is None else self.spec.to_dict(), self.origin,
                self.time_scale]


def _state(t: float, psi: float, dpsi: float, w: float, dw: float) -> StateSet:
    return StateSet(float(t), (float(psi), float(dpsi), float(w), float(dw)))


def _gust(t: float, spec: dict[str, Any] | None, origin: float, time_scale: float) -> GustSegment:
    rule = None if spec is None else turbulence_from_dict(spec, where="gust turbulence")
    return GustSegment(float(t), rule, float(origin), float(time_scale))


@dataclass(frozen=True)
class Plateau:
    """A constant-wind interval [t0, t1) at wind ``u``; ``leg`` is 'up', 'down' or 'flat'.

    With ``settle`` the plateau may end earlier than ``t1`` (its longest dwell): at the
    first of the rule's check points where the simulator finds it settled (see
    :mod:`seesaw_ros.wind.settle`).
    """

    t0: float
    t1: float
    u: float
    leg: str = "flat"
    settle: SettleRule | None = None


@dataclass(frozen=True)
class WindSchedule:
    """U(t) through breakpoints, linear in between, held at the last value afterwards.

    Two breakpoints at the same time make a step: the later value applies from that time on.
    ``horizon`` is the time up to which the schedule is authoritative (breakpoints beyond it
    are a preview that may still change); a simulator must not integrate past it, it waits
    for more schedule. ``math.inf`` means final.

    Attributes:
        times: breakpoint times, non-decreasing, finite, >= 0.
        values: wind U at each breakpoint, finite and >= 0.
        kicks: velocity impulses, sorted by time.
        states: state settings (an experiment's initial state), sorted by time.
        gusts: turbulence segments, sorted by time; none = smooth wind throughout.
        plateaus: constant-wind intervals, as declared by the profile that built this.
        horizon: how far the schedule is known.
        final: whether the run ends at ``horizon`` (True) or more schedule will follow
            (False: a simulator at the horizon waits instead of finishing its run).
    """

    times: tuple[float, ...]
    values: tuple[float, ...]
    kicks: tuple[Kick, ...] = ()
    plateaus: tuple[Plateau, ...] = ()
    horizon: float = math.inf
    final: bool = True
    states: tuple[StateSet, ...] = ()
    gusts: tuple[GustSegment, ...] = ()
    _t: np.ndarray = field(init=False, repr=False, compare=False)
    _u: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=np.float64)
        u = np.asarray(self.values, dtype=np.float64)
        if t.ndim != 1 or t.shape != u.shape or t.size == 0:
            msg = (f"wind schedule needs matching, non-empty times and values "
                   f"(got {t.size} times, {u.size} values)")
            raise WindSpecError(msg)
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(u))):
            msg = "wind schedule times and values must be finite"
            raise WindSpecError(msg)
        if t[0] < 0.0 or np.any(np.diff(t) < 0.0):
            msg = "wind schedule times must be >= 0 and non-decreasing"
            raise WindSpecError(msg)
        if np.any(u < 0.0):
            msg = f"wind U must be >= 0, got {float(u.min())!r}"
            raise WindSpecError(msg)
        if math.isnan(self.horizon) or self.horizon < t[0]:
            msg = (f"wind schedule horizon {float(self.horizon)!r} is before its first "
                   f"breakpoint {float(t[0])!r}")
            raise WindSpecError(msg)
        object.__setattr__(self, "times", tuple(float(x) for x in t))
        object.__setattr__(self, "values", tuple(float(x) for x in u))
        object.__setattr__(self, "kicks", tuple(sorted(self.kicks, key=lambda k: k.t)))
        for st in self.states:
            if len(st.state) != 4 or not all(math.isfinite(x) for x in (st.t, *st.state)):
                msg = f"a state setting needs a finite time and 4 finite values, got {st!r}"
                raise WindSpecError(msg)
        object.__setattr__(self, "states", tuple(sorted(self.states, key=lambda k: k.t)))
        for g in self.gusts:
            if not (math.isfinite(g.t) and math.isfinite(g.origin) and g.origin <= g.t
                    and math.isfinite(g.time_scale) and g.time_scale >= 0.0):
                msg = (f"a gust segment needs finite t >= origin and time_scale >= 0, "
                       f"got {g!r}")
                raise WindSpecError(msg)
        object.__setattr__(self, "gusts", tuple(sorted(self.gusts, key=lambda g: g.t)))
        t.flags.writeable = False
        u.flags.writeable = False
        object.__setattr__(self, "_t", t)
        object.__setattr__(self, "_u", u)

    @classmethod
    def constant(cls, u: float, *, kicks: tuple[Kick, ...] = ()) -> WindSchedule:
        """A wind held at ``u`` for ever."""
        return cls((0.0,), (float(u),), kicks=kicks, plateaus=(Plateau(0.0, math.inf, float(u)),))

    @property
    def t_array(self) -> np.ndarray:
        """Breakpoint times as a read-only float64 array."""
        return self._t

    @property
    def u_array(self) -> np.ndarray:
        """Breakpoint values as a read-only float64 array."""
        return self._u

    @property
    def end(self) -> float:
        """Time of the last breakpoint."""
        return self.times[-1]

    def at(self, t: float | np.ndarray) -> float | np.ndarray:
        """U at time(s) ``t``; at a step the later value applies."""
        idx = np.searchsorted(self._t, t, side="right") - 1
        idx = np.clip(idx, 0, self._t.size - 1)
        nxt = np.clip(idx + 1, 0, self._t.size - 1)
        t0, t1 = self._t[idx], self._t[nxt]
        u0, u1 = self._u[idx], self._u[nxt]
        span = np.where(t1 > t0, t1 - t0, 1.0)
        frac = np.clip(np.where(t1 > t0, (np.asarray(t) - t0) / span, 0.0), 0.0, 1.0)
        out = u0 + frac * (u1 - u0)
        return float(out) if np.ndim(out) == 0 else out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :meth:`from_dict` inverts it."""
        return {
            "times": list(self.times),
            "values": list(self.values),
            "kicks": [[k.t, k.dpsi] for k in self.kicks],
            "plateaus": [[p.t0, None if math.isinf(p.t1) else p.t1, p.u, p.leg,
                          *([p.settle.to_dict()] if p.settle else [])]
                         for p in self.plateaus],
            **({"states": [[s.t, *s.state] for s in self.states]} if self.states else {}),
            **({"gusts": [g.to_list() for g in self.gusts]} if self.gusts else {}),
            "horizon": None if math.isinf(self.horizon) else self.horizon,
            "final": self.final,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> WindSchedule:
        """Inverse of :meth:`to_dict`."""
        try:
            horizon = d.get("horizon")
            return cls(
                tuple(d["times"]), tuple(d["values"]),
                kicks=tuple(Kick(float(t), float(v)) for t, v in d.get("kicks", ())),
                plateaus=tuple(_plateau(*row) for row in d.get("plateaus", ())),
                states=tuple(_state(*row) for row in d.get("states", ())),
                gusts=tuple(_gust(*row) for row in d.get("gusts", ())),
                horizon=math.inf if horizon is None else float(horizon),
                final=bool(d.get("final", True)),
            )
        except (KeyError, TypeError, ValueError) as exc:
            msg = f"malformed wind schedule: {exc}"
            raise WindSpecError(msg) from None

    def splice(self, new: WindSchedule, at: float) -> WindSchedule:
        """This schedule up to ``at``, then ``new`` (whose first breakpoint must be ``at``).

        What a simulator may already have integrated (times before ``at``) is unchanged;
        the plateaus are those of ``new``.
        """
        if new.times[0] != at:
            msg = f"spliced schedule must start at {at!r}, starts at {new.times[0]!r}"
            raise WindSpecError(msg)
        keep = [i for i, t in enumerate(self.times) if t < at]
        return WindSchedule(
            tuple(self.times[i] for i in keep) + new.times,
            tuple(self.values[i] for i in keep) + new.values,
            kicks=tuple(k for k in self.kicks if k.t < at) + new.kicks,
            plateaus=new.plateaus,
            horizon=new.horizon,
            final=new.final,
            states=tuple(s for s in self.states if s.t < at) + new.states,
            gusts=self._gusts_until(at) + new.gusts if new.gusts and new.gusts[0].t == at
            else self._gusts_until(at, off=True) + new.gusts,
        )

    def _gusts_until(self, at: float, *, off: bool = False) -> tuple[GustSegment, ...]:
        """Gust segments before ``at``; with ``off``, smooth wind from ``at`` if they gust."""
        keep = tuple(g for g in self.gusts if g.t < at)
        if off and keep and keep[-1].spec is not None:
            keep += (GustSegment(at, None, at),)
        return keep

    def settle_plateau(self, t0: float) -> int | None:
        """Index of the settling plateau that starts at ``t0``, None if there is none."""
        for i, p in enumerate(self.plateaus):
            if p.t0 == t0 and p.settle is not None:
                return i
        return None

    def end_plateau(self, index: int, at: float, rest: WindSchedule) -> WindSchedule:
        """Plateau ``index`` ended (settled) at ``at``, followed by ``rest``.

        ``rest`` starts at ``at`` (the later levels, moved earlier); the plateaus before
        ``index`` are kept, so a level keeps its number.
        """
        p = self.plateaus[index]
        if not p.t0 < at <= p.t1:
            msg = f"plateau {index} [{p.t0!r}, {p.t1!r}) cannot end at {at!r}"
            raise WindSpecError(msg)
        cut = self.splice(rest, at)
        plats = (*self.plateaus[:index], dataclasses.replace(p, t1=at), *rest.plateaus)
        # The experiment goes on: its gust series continues from its own origin.
        keep = self._gusts_until(at)
        gusts = keep + tuple(
            dataclasses.replace(g, origin=keep[-1].origin)
            if keep and g.spec is not None and g.spec == keep[-1].spec else g
            for g in rest.gusts)
        return dataclasses.replace(cut, plateaus=plats, gusts=gusts)

    def with_horizon(self, horizon: float, *, final: bool = True) -> WindSchedule:
        """The same schedule known up to ``horizon``."""
        return WindSchedule(self.times, self.values, kicks=self.kicks, plateaus=self.plateaus,
                            horizon=horizon, final=final, states=self.states,
                            gusts=self.gusts)


def _plateau(t0: float, t1: float | None, u: float, leg: str, settle: dict[str, Any] | None = None
             ) -> Plateau:
    rule = None if settle is None else settle_from_dict(settle, where="plateau settle")
    return Plateau(float(t0), math.inf if t1 is None else float(t1), float(u), str(leg), rule)
