"""Schedules from profile bodies: breakpoints, plateaus, kicks and gust segments.

A profile describes its body relative to its start; :func:`assemble` places it at the
experiment start ``t0`` after the lead-in from the current wind, and adds the kicks and
the gust segments of its turbulence. Summaries share :func:`extras`. No ROS here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.fields import (
    FieldError,
    check_interval,
    check_kick,
    check_number,
    set_field,
)
from seesaw_ros.wind.schedule import GustSegment, Kick, Plateau, WindSchedule
from seesaw_ros.wind.settle import SettleRule, settle_from_dict
from seesaw_ros.wind.turbulence import Turbulence, turbulence_from_dict


def _legs(plateaus: Sequence[tuple[float, float, float]], u_now: float) -> list[str]:
    legs, prev = [], u_now
    for _, _, u in plateaus:
        legs.append("up" if u > prev else "down" if u < prev else "flat")
        prev = u
    return legs


def assemble(t0: float, u_now: float, *, ramp_in: float, points: Sequence[tuple[float, float]],
              plateaus: Sequence[tuple[float, float, float]], kick: float,
              settle: SettleRule | None = None, turbulence: Turbulence | None = None
              ) -> WindSchedule:
    """Schedule from body-relative breakpoints and plateaus; the body starts at t0 + ramp_in."""
    t0 = check_number("schedule", "t0", t0)
    if t0 < 0.0:
        raise FieldError("schedule", "t0", f"must be >= 0, got {t0!r}")
    u_now = check_number("schedule", "u_now", u_now)
    if u_now < 0.0:
        raise FieldError("schedule", "u_now", f"must be >= 0, got {u_now!r}")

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
                        kicks=kicks, plateaus=plats,
                        gusts=_gusts(turbulence, t0, plats, [u for _, u in pts]))


def _gusts(spec: Turbulence | None, t0: float, plateaus: Sequence[Plateau],
           winds: Sequence[float]) -> tuple[GustSegment, ...]:
    """Gust segments of an experiment started at ``t0``.

    With a length_scale, T_L = L / U of each plateau from its start (the lead-in and the
    transitions take the T_L of the plateau they lead to or follow); without plateaus,
    L / the largest wind.
    """
    if spec is None:
        return ()
    if spec.length_scale is None or not plateaus:
        u_ref = max(winds) if spec.length_scale is not None else 1.0
        return (GustSegment(t0, spec, t0, spec.scale_at(u_ref)),)
    out = [GustSegment(t0, spec, t0, spec.scale_at(plateaus[0].u))]
    for p in plateaus[1:]:
        ts = spec.scale_at(p.u)
        if ts != out[-1].time_scale:
            out.append(GustSegment(p.t0, spec, t0, ts))
    return tuple(out)


def stairs(levels: Sequence[float], dwell: float, transition: float
            ) -> tuple[list[tuple[float, float]], list[tuple[float, float, float]]]:
    period = dwell + transition
    points, plateaus = [], []
    for i, u in enumerate(levels):
        start = i * period
        end = start + dwell if transition > 0.0 else (i + 1) * period
        points += [(start, u), (end, u)]
        plateaus.append((start, end, u))
    return points, plateaus


def _sub_object(owner: str, value: Any, kind: type, parse: Any, where: str) -> Any:
    """``value`` as a ``kind`` parsed by ``parse`` (None stays None), errors re-labelled."""
    if value is None or isinstance(value, kind):
        return value
    try:
        return parse(value, where=where)
    except WindSpecError as exc:
        key, _, problem = str(exc).partition(" ")
        raise FieldError(owner, key, problem) from None


def settle_rule(owner: str, value: Any) -> SettleRule | None:
    """A settle rule from its mapping (or as it is), errors named ``owner.settle...``."""
    rule: SettleRule | None = _sub_object(owner, value, SettleRule, settle_from_dict, "settle")
    return rule


def turbulence_spec(owner: str, value: Any) -> Turbulence | None:
    """A turbulence from its mapping (or as it is), errors named ``owner.turbulence...``."""
    spec: Turbulence | None = _sub_object(owner, value, Turbulence, turbulence_from_dict,
                                          "turbulence")
    return spec


def turbulence_dict(spec: Turbulence | None) -> dict[str, Any]:
    return {} if spec is None else {"turbulence": spec.to_dict()}


def levels_schedule(prof: Any, t0: float, u_now: float, first: int
                     ) -> WindSchedule:
    """Schedule of ``prof``'s levels from ``first`` on, started at ``t0`` from ``u_now``.

    ``first`` > 0 is the rest of an experiment after a level settled: the next level is
    entered by the profile's transition, as it would have been at the full dwell.
    """
    points, plateaus = stairs(prof.levels[first:], prof.dwell, prof.transition)
    ramp_in = prof.ramp_in if first == 0 else prof.transition
    return assemble(t0, u_now, ramp_in=ramp_in, points=points, plateaus=plateaus,
                     kick=prof.kick, settle=prof.settle, turbulence=prof.turbulence)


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


def fmt(x: float) -> str:
    return f"{x:.6g}"


def settle_dict(rule: SettleRule | None) -> dict[str, Any]:
    return {} if rule is None else {"settle": rule.to_dict()}


def extras(kick: float, ramp_in: float, transition: float = 0.0,
            settle: SettleRule | None = None, turbulence: Turbulence | None = None) -> str:
    parts = [] if turbulence is None else [f", {turbulence.summary()}"]
    if settle is not None:
        parts.append(f", settling (|sigma| <= {settle.tol:.3g}/tau, every "
                     f"{fmt(settle.every)} tau from {fmt(settle.min_dwell)} tau)")
    if transition:
        parts.append(f", transition {fmt(transition)} tau")
    if kick:
        parts.append(f", kick {fmt(kick)}")
    if ramp_in:
        parts.append(f", ramp-in {fmt(ramp_in)} tau")
    return "".join(parts)

_INTERVALS = {"dwell": False, "transition": True, "ramp_in": True}


def check_common(prof: Any, *names: str) -> None:
    """Check and normalize the shared fields ``names`` of ``prof``, in that order."""
    for name in names:
        value = getattr(prof, name)
        if name == "kick":
            value = check_kick(prof.kind, value)
        elif name == "turbulence":
            value = turbulence_spec(prof.kind, value)
        elif name == "settle":
            value = settle_rule(prof.kind, value)
        else:
            value = check_interval(prof.kind, name, value, zero_ok=_INTERVALS[name])
        set_field(prof, name, value)
