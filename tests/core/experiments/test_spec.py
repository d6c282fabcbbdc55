"""Experiment files: every shipped one loads as declared; a bad file names the bad key."""

from __future__ import annotations

import textwrap

import pytest

from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.errors import ExperimentError
from seesaw_ros.experiments import list_experiments, load_experiment
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.linear import stability_boundaries
from seesaw_ros.theory.optimum import optimal_tuning

SHIPPED = ("absorber-q1", "envelope-clearance", "galloping-branch", "hysteresis",
           "no-absorber", "optimal-tuning", "restabilization")

GOOD = """\
description: a user's own experiment
model:
  preset: paper
  variant: full
  overrides: {q: 1.01, beta2: 0.03}
wind:
  profile: {type: staircase, u_start: 4.0, u_stop: 6.0, step: 0.5, dwell: 1000, kick: 0.001}
analysis: {settle_tau: 300, min_fit_cycles: 12}
recording: {storage: sqlite3, compression: none}
"""


def _write(tmp_path, text: str, name: str = "mine.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_the_shipped_experiments_are_listed():
    assert list_experiments() == SHIPPED


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_experiment_loads(name):
    spec = load_experiment(name)
    assert spec.name == name
    assert spec.description
    assert spec.profile.kick != 0.0
    assert spec.storage == "mcap" and spec.compression == "zstd"
    # The settling experiments count a plateau as saturated only when it is as flat as a
    # settled level; every other shipped experiment uses the defaults.
    flat = {"saturation_rate_max": 1e-6} if spec.profile.settle is not None else {}
    assert spec.analysis == AnalysisSettings().replace(**flat)
    assert spec.command()["profile"] == spec.profile.to_dict()


def test_shipped_models_are_the_papers_cases():
    no = load_experiment("no-absorber")
    assert no.variant == "no_absorber"
    assert no.profile.levels[0] == 0.5 and no.profile.levels[-1] == 2.0
    assert no.profile.dwell == 4000.0 and no.profile.kick == 0.001
    q1 = load_experiment("absorber-q1")
    assert (q1.params.q, q1.params.beta2, q1.variant) == (1.0, 0.028, "full")
    restab = load_experiment("restabilization")
    assert restab.params == preset("paper-q1022")
    assert restab.profile.to_dict()["type"] == "sweep"
    assert (restab.profile.u_lo, restab.profile.u_hi, restab.profile.step) == (3.0, 10.0, 0.25)


def test_absorber_q1_levels_bracket_the_linear_onset():
    spec = load_experiment("absorber-q1")
    (onset,) = stability_boundaries(spec.params, u_max=12.0)
    assert onset.u == pytest.approx(5.463, abs=1e-3)  # the paper's Figure 5 value
    levels = spec.profile.levels
    assert min(levels) < onset.u < max(levels)
    assert any(u < onset.u for u in levels) and any(u > onset.u for u in levels)


def test_optimal_tuning_takes_q_and_beta2_from_the_theory_optimum():
    spec = load_experiment("optimal-tuning")
    best = optimal_tuning(preset("paper"))
    assert (spec.params.q, spec.params.beta2) == (best.q, best.beta2)
    assert spec.params == preset("paper").replace(q=best.q, beta2=best.beta2)
    # Its first (here only) linear boundary below 12 lies inside the staircase.
    bounds = stability_boundaries(spec.params, u_max=12.0)
    assert bounds[0].u == pytest.approx(best.u, abs=1e-6)
    assert spec.profile.levels[0] < bounds[0].u < spec.profile.levels[-1]


def test_a_users_file_loads_with_every_section(tmp_path):
    spec = load_experiment(_write(tmp_path, GOOD))
    assert spec.name == "mine"
    assert (spec.params.q, spec.params.beta2) == (1.01, 0.03)
    assert spec.analysis == AnalysisSettings(settle_tau=300.0, min_fit_cycles=12)
    assert isinstance(spec.analysis.settle_tau, float)  # ROS declares it a double
    assert (spec.storage, spec.compression) == ("sqlite3", "")
    assert spec.profile.levels == (4.0, 4.5, 5.0, 5.5, 6.0)


def _bad(replace: str, by: str) -> str:
    assert replace in GOOD
    return GOOD.replace(replace, by)


BAD = {
    "unknown top key": (_bad("recording:", "turbulence: {seed: 1}\nrecording:"),
                        r"mine\.yaml: turbulence is not a known key"),
    "unknown model key": (_bad("variant: full", "variant: full\n  Q: 1.0"),
                          r"mine\.yaml: model\.Q is not a known key"),
    "unknown parameter": (_bad("q: 1.01", "qq: 1.01"),
                          r"mine\.yaml: model\.overrides\.qq: unknown parameter 'qq'"),
    "bad parameter value": (_bad("q: 1.01", "q: -1"),
                            r"mine\.yaml: model\.overrides\.q: parameter 'q' = -1\.0 is out of "
                            r"range"),
    "parameter not a number": (_bad("q: 1.01", "q: fast"),
                               r"model\.overrides\.q must be a number, got 'fast'"),
    "unknown preset": (_bad("preset: paper", "preset: paper2"),
                       r"model\.preset must be one of paper, paper-q1022, got 'paper2'"),
    "unknown variant": (_bad("variant: full", "variant: fool"), r"model\.variant must be one of"),
    "bad profile value": (_bad("dwell: 1000", "dwell: -1"),
                          r"mine\.yaml: wind\.profile\.dwell must be > 0 tau, got -1"),
    "unknown profile key": (_bad("dwell: 1000", "dwell: 1000, dwel: 3"),
                            r"mine\.yaml: wind\.profile\.dwel is not a key of a 'staircase'"),
    "bad profile type": (_bad("type: staircase", "type: stairs"),
                         r"wind\.profile\.type must be one of"),
    "no kick": (_bad("kick: 0.001", "kick: 0"), r"wind\.profile\.kick must be non-zero"),
    "endless profile": (_bad("{type: staircase, u_start: 4.0, u_stop: 6.0, step: 0.5, "
                             "dwell: 1000, kick: 0.001}", "{type: constant, u: 4, kick: 0.001}"),
                        r"wind\.profile has type 'constant', which never ends"),
    "bad analysis setting": (_bad("settle_tau: 300", "settle_tau: -5"),
                             r"mine\.yaml: analysis\.settle_tau: analysis setting 'settle_tau' "
                             r"= -5\.0 is out of range"),
    "analysis integer": (_bad("min_fit_cycles: 12", "min_fit_cycles: 12.5"),
                         r"analysis\.min_fit_cycles must be an integer, got 12\.5"),
    "unknown analysis setting": (_bad("settle_tau: 300", "settle: 300"),
                                 r"mine\.yaml: analysis\.settle is not a known key"),
    # Each value is valid alone; together amplitude_quiet > amplitude_off.
    "inconsistent analysis": (_bad("settle_tau: 300",
                                   "amplitude_quiet: 0.02, amplitude_off: 0.015"),
                              r"mine\.yaml: analysis: .*amplitude_quiet < amplitude_off"),
    "bad storage": (_bad("storage: sqlite3", "storage: rosbag"),
                    r"recording\.storage must be one of mcap, sqlite3, got 'rosbag'"),
    "unknown recording key": (_bad("compression: none", "compression: none, split: 3"),
                              r"recording\.split is not a known key"),
    "tuning with q": (_bad("variant: full", "variant: full\n  tuning: optimum"),
                      r"model\.overrides\.q conflicts with model\.tuning = optimum"),
    "missing wind": (GOOD.split("wind:")[0], r"mine\.yaml: wind is required"),
    "empty description": (_bad("description: a user's own experiment", "description: ''"),
                          r"description must be a non-empty string"),
    "duplicate key": (_bad("recording:", "analysis: {}\nrecording:"),
                      r"mine\.yaml: line 9: key 'analysis' appears twice"),
    "not yaml": (_bad("model:", "model: [\n"), r"mine\.yaml: not valid YAML at line"),
    "not a mapping": ("- 1\n- 2\n", r"mine\.yaml: the file must be a mapping"),
}


@pytest.mark.parametrize("case", BAD, ids=list(BAD))
def test_a_bad_file_names_the_key(tmp_path, case):
    text, match = BAD[case]
    path = _write(tmp_path, text)
    with pytest.raises(ExperimentError, match=match):
        load_experiment(path)


def test_unknown_name_and_missing_file():
    with pytest.raises(ExperimentError, match=r"unknown experiment 'nope' \(shipped: "
                                              r"absorber-q1, envelope-clearance, "
                                              r"galloping-branch, hysteresis, "
                                              r"no-absorber"):
        load_experiment("nope")
    with pytest.raises(ExperimentError, match=r"experiment file '/no/such\.yaml' does not exist"):
        load_experiment("/no/such.yaml")


def test_amplitude_thresholds_given_together_are_checked_together(tmp_path):
    """A valid amplitude_off/amplitude_on pair above the default amplitude_on is accepted;
    amplitude_off alone above the default amplitude_on is refused, naming it."""
    pair = tmp_path / "pair.yaml"
    pair.write_text(_bad("settle_tau: 300", "amplitude_off: 0.06, amplitude_on: 0.08"))
    spec = load_experiment(pair)
    assert (spec.analysis.amplitude_off, spec.analysis.amplitude_on) == (0.06, 0.08)
    alone = tmp_path / "alone.yaml"
    alone.write_text(_bad("settle_tau: 300", "amplitude_off: 0.06"))
    with pytest.raises(ExperimentError, match=r"alone\.yaml: analysis\.amplitude_off: "
                                              r".*amplitude_off < amplitude_on"):
        load_experiment(alone)


def test_initial_state_goes_into_the_command_and_bad_ones_name_the_key(tmp_path):
    """wind.initial is validated with its path and sent with the start command."""
    good = GOOD.replace("wind:\n", "wind:\n  initial: {psi: 0.05, w: 0.9}\n")
    spec = load_experiment(_write(tmp_path, good))
    assert spec.initial == (0.05, 0.0, 0.9, 0.0)
    assert spec.command()["initial"] == {"psi": 0.05, "dpsi": 0.0, "w": 0.9, "dw": 0.0}
    bad = GOOD.replace("wind:\n", "wind:\n  initial: {psi: 3}\n")
    with pytest.raises(ExperimentError, match=r"^mine\.yaml: wind\.initial\.psi must be a finite"):
        load_experiment(_write(tmp_path, bad))
