"""Linear stability boundaries by the paper's harmonic-balance route, (3.23)-(3.28).

With psi = cos(Omega tau) and w = A cos(Omega tau) + B sin(Omega tau) in (3.21)-(3.22),
a periodic solution of the linearization exists where (3.28) holds for Omega, at the
wind U of (3.27). No eigenvalue is computed. Multiplied by
D = (Q^2 - Omega^2)^2 + beta2^2 Omega^2, (3.28) is a quintic in s = Omega^2, so all its
roots are found at once (numpy companion matrix) and then polished on the unexpanded
(3.28) with Brent's method.

The paper's labels "Omega_1 = 1.005, Omega_2 = 1.018, Omega_3 = 1.06" for
(Q, beta2) = (1.022, 0.028) are values of Omega^2 (docs/model.md, erratum 2); the records
carry both ``omega`` and ``omega_sq``.

Every crossing of the imaginary axis by any mode is listed, with the direction in which
that mode crosses (the sign of Re(d lambda/dU) from the characteristic polynomial,
again without eigenvalues). :func:`seesaw_ros.theory.linear.stability_boundaries` lists
the changes of the overall stability. Below
:func:`seesaw_ros.theory.linear.instability_bound` the two lists are the same: there the
trace of the state matrix is negative and the product of its eigenvalues positive, so
while one pair sits on the imaginary axis the other two eigenvalues lie in the open
left half-plane.
"""

from __future__ import annotations

import math
from typing import Any, cast

import numpy as np
from scipy.optimize import brentq

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.linear import (
    DESTABILIZING,
    RESTABILIZING,
    Boundary,
    check_variant,
)


def _d(p: ModelParameters, s: Any) -> Any:
    """D of (3.27) at s = Omega^2 (a float or an array)."""
    return (p.q**2 - s) ** 2 + p.beta2**2 * s


def wind_speed(p: ModelParameters, omega: float | np.ndarray) -> float | np.ndarray:
    """Wind U of (3.27) at which the linearization has a periodic solution of frequency omega."""
    s = np.asarray(omega, dtype=float) ** 2
    return cast("float | np.ndarray", 1.0 + p.beta2 * p.eta3 * s**2 / (p.beta1 * _d(p, s)))


def frequency_residual(p: ModelParameters, omega: float | np.ndarray) -> float | np.ndarray:
    """Left-hand side of (3.28); its zeros in omega are the frequencies of the boundaries."""
    s = np.asarray(omega, dtype=float) ** 2
    d = _d(p, s)
    u = 1.0 + p.beta2 * p.eta3 * s**2 / (p.beta1 * d)
    return cast("float | np.ndarray", ((1.0 - s) - p.eps * p.beta1**2 * u**2 / p.c1) * d
                - p.eps * p.eta3 * s**2 * (p.q**2 - s))


def _cleared(p: ModelParameters, s: float) -> float:
    """(3.28) times D: finite for every s, a quintic in s."""
    d = _d(p, s)
    kappa = p.beta2 * p.eta3 / p.beta1
    return float((1.0 - s) * d * d - p.eps * p.beta1**2 / p.c1 * (d + kappa * s * s) ** 2
                 - p.eps * p.eta3 * s * s * (p.q**2 - s) * d)


def cleared_coefficients(p: ModelParameters) -> np.ndarray:
    """Ascending coefficients in s = Omega^2 of (3.28) multiplied by D."""
    q2 = p.q**2
    d = np.array([q2 * q2, p.beta2**2 - 2.0 * q2, 1.0])
    kappa = p.beta2 * p.eta3 / p.beta1
    dk = d + np.array([0.0, 0.0, kappa])
    out = np.convolve(np.array([1.0, -1.0]), np.convolve(d, d))
    out[:5] -= p.eps * p.beta1**2 / p.c1 * np.convolve(dk, dk)
    out -= p.eps * p.eta3 * np.convolve(np.array([0.0, 0.0, q2, -1.0]), d)
    return out


