"""Onset prediction from plateaus below 90 % of the first instability."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.analysis.modal_id import ModalFit, Mode
from seesaw_ros.analysis.modal_stream import ModalTracker, PlateauIdentification
from seesaw_ros.analysis.prediction import PlateauModes, Prediction, predict
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.simulator import Chunk, Simulator
from seesaw_ros.theory.linear import stability_boundaries
from seesaw_ros.wind.profiles import Staircase
from seesaw_ros.wind.turbulence import Buffeting, Turbulence
from tests.core.analysis.helpers import ONSET_CASES, assert_identical


CASES = ONSET_CASES


def _kicked_run(p: ModelParameters, variant: str, uc: float,
                turbulence: Turbulence | None = None) -> Chunk:
    levels = tuple(round(x, 4) for x in np.linspace(0.5 * uc, 0.89 * uc, 6))
    sch = Staircase(levels, 500.0, kick=0.001, turbulence=turbulence).schedule(0.0, levels[0])
    return Simulator(p, variant=variant, schedule=sch).run(6 * 500.0)


def _kicked_rows(p: ModelParameters, variant: str, uc: float) -> np.ndarray:
    return _kicked_run(p, variant, uc).samples


@pytest.mark.parametrize("case", list(CASES))
def test_kicks_in_smooth_wind_predict_the_onset_within_2_percent(case):
    """Six plateaus of 500 tau at 50-89 % of the onset call it within 2 % (0.001 % seen),
    and so does the mode-based margin polynomial alone (0.02 %)."""
    p, variant = CASES[case]()
    uc = stability_boundaries(p, u_max=12.0, variant=variant)[0].u
    tr = ModalTracker()
    out = tr.feed(_kicked_rows(p, variant, uc)) + tr.finish()
    preds = [o for o in out if isinstance(o, Prediction)]
    assert [p.status for p in preds] == ["insufficient"] * 3 + ["ok"] * 3
    last = preds[-1]
    assert last.method == "state_matrix"
    assert max(last.plateaus) < 0.9 * uc
    assert last.predicted_u == pytest.approx(uc, rel=0.02)
    poly = next(m for m in last.methods if m.method == "margin_polynomial")
    assert poly.u == pytest.approx(uc, rel=0.02)
    assert last.low <= last.predicted_u <= last.high
    assert last.margin == pytest.approx(1 - last.after_u / last.predicted_u)
    assert all(pl.method == "free_decay" for pl in tr.plateaus)


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("seed", [1, 2])
def test_gusts_with_the_measured_wind_predict_the_onset_within_2_percent(case, seed):
    """5 % von Karman gusts (T_L = 10 tau), the same six kicked plateaus, the wind the
    simulator applied given with the state: the state-matrix fit calls the onset within 2 %
    (0.02-0.11 % measured over seeds 1-3), from plateaus below 90 % of it."""
    p, variant = CASES[case]()
    uc = stability_boundaries(p, u_max=12.0, variant=variant)[0].u
    run = _kicked_run(p, variant, uc, Turbulence(0.05, seed, time_scale=10.0))
    tr = ModalTracker()
    out = tr.feed(run.samples, run.wind) + tr.finish()
    last = [o for o in out if isinstance(o, Prediction)][-1]
    assert (last.status, last.method) == ("ok", "state_matrix")
    assert max(last.plateaus) < 0.9 * uc
    assert last.predicted_u == pytest.approx(uc, rel=0.02)
    assert last.low <= last.predicted_u <= last.high
    assert all(pl.state is not None and pl.state.explained for pl in tr.plateaus)
    # A kick's response in measured gusts is forced, however free-decay-like its rank:
    # identified by the state fit alone (ERA on it picked wrong modes).
    assert all(pl.method == "state_regression" and len(pl.fits) == 1 for pl in tr.plateaus)


def test_an_unseen_input_keeps_the_state_matrix_out_of_the_prediction():
    """Buffeting is a load the rig does not measure: it stays in the residual (3e-2 to
    0.14 here), so no plateau is used for ``state_matrix`` and another method is primary."""
    p = ModelParameters(q=1.022)
    run = _kicked_run(p, "full", 4.048, Turbulence(0.05, 1, time_scale=10.0,
                                                   buffeting=Buffeting(0.02)))
    tr = ModalTracker()
    out = tr.feed(run.samples, run.wind) + tr.finish()
    last = [o for o in out if isinstance(o, Prediction)][-1]
    assert all(pl.state is not None and not pl.state.explained for pl in tr.plateaus)
    state = next(m for m in last.methods if m.method == "state_matrix")
    assert state.plateaus == () and math.isnan(state.u)
    assert last.method != "state_matrix"


@pytest.mark.parametrize("gusts", [False, True])
def test_tracker_output_does_not_depend_on_block_splits(gusts):
    p = ModelParameters(q=1.022)
    run = _kicked_run(p, "full", 4.048, Turbulence(0.05, 3, time_scale=10.0) if gusts else None)
    rows, wind = run.samples, run.wind if gusts else None
    whole = ModalTracker()
    a = whole.feed(rows, wind) + whole.finish()
    cut = ModalTracker()
    b = []
    for idx in np.array_split(np.arange(len(rows)), 37):
        b += cut.feed(rows[idx], None if wind is None else wind[idx])
    b += cut.finish()
    assert len(a) == len(b) == 12
    assert_identical([x for x in a if isinstance(x, Prediction)],
                     [x for x in b if isinstance(x, Prediction)])
    assert_identical([x for x in a if isinstance(x, PlateauIdentification)],
                     [x for x in b if isinstance(x, PlateauIdentification)])


def _rows(us, sigma) -> list[PlateauModes]:
    out = []
    for i, u in enumerate(us):
        s = sigma(u)
        md = Mode(1.0, s, -s, 1e-6, abs(s) * 0.01, 0.01, math.nan, 5)
        out.append(PlateauModes(u, 100.0 * (i + 1), ModalFit("ssi_cov", (md,), 0.5, 1000),
                                1.0, 0.5))
    return out


def test_one_mode_damping_trend_is_linear_and_exact():
    pred = predict(_rows([0.5, 0.6, 0.7, 0.8], lambda u: -1e-3 * (1.3 - u)))
    assert pred.status == "ok"
    assert pred.predicted_u == pytest.approx(1.3, rel=1e-4)
    assert {m.method for m in pred.methods} == {"state_matrix", "margin_polynomial",
                                                "damping_trend"}


def test_too_few_plateaus_and_a_flat_trend_give_no_number():
    few = predict(_rows([0.5, 0.6, 0.7], lambda u: -1e-3 * (1.3 - u)))
    assert few.status == "insufficient"
    assert math.isnan(few.predicted_u)
    flat = predict(_rows([0.5, 0.6, 0.7, 0.8], lambda u: -1e-3 * (1 + u)))
    assert flat.status == "no_crossing"
    assert math.isnan(flat.predicted_u)


def test_an_unstable_last_plateau_is_reported_as_such():
    rows = _rows([0.5, 0.6, 0.7, 0.8, 0.9], lambda u: -1e-3 * (0.85 - u))
    pred = predict(rows)
    assert pred.status == "unstable"
    assert pred.plateaus == (0.5, 0.6, 0.7, 0.8)


def test_early_warning_trend_is_kendalls_tau_b():
    """The trend (numpy, no scipy.stats at start-up) equals scipy's tau-b, ties and NaN too
    (NaN below three finite values)."""
    from scipy.stats import kendalltau

    from seesaw_ros.analysis.prediction import _trend

    rng = np.random.default_rng(1)
    for n in (3, 5, 9, 20):
        for k in range(20):
            v = rng.normal(size=n)
            if k % 3 == 0:
                v[1] = v[0]
            if k % 5 == 0:
                v[2] = math.nan
            ok = np.isfinite(v)
            ref = kendalltau(np.arange(n)[ok], v[ok]).statistic if ok.sum() >= 3 else math.nan
            assert _trend(list(v)) == pytest.approx(ref, abs=1e-12, nan_ok=True)
    assert math.isnan(_trend([1.0, math.nan, 2.0]))


def test_a_plateau_past_the_linear_range_is_not_identified_and_withholds_the_prediction():
    """|psi| > 0.02: method 'nonlinear' with no modes; the prediction after it is made
    after that plateau (its wind and time) with status 'nonlinear' and no number."""
    from seesaw_ros.analysis.modal_stream import modal_payload

    sch = Staircase((2.0, 2.5), 500.0).schedule(0.0, 2.0)
    rows = Simulator(ModelParameters(q=1.022), schedule=sch, initial=[0.05, 0, 0, 0]).run(
        1000.0).samples
    tr = ModalTracker()
    out = tr.feed(rows) + tr.finish()
    first = tr.plateaus[0]
    assert (first.method, first.fits[0].modes) == ("nonlinear", ())
    preds = [o for o in out if isinstance(o, Prediction)]
    assert [(p.after_u, p.status) for p in preds] == [(2.0, "nonlinear"), (2.5, "nonlinear")]
    # Nothing is extrapolated once a plateau has been nonlinear.
    assert all((p.method, p.methods, p.plateaus) == ("none", (), ()) for p in preds)
    payload = modal_payload(preds[0])
    assert payload["t"] == first.t1 and payload["predicted_u"] is None
