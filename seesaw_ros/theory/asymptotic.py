"""Two-time-scale (slow-flow) results of section 3.2: (3.42)-(3.45).

The slow flow (3.42) for the amplitude A(eta) of psi, eta = eps tau, is
dA/deta = -(a/2) A + (b/2) A^3 with::

    a = beta1 - beta1 U + beta2 eta3 / D0
    b = 3 c3 (c1^2 + beta1^2 U^2) / (4 beta1 c1 U) + beta2 eta1 (Q^2 - 1) / (2 D0^2)
    D0 = (Q^2 - 1)^2 + beta2^2

It is derived from the reduced model (3.29)-(3.30) with a cubic C_N and assumes the
absorber follows psi adiabatically, which is doubtful when beta2^2 is as small as eps
(docs/model.md, erratum 4); the linear analysis and the simulations are the judges.
Amplitudes are in psi units, rates per unit tau unless named per eta.
"""

from __future__ import annotations

import numpy as np

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters


def _d0(p: ModelParameters) -> float:
    d0 = (p.q**2 - 1.0) ** 2 + p.beta2**2
    if d0 == 0.0:
        msg = (f"D0 = (Q^2 - 1)^2 + beta2^2 is 0 at Q = {p.q!r}, beta2 = {p.beta2!r}: an "
               "undamped absorber tuned exactly to the seesaw makes (3.42) singular")
        raise TheoryError(msg)
    return d0


def _cubic_only(p: ModelParameters) -> None:
    if any(c != 0.0 for c in p.cn[2:]):
        msg = (f"parameter 'cn' = {list(p.cn)!r} has terms beyond c~3; the asymptotic "
               "amplitudes (3.42)-(3.45) hold for a cubic C_N only")
        raise TheoryError(msg)


def _u(u: float | np.ndarray) -> np.ndarray:
    arr = np.asarray(u, dtype=float)
    bad = ~np.isfinite(arr) | (arr <= 0.0)
    if np.any(bad):
        msg = f"wind speed U must be finite and > 0 for the slow flow, got {arr[bad].flat[0]!r}"
        raise TheoryError(msg)
    return arr


def _sqrt_or_nan(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        r = num / den
    return np.sqrt(np.where(np.isfinite(r) & (r >= 0.0), r, np.nan))


def _result(x: np.ndarray) -> float | np.ndarray:
    return float(x) if x.ndim == 0 else x


def critical_u(p: ModelParameters) -> float:
    """Critical wind of the slow flow, after (3.42): 1 + beta2 eta3 / (beta1 D0).

    10.17 for the paper's values at Q = 1, beta2 = 0.028; 1 with eta3 = 0 (no absorber).
    """
    return 1.0 + p.beta2 * p.eta3 / (p.beta1 * _d0(p))


def slow_flow_growth_rate(p: ModelParameters, u: float | np.ndarray) -> float | np.ndarray:
    """Linear growth rate of psi from (3.42), per unit tau: -(eps/2) a(U).

    Comparable with max Re(lambda) of :mod:`seesaw_ros.theory.linear` to first order in
    eps.
    """
    uu = np.asarray(u, dtype=float)
    a = p.beta1 - p.beta1 * uu + p.beta2 * p.eta3 / _d0(p)
    return _result(-0.5 * p.eps * a)


def amplitude_rate(p: ModelParameters, u: float | np.ndarray, a: float | np.ndarray
                   ) -> float | np.ndarray:
    """Right-hand side dA/deta of (3.42) at wind ``u`` and amplitude ``a``.

    Raises:
        TheoryError: if U <= 0 or C_N has terms beyond the cubic.
    """
    _cubic_only(p)
    uu = _u(u)
    aa = np.asarray(a, dtype=float)
    d0 = _d0(p)
    lin = p.beta1 - p.beta1 * uu + p.beta2 * p.eta3 / d0
    cub = (3.0 * p.c3 * (p.c1**2 + p.beta1**2 * uu**2) / (4.0 * p.beta1 * p.c1 * uu)
           + p.beta2 * p.eta1 * (p.q**2 - 1.0) / (2.0 * d0**2))
    return _result(-0.5 * lin * aa + 0.5 * cub * aa**3)


def amplitude(p: ModelParameters, u: float | np.ndarray) -> float | np.ndarray:
    """Nontrivial critical point A of the slow flow with the absorber, (3.43).

    NaN where the radicand is negative or undefined (no nontrivial solution).

    Raises:
        TheoryError: if U <= 0 or C_N has terms beyond the cubic.
    """
    _cubic_only(p)
    uu = _u(u)
    d0 = _d0(p)
    b1, c1, c3 = p.beta1, p.c1, p.c3
    num = 4.0 * b1 * c1 * d0 * uu * (b1 * d0 * (1.0 - uu) + p.beta2 * p.eta3)
    den = (3.0 * c3 * d0**2 * (c1**2 + b1**2 * uu**2)
           + 2.0 * b1 * p.beta2 * c1 * p.eta1 * uu * (p.q**2 - 1.0))
    return _result(_sqrt_or_nan(num, den))


def amplitude_no_absorber(p: ModelParameters, u: float | np.ndarray) -> float | np.ndarray:
    """Amplitude A0 of the galloping cycle without absorber, (3.44); NaN where none exists.

    Raises:
        TheoryError: if U <= 0 or C_N has terms beyond the cubic.
    """
    _cubic_only(p)
    uu = _u(u)
    b1, c1 = p.beta1, p.c1
    num = 4.0 * b1**2 * c1 * uu * (1.0 - uu)
    den = 3.0 * p.c3 * (c1**2 + b1**2 * uu**2)
    return _result(_sqrt_or_nan(num, den))


def amplitude_ratio(p: ModelParameters, u: float | np.ndarray) -> float | np.ndarray:
    """Suppression ratio A/A0 of (3.45); NaN where either amplitude does not exist.

    Raises:
        TheoryError: if U <= 0 or C_N has terms beyond the cubic.
    """
    _cubic_only(p)
    uu = _u(u)
    d0 = _d0(p)
    b1, c1 = p.beta1, p.c1
    with np.errstate(divide="ignore", invalid="ignore"):
        top = 1.0 + p.beta2 * p.eta3 / (b1 * d0 * (1.0 - uu))
        bottom = 1.0 + (2.0 * b1 * p.beta2 * c1 * p.eta1 * uu * (p.q**2 - 1.0)
                        / (3.0 * p.c3 * d0**2 * (c1**2 + b1**2 * uu**2)))
    ratio = _sqrt_or_nan(top, bottom)
    # (3.45) is A/A0 only where both cycles exist; elsewhere its radicand can be positive
    # although (3.43) and (3.44) are both imaginary.
    exists = np.isfinite(np.asarray(amplitude(p, uu))) \
        & np.isfinite(np.asarray(amplitude_no_absorber(p, uu)))
    return _result(np.where(exists, ratio, np.nan))
