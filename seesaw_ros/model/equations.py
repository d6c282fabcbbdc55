"""Equations of motion (2.19)-(2.20) and their variants, compiled with numba.

All four variants come from one function, :func:`accelerations`:

- ``full``: (2.19)-(2.20) as printed (the garbled (2.17)-(2.18) are not used: docs/model.md,
  erratum 1);
- ``reduced``: (3.29)-(3.30), the w-equation without its nonlinear right-hand side;
- ``linear``: (3.21)-(3.22), the linear terms only;
- ``no_absorber``: eta1 = eta2 = eta3 = eta4 = 0 and no absorber: w = w' = 0 for ever,
  the 1-DOF galloping oscillator whose critical wind is U = 1.

The aerodynamic load is eps mu^2 C_N(alpha) with alpha = psi - psi'/mu and
mu = -beta1 U / c1, for any odd polynomial C_N (coefficients ``cn``). For the cubic
C_N this expands to exactly the bracket of (2.19).

Low-wind rule (docs/model.md, erratum 3): mu^2 C_N(alpha) contains (c1/(beta1 U)) psi'^3,
singular as U -> 0, and quasi-steady theory is invalid at very low wind. For U < ``u_min``
the aerodynamic load is therefore zero (wind off): only structural damping, stiffness and the
absorber act. Nothing is extrapolated below the floor.

Both equations contain psi'' and w''; they are linear in the accelerations, so each
evaluation solves the 2x2 system ``M(w) [psi'', w'']^T = r``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from seesaw_ros.model.options import VARIANTS
from seesaw_ros.model.parameters import ModelParameters

FULL, REDUCED, LINEAR, NO_ABSORBER = range(4)

# Layout of the packed parameter vector the compiled kernels take.
P_EPS, P_BETA1, P_BETA2, P_Q, P_ETA1 = 0, 1, 2, 3, 4  # eta_k at P_ETA1 + k - 1
P_U_MIN = 11
N_PACKED = 12


def variant_code(variant: str) -> int:
    """Integer code of a variant name."""
    try:
        return VARIANTS.index(variant)
    except ValueError:
        from seesaw_ros.errors import ParameterError

        msg = f"unknown model variant {variant!r} (known: {', '.join(VARIANTS)})"
        raise ParameterError(msg) from None


def pack(p: ModelParameters) -> tuple[np.ndarray, np.ndarray]:
    """The parameter vector and C_N coefficient vector the compiled kernels take."""
    vec = np.array(
        [p.eps, p.beta1, p.beta2, p.q, p.eta1, p.eta2, p.eta3, p.eta4, p.eta5, p.eta6,
         p.eta7, p.u_min],
        dtype=np.float64,
    )
    return vec, np.asarray(p.cn, dtype=np.float64)


@njit(cache=True, fastmath=False)
def aero_load(u, psi, dpsi, beta1, cn, u_min):  # pragma: no cover - compiled
    """mu^2 C_N(alpha): the bracketed aerodynamic terms of (2.19) without the -beta1 psi'."""
    if u < u_min:
        return 0.0
    mu = -beta1 * u / cn[0]
    alpha = psi - dpsi / mu
    a2 = alpha * alpha
    # Horner in alpha^2 for the odd polynomial c1 a + c3 a^3 + c5 a^5 + ...
    acc = 0.0
    for k in range(cn.shape[0] - 1, -1, -1):
        acc = acc * a2 + cn[k]
    return mu * mu * alpha * acc


