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
from seesaw_ros.model.gust import NO_REFCOUNT, gust_value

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


@njit(cache=True, **NO_REFCOUNT)
def integrate(y, step0, h, k, n_samples, variant, p, cn, tb, ub, psi_max, out, gu, gb,
              gust, gust_state, lead, counter, wind_out):  # pragma: no cover
    """Advance ``y`` in place by ``n_samples`` samples of ``k`` RK4 steps of size ``h``.

    Sample i is written to ``out[i] = (t, psi, psi', w, w', U)`` at step ``step0 + (i+1) k``;
    U is the schedule's (mean) wind; ``wind_out[i]`` the wind applied at that time, gust
    included (the last RK4 stage's U(t) (1 + gu)). ``gu`` and ``gb`` are empty (smooth
    wind) or hold the gust factor I_u xi and the buffeting coefficient I_b b at the
    half-steps of the run
    (index 0 at step ``step0``): the stage at time t + c h of local step s uses index
    2 s + 2 c, so the wind at every stage is U(t) (1 + gu) and its load gets gb.
    Only ``gu[:lead]``, ``gb[:lead]`` are given; the later indices are drawn here as the
    steps need them, :func:`~seesaw_ros.model.gust.gust_value` of the design ``gust`` on
    ``gust_state`` at counters ``counter``, ``counter + 1``, ... (see
    :meth:`~seesaw_ros.model.gust.GustGenerator.prepare`), and only the last is written
    back (the next block starts from it). Drawn inside the loop, the gusts overlap the
    steps' chains of dependent operations instead of taking a pass of their own.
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
    c0 = cm = c1 = g0 = gm = g1 = 0.0
    u1 = 0.0
    j = 0
    pu = pb = 0.0
    kind, ga, gbb, m, gain, iu, cb, sb, ib, key_u, key_b = gust
    if gusty:
        if lead == 0:
            gu[0], gb[0], pu, pb = gust_value(kind, ga, gbb, m, gain, iu, cb, sb, ib, key_u,
                                              key_b, gust_state, counter, True, pu, pb)
        g1 = gu[0]
        c1 = gb[0]
    for i in range(n_samples):
        for _ in range(k):
            t = step * h
            u0, seg = wind_at(t, tb, ub, seg)
            um, seg = wind_at(t + half, tb, ub, seg)
            u1, seg = wind_at((step + 1) * h, tb, ub, seg)
            if gusty:
                g0 = g1
                c0 = c1
                for q in range(j + 1, j + 3):  # the midpoint's index, then the end's
                    if q < lead:
                        vu, vb = gu[q], gb[q]
                    else:
                        vu, vb, pu, pb = gust_value(kind, ga, gbb, m, gain, iu, cb, sb, ib,
                                                    key_u, key_b, gust_state,
                                                    counter + q - lead, q == lead, pu, pb)
                    if q == j + 1:
                        gm, cm = vu, vb
                    else:
                        g1, c1 = vu, vb
                u0 = u0 * (1.0 + g0)
                um = um * (1.0 + gm)
                u1 = u1 * (1.0 + g1)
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
        wind_out[i] = u1
        y[0] = y0
        y[1] = y1
        y[2] = y2
        y[3] = y3
    if gusty and j >= lead:
        gu[j] = g1  # the last value, which the next block starts from
        gb[j] = c1
    return n_samples, OK
