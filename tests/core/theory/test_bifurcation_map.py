"""Two-parameter (Q, U) picture: Hopf curves, the cliff, robust tuning."""

from __future__ import annotations

import numpy as np
import pytest

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.bifurcation_map import (
    BIRTH,
    MERGE,
    band_tunings,
    cliff_distance,
    first_root,
    hopf_curves,
    robust_tuning,
    worst_case,
)
from seesaw_ros.theory.linear import hurwitz_coefficients, stability_boundaries
from seesaw_ros.theory.optimum import optimal_tuning

PAPER = preset("paper")


@pytest.fixture(scope="module")
def curves():
    return hopf_curves(PAPER)


@pytest.fixture(scope="module")
def optimum():
    o = optimal_tuning(PAPER)
    return PAPER.replace(q=o.q, beta2=o.beta2)


def test_hopf_curves_pass_through_the_papers_boundaries(curves):
    """At Q = 1.022 the curves give 4.048, 5.953, 8.507 (abs 1e-3)."""
    assert curves.boundaries_at(1.022) == pytest.approx([4.048, 5.953, 8.507], abs=1e-3)


@pytest.mark.parametrize("q", [0.98, 0.99137, 1.0213, 1.02201, 1.03017, 1.0444, 1.05])
def test_hopf_curves_agree_with_the_eigenvalue_scan(curves, q):
    """Between grid points too: every boundary of the eigenvalue scan, abs 2e-5."""
    ref = [b.u for b in stability_boundaries(PAPER.replace(q=q), u_max=curves.u_bound)]
    assert curves.boundaries_at(q) == pytest.approx(ref, abs=2e-5)


def test_turns_are_double_roots_where_windows_open_and_close(curves):
    """One unstable window is born (near U = 4.94) and one stable window merges away."""
    kinds = [(t.kind, t.window) for t in curves.turns]
    assert kinds == [(BIRTH, "unstable"), (MERGE, "stable")]
    for t in curves.turns:
        c = hurwitz_coefficients(PAPER.replace(q=t.q))[::-1]
        scale = np.abs(c).max() * t.u**5
        assert abs(np.polyval(c, t.u)) < 1e-9 * scale
        assert abs(np.polyval(np.polyder(c), t.u)) < 1e-7 * scale
        n_before = len(stability_boundaries(PAPER.replace(q=t.q - 1e-6), u_max=curves.u_bound))
        n_after = len(stability_boundaries(PAPER.replace(q=t.q + 1e-6), u_max=curves.u_bound))
        assert n_after - n_before == (2 if t.kind == BIRTH else -2)
    # One S-shaped curve joins all three boundaries through both turns.
    assert len(curves.curves) == 1


def test_the_cliff_is_at_the_linear_optimum(optimum):
    """The window opens within 1e-5 of the optimum's Q (above it), near U = 5.03."""
    h = hopf_curves(optimum, q_range=(1.0, 1.04), n_q=101)
    birth = next(t for t in h.turns if t.kind == BIRTH)
    assert 0.0 <= birth.q - optimum.q < 1e-5
    assert birth.u == pytest.approx(5.03, abs=0.01)
    d = cliff_distance(optimum)
    assert d.bands < 1e-3
    assert 0.0 < d.q_plus < 1e-5
    assert d.u == pytest.approx(birth.u, abs=1e-3)
    opened = stability_boundaries(optimum.replace(q=optimum.q + 1e-5), u_max=12.0)
    assert opened[0].u < 5.1 < opened[1].u


def test_robust_tuning_worst_case_is_its_bands(optimum):
    """The reported worst case is the minimum of U_c on a 21 x 21 grid of the band (1e-9);
    it beats the linear optimum's band, whose worst case is far below."""
    r = robust_tuning(PAPER, n_q=15, n_beta2=9)
    band = band_tunings(r.q, r.beta2, n=21)
    brute = min(first_root(PAPER.replace(q=q, beta2=b)) for q, b in band)
    assert r.worst.value == pytest.approx(brute, abs=1e-9)
    assert r.u == pytest.approx(first_root(PAPER.replace(q=r.q, beta2=r.beta2)), abs=1e-8)
    linear_worst = worst_case(optimum, n=21).value
    assert r.worst.value > linear_worst + 1.0
    assert r.u < first_root(optimum)
    assert cliff_distance(PAPER.replace(q=r.q, beta2=r.beta2)).bands >= 1.0


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"variant": "no_absorber"}, "needs the absorber"),
    ({"q_range": (1.05, 0.98)}, "0 < LO < HI"),
    ({"q_range": (-1.0, 1.0)}, "0 < LO < HI"),
    ({"n_q": 2}, "n_q"),
])
def test_bad_map_input(kwargs, match):
    with pytest.raises(TheoryError, match=match):
        hopf_curves(PAPER, **kwargs)


def test_lookup_outside_the_map_range(curves):
    with pytest.raises(TheoryError, match="outside the map's range"):
        curves.boundaries_at(1.2)


def test_records_are_strict_json():
    """Infinity (no cliff within reach, a failed safe wind) is written as null."""
    import json

    from seesaw_ros.theory.bifurcation_map import WorstCase

    d = cliff_distance(PAPER).to_dict()
    assert d["bands"] is None and d["q_plus"] is None
    json.dumps(d, allow_nan=False)
    assert WorstCase(value=float("-inf"), q=1.0, beta2=0.03).to_dict()["value"] is None
