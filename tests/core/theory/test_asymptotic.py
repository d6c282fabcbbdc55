"""Slow-flow results (3.42)-(3.45), checked against independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.asymptotic import (
    amplitude,
    amplitude_no_absorber,
    amplitude_rate,
    amplitude_ratio,
    critical_u,
    slow_flow_growth_rate,
)
from seesaw_ros.theory.linear import growth_rate

PAPER = preset("paper")


def _rhs_342(p, u, a):
    """dA/deta of (3.42), typed from the paper independently of the module."""
    d0 = (p.q**2 - 1) ** 2 + p.beta2**2
    lin = -0.5 * (p.beta1 - p.beta1 * u + p.beta2 * p.eta3 / d0) * a
    cub = 0.5 * (3 * p.c3 * (p.c1**2 + p.beta1**2 * u**2) / (4 * p.beta1 * p.c1 * u)
                 + p.beta2 * p.eta1 / (2 * d0**2) * (p.q**2 - 1)) * a**3
    return lin + cub


def test_critical_u_paper():
    """Q = 1, beta2 = 0.028: U = 10.17 (paper, +-0.01)."""
    assert critical_u(PAPER) == pytest.approx(10.17, abs=0.01)


@pytest.mark.parametrize("q", [0.98, 1.0, 1.022])
def test_critical_u_is_where_the_slow_growth_rate_vanishes(q):
    """The linear part of (3.42) changes sign at critical_u (abs 1e-10)."""
    p = PAPER.replace(q=q)
    root = brentq(lambda u: slow_flow_growth_rate(p, u), 0.5, 100.0, xtol=1e-13)
    assert root == pytest.approx(critical_u(p), abs=1e-10)


@pytest.mark.parametrize("q", [0.98, 1.0, 1.02])
@pytest.mark.parametrize("offset", [0.1, 1.0, 5.0, 20.0])
def test_amplitude_343_is_the_nontrivial_root_of_342(q, offset):
    """(3.43) equals the positive root of the paper's (3.42) found by brentq (rel 1e-10)."""
    p = PAPER.replace(q=q)
    u = critical_u(p) + offset
    ref = brentq(lambda a: _rhs_342(p, u, a), 1e-9, 50.0, xtol=1e-15, rtol=1e-14)
    assert amplitude(p, u) == pytest.approx(ref, rel=1e-10)
    assert amplitude_rate(p, u, ref) == pytest.approx(0.0, abs=1e-12)
    assert amplitude_rate(p, u, 0.7 * ref) == pytest.approx(_rhs_342(p, u, 0.7 * ref),
                                                            rel=1e-12)


def test_a0_hand_computed_at_u2():
    """(3.44) at U = 2 with beta1 = 1.285, c1 = -3, c~3 = 5.867, worked by hand (rel 1e-12)."""
    num = 4 * 1.285**2 * (-3) * 2 * (1 - 2)  # 4 beta1^2 c1 U (1 - U) = 39.62940
    den = 3 * 5.867 * ((-3) ** 2 + 1.285**2 * 2**2)  # 3 c3 (c1^2 + beta1^2 U^2) = 274.6618
    assert math.sqrt(num / den) == pytest.approx(0.379848, abs=1e-6)
    assert amplitude_no_absorber(PAPER, 2.0) == pytest.approx(math.sqrt(num / den), rel=1e-12)


def test_no_nontrivial_solution_is_nan():
    """Below the critical winds the radicands are negative: NaN, vectorized over U."""
    u = np.array([0.5, 0.99, 5.0, critical_u(PAPER) - 0.01, critical_u(PAPER) + 0.01])
    a = amplitude(PAPER, u)
    assert a.shape == u.shape
    assert np.all(np.isnan(a[:4])) and np.isfinite(a[4])
    a0 = amplitude_no_absorber(PAPER, u)
    assert np.all(np.isnan(a0[:2])) and np.all(np.isfinite(a0[2:]))


@pytest.mark.parametrize("q", [0.98, 1.0, 1.01, 1.02])
def test_ratio_345_is_343_over_344(q):
    """(3.45) equals (3.43)/(3.44) wherever both exist (rel 1e-12); NaN elsewhere."""
    p = PAPER.replace(q=q)
    u = np.linspace(0.2, critical_u(p) + 15.0, 400)
    a, a0, r = amplitude(p, u), amplitude_no_absorber(p, u), amplitude_ratio(p, u)
    both = np.isfinite(a) & np.isfinite(a0)
    assert both.sum() > 50
    np.testing.assert_allclose(r[both], a[both] / a0[both], rtol=1e-12)
    assert np.all(np.isnan(r[~both]))


def test_absorber_suppresses_amplitude_for_q_at_most_one():
    """(3.46): A < A0 above the critical wind when Q <= 1."""
    for q in (0.95, 0.99, 1.0):
        p = PAPER.replace(q=q)
        u = np.linspace(critical_u(p) + 0.01, critical_u(p) + 30.0, 50)
        assert np.all(amplitude_ratio(p, u) < 1.0)


@pytest.mark.parametrize("q", [1.0, 1.02])
@pytest.mark.parametrize("u", [3.0, 8.0, 12.0])
def test_slow_growth_rate_is_the_first_order_linear_rate(q, u):
    """As eps -> 0 the linear max Re(lambda) approaches (3.42)'s rate: rel 1e-3 at eps 1e-7.

    The error falls by more than 10x from eps = 1e-5 to 1e-7 (first-order asymptotics).
    """
    errs = []
    for eps in (1e-5, 1e-7):
        p = PAPER.replace(q=q, eps=eps)
        lin, asym = growth_rate(p, u).sigma, slow_flow_growth_rate(p, u)
        errs.append(abs(lin - asym) / abs(asym))
    assert errs[1] < 1e-3
    assert errs[1] < errs[0] / 10


def test_higher_cn_terms_are_rejected():
    """(3.43)-(3.45) are for a cubic C_N: a c~5 term raises TheoryError naming cn."""
    p = PAPER.replace(cn=[-3.0, 5.867, -1.0])
    with pytest.raises(TheoryError, match="'cn'"):
        amplitude(p, 12.0)
    with pytest.raises(TheoryError, match="'cn'"):
        amplitude_ratio(p, 12.0)
    assert amplitude(PAPER.replace(cn=[-3.0, 5.867, 0.0]), 12.0) == amplitude(PAPER, 12.0)


def test_singular_inputs_raise_typed_errors():
    """D0 = 0 (Q = 1, beta2 = 0) and U <= 0 raise TheoryError naming the value."""
    with pytest.raises(TheoryError, match=r"beta2 = 0\.0"):
        critical_u(PAPER.replace(beta2=0.0))
    with pytest.raises(TheoryError, match=r"0\.0"):
        amplitude(PAPER, np.array([1.0, 0.0]))
