"""Stability boundaries from consecutive plateau reports, free of bifurcation delay.

On a ramp or staircase, a small perturbation grows at a rate of only 1e-4..1e-2 /tau, so
visible galloping shows up long after the wind has crossed the boundary (the bifurcation
delay), and the wind at which the amplitude becomes visible overestimates the onset.
Never reported here. Two methods are used instead:

``plateau_sigma_interp``
    Both plateaus are in the 'linear' regime (their growth rate is the linear rate of the
    trivial state) and the rates have opposite signs. The boundary is where the straight
    line through (u_lo, sigma_lo) and (u_hi, sigma_hi) crosses zero; its standard error
    follows from the two rates' errors. This works on either leg and for both kinds,
    including an onset seen only as growth out of quiet. It is not used when either
    plateau is saturated or nonlinear: a limit cycle's envelope slope is about 0 and says
    nothing about the linear rate.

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
"""

from __future__ import annotations

import math

from seesaw_ros.analysis.records import BoundaryEstimate, OnsetState, PlateauReport


#: The kinds a boundary can have.
KINDS = ("onset", "restabilization", "collapse")
_FLIP = {"onset": "restabilization", "restabilization": "onset"}


def kind_along_u(kind: str, direction: str) -> str:
    """``kind`` as met along increasing U ('onset' on a down leg is a restabilization)."""
    return _FLIP.get(kind, kind) if direction == "down" else kind


def _shrank_to_zero(before: PlateauReport | None, previous: PlateauReport,
                    current: PlateauReport) -> bool:
    """Whether A^2 of the last two galloping plateaus reaches 0 by one bracket past it."""
    if (before is None or before.final_state is not OnsetState.GALLOPING
            or before.u == previous.u or (before.u < previous.u) != (previous.u < current.u)):
        return True  # nothing to extrapolate from: the linear boundary, as before
    a1, a2 = before.amplitude ** 2, previous.amplitude ** 2
    if not (math.isfinite(a1) and math.isfinite(a2)) or a2 >= a1:
        return not (math.isfinite(a1) and math.isfinite(a2))
    zero = previous.u + a2 * (previous.u - before.u) / (a1 - a2)
    return abs(zero - previous.u) <= 2.0 * abs(current.u - previous.u)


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
    if (lo.regime == "linear" and hi.regime == "linear" and s_lo * s_hi < 0.0):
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
