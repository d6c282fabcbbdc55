"""Linear stability of the trivial state from the eigenvalues of (3.21)-(3.22).

The linearization of every nonlinear variant (``full``, ``reduced``, ``linear``) is the
same second-order system ``M x'' + C x' + K x = 0`` for x = (psi, w)::

    M = [[1, eps*eta3], [1, 1]]
    C = diag(eps*beta1*(1 - U), beta2)
    K = diag(1 - eps*beta1^2*U^2/c1, Q^2)

``no_absorber`` is the 1-DOF oscillator psi'' + (1 - eps*beta1^2*U^2/c1) psi
+ eps*beta1*(1 - U) psi' = 0 (w = 0 for ever), whose critical wind is U = 1.

Low-wind rule, as in the simulator: below ``p.u_min`` the aerodynamic load is zero, so
C[0, 0] = eps*beta1 and K[0, 0] = 1 there. It cannot change a stability boundary: for
U <= 1 all damping is non-negative and the system is passive, hence stable.

Beyond U_bound = 1 + beta2/(eps*beta1) the trace of the state matrix, the sum of all
eigenvalues, is positive, so the trivial state is unstable for every U >= U_bound
(:func:`instability_bound`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters

VARIANTS = ("full", "reduced", "linear", "no_absorber")
DESTABILIZING = "destabilizing"
RESTABILIZING = "restabilizing"

#: Boundaries are located to this absolute tolerance in U.
U_XTOL = 1e-12


class LinearMode(NamedTuple):
    """The least stable eigenvalue: growth rate sigma = max Re(lambda), omega = |Im(lambda)|.

    Both are per unit nondimensional time tau; arrays when computed over an array of U.
    """

    # float for one U, an array shaped like U for an array (growth_rates)
    sigma: Any
    omega: Any


class Boundary(NamedTuple):
    """A wind speed where the trivial state changes stability.

    Attributes:
        u: wind speed U of the crossing.
        omega: frequency of the critical mode, |Im(lambda)| (Omega of the paper).
        omega_sq: omega**2 (the paper's Figure 3(a) and its "Omega_1 = 1.005" labels).
        direction: ``"destabilizing"`` if sigma goes from - to + as U increases,
            ``"restabilizing"`` if from + to -.
    """

    u: float
    omega: float
    omega_sq: float
    direction: str


class Intervals(NamedTuple):
    """Stable and unstable wind ranges of the trivial state, each a tuple of (a, b).

    The last unstable interval ends at ``math.inf`` when instability is proven to
    persist for every larger U (see :func:`stability_intervals`).
    """

    stable: tuple[tuple[float, float], ...]
    unstable: tuple[tuple[float, float], ...]


def check_variant(variant: str) -> bool:
    """Whether ``variant`` has the absorber degree of freedom.

    Raises:
        TheoryError: if ``variant`` is not one of :data:`VARIANTS`.
    """
    if variant not in VARIANTS:
        msg = f"unknown model variant {variant!r} (known: {', '.join(VARIANTS)})"
        raise TheoryError(msg)
    return variant != "no_absorber"


def _psi_coefficients(p: ModelParameters, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Damping C[0,0] and stiffness K[0,0] of the psi equation, with the low-wind rule."""
    aero = u >= p.u_min
    ua = np.where(aero, u, 0.0)
    c11 = p.eps * p.beta1 * (1.0 - ua)
    k11 = 1.0 - p.eps * p.beta1**2 * ua**2 / p.c1
    return c11, k11


def _state_matrices(p: ModelParameters, u: np.ndarray, variant: str) -> np.ndarray:
    has_absorber = check_variant(variant)
    c11, k11 = _psi_coefficients(p, u)
    if not has_absorber:
        a = np.zeros((u.size, 2, 2))
        a[:, 0, 1] = 1.0
        a[:, 1, 0] = -k11
        a[:, 1, 1] = -c11
        return a
    m12 = p.eps * p.eta3
    det = 1.0 - m12
    q2 = p.q**2
    a = np.zeros((u.size, 4, 4))
    a[:, 0, 2] = 1.0
    a[:, 1, 3] = 1.0
    # Rows 2-3 are -M^-1 K and -M^-1 C, with M^-1 = [[1, -m12], [-1, 1]] / det.
    a[:, 2, 0] = -k11 / det
    a[:, 2, 1] = m12 * q2 / det
    a[:, 2, 2] = -c11 / det
    a[:, 2, 3] = m12 * p.beta2 / det
    a[:, 3, 0] = k11 / det
    a[:, 3, 1] = -q2 / det
    a[:, 3, 2] = c11 / det
    a[:, 3, 3] = -p.beta2 / det
    return a


def _winds(u: float | np.ndarray) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(u, dtype=float))
    if not np.all(np.isfinite(arr)) or np.any(arr < 0.0):
        bad = arr[~(np.isfinite(arr) & (arr >= 0.0))][0]
        msg = f"wind speed U must be finite and >= 0, got {bad!r}"
        raise TheoryError(msg)
    return arr


