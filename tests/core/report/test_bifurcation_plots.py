"""The bifurcation diagram: runs of equal stability and the figure."""

from __future__ import annotations

import pytest

from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.report.bifurcation_plots import (
    bifurcation_figure,
    save_bifurcation_diagram,
    stability_runs,
)
from seesaw_ros.theory.continuation import (
    Branch,
    BranchSet,
    CyclePoint,
    SpecialPoint,
    safe_wind,
)


def _pt(u, a, stable):
    return CyclePoint(u=u, period=6.28, amplitude=a, amplitude_w=0.0, stable=stable,
                      max_multiplier=0.99 if stable else 1.01, multipliers=())


BRANCH = Branch(
    from_hopf_u=4.0,
    points=(_pt(4.1, 0.1, True), _pt(4.5, 0.2, True), _pt(4.6, 0.21, False),
            _pt(4.2, 0.05, False)),
    special=(SpecialPoint("hopf", 4.0, 0.0, 6.28, after=-1),
             SpecialPoint("fold", 4.55, 0.205, 6.28, after=1),
             SpecialPoint("hopf", 4.15, 0.0, 6.28, after=3)),
    end="hopf")


def test_runs_join_at_special_points():
    """Stable from the Hopf point to the fold, unstable from the fold to the landing."""
    runs = stability_runs(BRANCH)
    assert [r[0] for r in runs] == [True, False]
    assert runs[0][1] == [4.0, 4.1, 4.5, 4.55]
    assert runs[1][1] == [4.55, 4.6, 4.2, 4.15]
    assert runs[1][2][-1] == 0.0


def test_stable_amplitudes_and_safe_wind_use_special_points():
    """Between the last stable point and the fold the stable amplitude is interpolated."""
    assert BRANCH.stable_amplitudes_at(4.52) == [pytest.approx(0.202, abs=1e-12)]
    assert BRANCH.stable_amplitudes_at(4.58) == []
    assert BRANCH.stable_amplitudes_at(4.05) == [pytest.approx(0.05, abs=1e-12)]
    assert safe_wind([BRANCH]) == 4.0


def test_figure_is_written(tmp_path):
    """The diagram has the trivial state, both line styles and a legend, and saves as PNG."""
    bs = BranchSet(branches=(BRANCH,), safe_wind=4.0, u_range=(3.5, 5.0), variant="full")
    fig = bifurcation_figure(bs, ModelParameters(q=1.022))
    ax = fig.axes[0]
    styles = {line.get_linestyle() for line in ax.get_lines()}
    assert {"-", "--"} <= styles
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "cycles, stable" in labels and "cycles, unstable" in labels
    assert "fold of cycles" in labels and "trivial, stable" in labels
    out = save_bifurcation_diagram(bs, ModelParameters(q=1.022), tmp_path / "b.png")
    assert out.read_bytes()[:4] == b"\x89PNG"
