"""The paper's harmonic-balance route (3.27)-(3.28), checked against the eigenvalue route."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.harmonic_balance import (
    cleared_coefficients,
    frequency_residual,
    harmonic_balance_boundaries,
    wind_speed,
)
from seesaw_ros.theory.linear import (
    DESTABILIZING,
    RESTABILIZING,
    instability_bound,
    stability_boundaries,
    state_matrix,
)

P1022 = preset("paper").replace(q=1.022)
# Q < 1, Q = 1 (one boundary), the paper's three-boundary case, Q > 1, strong damping.
POINTS = [(0.97, 0.02), (0.99, 0.06), (1.0, 0.028), (1.022, 0.028), (1.03, 0.028),
          (1.05, 0.05), (1.2, 0.028)]


def test_paper_boundaries_q1022():
    """U = 4.048, 5.953, 8.507 (+-0.002) at Omega^2 = 1.005, 1.018, 1.06 (paper, rounded)."""
    hb = harmonic_balance_boundaries(P1022, u_max=12.0)
    assert [b.u for b in hb] == pytest.approx([4.048, 5.953, 8.507], abs=2e-3)
    assert [b.direction for b in hb] == [DESTABILIZING, RESTABILIZING, DESTABILIZING]
    assert [round(b.omega_sq, 3) for b in hb[:2]] == [1.005, 1.018]
    assert round(hb[2].omega_sq, 2) == 1.06
    assert [b.omega for b in hb] == pytest.approx([1.0023, 1.0089, 1.0296], abs=1e-4)


@pytest.mark.parametrize(("q", "beta2"), POINTS)
def test_agrees_with_eigenvalue_route(q, beta2):
    """Same boundaries (abs 1e-6 in U and Omega) and directions below the trace bound."""
    p = preset("paper").replace(q=q, beta2=beta2)
    u_max = min(40.0, instability_bound(p) * (1 - 1e-9))
    hb = harmonic_balance_boundaries(p, u_max=u_max)
    eig = stability_boundaries(p, u_max=u_max, n_scan=4000)
    assert len(hb) == len(eig) >= 1
    np.testing.assert_allclose([b.u for b in hb], [b.u for b in eig], atol=1e-6)
    np.testing.assert_allclose([b.omega for b in hb], [b.omega for b in eig], atol=1e-6)
    assert [b.direction for b in hb] == [b.direction for b in eig]


def test_one_boundary_only_at_q1():
    """At Q = 1, beta2 = 0.028 there is a single boundary in U <= 12."""
    hb = harmonic_balance_boundaries(preset("paper"), u_max=12.0)
    assert len(hb) == 1 and hb[0].direction == DESTABILIZING


@pytest.mark.parametrize(("q", "beta2"), POINTS)
def test_i_omega_is_an_eigenvalue_at_each_boundary(q, beta2):
    """At each (U, Omega) of (3.27)-(3.28), i Omega is an eigenvalue of A(U) (abs 1e-9)."""
    p = preset("paper").replace(q=q, beta2=beta2)
    for b in harmonic_balance_boundaries(p, u_max=40.0):
        lam = np.linalg.eigvals(state_matrix(p, b.u))
        assert np.min(np.abs(lam - 1j * b.omega)) < 1e-9
        assert wind_speed(p, b.omega) == pytest.approx(b.u, rel=1e-14)
        assert abs(frequency_residual(p, b.omega)) < 1e-12


def test_above_the_trace_bound_crossings_need_not_change_stability():
    """Q = 1.03, beta2 = 0.01: HB lists crossings above the bound; stability does not change."""
    p = preset("paper").replace(q=1.03, beta2=0.01)
    bound = instability_bound(p)
    hb = harmonic_balance_boundaries(p, u_max=12.0)
    eig = stability_boundaries(p, u_max=12.0)
    assert len(eig) == 1 and eig[0].u < bound
    assert hb[0].u == pytest.approx(eig[0].u, abs=1e-9)
    assert len(hb) > 1 and all(b.u > bound for b in hb[1:])


@pytest.mark.parametrize("s", [0.3, 0.9, 1.0, 1.04, 1.7, 3.5])
def test_cleared_polynomial_is_residual_times_d(s):
    """The quintic's value equals (3.28) times D at s = Omega^2 (rel 1e-10)."""
    d = (P1022.q**2 - s) ** 2 + P1022.beta2**2 * s
    got = np.polynomial.polynomial.polyval(s, cleared_coefficients(P1022))
    assert got == pytest.approx(frequency_residual(P1022, math.sqrt(s)) * d, rel=1e-10)


def test_no_absorber_boundary():
    """1-DOF: U = 1 at Omega^2 = 1 - eps beta1^2 / c1 (abs 1e-15)."""
    p = preset("paper")
    (b,) = harmonic_balance_boundaries(p, u_max=12.0, variant="no_absorber")
    assert b.u == 1.0
    assert b.omega_sq == pytest.approx(1 - p.eps * p.beta1**2 / p.c1, abs=1e-15)
    assert b.direction == DESTABILIZING


def test_u_max_filters():
    """Only boundaries with U <= u_max are returned."""
    assert [b.u for b in harmonic_balance_boundaries(P1022, u_max=6.0)] == pytest.approx(
        [b.u for b in harmonic_balance_boundaries(P1022, u_max=12.0)[:2]], abs=0)


def test_bad_inputs_raise_typed_errors():
    """Bad omega_range, u_max or variant raise TheoryError naming the value."""
    with pytest.raises(TheoryError, match="omega_range"):
        harmonic_balance_boundaries(P1022, u_max=12.0, omega_range=(2.0, 0.5))
    with pytest.raises(TheoryError, match=r"u_max = -1\.0"):
        harmonic_balance_boundaries(P1022, u_max=-1.0)
    with pytest.raises(TheoryError, match="'nope'"):
        harmonic_balance_boundaries(P1022, u_max=12.0, variant="nope")