def state_matrix(p: ModelParameters, u: float, *, variant: str = "full") -> np.ndarray:
    """First-order matrix A of y' = A y, y = (psi, w, psi', w'), at wind ``u``.

    Returns:
        A (4, 4) array, or (2, 2) for y = (psi, psi') with ``variant="no_absorber"``.
    """
    return np.asarray(_state_matrices(p, _winds(u)[:1], variant)[0])


def growth_rates(p: ModelParameters, u: float | np.ndarray, *, variant: str = "full"
                 ) -> LinearMode:
    """Least stable mode at each wind speed of ``u``; fields are arrays shaped like ``u``."""
    arr = _winds(u).ravel()
    lam = np.linalg.eigvals(_state_matrices(p, arr, variant))
    i = np.argmax(lam.real, axis=1)
    top = lam[np.arange(arr.size), i]
    shape = np.shape(u)
    return LinearMode(sigma=top.real.reshape(shape), omega=np.abs(top.imag).reshape(shape))


def growth_rate(p: ModelParameters, u: float, *, variant: str = "full") -> LinearMode:
    """Least stable mode at wind ``u``: sigma = max Re(lambda), omega = its |Im(lambda)|."""
    lam = np.linalg.eigvals(state_matrix(p, u, variant=variant))
    top = lam[np.argmax(lam.real)]
    return LinearMode(sigma=float(top.real), omega=float(abs(top.imag)))


def instability_bound(p: ModelParameters, *, variant: str = "full") -> float:
    """U above which the trivial state is certainly unstable (positive trace of A).

    The trace is -(eps*beta1*(1 - U) + beta2)/(1 - eps*eta3) with the absorber and
    -eps*beta1*(1 - U) without, so the bound is 1 + beta2/(eps*beta1), or 1.
    """
    if not check_variant(variant):
        return 1.0
    return 1.0 + p.beta2 / (p.eps * p.beta1)


def hurwitz_coefficients(p: ModelParameters, *, variant: str = "full") -> np.ndarray:
    """Ascending coefficients in U of the Hurwitz determinant that decides stability.

    With the characteristic polynomial a4 l^4 + a3 l^3 + a2 l^2 + a1 l + a0 of the
    linearization, this is Delta3 = a1 a2 a3 - a4 a1^2 - a0 a3^2, a quintic in U (a1 for
    ``no_absorber``). On 0 < U < :func:`instability_bound` the trivial state is stable
    exactly where it is positive, so every stability boundary there is one of its real
    roots. It uses the quasi-steady law at every U (no low-wind rule); all its roots
    lie above U = 1.
    """
    e = p.eps
    c11 = np.array([e * p.beta1, -e * p.beta1])
    k11 = np.array([1.0, 0.0, -e * p.beta1**2 / p.c1])
    if not check_variant(variant):
        return c11
    q2, b2 = p.q**2, p.beta2
    a4 = 1.0 - e * p.eta3
    a3 = c11 + np.array([b2, 0.0])
    a2 = np.array([q2 + 1.0 + b2 * c11[0], b2 * c11[1], k11[2]])
    a1 = np.array([q2 * c11[0] + b2, q2 * c11[1], b2 * k11[2]])
    a0 = q2 * k11
    d = np.convolve(np.convolve(a1, a2), a3)
    d[:5] -= a4 * np.convolve(a1, a1)
    d[:5] -= np.convolve(a0, np.convolve(a3, a3))
    return d


def _sigma(p: ModelParameters, variant: str) -> Callable[[float], float]:
    return lambda u: growth_rate(p, u, variant=variant).sigma


def _scan_brackets(f: Callable[[float], float], u: np.ndarray, s: np.ndarray,
                   ) -> list[tuple[float, float]]:
    """Brackets [a, b] with f(a), f(b) of opposite sign, one per root of f on the grid.

    A sign change between neighbours gives one bracket. A pair of roots closer than the
    grid step shows up as a local extremum of the samples that stays on one side of
    zero; the extremum is refined with a bounded Brent search and, if it crosses zero,
    splits the cell into two brackets. Roots are missed only if f has two extrema in
    two grid cells.
    """
    pos = s >= 0.0
    out = [(float(u[i]), float(u[i + 1])) for i in np.nonzero(pos[:-1] != pos[1:])[0]]
    n = u.size
    left, right = np.r_[s[0], s[:-1]], np.r_[s[1:], s[-1]]
    first = np.arange(n) == 0
    # Local maxima of the samples below zero and local minima above it (the first sample
    # of a flat run only).
    peaks = (s < 0.0) & (s >= right) & ((s > left) | first)
    dips = (s > 0.0) & (s <= right) & ((s < left) | first)
    for i in np.nonzero(peaks | dips)[0]:
        sign = 1.0 if peaks[i] else -1.0
        a, b = float(u[max(i - 1, 0)]), float(u[min(i + 1, n - 1)])
        res = minimize_scalar(lambda x, sg=sign: -sg * f(x), bounds=(a, b),
                              method="bounded", options={"xatol": 1e-10})
        if -res.fun >= 0.0 and a < res.x < b:
            out += [(a, float(res.x)), (float(res.x), b)]
    return sorted(out)