@njit(cache=True, fastmath=False)
def forced_accelerations(variant, psi, dpsi, w, dw, u, cb, p, cn):  # pragma: no cover
    """(psi'', w'') at state (psi, psi', w, w') and wind u, with a buffeting load.

    ``cb`` is a fluctuating normal-force coefficient: it adds eps mu^2 cb to the moment
    (zero below ``u_min``, like the rest of the aerodynamic load); 0 gives
    :func:`accelerations` bit for bit.
    """
    eps = p[P_EPS]
    beta1 = p[P_BETA1]
    q2 = p[P_Q] * p[P_Q]
    beta2 = p[P_BETA2]
    buff = 0.0
    if cb != 0.0 and u >= p[P_U_MIN]:
        mu = beta1 * u / cn[0]
        buff = mu * mu * cb
    if variant == NO_ABSORBER:
        return -psi + eps * (-beta1 * dpsi + aero_load(u, psi, dpsi, beta1, cn, p[P_U_MIN])
                             + buff), 0.0
    eta1 = p[P_ETA1]
    eta2 = p[P_ETA1 + 1]
    eta3 = p[P_ETA1 + 2]
    eta4 = p[P_ETA1 + 3]
    if variant == LINEAR:
        if u < p[P_U_MIN]:
            f = 0.0
        else:
            f = (beta1 * beta1 * u * u / cn[0]) * psi + beta1 * u * dpsi
        m11 = 1.0
        r1 = -psi + eps * (-beta1 * dpsi + f + buff)
        r2 = -q2 * w - beta2 * dw
    else:
        m11 = 1.0 + eps * (eta1 * w * w - eta2 * w)
        r1 = -psi + eps * (
            -2.0 * eta1 * w * dw * dpsi + eta2 * dw * dpsi + eta4 * w * psi
            - beta1 * dpsi + aero_load(u, psi, dpsi, beta1, cn, p[P_U_MIN]) + buff
        )
        r2 = -q2 * w - beta2 * dw
        if variant == FULL:
            dpsi2 = dpsi * dpsi
            r2 += -p[P_ETA1 + 4] * dpsi2 + p[P_ETA1 + 5] * psi * psi + p[P_ETA1 + 6] * w * dpsi2
    # [[m11, eps*eta3], [1, 1]] [psi'', w''] = [r1, r2]
    m12 = eps * eta3
    det = m11 - m12
    ddpsi = (r1 - m12 * r2) / det
    return ddpsi, r2 - ddpsi


@njit(cache=True, fastmath=False)
def accelerations(variant, psi, dpsi, w, dw, u, p, cn):  # pragma: no cover - compiled
    """(psi'', w'') of the chosen variant at state (psi, psi', w, w') and wind u."""
    return forced_accelerations(variant, psi, dpsi, w, dw, u, 0.0, p, cn)


def rhs(variant: str, p: ModelParameters, u: float, y: np.ndarray) -> np.ndarray:
    """First-order right-hand side dy/dtau for y = (psi, psi', w, w') at wind ``u``."""
    vec, cn = pack(p)
    a, b = accelerations(variant_code(variant), y[0], y[1], y[2], y[3], float(u), vec, cn)
    return np.array([y[1], a, y[3], b])


@njit(cache=True, fastmath=False)
def _aero_partials(u, psi, dpsi, beta1, cn, u_min):  # pragma: no cover - compiled
    """(F, dF/dpsi, dF/dpsi', dF/dU) of F = :func:`aero_load`; zeros below ``u_min``."""
    if u < u_min:
        return 0.0, 0.0, 0.0, 0.0
    mu = -beta1 * u / cn[0]
    mu_u = mu / u
    alpha = psi - dpsi / mu
    a2 = alpha * alpha
    g = 0.0   # G(alpha) / alpha = sum c_k alpha^(2k)
    dg = 0.0  # G'(alpha) = sum (2k+1) c_k alpha^(2k)
    for k in range(cn.shape[0] - 1, -1, -1):
        g = g * a2 + cn[k]
        dg = dg * a2 + (2 * k + 1) * cn[k]
    big_g = alpha * g
    f = mu * mu * big_g
    return f, mu * mu * dg, -mu * dg, 2.0 * mu * mu_u * big_g + dg * dpsi * mu_u


