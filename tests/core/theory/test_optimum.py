"""First instability and the optimal absorber tuning (Q, beta2)."""

from __future__ import annotations

import numpy as np
import pytest

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.linear import DESTABILIZING, stability_boundaries
from seesaw_ros.theory.optimum import first_instability, optimal_tuning

PAPER = preset("paper")


@pytest.fixture(scope="module")
def optimum():
    return optimal_tuning(PAPER)


@pytest.mark.parametrize(("q", "beta2"), [(0.97, 0.02), (1.0, 0.028), (1.021, 0.028),
                                          (1.022, 0.028), (1.05, 0.05), (1.03, 0.01)])
def test_first_instability_is_the_first_eigenvalue_boundary(q, beta2):
    """Equals the lowest boundary of the eigenvalue scan (abs 1e-9), Omega too."""
    p = PAPER.replace(q=q, beta2=beta2)
    first = first_instability(p)
    ref = stability_boundaries(p, u_max=20.0)[0]
    assert ref.direction == DESTABILIZING
    assert first.u == pytest.approx(ref.u, abs=1e-9)
    assert first.omega == pytest.approx(ref.omega, abs=1e-9)
    assert first.direction == DESTABILIZING


def test_first_instability_reference_values():
    """Q = 1: U = 5.462 (+-0.002); Q = 1.022: U1 = 4.048; no absorber: U = 1 (abs 1e-9)."""
    assert first_instability(PAPER).u == pytest.approx(5.462, abs=2e-3)
    assert first_instability(PAPER.replace(q=1.022)).u == pytest.approx(4.048, abs=2e-3)
    assert first_instability(PAPER, variant="no_absorber").u == pytest.approx(1.0, abs=1e-9)


def test_first_instability_above_u_max_is_none():
    """No boundary at or below u_max gives None."""
    assert first_instability(PAPER, u_max=5.0) is None
    assert first_instability(PAPER, u_max=6.0) is not None


def test_paper_grid_point():
    """The paper's 8.375 is U_c at (Q, beta2) = (1.021, 0.028) (+-0.001)."""
    assert first_instability(PAPER.replace(q=1.021, beta2=0.028)).u == pytest.approx(
        8.375, abs=1e-3)


def test_optimum_is_near_the_papers(optimum):
    """Q in [1.021, 1.022], beta2 in [0.028, 0.031], Omega = 1.029 (+-0.0005), U >= 8.375.

    The paper's 8.375 is a value near the optimum, so the optimum is at least that; the
    supremum on the drop of U_c is higher (about 8.41), bounded here by 8.42.
    """
    assert 1.021 <= optimum.q <= 1.022
    assert 0.028 <= optimum.beta2 <= 0.031
    assert optimum.omega == pytest.approx(1.029, abs=5e-4)
    assert optimum.omega_sq == pytest.approx(optimum.omega**2, rel=1e-15)
    assert 8.375 <= optimum.u <= 8.42


def test_no_better_point_along_lines_through_the_optimum(optimum):
    """Eigenvalue-route U_c on lines in Q and beta2 never beats the optimum (by > 1e-6)."""
    values = []
    for dq in np.linspace(-3e-3, 3e-3, 13):
        p = PAPER.replace(q=optimum.q + dq, beta2=optimum.beta2)
        values.append(stability_boundaries(p, u_max=20.0)[0].u)
    for db in np.linspace(-4e-3, 4e-3, 9):
        p = PAPER.replace(q=optimum.q, beta2=optimum.beta2 + db)
        values.append(stability_boundaries(p, u_max=20.0)[0].u)
    assert max(values) <= optimum.u + 1e-6
    at_opt = stability_boundaries(PAPER.replace(q=optimum.q, beta2=optimum.beta2), u_max=20.0)
    assert at_opt[0].u == pytest.approx(optimum.u, abs=1e-9)


def test_optimum_sits_on_the_drop(optimum):
    """Raising Q by 1e-6 past the optimum opens an unstable interval far below it."""
    p = PAPER.replace(q=optimum.q + 1e-6, beta2=optimum.beta2)
    bounds = stability_boundaries(p, u_max=20.0)
    assert len(bounds) == 3 and bounds[0].u < 6.0
    assert bounds[2].u == pytest.approx(optimum.u, abs=1e-3)


def test_bad_boxes_raise_typed_errors():
    """Empty or non-finite boxes and tiny grids raise TheoryError naming the value."""
    with pytest.raises(TheoryError, match="q_range"):
        optimal_tuning(PAPER, q_range=(1.1, 1.0))
    with pytest.raises(TheoryError, match="beta2_range"):
        optimal_tuning(PAPER, beta2_range=(-0.01, 0.05))
    with pytest.raises(TheoryError, match="n_q = 2"):
        optimal_tuning(PAPER, n_q=2)
    with pytest.raises(TheoryError, match="'nope'"):
        first_instability(PAPER, variant="nope")