def _check_range(u_lo: float, u_max: float, n_scan: int) -> None:
    if not (math.isfinite(u_lo) and u_lo > 0.0):
        msg = f"u_lo = {u_lo!r} must be finite and > 0"
        raise TheoryError(msg)
    if not (math.isfinite(u_max) and u_max > u_lo):
        msg = f"u_max = {u_max!r} must be finite and > u_lo = {u_lo!r}"
        raise TheoryError(msg)
    if int(n_scan) != n_scan or n_scan < 3:
        msg = f"n_scan = {n_scan!r} must be an integer >= 3"
        raise TheoryError(msg)


def stability_boundaries(p: ModelParameters, *, u_max: float, u_lo: float = 1e-3,
                         n_scan: int = 2000, variant: str = "full") -> tuple[Boundary, ...]:
    """Wind speeds in (u_lo, u_max] where sigma = max Re(lambda) changes sign, ascending.

    sigma is sampled on ``n_scan`` evenly spaced winds; every sign change, and every pair
    of roots hidden inside a cell (found by refining local extrema of the samples), is
    bracketed and solved with Brent's method to ``xtol = 1e-12``. The default of 2000
    samples over U <= 12 is a step of 0.006; sigma is smooth on that scale except at
    kinks where the least stable mode switches, which the extremum refinement handles.

    Raises:
        TheoryError: on an unknown variant or an invalid range.
    """
    _check_range(u_lo, u_max, n_scan)
    f = _sigma(p, variant)
    u = np.linspace(u_lo, u_max, int(n_scan))
    s = growth_rates(p, u, variant=variant).sigma
    found: list[Boundary] = []
    for a, b in _scan_brackets(f, u, s):
        fa, fb = f(a), f(b)
        if (fa >= 0.0) == (fb >= 0.0):
            continue
        root = brentq(f, a, b, xtol=U_XTOL, rtol=4 * np.finfo(float).eps, maxiter=200)
        if found and abs(root - found[-1].u) <= 10 * U_XTOL:
            continue
        om = growth_rate(p, root, variant=variant).omega
        found.append(Boundary(u=float(root), omega=om, omega_sq=om * om,
                              direction=DESTABILIZING if fa < 0.0 else RESTABILIZING))
    return tuple(found)


def stability_intervals(p: ModelParameters, *, u_max: float, u_lo: float = 1e-3,
                        n_scan: int = 2000, variant: str = "full") -> Intervals:
    """Stable and unstable wind intervals of the trivial state up to ``u_max``.

    The first interval starts at 0 when ``u_lo <= 1``: for U <= 1 every damping term is
    non-negative and the system is passive. If the state is unstable at ``u_max``, the
    last unstable interval extends to ``math.inf`` when no boundary lies in
    (u_max, :func:`instability_bound`] (scanned at the same density), beyond which
    instability is proven; otherwise it ends at ``u_max``.

    Raises:
        TheoryError: on an unknown variant or an invalid range.
    """
    bounds = stability_boundaries(p, u_max=u_max, u_lo=u_lo, n_scan=n_scan, variant=variant)
    start = 0.0 if u_lo <= 1.0 else u_lo
    edges = [start, *(b.u for b in bounds), float(u_max)]
    unstable_now = growth_rate(p, u_lo, variant=variant).sigma >= 0.0
    stable: list[tuple[float, float]] = []
    unstable: list[tuple[float, float]] = []
    for a, b in itertools.pairwise(edges):
        (unstable if unstable_now else stable).append((a, b))
        unstable_now = not unstable_now
    last_unstable = not unstable_now
    if last_unstable:
        bound = instability_bound(p, variant=variant)
        beyond: tuple[Boundary, ...] = ()
        if bound > u_max:
            n_more = max(3, math.ceil(n_scan * (bound - u_max) / (u_max - u_lo)))
            beyond = stability_boundaries(p, u_max=bound, u_lo=u_max, n_scan=n_more,
                                          variant=variant)
        if not beyond:
            unstable[-1] = (unstable[-1][0], math.inf)
    return Intervals(stable=tuple(stable), unstable=tuple(unstable))