@njit(cache=True, fastmath=False)
def accelerations_jacobian(variant, psi, dpsi, w, dw, u, p, cn):  # pragma: no cover
    """(psi'', w'') of :func:`accelerations` and their partial derivatives.

    Returns ``(a, b, a_psi, a_dpsi, a_w, a_dw, a_u, b_psi, b_dpsi, b_w, b_dw, b_u)``, the
    same terms differentiated by hand (tests/core/model/test_equations.py checks them
    against central differences of :func:`accelerations` for every variant).
    """
    eps = p[P_EPS]
    beta1 = p[P_BETA1]
    q2 = p[P_Q] * p[P_Q]
    beta2 = p[P_BETA2]
    if variant == NO_ABSORBER:
        f, f_s, f_d, f_u = _aero_partials(u, psi, dpsi, beta1, cn, p[P_U_MIN])
        a = -psi + eps * (-beta1 * dpsi + f)
        return (a, 0.0, -1.0 + eps * f_s, eps * (-beta1 + f_d), 0.0, 0.0, eps * f_u,
                0.0, 0.0, 0.0, 0.0, 0.0)
    eta1 = p[P_ETA1]
    eta2 = p[P_ETA1 + 1]
    eta3 = p[P_ETA1 + 2]
    eta4 = p[P_ETA1 + 3]
    r2 = -q2 * w - beta2 * dw
    r2_s = 0.0
    r2_d = 0.0
    r2_w = -q2
    if variant == LINEAR:
        if u < p[P_U_MIN]:
            f = f_s = f_d = f_u = 0.0
        else:
            f = (beta1 * beta1 * u * u / cn[0]) * psi + beta1 * u * dpsi
            f_s = beta1 * beta1 * u * u / cn[0]
            f_d = beta1 * u
            f_u = 2.0 * beta1 * beta1 * u / cn[0] * psi + beta1 * dpsi
        m11 = 1.0
        m11_w = 0.0
        r1 = -psi + eps * (-beta1 * dpsi + f)
        r1_s = -1.0 + eps * f_s
        r1_d = eps * (-beta1 + f_d)
        r1_w = 0.0
        r1_dw = 0.0
        r1_u = eps * f_u
    else:
        f, f_s, f_d, f_u = _aero_partials(u, psi, dpsi, beta1, cn, p[P_U_MIN])
        m11 = 1.0 + eps * (eta1 * w * w - eta2 * w)
        m11_w = eps * (2.0 * eta1 * w - eta2)
        r1 = -psi + eps * (
            -2.0 * eta1 * w * dw * dpsi + eta2 * dw * dpsi + eta4 * w * psi
            - beta1 * dpsi + f
        )
        r1_s = -1.0 + eps * (eta4 * w + f_s)
        r1_d = eps * (-2.0 * eta1 * w * dw + eta2 * dw - beta1 + f_d)
        r1_w = eps * (-2.0 * eta1 * dw * dpsi + eta4 * psi)
        r1_dw = eps * (-2.0 * eta1 * w * dpsi + eta2 * dpsi)
        r1_u = eps * f_u
        if variant == FULL:
            eta5 = p[P_ETA1 + 4]
            eta6 = p[P_ETA1 + 5]
            eta7 = p[P_ETA1 + 6]
            dpsi2 = dpsi * dpsi
            r2 += -eta5 * dpsi2 + eta6 * psi * psi + eta7 * w * dpsi2
            r2_s = 2.0 * eta6 * psi
            r2_d = -2.0 * eta5 * dpsi + 2.0 * eta7 * w * dpsi
            r2_w += eta7 * dpsi2
    m12 = eps * eta3
    det = m11 - m12
    a = (r1 - m12 * r2) / det
    a_s = (r1_s - m12 * r2_s) / det
    a_d = (r1_d - m12 * r2_d) / det
    a_w = (r1_w - m12 * r2_w - a * m11_w) / det
    a_dw = (r1_dw + m12 * beta2) / det
    a_u = r1_u / det
    return (a, r2 - a, a_s, a_d, a_w, a_dw, a_u,
            r2_s - a_s, r2_d - a_d, r2_w - a_w, -beta2 - a_dw, -a_u)
