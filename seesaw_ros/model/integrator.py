"""Fixed-step classical Runge-Kutta (RK4) kernel, compiled with numba and cached on disk.

Fixed steps make the output a pure function of the inputs: the same state, schedule and
step give bit-identical samples, and advancing in chunks gives the same samples as one
long advance. The default step (1/16 tau, about 100 steps per oscillation) keeps the
steady amplitude within 1e-6 relative of a DOP853 solution at rtol 1e-10 (measured at
Q = 1, U = 8 over 40 000 tau: 7.6e-7; see tests/core/model/test_accuracy.py).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from seesaw_ros.model.equations import forced_accelerations

#: Columns of a sample row.
COLUMNS = ("t", "psi", "dpsi", "w", "dw", "u")
OK, DIVERGED = 0, 1


@njit(cache=True)
def wind_at(t, tb, ub, seg):  # pragma: no cover - compiled
    """(U(t), segment) of a piecewise-linear schedule; at a step the later value applies.

    ``seg`` is a starting guess of the largest index with ``tb[seg] <= t``; times only move
    forward inside a run, so the search walks forward from it. The value does not depend
    on the guess.
    """
    n = tb.shape[0]
    if t < tb[0]:
        return ub[0], 0
    while seg + 1 < n and tb[seg + 1] <= t:
        seg += 1
    if seg + 1 >= n:
        return ub[n - 1], seg
    t0 = tb[seg]
    return ub[seg] + (t - t0) / (tb[seg + 1] - t0) * (ub[seg + 1] - ub[seg]), seg


@njit(cache=True)
def integrate(y, step0, h, k, n_samples, variant, p, cn, tb, ub, psi_max, out, gu, gb
              ):  # pragma: no cover
    """Advance ``y`` in place by ``n_samples`` samples of ``k`` RK4 steps of size ``h``.

    Sample i is written to ``out[i] = (t, psi, psi', w, w', U)`` at step ``step0 + (i+1) k``;
    U is the schedule's (mean) wind. ``gu`` and ``gb`` are empty (smooth wind) or hold the
    gust factor I_u xi and the buffeting coefficient I_b b at the half-steps of the run
    (index 0 at step ``step0``): the stage at time t + c h of local step s uses index
    2 s + 2 c, so the wind at every stage is U(t) (1 + gu) and its load gets gb.
    Returns ``(samples_written, status)``; on divergence (non-finite state or
    ``|psi| > psi_max``) integration stops before writing the bad sample and ``y`` keeps
    the last good state.
    """
    y0 = y[0]
    y1 = y[1]
    y2 = y[2]
    y3 = y[3]
    step = step0
    seg = 0
    half = 0.5 * h
    sixth = h / 6.0
    gusty = gu.shape[0] > 0
    c0 = cm = c1 = 0.0
    j = 0
    for i in range(n_samples):
        for _ in range(k):
            t = step * h
            u0, seg = wind_at(t, tb, ub, seg)
            um, seg = wind_at(t + half, tb, ub, seg)
            u1, seg = wind_at((step + 1) * h, tb, ub, seg)
            if gusty:
                u0 = u0 * (1.0 + gu[j])
                um = um * (1.0 + gu[j + 1])
                u1 = u1 * (1.0 + gu[j + 2])
                c0 = gb[j]
                cm = gb[j + 1]
                c1 = gb[j + 2]
                j += 2
            a1, b1 = forced_accelerations(variant, y0, y1, y2, y3, u0, c0, p, cn)
            a2, b2 = forced_accelerations(variant, y0 + half * y1, y1 + half * a1,
                                          y2 + half * y3, y3 + half * b1, um, cm, p, cn)
            a3, b3 = forced_accelerations(variant, y0 + half * (y1 + half * a1),
                                          y1 + half * a2, y2 + half * (y3 + half * b1),
                                          y3 + half * b2, um, cm, p, cn)
            a4, b4 = forced_accelerations(variant, y0 + h * (y1 + half * a2), y1 + h * a3,
                                          y2 + h * (y3 + half * b2), y3 + h * b3, u1, c1, p,
                                          cn)
            n0 = y0 + sixth * (y1 + 2.0 * (y1 + half * a1) + 2.0 * (y1 + half * a2)
                               + (y1 + h * a3))
            n1 = y1 + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            n2 = y2 + sixth * (y3 + 2.0 * (y3 + half * b1) + 2.0 * (y3 + half * b2)
                               + (y3 + h * b3))
            n3 = y3 + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
            y0 = n0
            y1 = n1
            y2 = n2
            y3 = n3
            step += 1
        ok = (np.isfinite(y0) and np.isfinite(y1) and np.isfinite(y2) and np.isfinite(y3)
              and abs(y0) <= psi_max)
        if not ok:
            return i, DIVERGED
        t = step * h
        out[i, 0] = t
        out[i, 1] = y0
        out[i, 2] = y1
        out[i, 3] = y2
        out[i, 4] = y3
        out[i, 5] = wind_at(t, tb, ub, seg)[0]
        y[0] = y0
        y[1] = y1
        y[2] = y2
        y[3] = y3
    return n_samples, OK
