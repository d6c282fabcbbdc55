"""The 'jump' kind: an onset that lands on a finite cycle, told from the data alone.

The plateau figures are the live analysis of shipped experiments (amplitude, growth rate,
regime, final state per level), replayed through the boundary rule the way
:class:`~seesaw_ros.analysis.online.OnlineAnalyzer` does.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from seesaw_ros.analysis.boundary import JumpWatch, boundary_between
from seesaw_ros.analysis.records import BoundaryEstimate, OnsetState, PlateauReport
from seesaw_ros.compare.load import load_run
from seesaw_ros.experiments import load_experiment

REPO = Path(__file__).resolve().parents[3]
Q, G, R = OnsetState.QUIET, OnsetState.GALLOPING, OnsetState.RESTABILIZED
GR = OnsetState.GROWING

# hysteresis (Q = 1.022, eta7 = 0), way down: quiet above 5.953, slow growth below it,
# then the seesaw lands on the large cycle (A ~ 0.34) that extends up to the fold 6.72.
HYSTERESIS_DOWN = [
    (6.1, 0.00118, -7.775e-05, "linear", R), (6.0, 0.00190, -2.329e-05, "linear", R),
    (5.9, 0.00293, 2.353e-05, "linear", GR), (5.8, 0.00378, 6.340e-05, "linear", GR),
    (5.5, 0.00541, 1.448e-04, "linear", GR), (5.3, 0.00803, 1.720e-04, "linear", GR),
    (5.2, 0.34757, 1.784e-04, "linear", G), (5.1, 0.33637, -3.316e-06, "saturated", G),
    (5.0, 0.32312, -3.569e-06, "saturated", G), (4.9, 0.30862, -3.823e-06, "saturated", G)]
# no-absorber, way up: supercritical onset at U = 1 under bifurcation delay; the first
# saturated plateau is 0.6 past it, at A = 0.28.
NO_ABSORBER_UP = [
    (0.9, 0.00073, -8.547e-05, "linear", Q), (1.0, 0.00116, -1.802e-08, "linear", Q),
    (1.1, 0.00210, 8.542e-05, "linear", GR), (1.3, 0.01342, 2.557e-04, "linear", GR),
    (1.4, 0.05204, 3.395e-04, "linear", G), (1.5, 0.19277, 3.104e-04, "nonlinear", G),
    (1.6, 0.28260, 6.009e-05, "saturated", G), (1.7, 0.31127, 1.294e-05, "saturated", G),
    (1.8, 0.33568, 9.041e-06, "saturated", G)]
# absorber-q1, way up: onset 5.46 in a 0.5 bracket, saturated only from 7.0 on.
ABSORBER_Q1_UP = [
    (5.0, 0.00010, -8.298e-04, "linear", Q), (5.5, 0.00118, 6.432e-05, "linear", GR),
    (6.0, 0.01098, 9.174e-04, "linear", GR), (6.5, 0.36694, 1.057e-03, "nonlinear", G),
    (7.0, 0.44289, 4.003e-06, "saturated", G), (7.5, 0.49087, 1.008e-06, "saturated", G)]


def _reports(rows, leg: str) -> list[PlateauReport]:
    return [PlateauReport(u, 0.0, 1.0, leg, a, 0.0, s, 1e-6, 1.0, 100, regime, final)
            for u, a, s, regime, final in rows]


def _replay(reports: list[PlateauReport]) -> list[BoundaryEstimate]:
    """Boundaries and jumps in the order the online analyzer emits them."""
    out, watch, before, previous = [], JumpWatch(), None, None
    for r in reports:
        b = boundary_between(previous, r, before=before) if previous is not None else None
        jump = watch.update(r, b)
        out += [x for x in (b, jump) if x is not None]
        before, previous = previous, r
    return out


def _mirror(rows, about: float):
    return [(round(2.0 * about - u, 10), *rest) for u, *rest in rows]


@pytest.mark.parametrize("leg", ["down", "up"])
def test_an_onset_onto_a_finite_cycle_is_a_jump(leg: str) -> None:
    """The falling leg of hysteresis (and its mirror image in U on a rising leg)."""
    rows = HYSTERESIS_DOWN if leg == "down" else _mirror(HYSTERESIS_DOWN, 5.95)
    out = _replay(_reports(rows, leg))
    assert [(b.kind, b.direction) for b in out] == [("onset", leg), ("jump", leg)]
    onset, jump = out
    assert abs(onset.u - 5.95) < 0.01
    assert jump == onset._replace(kind="jump", method="amplitude_jump", t=jump.t)


@pytest.mark.parametrize("rows", [NO_ABSORBER_UP, ABSORBER_Q1_UP],
                         ids=["no-absorber", "absorber-q1"])
def test_a_supercritical_branch_under_bifurcation_delay_is_no_jump(rows) -> None:
    """A^2 of the first saturated plateaus extrapolates back to the onset's bracket."""
    out = _replay(_reports(rows, "up"))
    assert [b.kind for b in out] == ["onset"]


def test_a_finite_amplitude_that_falls_slowly_towards_the_onset_is_a_jump() -> None:
    """A^2 shrinks towards the onset but reaches 0 only far beyond its bracket."""
    rows = list(HYSTERESIS_DOWN)
    rows[-3:-1] = [(5.1, 0.3300, -3e-6, "saturated", G), (5.0, 0.3400, -3e-6, "saturated", G)]
    out = _replay(_reports(rows, "down"))
    assert [b.kind for b in out] == ["onset", "jump"]


def test_no_jump_is_decided_without_two_saturated_plateaus_on_the_leg() -> None:
    """The leg turns after the first saturated plateau: nothing to extrapolate from."""
    down = _reports(HYSTERESIS_DOWN[:8], "down")
    up = _reports([(5.2, 0.34, 1e-6, "saturated", G), (5.3, 0.35, 1e-6, "saturated", G)], "up")
    assert [b.kind for b in _replay(down + up)] == ["onset"]


def test_a_boundary_in_between_cancels_the_watch() -> None:
    """An onset followed by a restabilization before any saturation (restabilization's
    window 4.05..5.95) leaves no jump pending for later saturated plateaus."""
    rows = [(4.0, 0.00069, -1.528e-05, "linear", Q), (4.5, 0.00178, 1.179e-04, "linear", GR),
            (5.5, 0.00216, 1.445e-04, "linear", GR), (6.0, 0.00254, -2.289e-05, "linear", Q),
            (6.5, 0.30, 1e-6, "saturated", G), (7.0, 0.31, 1e-6, "saturated", G)]
    assert [b.kind for b in _replay(_reports(rows, "up"))] == ["onset", "restabilization"]


@pytest.mark.parametrize("name", ["no-absorber", "restabilization"])
def test_the_example_bags_report_no_jump(name: str) -> None:
    """Their onsets are supercritical Hopf points (one under bifurcation delay)."""
    run = load_run(REPO / "bags" / name, settings=load_experiment(name).analysis)
    kinds = [b.kind for b in run.boundaries]
    assert "onset" in kinds and "jump" not in kinds, run.boundaries
