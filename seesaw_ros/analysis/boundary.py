"""Stability boundaries from consecutive plateau reports, free of bifurcation delay.

On a ramp or staircase, a small perturbation grows at a rate of only 1e-4..1e-2 /tau, so
visible galloping shows up long after the wind has crossed the boundary (the bifurcation
delay), and the wind at which the amplitude becomes visible overestimates the onset.
Never reported here. Two methods are used instead:

``plateau_sigma_interp``
    Both plateaus have a linear rate (regime 'linear', or 'saturated' after growing from
    the kick: ``linear_growth``) and the rates have opposite signs. The boundary is where the
    straight
    line through (u_lo, sigma_lo) and (u_hi, sigma_hi) crosses zero; its standard error
    follows from the two rates' errors. This works on either leg and for both kinds,
    including an onset seen only as growth out of quiet. It is not used when either
    plateau's rate is only an envelope slope (saturated from the start, or nonlinear): a
    limit cycle's envelope slope is about 0 and says nothing about the linear rate.

``amplitude_collapse``
    The earlier plateau ended galloping and the later one ended out of galloping (its
    running peak fell below ``amplitude_off``): the galloping branch was lost between
    them. ``u`` is the bracket midpoint and the bracket is the whole uncertainty. A slow
    decay can need more than one plateau to drop below ``amplitude_off``; the bracket
    then sits one step too far.

``kind`` says what happened to the trivial state as the wind moved along the leg:
'onset' where it loses stability (sigma goes from - to + along the leg) and
'restabilization' where it regains it, so one boundary has opposite kinds on the two
legs (:func:`kind_along_u` names it along increasing U). A lost cycle is a
'restabilization' when it shrank into a Hopf point there, and a 'collapse' when it
vanished at a finite amplitude while the trivial state is stable, a fold of cycles:
the amplitudes A of the last two galloping plateaus, extrapolated linearly in A^2 (the
law of a cycle born at a Hopf point), reach zero within one bracket width beyond the
bracket for a Hopf point, and not for a fold.

A 'jump' is the mirror of a collapse, the jump up: the trivial state lost stability (an
'onset') and the seesaw landed on a cycle of finite amplitude (a subcritical Hopf point)
instead of growing into a small one. It is judged from the first two saturated galloping
plateaus after the onset on the same leg: on a supercritical branch A^2 grows linearly
from 0 at the boundary, so their A^2, extrapolated linearly back towards the onset,
reaches zero within one bracket width beyond the onset's bracket; a jump lands on a
finite amplitude, and the line does not. This holds under bifurcation delay too (the
galloping that only saturates several levels past the onset). A jump is a separate
boundary, emitted after the report of the second saturated plateau (:class:`JumpWatch`),
with the onset's ``u``, bracket and rates and method 'amplitude_jump'; the onset stays an
'onset'. A collapse is itself the jump down, so no 'jump' accompanies it. Nothing is
decided when the leg, or the galloping, ends before two saturated plateaus.
"""

from __future__ import annotations

import math

from seesaw_ros.analysis.records import BoundaryEstimate, OnsetState, PlateauReport


#: The kinds a boundary can have.
KINDS = ("onset", "restabilization", "collapse", "jump")
#: The kinds that concern a cycle at a finite amplitude, not the trivial state's linear
#: stability (no linear boundary corresponds to them).
CYCLE_KINDS = ("collapse", "jump")
_FLIP = {"onset": "restabilization", "restabilization": "onset"}


def kind_along_u(kind: str, direction: str) -> str:
    """``kind`` as met along increasing U ('onset' on a down leg is a restabilization)."""
    return _FLIP.get(kind, kind) if direction == "down" else kind


def _a2_zero(far: PlateauReport, near: PlateauReport) -> float:
    """U where the line through (U, A^2) of ``far`` and ``near`` reaches 0 past ``near``.

    NaN when A^2 does not decrease from ``far`` to ``near`` (it never reaches 0 there).
    """
    a1, a2 = far.amplitude ** 2, near.amplitude ** 2
    if not (math.isfinite(a1) and math.isfinite(a2)) or a2 >= a1:
        return math.nan
    return near.u + a2 * (near.u - far.u) / (a1 - a2)


