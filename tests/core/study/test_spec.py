"""Study files: grids and run lists expand into validated experiments; a bad file names
the study file, the run and the key, before any rig starts."""

from __future__ import annotations

import textwrap

import pytest

from seesaw_ros.errors import StudyError
from seesaw_ros.study.spec import list_studies, load_study

BASE = """\
description: a short staircase
model:
  preset: paper-q1022
  overrides: {Q: 1.022}
wind:
  profile: {type: staircase, u_start: 3.5, u_stop: 5.5, step: 0.5, dwell: 500, kick: 0.001}
"""


def _study(tmp_path, body: str, *, base: str = BASE):
    (tmp_path / "short.yaml").write_text(base, encoding="utf-8")
    path = tmp_path / "s.yaml"
    path.write_text(textwrap.dedent(body), encoding="utf-8")
    return path


def test_a_grid_is_the_cartesian_product_in_axis_order(tmp_path):
    s = load_study(_study(tmp_path, """\
        description: grid
        experiment: short.yaml
        grid:
          Q: {from: 1.0, to: 1.04, num: 3}
          beta2: [0.02, 0.03]
          dwell: [400]
        fixed: {eta7: 0.0}
        """))
    assert s.axes == ("Q", "beta2", "dwell")
    assert [dict(r.overrides) for r in s.runs][:3] == [
        {"Q": 1.0, "beta2": 0.02, "dwell": 400}, {"Q": 1.0, "beta2": 0.03, "dwell": 400},
        {"Q": 1.02, "beta2": 0.02, "dwell": 400}]
    assert len(s.runs) == 6
    assert s.paths == {"eta7": "model.overrides.eta7", "Q": "model.overrides.q",
                       "beta2": "model.overrides.beta2", "dwell": "wind.profile.dwell"}
    last = s.runs[-1].spec
    # The study's Q replaces the base file's own spelling of it, not beside it.
    assert dict(last.overrides) == {"q": 1.04, "beta2": 0.03, "eta7": 0.0}
    assert last.params.q == 1.04 and last.params.beta2 == 0.03 and last.params.eta7 == 0.0
    assert last.profile.dwell == 400
    # Ids are stable (resume finds finished runs by them) and distinct.
    again = load_study(tmp_path / "s.yaml")
    assert [r.run_id for r in again.runs] == [r.run_id for r in s.runs]
    assert len({r.run_id for r in s.runs}) == 6
    assert again.fingerprint() == s.fingerprint()


def test_a_run_list_and_dotted_paths(tmp_path):
    s = load_study(_study(tmp_path, """\
        description: list
        experiment: short.yaml
        runs:
          - {model.variant: reduced}
          - {model.variant: full, wind.profile.u_stop: 6.5}
        """))
    assert s.axes == ("model.variant", "wind.profile.u_stop")
    assert [r.spec.variant for r in s.runs] == ["reduced", "full"]
    assert s.runs[1].spec.profile.levels[-1] == 6.5
    assert s.runs[0].overrides == {"model.variant": "reduced"}


def test_an_inline_experiment_and_the_shipped_study():
    assert "tuning-map" in list_studies()
    s = load_study("tuning-map")
    assert s.axes == ("Q", "beta2") and len(s.runs) == 25
    qs = sorted({r.spec.params.q for r in s.runs})
    b2 = sorted({r.spec.params.beta2 for r in s.runs})
    assert qs[0] == 1.0 and qs[-1] == 1.04 and b2[0] == 0.02 and b2[-1] == 0.04
    assert s.base.profile.kind == "sweep"


@pytest.mark.parametrize(("body", "message"), [
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0]}\nruns: [{Q: 1.0}]\n",
     "either grid"),
    ("description: x\nexperiment: short.yaml\n", "either grid"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0]}\nseeds: 3\n",
     "seeds is not a known key"),
    ("experiment: short.yaml\ngrid: {Q: [1.0]}\n", "description is required"),
    ("description: x\nexperiment: nope\ngrid: {Q: [1.0]}\n", "unknown experiment 'nope'"),
    ("description: x\nexperiment: short.yaml\ngrid: {bogus: [1.0]}\n",
     "grid.bogus is not a model parameter"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0, -2.0]}\n",
     "run 1 (Q = -2): short.yaml: model.overrides.q"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0, 1.0]}\n", "lists a value twice"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: []}\n", "non-empty list"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: {from: 1, to: 2}}\n",
     "needs exactly from, to, num"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: {from: 1, to: 2, num: 0}}\n",
     "num must be an integer >= 1"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0]}\nfixed: {Q: 1.0}\n",
     "fixed.Q is also a study axis"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0], q: [1.01]}\n",
     "set the same key model.overrides.q"),
    ("description: x\nexperiment: short.yaml\nruns: [{dwell: 500}, {dwell: 500.0}]\n",
     "run 1 (dwell = 500) is the same experiment as run 0"),
    ("description: x\nexperiment: short.yaml\ngrid: {wind.profile.dwell: [-1]}\n",
     "wind.profile.dwell must be > 0"),
    ("description: x\nexperiment: short.yaml\ngrid: {model.colour: [1]}\n",
     "model.colour is not a known key"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [[1.0]]}\n",
     "each value must be a number or a word"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0]}\ntimeout: 0\n",
     "timeout must be a number of seconds > 0"),
    ("description: x\nexperiment: {description: y, model: {}, wind: {profile: {type: x}}}\n"
     + "grid: {Q: [1.0]}\n", "s.yaml: experiment.wind.profile"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0]}\nfixed: [1]\n",
     "fixed must be a mapping"),
    ("description: x\nexperiment: short.yaml\ngrid: {Q: [1.0]}\ngrid: {Q: [2.0]}\n",
     "key 'grid' appears twice"),
])
def test_bad_study_files_name_the_file_run_and_key(tmp_path, body, message):
    with pytest.raises(StudyError) as err:
        load_study(_study(tmp_path, body))
    assert message in str(err.value)
    assert str(err.value).startswith("s.yaml: ")


def test_a_missing_study_file_and_a_shipped_name():
    with pytest.raises(StudyError, match="does not exist"):
        load_study("no/such/study.yaml")
    with pytest.raises(StudyError, match=r"unknown study 'nope' .shipped: .*tuning-map"):
        load_study("nope")