def _real_roots(p: ModelParameters) -> list[float]:
    roots = np.roots(cleared_coefficients(p)[::-1])
    near_real = roots[np.abs(roots.imag) <= 1e-6 * np.maximum(1.0, np.abs(roots))]
    centres = sorted(set(float(r.real) for r in near_real))
    if not centres:
        return []
    # Between consecutive candidates there is no other real root, so signs sampled at
    # the candidates' midpoints and at the centre of each near-real complex pair (which
    # may hide a close real pair) bracket every real root.
    paired = {float(r.real) for r in near_real if r.imag != 0.0}
    margin = 1e-6 * max(1.0, abs(centres[-1]))
    probes = [centres[0] - margin]
    for i, c in enumerate(centres):
        if c in paired:
            probes.append(c)
        probes.append(c + margin if i == len(centres) - 1 else 0.5 * (c + centres[i + 1]))
    g = [_cleared(p, x) for x in probes]
    out = []
    for (a, ga), (b, gb) in zip(zip(probes, g), zip(probes[1:], g[1:])):
        if ga == 0.0:
            out.append(a)
        elif (ga > 0.0) != (gb > 0.0) and gb != 0.0:
            out.append(brentq(lambda x: _cleared(p, x), a, b, xtol=1e-15, rtol=1e-15))
    if g[-1] == 0.0:
        out.append(probes[-1])
    return out


def _crossing_direction(p: ModelParameters, u: float, omega: float, has_absorber: bool) -> str:
    """Sign of Re(d lambda/dU) at lambda = i omega, from P(lambda, U) = det(lambda^2 M + ...)."""
    lam = 1j * omega
    c11 = p.eps * p.beta1 * (1.0 - u)
    k11 = 1.0 - p.eps * p.beta1**2 * u**2 / p.c1
    dc11, dk11 = -p.eps * p.beta1, -2.0 * p.eps * p.beta1**2 * u / p.c1
    psi = lam**2 + c11 * lam + k11
    dpsi = 2.0 * lam + c11
    if has_absorber:
        w = lam**2 + p.beta2 * lam + p.q**2
        dw = 2.0 * lam + p.beta2
        p_u = (dc11 * lam + dk11) * w
        p_lam = dpsi * w + psi * dw - 4.0 * p.eps * p.eta3 * lam**3
    else:
        p_u, p_lam = dc11 * lam + dk11, dpsi
    return DESTABILIZING if (-p_u / p_lam).real > 0.0 else RESTABILIZING


def harmonic_balance_boundaries(p: ModelParameters, *, u_max: float,
                                omega_range: tuple[float, float] = (0.5, 2.0),
                                variant: str = "full") -> tuple[Boundary, ...]:
    """Stability boundaries from (3.27)-(3.28) with 0 < U <= ``u_max``, sorted by U.

    Args:
        p: model parameters.
        u_max: largest wind speed reported.
        omega_range: open interval of frequencies Omega searched for roots of (3.28).
        variant: ``no_absorber`` gives the single 1-DOF boundary U = 1 at
            Omega^2 = 1 - eps beta1^2/c1; all other variants share (3.21)-(3.22).

    Raises:
        TheoryError: on an unknown variant or an invalid range.
    """
    has_absorber = check_variant(variant)
    if not (math.isfinite(u_max) and u_max > 0.0):
        msg = f"u_max = {u_max!r} must be finite and > 0"
        raise TheoryError(msg)
    lo, hi = omega_range
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
        msg = f"omega_range = {omega_range!r} must be finite with 0 < low < high"
        raise TheoryError(msg)
    if not has_absorber:
        s = 1.0 - p.eps * p.beta1**2 / p.c1
        found = [(1.0, s)] if lo < math.sqrt(s) < hi and u_max >= 1.0 else []
    else:
        found = []
        for s in _real_roots(p):
            if not (s > 0.0 and lo < math.sqrt(s) < hi) or _d(p, s) <= 0.0:
                continue
            u = float(wind_speed(p, math.sqrt(s)))
            if 0.0 < u <= u_max:
                found.append((u, s))
    out = [Boundary(u=u, omega=math.sqrt(s), omega_sq=s,
                    direction=_crossing_direction(p, u, math.sqrt(s), has_absorber))
           for u, s in found]
    return tuple(sorted(out))
