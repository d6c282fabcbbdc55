"""Onset prediction from plateaus below 90 % of the first instability."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from seesaw_ros.analysis.modal_id import ModalFit, Mode
from seesaw_ros.analysis.modal_stream import ModalTracker, PlateauIdentification
from seesaw_ros.analysis.prediction import PlateauModes, Prediction, predict
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.theory.linear import stability_boundaries
from seesaw_ros.theory.optimum import optimal_tuning
from seesaw_ros.wind.profiles import Staircase
from tests.core.analysis.helpers import assert_identical


def _optimum() -> ModelParameters:
    o = optimal_tuning(ModelParameters())
    return dataclasses.replace(ModelParameters(), q=o.q, beta2=o.beta2)


CASES = {"no_absorber": lambda: (ModelParameters(), "no_absorber"),
         "q1": lambda: (ModelParameters(q=1.0), "full"),
         "q1022": lambda: (ModelParameters(q=1.022), "full"),
         "optimum": lambda: (_optimum(), "full")}


def _kicked_rows(p: ModelParameters, variant: str, uc: float) -> np.ndarray:
    levels = tuple(round(x, 4) for x in np.linspace(0.5 * uc, 0.89 * uc, 6))
    sch = Staircase(levels, 500.0, kick=0.001).schedule(0.0, levels[0])
    return Simulator(p, variant=variant, schedule=sch).run(6 * 500.0).samples


@pytest.mark.parametrize("case", list(CASES))
def test_kicks_in_smooth_wind_predict_the_onset_within_2_percent(case):
    """Six plateaus of 500 tau at 50-89 % of the onset call it within 2 % (0.02 % seen)."""
    p, variant = CASES[case]()
    uc = stability_boundaries(p, u_max=12.0, variant=variant)[0].u
    tr = ModalTracker()
    out = tr.feed(_kicked_rows(p, variant, uc)) + tr.finish()
    preds = [o for o in out if isinstance(o, Prediction)]
    assert [p.status for p in preds] == ["insufficient"] * 3 + ["ok"] * 3
    last = preds[-1]
    assert last.method == "margin_polynomial"
    assert max(last.plateaus) < 0.9 * uc
    assert last.predicted_u == pytest.approx(uc, rel=0.02)
    assert last.low <= last.predicted_u <= last.high
    assert last.margin == pytest.approx(1 - last.after_u / last.predicted_u)
    assert all(pl.method == "free_decay" for pl in tr.plateaus)


def test_tracker_output_does_not_depend_on_block_splits():
    p = ModelParameters(q=1.022)
    rows = _kicked_rows(p, "full", 4.048)
    whole = ModalTracker()
    a = whole.feed(rows) + whole.finish()
    cut = ModalTracker()
    b = []
    for block in np.array_split(rows, 37):
        b += cut.feed(block)
    b += cut.finish()
    assert len(a) == len(b) == 12
    assert_identical([x for x in a if isinstance(x, Prediction)],
                     [x for x in b if isinstance(x, Prediction)])
    assert [x for x in a if isinstance(x, PlateauIdentification)] == \
        [x for x in b if isinstance(x, PlateauIdentification)]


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
    assert {m.method for m in pred.methods} == {"margin_polynomial", "damping_trend"}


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
