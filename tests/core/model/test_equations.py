"""Equations of motion: the compiled variants against a plain transcription of the paper."""

import numpy as np
import pytest

from seesaw_ros.errors import ParameterError
from seesaw_ros.model.equations import VARIANTS, rhs
from seesaw_ros.model.parameters import preset

P = preset("paper").replace(eta2=0.011, eta4=0.007, eta5=0.003, eta6=0.002, Q=1.022)


def paper_219_220(p, u, y, *, w_nonlinear=True):
    """(2.19)-(2.20) typed in from the paper, accelerations by numpy's linear solver."""
    s, ds, w, dw = y
    e, b1, c1, c3 = p.eps, p.beta1, p.c1, p.c3
    bracket = (-b1 * (1 - u) * ds + b1**2 / c1 * u**2 * s - 2 * p.eta1 * w * dw * ds
               + p.eta2 * dw * ds + p.eta4 * w * s
               + c3 * (b1**2 * u**2 / c1**2 * s**3 + 3 * b1 * u / c1 * s**2 * ds
                       + 3 * s * ds**2 + c1 / (b1 * u) * ds**3))
    # psi'' + psi = eps(-eta3 w'' - eta1 w^2 psi'' + eta2 w psi'' + bracket)
    m = np.array([[1 + e * p.eta1 * w**2 - e * p.eta2 * w, e * p.eta3], [1.0, 1.0]])
    r2 = -p.q**2 * w - p.beta2 * dw
    if w_nonlinear:
        r2 += -p.eta5 * ds**2 + p.eta6 * s**2 + p.eta7 * w * ds**2
    acc = np.linalg.solve(m, [-s + e * bracket, r2])
    return np.array([ds, acc[0], dw, acc[1]])


STATES = np.random.default_rng(7).uniform(-0.8, 0.8, size=(50, 4))


@pytest.mark.parametrize("u", [0.3, 1.0, 4.048, 9.5])
def test_full_matches_the_printed_equations(u):
    """The full variant is (2.19)-(2.20), with the cubic C_N expanded by hand (rtol 1e-12)."""
    for y in STATES:
        np.testing.assert_allclose(rhs("full", P, u, y), paper_219_220(P, u, y), rtol=1e-12,
                                   atol=1e-15)


def test_reduced_drops_only_the_w_nonlinearity():
    """(3.29)-(3.30): same psi forcing, no right-hand side in the w equation."""
    for y in STATES:
        np.testing.assert_allclose(rhs("reduced", P, 5.0, y),
                                   paper_219_220(P, 5.0, y, w_nonlinear=False), rtol=1e-12,
                                   atol=1e-15)


def test_linear_is_the_jacobian_of_full_at_rest():
    """(3.21)-(3.22) is linear, and equals the full model's Jacobian at the origin."""
    u, h = 6.0, 1e-6
    jac = np.column_stack([(rhs("full", P, u, h * e) - rhs("full", P, u, -h * e)) / (2 * h)
                           for e in np.eye(4)])
    for y in STATES:
        np.testing.assert_allclose(rhs("linear", P, u, y), jac @ y, rtol=1e-7, atol=1e-12)
    a = rhs("linear", P, u, STATES[0]) + rhs("linear", P, u, STATES[1])
    np.testing.assert_allclose(rhs("linear", P, u, STATES[0] + STATES[1]), a, rtol=1e-12)


def test_no_absorber_is_the_one_dof_oscillator():
    """No absorber: w stays at rest and psi follows the 1-DOF galloping equation."""
    p0 = P.replace(eta1=0.0, eta2=0.0, eta3=0.0, eta4=0.0)
    for y in STATES:
        y = y.copy()
        y[2:] = 0.0
        out = rhs("no_absorber", P, 2.0, y)
        assert out[2] == 0.0 and out[3] == 0.0
        assert out[1] == pytest.approx(paper_219_220(p0, 2.0, y)[1], rel=1e-12)


def test_general_cn_polynomial():
    """A seventh-order C_N adds eps mu^2 c7 alpha^7 to the psi acceleration."""
    u, y = 3.0, np.array([0.3, -0.2, 0.0, 0.0])
    p7 = P.replace(cn=[-3.0, 5.867, 0.0, -40.0])
    mu = -P.beta1 * u / P.c1
    alpha = y[0] - y[1] / mu
    extra = P.eps * mu**2 * -40.0 * alpha**7
    got = rhs("no_absorber", p7, u, y)[1] - rhs("no_absorber", P, u, y)[1]
    assert got == pytest.approx(extra, rel=1e-10)


def test_below_the_quasi_steady_floor_the_wind_is_off():
    """For U < u_min the aerodynamic load is exactly zero: the documented low-wind rule."""
    for variant in VARIANTS:
        for y in STATES[:5]:
            assert np.array_equal(rhs(variant, P, 0.0, y), rhs(variant, P, P.u_min / 2, y))
    y = STATES[0]
    off = rhs("full", P, 0.0, y)
    mu = -P.beta1 * P.u_min / P.c1
    assert not np.array_equal(off, rhs("full", P, P.u_min, y)) and mu > 0


def test_unknown_variant():
    """An unknown variant name is a ParameterError naming the choices."""
    with pytest.raises(ParameterError, match=r"unknown model variant 'ful'.*full, reduced"):
        rhs("ful", P, 1.0, STATES[0])


@pytest.mark.parametrize("variant", VARIANTS)
def test_jacobian_matches_differences(variant):
    """accelerations_jacobian against central differences of accelerations (1e-7 relative),
    at random states, with a quintic C_N and every eta non-zero, above and below u_min."""
    from seesaw_ros.model.equations import (
        accelerations,
        accelerations_jacobian,
        pack,
        variant_code,
    )
    from seesaw_ros.model.parameters import ModelParameters

    p = ModelParameters(q=1.022, eta2=0.01, eta4=0.02, eta5=0.03, eta6=0.04,
                        cn=(-3.0, 5.867, -1.5))
    vec, cn = pack(p)
    code = variant_code(variant)
    rng = np.random.default_rng(7)
    for _ in range(20):
        y = rng.normal(scale=[0.3, 0.3, 3.0, 3.0])
        u = float(rng.choice([0.01, rng.uniform(1.0, 12.0)]))
        out = accelerations_jacobian(code, *y, u, vec, cn)
        assert out[:2] == pytest.approx(accelerations(code, *y, u, vec, cn), rel=1e-14, abs=1e-15)
        for j in range(5):
            x = np.append(y, u)
            d = 1e-6 * (1.0 + abs(x[j]))
            hi, lo = x.copy(), x.copy()
            hi[j] += d
            lo[j] -= d
            if j == 4 and lo[4] < p.u_min <= hi[4]:
                continue
            fd = (np.array(accelerations(code, *hi[:4], hi[4], vec, cn))
                  - np.array(accelerations(code, *lo[:4], lo[4], vec, cn))) / (2 * d)
            assert out[2 + j] == pytest.approx(fd[0], rel=1e-7, abs=1e-9), (j, "a")
            assert out[7 + j] == pytest.approx(fd[1], rel=1e-7, abs=1e-9), (j, "b")
