"""Linear stability of the trivial state from the eigenvalues of (3.21)-(3.22)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.linear import (
    DESTABILIZING,
    RESTABILIZING,
    growth_rate,
    growth_rates,
    hurwitz_coefficients,
    instability_bound,
    stability_boundaries,
    stability_intervals,
    state_matrix,
)

P1022 = preset("paper").replace(q=1.022)
POINTS = [(0.97, 0.02), (1.0, 0.028), (1.022, 0.028), (1.05, 0.05), (0.99, 0.06), (1.2, 0.028)]


def _pencil_eigenvalues(p, u):
    """Eigenvalues of lambda^2 M + lambda C + K from a generalized eigenproblem."""
    m = np.array([[1.0, p.eps * p.eta3], [1.0, 1.0]])
    c = np.diag([p.eps * p.beta1 * (1 - u), p.beta2])
    k = np.diag([1 - p.eps * p.beta1**2 * u**2 / p.c1, p.q**2])
    z, i = np.zeros((2, 2)), np.eye(2)
    a = np.block([[z, i], [-k, -c]])
    b = np.block([[i, z], [z, m]])
    return scipy.linalg.eigvals(a, b)


def _hurwitz_from_char_poly(a_matrix):
    """Delta3 of the monic characteristic polynomial of a 4x4 matrix."""
    _, a3, a2, a1, a0 = np.poly(a_matrix).real
    return a1 * a2 * a3 - a1**2 - a0 * a3**2


@pytest.mark.parametrize("u", [0.5, 1.0, 4.0, 8.5, 15.0])
def test_state_matrix_eigenvalues_match_the_second_order_pencil(u):
    """The eigenvalues of A are those of lambda^2 M + lambda C + K (abs tol 1e-12)."""
    lam = np.linalg.eigvals(state_matrix(P1022, u))
    ref = _pencil_eigenvalues(P1022, u)
    dist = np.abs(lam[:, None] - ref[None, :])
    assert np.all(dist.min(axis=0) < 1e-12) and np.all(dist.min(axis=1) < 1e-12)


def test_growth_rates_vectorized_matches_scalar():
    """growth_rates over an array equals growth_rate point by point (exact) and keeps shape."""
    u = np.linspace(0.2, 12.0, 12).reshape(3, 4)
    modes = growth_rates(P1022, u)
    assert modes.sigma.shape == (3, 4) and modes.omega.shape == (3, 4)
    for uu, s, om in zip(u.ravel(), modes.sigma.ravel(), modes.omega.ravel()):
        one = growth_rate(P1022, uu)
        assert s == pytest.approx(one.sigma, abs=1e-15)
        assert om == pytest.approx(one.omega, abs=1e-15)


@pytest.mark.parametrize("u", [0.3, 0.9, 1.0, 2.5, 7.0])
def test_no_absorber_growth_rate_is_the_damped_oscillator_closed_form(u):
    """1-DOF: sigma = -eps beta1 (1-U)/2, omega = sqrt(k - c^2/4) (abs tol 1e-14)."""
    p = preset("paper")
    c = p.eps * p.beta1 * (1 - u)
    k = 1 - p.eps * p.beta1**2 * u**2 / p.c1
    mode = growth_rate(p, u, variant="no_absorber")
    assert state_matrix(p, u, variant="no_absorber").shape == (2, 2)
    assert mode.sigma == pytest.approx(-c / 2, abs=1e-14)
    assert mode.omega == pytest.approx(math.sqrt(k - c * c / 4), abs=1e-14)


def test_no_absorber_boundary_is_one():
    """Without absorber the only boundary is U = 1 (abs tol 1e-9), destabilizing."""
    (b,) = stability_boundaries(preset("paper"), u_max=12.0, variant="no_absorber")
    assert b.u == pytest.approx(1.0, abs=1e-9)
    assert b.direction == DESTABILIZING
    intervals = stability_intervals(preset("paper"), u_max=12.0, variant="no_absorber")
    assert intervals.unstable == ((b.u, math.inf),)


def test_variants_with_absorber_share_the_linearization():
    """full, reduced and linear have the same state matrix (exact)."""
    ref = state_matrix(P1022, 5.0)
    for variant in ("reduced", "linear"):
        np.testing.assert_array_equal(state_matrix(P1022, 5.0, variant=variant), ref)


def test_paper_boundaries_q1022():
    """Q = 1.022, beta2 = 0.028: U = 4.048, 5.953, 8.507 (paper, +-0.002), Omega^2 per Fig. 3."""
    bounds = stability_boundaries(P1022, u_max=12.0)
    assert [b.u for b in bounds] == pytest.approx([4.048, 5.953, 8.507], abs=2e-3)
    assert [b.direction for b in bounds] == [DESTABILIZING, RESTABILIZING, DESTABILIZING]
    # The paper's "Omega_1 = 1.005, Omega_2 = 1.018, Omega_3 = 1.06" are Omega^2, rounded.
    assert [round(b.omega_sq, 3) for b in bounds[:2]] == [1.005, 1.018]
    assert round(bounds[2].omega_sq, 2) == 1.06
    assert [b.omega for b in bounds] == pytest.approx([1.0023, 1.0089, 1.0296], abs=1e-4)
    for b in bounds:
        assert b.omega_sq == pytest.approx(b.omega**2, rel=1e-15)


def test_paper_intervals_q1022():
    """Stable on (0, U1) and (U2, U3); unstable on (U1, U2) and (U3, inf)."""
    u1, u2, u3 = (b.u for b in stability_boundaries(P1022, u_max=12.0))
    got = stability_intervals(P1022, u_max=12.0)
    np.testing.assert_allclose(got.stable, [(0.0, u1), (u2, u3)], atol=1e-9)
    np.testing.assert_allclose(got.unstable[0], (u1, u2), atol=1e-9)
    assert got.unstable[1][0] == pytest.approx(u3, abs=1e-9)
    assert got.unstable[1][1] == math.inf


def test_intervals_end_at_u_max_when_instability_is_not_proven_beyond():
    """Unstable at u_max = 5 but re-stabilizing above: the interval ends at 5, not inf."""
    got = stability_intervals(P1022, u_max=5.0)
    assert got.unstable[-1][1] == 5.0
    stable_end = stability_intervals(P1022, u_max=7.0)
    assert stable_end.stable[-1][1] == 7.0


@pytest.mark.parametrize(("q", "beta2"), POINTS)
def test_boundaries_are_real_roots_of_the_hurwitz_determinant(q, beta2):
    """Eigenvalue boundaries below the trace bound = real roots of Delta3(U) (abs tol 1e-8)."""
    p = preset("paper").replace(q=q, beta2=beta2)
    bound = instability_bound(p)
    roots = np.roots(hurwitz_coefficients(p)[::-1])
    real = np.sort(roots[(roots.imag == 0) & (roots.real > 0) & (roots.real < bound)].real)
    bounds = stability_boundaries(p, u_max=bound * (1 - 1e-9), n_scan=4000)
    np.testing.assert_allclose([b.u for b in bounds], real, atol=1e-8)
    # Directions alternate, starting with a loss of stability.
    assert [b.direction for b in bounds] == [
        DESTABILIZING if i % 2 == 0 else RESTABILIZING for i in range(len(bounds))]


@pytest.mark.parametrize("u", [0.5, 3.0, 8.0, 20.0])
def test_hurwitz_coefficients_match_the_characteristic_polynomial(u):
    """Delta3(U) from the coefficients equals a4^3 times Delta3 of np.poly(A) (rel 1e-9)."""
    a4 = 1 - P1022.eps * P1022.eta3
    ref = a4**3 * _hurwitz_from_char_poly(state_matrix(P1022, u))
    got = np.polynomial.polynomial.polyval(u, hurwitz_coefficients(P1022))
    assert got == pytest.approx(ref, rel=1e-9)


def test_close_pair_inside_one_scan_cell_is_found():
    """A pair of boundaries closer than the scan step is found (abs tol 1e-8 vs Hurwitz)."""
    base = preset("paper")

    def n_roots(q):
        roots = np.roots(hurwitz_coefficients(base.replace(q=q))[::-1])
        return int(np.sum((roots.imag == 0) & (roots.real > 0)))

    lo, hi = 1.021, 1.022  # one boundary at lo, three at hi
    assert n_roots(lo) == 1 and n_roots(hi) == 3
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if n_roots(mid) == 1 else (lo, mid)
    p = base.replace(q=hi + 1e-8)
    roots = np.roots(hurwitz_coefficients(p)[::-1])
    ref = np.sort(roots[(roots.imag == 0) & (roots.real > 0)].real)
    assert ref.size == 3 and ref[1] - ref[0] < 0.01

    def plain_sign_changes(n):
        s = growth_rates(p, np.linspace(1e-3, 12.0, n)).sigma
        return int(np.sum(np.diff(np.sign(s)) != 0))

    # A step of about 0.06, several times the pair's spacing, with no sample in the pair:
    # a plain sign-change scan sees only the third boundary.
    n_scan = next(n for n in range(200, 220) if plain_sign_changes(n) == 1)
    bounds = stability_boundaries(p, u_max=12.0, n_scan=n_scan)
    np.testing.assert_allclose([b.u for b in bounds], ref, atol=1e-8)


@pytest.mark.parametrize(("q", "beta2"), POINTS)
def test_stable_up_to_one_and_unstable_beyond_the_trace_bound(q, beta2):
    """sigma < 0 on (0, 1] (passive system) and sigma > 0 just above instability_bound."""
    p = preset("paper").replace(q=q, beta2=beta2)
    assert np.all(growth_rates(p, np.linspace(1e-3, 1.0, 200)).sigma < 0)
    bound = instability_bound(p)
    assert np.all(growth_rates(p, bound * np.array([1.0001, 1.5, 3.0])).sigma > 0)


def test_low_wind_rule_turns_the_aerodynamic_load_off():
    """Below u_min the linearization is that of U = 0 (exact), as in the simulator."""
    p = preset("paper")
    np.testing.assert_array_equal(state_matrix(p, 0.5 * p.u_min), state_matrix(p, 0.0))
    assert not np.array_equal(state_matrix(p, p.u_min), state_matrix(p, 0.0))


def test_bad_inputs_raise_typed_errors():
    """Unknown variants, bad ranges and negative winds raise TheoryError naming the value."""
    with pytest.raises(TheoryError, match="'bogus'"):
        growth_rate(P1022, 1.0, variant="bogus")
    with pytest.raises(TheoryError, match=r"u_max = 0\.0"):
        stability_boundaries(P1022, u_max=0.0)
    with pytest.raises(TheoryError, match="n_scan = 2"):
        stability_boundaries(P1022, u_max=5.0, n_scan=2)
    with pytest.raises(TheoryError, match=r"-1\.0"):
        growth_rates(P1022, np.array([1.0, -1.0]))
