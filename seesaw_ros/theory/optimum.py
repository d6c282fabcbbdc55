"""The absorber tuning (Q, beta2) that puts the first linear instability at the highest wind.

The first instability U_c(Q, beta2) is the smallest real root of the Hurwitz determinant
(:func:`seesaw_ros.theory.linear.hurwitz_coefficients`), a quintic in U: the trivial
state is stable for U <= 1 and the determinant is negative at
:func:`seesaw_ros.theory.linear.instability_bound`, so that root exists and is the first
U where max Re(lambda) reaches zero.

U_c is not smooth. Near its maximum, raising Q makes a small unstable interval (U1, U2)
appear far below the current first instability, so U_c drops abruptly (for the paper's
values from about 8.4 to about 5) across a curve in the (Q, beta2) plane; the maximum
sits on that curve. Along Q (at fixed beta2) U_c still rises up to the drop and falls
after it, so a bounded scalar search (scipy's ``minimize_scalar``, Brent's method) that
keeps the best point it evaluated converges onto the drop. The search is nested: in beta2
over the best inner value, in Q inside, each started from a coarse grid. It is
deterministic.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.linear import (
    DESTABILIZING,
    U_XTOL,
    Boundary,
    check_variant,
    growth_rate,
    hurwitz_coefficients,
)

class Optimum(NamedTuple):
    """Best tuning found: first instability ``u`` at (``q``, ``beta2``), mode frequency there."""

    u: float
    q: float
    beta2: float
    omega: float
    omega_sq: float


def _hurwitz_first_root(p: ModelParameters, variant: str = "full") -> tuple[float, float]:
    """Smallest positive real root of the Hurwitz determinant and the gap to the next root."""
    roots = np.roots(hurwitz_coefficients(p, variant=variant)[::-1])
    real = np.sort(roots[(roots.imag == 0.0) & (roots.real > 0.0)].real)
    if real.size == 0:
        msg = (f"no positive real root of the Hurwitz determinant for Q = {p.q!r}, "
               f"beta2 = {p.beta2!r}")
        raise TheoryError(msg)
    dist = np.abs(roots - real[0])
    dist = dist[dist > 0.0]
    gap = float(dist.min()) if dist.size else math.inf
    return float(real[0]), gap


def first_instability(p: ModelParameters, *, u_max: float = math.inf,
                      variant: str = "full") -> Boundary | None:
    """The lowest wind speed at which the trivial state loses stability, if <= ``u_max``.

    The Hurwitz root is polished with Brent's method on sigma = max Re(lambda) of the
    eigenvalue route, to ``xtol = 1e-12``, when sigma changes sign around it (always,
    except at an exact tangency).

    Raises:
        TheoryError: on an unknown variant or an invalid ``u_max``.
    """
    check_variant(variant)
    if not (u_max > 0.0):
        msg = f"u_max = {u_max!r} must be > 0"
        raise TheoryError(msg)
    root, gap = _hurwitz_first_root(p, variant)
    if root > u_max:
        return None
    half = min(1e-6 * max(1.0, root), 0.5 * gap)

    def sigma(u: float) -> float:
        return float(growth_rate(p, u, variant=variant).sigma)

    a, b = root - half, root + half
    if sigma(a) < 0.0 <= sigma(b):
        root = brentq(sigma, a, b, xtol=U_XTOL, rtol=4 * np.finfo(float).eps)
    om = growth_rate(p, root, variant=variant).omega
    return Boundary(u=float(root), omega=om, omega_sq=om * om, direction=DESTABILIZING)


def _bounded_max(f: Callable[[float], float], a: float, b: float, xtol: float
                 ) -> tuple[float, float]:
    """Best (value, x) that scipy's bounded Brent search for a maximum of f on [a, b]
    evaluated (the best seen, not its last iterate: at a drop the last iterate may sit
    on the low side)."""
    seen: list[tuple[float, float]] = []

    def negated(x: float) -> float:
        value = f(float(x))
        seen.append((value, float(x)))
        return -value

    minimize_scalar(negated, bounds=(a, b), method="bounded", options={"xatol": xtol})
    return max(seen)


def grid_then_bounded_max(f: Callable[[float], float], lo: float, hi: float, n: int,
                          xtol: float) -> tuple[float, float]:
    """Best (value, x) of an n-point grid on [lo, hi], refined by a bounded Brent search
    (:func:`scipy.optimize.minimize_scalar`) over the best point's two neighbouring cells;
    at a drop (a cliff) the best point seen is on the high side."""
    xs = np.linspace(lo, hi, n)
    vals = [f(float(x)) for x in xs]
    i = int(np.argmax(vals))
    best = (vals[i], float(xs[i]))
    refined = _bounded_max(f, float(xs[max(i - 1, 0)]), float(xs[min(i + 1, n - 1)]), xtol)
    return max(best, refined)


def _check_box(name: str, rng: tuple[float, float], floor: float) -> None:
    lo, hi = rng
    if not (math.isfinite(lo) and math.isfinite(hi) and floor <= lo < hi):
        msg = f"{name} = {rng!r} must be finite with {floor} <= low < high"
        raise TheoryError(msg)


def optimal_tuning(p: ModelParameters, *, q_range: tuple[float, float] = (0.95, 1.08),
                   beta2_range: tuple[float, float] = (0.005, 0.08), n_q: int = 27,
                   n_beta2: int = 16, q_xtol: float = 1e-10, beta2_xtol: float = 1e-8
                   ) -> Optimum:
    """Tuning (Q, beta2) in the given box that maximizes the first instability U_c.

    Coarse grids of ``n_q`` x ``n_beta2`` points pick the cell; nested bounded scalar
    searches refine it to ``q_xtol`` and ``beta2_xtol``. At a drop of U_c (see the module
    docstring) the returned point is the best one evaluated, on the high side of the drop
    and within ``q_xtol`` of it; ``u`` there is the supremum to about dU_c/dQ * q_xtol.
    The other parameters of ``p`` are kept. ``u`` and ``omega`` are then recomputed with
    :func:`first_instability` (eigenvalue polish).

    Raises:
        TheoryError: on an invalid box or grid size.
    """
    _check_box("q_range", q_range, 0.0)
    _check_box("beta2_range", beta2_range, 0.0)
    if q_range[0] <= 0.0:
        msg = f"q_range = {q_range!r} must have low > 0"
        raise TheoryError(msg)
    for name, n in (("n_q", n_q), ("n_beta2", n_beta2)):
        if int(n) != n or n < 3:
            msg = f"{name} = {n!r} must be an integer >= 3"
            raise TheoryError(msg)

    def u_c(q: float, beta2: float) -> float:
        return _hurwitz_first_root(dataclasses.replace(p, q=q, beta2=beta2))[0]

    def best_q(beta2: float) -> tuple[float, float]:
        return grid_then_bounded_max(lambda q: u_c(q, beta2), *q_range, int(n_q), q_xtol)

    _, beta2 = grid_then_bounded_max(lambda b: best_q(b)[0], *beta2_range, int(n_beta2),
                                     beta2_xtol)
    _, q = best_q(beta2)
    tuned = dataclasses.replace(p, q=q, beta2=beta2)
    first = first_instability(tuned)
    assert first is not None  # u_max is infinite, and a first root always exists
    return Optimum(u=first.u, q=q, beta2=beta2, omega=first.omega, omega_sq=first.omega_sq)
