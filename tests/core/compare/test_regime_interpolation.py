"""A plateau that grows from its kick and saturates is 'saturated' (with its linear rate);
a boundary interpolated over a wide bracket is judged against the theory's own chord."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from seesaw_ros.compare.compare import (
    Tolerances,
    boundary_rows,
    chord_zero,
    compare_run,
    linear_sigma,
    theory_curves,
)
from seesaw_ros.compare.load import load_run
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.linear import stability_boundaries
from tests.core.compare.bags import write_rig_bag

Q1022 = preset("paper-q1022")
#: U = 8 is quiet; at U = 9 a 0.001 kick grows at about 1.7e-3 /tau through the linear
#: range and settles on the cycle of amplitude about 0.25 well within the 5000 tau dwell.
GROW_THEN_SATURATE = {"type": "staircase", "u_start": 8.0, "u_stop": 9.0, "step": 1.0,
                      "dwell": 5000, "kick": 0.001}
#: Two levels 1.0 apart around the re-stabilization near U = 5.93.
WIDE_BRACKET = {"type": "staircase", "u_start": 5.5, "u_stop": 6.5, "step": 1.0,
                "dwell": 3000, "kick": 0.001}


@pytest.fixture(scope="module")
def grown(tmp_path_factory: pytest.TempPathFactory):
    bag = write_rig_bag(tmp_path_factory.mktemp("grow") / "bag", params=Q1022, variant="full",
                        profile=GROW_THEN_SATURATE, with_analysis=True)
    return compare_run(load_run(bag))


def test_grown_then_saturated_plateau_is_saturated_with_its_linear_rate(grown) -> None:
    run = grown.run
    quiet, top = run.plateaus
    assert quiet.regime == "linear" and not quiet.linear_growth
    assert top.regime == "saturated" and top.linear_growth and top.has_linear_rate
    assert top.amplitude > 0.1 and top.amplitude_std < 1e-2 * top.amplitude
    # Its rate is the linear one (the kick's growth), not the ~0 envelope slope.
    assert Tolerances().sigma_ok(top.growth_rate, float(linear_sigma(Q1022, "full", 9.0)))
    # So the onset between the two is still interpolated from the two rates ...
    (onset,) = run.boundaries
    assert (onset.kind, onset.method) == ("onset", "plateau_sigma_interp")
    # ... the amplitude is in the table and compared, and the rate in the growth table.
    (row,) = grown.amplitudes
    assert (row.u, row.regime, row.compared) == (9.0, "saturated", True)
    assert [r.u for r in grown.growth] == [8.0, 9.0]
    assert all(x.ok for x in run.cross_checks)


def _wide(tmp_path: Path):
    bag = write_rig_bag(tmp_path / "wide", params=Q1022, variant="full",
                        profile=WIDE_BRACKET)
    return load_run(bag)


def test_wide_bracket_is_judged_against_the_theory_chord(tmp_path: Path) -> None:
    """5.5..6.5: the chord's zero is far from the boundary, yet no false 'disagrees'; the
    same boundary moved by 2 x boundary_u does disagree."""
    run = _wide(tmp_path)
    (b,) = run.boundaries
    assert (b.u_lo, b.u_hi, b.method) == (5.5, 6.5, "plateau_sigma_interp")
    tol = Tolerances()
    linear_u = min((t.u for t in stability_boundaries(Q1022, u_max=7.0)),
                   key=lambda u: abs(u - b.u))
    assert abs(b.u - linear_u) > tol.boundary_u  # the plain check would disagree
    theory = theory_curves(run)
    (row,) = boundary_rows(run, theory, tol)
    chord = chord_zero(lambda u: linear_sigma(Q1022, "full", u), 5.5, 6.5)
    assert row.linear_chord_u == chord and abs(b.u - chord) < 0.1 * tol.boundary_u
    assert row.agrees_linear
    assert compare_run(run).verdicts["linear"].status == "agrees"
    for shift in (-2 * tol.boundary_u, 2 * tol.boundary_u):
        moved = run._replace(boundaries=(b._replace(u=b.u + shift),))
        (bad,) = boundary_rows(moved, theory, tol)
        assert not bad.agrees_linear, shift


def test_chord_zero_without_a_sign_change_is_nan() -> None:
    assert math.isnan(chord_zero(lambda u: u * 0 + 1.0, 1.0, 2.0))
    assert chord_zero(lambda u: u - 1.25, 1.0, 2.0) == pytest.approx(1.25)


def test_a_run_without_plateaus_says_so(tmp_path: Path) -> None:
    """A pure ramp holds no wind long enough for a plateau: every figure says so in text
    (SVG with real text) instead of drawing empty axes at U = 1."""
    import matplotlib

    from seesaw_ros.compare.report import compare_bags

    bag = write_rig_bag(tmp_path / "ramp", params=Q1022, variant="full",
                        profile={"type": "ramp", "u0": 3.0, "u1": 4.0, "duration": 400})
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        doc = compare_bags([bag], out_dir=tmp_path / "out", formats=("svg",))
    assert doc["plateaus"] == [] and doc["bags"][0]["samples"] > 0
    for path in doc["plots"].values():
        text = Path(path).read_text(encoding="utf-8")
        assert "no plateaus in ramp" in text, path
