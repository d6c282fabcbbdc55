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
    them. ``u`` is the bracket midpoint and the bracket is the whole uncertainty. For a
    subcritical bifurcation this locates the end of the galloping branch (fold of limit
    cycles), not the linear boundary. A slow decay can need more than one plateau to drop
    below ``amplitude_off``; the bracket then sits one step too far.

``kind`` is named along increasing U, whatever the leg: 'onset' where the trivial state
loses stability (sigma goes from - to +, or galloping lies above the bracket) and
'restabilization' where it regains it.
"""

from __future__ import annotations

import math

from seesaw_ros.analysis.records import BoundaryEstimate, OnsetState, PlateauReport


def boundary_between(previous: PlateauReport, current: PlateauReport) -> BoundaryEstimate | None:
    """The boundary crossed between two consecutive plateaus, or None."""
    if previous.u == current.u:
        return None
    lo, hi = (previous, current) if previous.u < current.u else (current, previous)
    s_lo, s_hi = lo.growth_rate, hi.growth_rate
    if (lo.regime == "linear" and hi.regime == "linear" and s_lo * s_hi < 0.0):
        du, ds = hi.u - lo.u, s_hi - s_lo
        u = (lo.u * s_hi - hi.u * s_lo) / ds
        u_stderr = abs(du) / ds ** 2 * math.hypot(s_hi * lo.growth_rate_stderr,
                                                  s_lo * hi.growth_rate_stderr)
        kind = "onset" if s_lo < 0.0 else "restabilization"
        return BoundaryEstimate(u, current.leg, kind, lo.u, hi.u, s_lo, s_hi,
                                "plateau_sigma_interp", u_stderr, current.t1)
    if (previous.final_state is OnsetState.GALLOPING
            and current.final_state not in (OnsetState.GALLOPING, OnsetState.DIVERGED)):
        kind = "restabilization" if current.u > previous.u else "onset"
        return BoundaryEstimate(0.5 * (lo.u + hi.u), current.leg, kind, lo.u, hi.u, s_lo,
                                s_hi, "amplitude_collapse", math.nan, current.t1)
    return None