def _reaches_zero(far: PlateauReport, near: PlateauReport, u: float, tol: float) -> bool:
    """Whether A^2 extrapolated from ``far`` through ``near`` reaches 0 within ``tol`` of u."""
    return abs(_a2_zero(far, near) - u) <= tol


def _shrank_to_zero(before: PlateauReport | None, previous: PlateauReport,
                    current: PlateauReport) -> bool:
    """Whether A^2 of the last two galloping plateaus reaches 0 by one bracket past it."""
    if (before is None or before.final_state is not OnsetState.GALLOPING
            or before.u == previous.u or (before.u < previous.u) != (previous.u < current.u)):
        return True  # nothing to extrapolate from: the linear boundary, as before
    if not (math.isfinite(before.amplitude) and math.isfinite(previous.amplitude)):
        return True
    return _reaches_zero(before, previous, previous.u, 2.0 * abs(current.u - previous.u))


class JumpWatch:
    """Follows the plateaus after an onset and tells a jump onto a finite cycle."""

    def __init__(self) -> None:
        self._onset: BoundaryEstimate | None = None
        self._landed: list[PlateauReport] = []

    def update(self, report: PlateauReport,
               boundary: BoundaryEstimate | None) -> BoundaryEstimate | None:
        """Take the next plateau report and the boundary it completed; a jump or None."""
        onset = self._onset
        if boundary is not None or onset is None or report.leg != onset.direction:
            self._onset = boundary if boundary is not None and boundary.kind == "onset" else None
            self._landed = []
            return None
        if report.final_state is not OnsetState.GALLOPING:
            if self._landed:
                self._onset = None  # the galloping ended before it could be judged
            return None
        if report.regime != "saturated" or not math.isfinite(report.amplitude):
            return None
        self._landed.append(report)
        if len(self._landed) < 2:
            return None
        self._onset = None
        near, far = self._landed
        # Within one bracket width beyond the onset's bracket, on either side.
        if _reaches_zero(far, near, 0.5 * (onset.u_lo + onset.u_hi),
                         1.5 * (onset.u_hi - onset.u_lo)):
            return None
        return onset._replace(kind="jump", method="amplitude_jump", t=report.t1)


def boundary_between(previous: PlateauReport, current: PlateauReport, *,
                     before: PlateauReport | None = None) -> BoundaryEstimate | None:
    """The boundary crossed between two consecutive plateaus, or None.

    ``before`` is the plateau before ``previous``; it tells a collapse from a
    restabilization (without it a lost cycle is a restabilization).
    """
    if previous.u == current.u:
        return None
    lo, hi = (previous, current) if previous.u < current.u else (current, previous)
    s_lo, s_hi = lo.growth_rate, hi.growth_rate
    if lo.has_linear_rate and hi.has_linear_rate and s_lo * s_hi < 0.0:
        du, ds = hi.u - lo.u, s_hi - s_lo
        u = (lo.u * s_hi - hi.u * s_lo) / ds
        u_stderr = abs(du) / ds ** 2 * math.hypot(s_hi * lo.growth_rate_stderr,
                                                  s_lo * hi.growth_rate_stderr)
        kind = kind_along_u("onset" if s_lo < 0.0 else "restabilization", current.leg)
        return BoundaryEstimate(u, current.leg, kind, lo.u, hi.u, s_lo, s_hi,
                                "plateau_sigma_interp", u_stderr, current.t1)
    if (previous.final_state is OnsetState.GALLOPING
            and current.final_state not in (OnsetState.GALLOPING, OnsetState.DIVERGED)):
        kind = ("restabilization" if _shrank_to_zero(before, previous, current)
                else "collapse")
        return BoundaryEstimate(0.5 * (lo.u + hi.u), current.leg, kind, lo.u, hi.u, s_lo,
                                s_hi, "amplitude_collapse", math.nan, current.t1)
    return None
