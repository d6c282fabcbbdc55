"""The rig measures the galloping branch: settling plateaus end to end, against continuation."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.compare.load import load_run
from seesaw_ros.experiments import load_experiment
from seesaw_ros.experiments.runner import run_experiment
from seesaw_ros.experiments.spec import spec_from_dict
from seesaw_ros.theory.continuation import limit_cycle_branches

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: Largest relative difference of a saturated amplitude from the continued stable cycle.
REL = 0.01


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Each experiment run once for the module, lazily; with its continued branches."""
    cache: dict[str, tuple[dict, object]] = {}

    def get(name: str):
        if name not in cache:
            spec = load_experiment(name)
            r = run_experiment(spec, out_dir=tmp_path_factory.mktemp(name), timeout=300)
            print(f"\n{name}: {r['wall_seconds']:.1f} s wall end to end, {r['tau_run']:g} of "
                  f"{r['tau']:g} planned tau ("
                  + ", ".join(f"{k} {v:.1f} s" for k, v in r["timings"].items()) + ")")
            cache[name] = (r, limit_cycle_branches(spec.params, u_range=(3.5, 8.0)))
        return cache[name]

    return get


def _check_saturated(r: dict, branches) -> list[dict]:
    saturated = [p for p in r["plateaus"] if p["regime"] == "saturated"]
    for p in saturated:
        stable = branches.stable_amplitudes_at(p["u"])
        assert stable, p
        best = min(stable, key=lambda a: abs(a - p["amplitude"]))
        assert abs(p["amplitude"] / best - 1.0) <= REL, (p["u"], p["leg"], p["amplitude"], best)
    return saturated


def test_galloping_branch_amplitudes_are_on_the_continued_branch(results):
    """Every saturated plateau (32 of 37 in a run) is within 1 % of the stable cycle."""
    r, branches = results("galloping-branch")
    assert set(r["exit_codes"].values()) == {0}
    saturated = _check_saturated(r, branches)
    assert len(saturated) >= 25
    assert {p["u"] for p in saturated} >= {4.5, 5.0, 5.5}
    assert not [o for o in r["onsets"] if o["kind"] == "jump"], r["onsets"]
    assert r["verdict"]["limit_cycle"]["status"] == "agrees", r["verdict"]["limit_cycle"]
    # Levels settled before their longest dwell: the run is shorter than planned.
    assert r["plateaus"][-1]["t1"] <= r["tau_run"] < r["tau"]


def test_hysteresis_collapses_at_the_fold_and_sets_in_at_the_boundary(results):
    """Galloping past 5.953 up to a collapse at the fold, quiet above, onset at 5.953
    on the way down; saturated amplitudes on the branch; compare agrees."""
    r, branches = results("hysteresis")
    assert set(r["exit_codes"].values()) == {0}
    saturated = _check_saturated(r, branches)
    assert any(p["u"] > 6.3 and p["leg"] == "up" for p in saturated)
    (fold,) = branches.folds()
    collapses = [o for o in r["onsets"] if o["kind"] == "collapse"]
    assert len(collapses) == 1 and collapses[0]["direction"] == "up", r["onsets"]
    assert abs(collapses[0]["u"] - fold.u) <= 0.1, (collapses, fold.u)
    onsets = [o for o in r["onsets"] if o["kind"] == "onset" and o["direction"] == "down"]
    assert any(abs(o["u"] - 5.953) <= 0.1 for o in onsets), r["onsets"]
    # The seesaw jumps from rest onto the large cycle there (subcritical Hopf point): the
    # one jump is that onset's, on the falling leg; the collapse is not doubled as a jump.
    (jump,) = [o for o in r["onsets"] if o["kind"] == "jump"]
    assert jump["direction"] == "down" and abs(jump["u"] - 5.953) <= 0.1, r["onsets"]
    assert any(o["u"] == jump["u"] for o in onsets), r["onsets"]
    quiet = [p for p in r["plateaus"] if p["u"] > fold.u + 0.1]
    assert quiet and all(p["amplitude"] < 0.01 for p in quiet)
    assert r["verdict"]["limit_cycle"]["status"] == "agrees", r["verdict"]["limit_cycle"]
    (row,) = r["limit_cycle"]["folds"]
    assert row["agrees"] and row["fold_u"] == pytest.approx(fold.u, abs=1e-6)
    report = Path(r["report"]).read_text(encoding="utf-8")
    assert f"| {row['u']:.4f} | up | {row['u_lo']:g}–{row['u_hi']:g} | {fold.u:.4f} |" in report


SHORT = {
    "description": "three settling levels on the eta7 = 0 branch",
    "model": {"preset": "paper-q1022", "overrides": {"eta7": 0.0}},
    "wind": {"initial": {"psi": 0.30, "w": 5.0, "dw": 4.0},
             "profile": {"type": "staircase", "levels": [5.0, 5.2, 5.4], "dwell": 20000,
                         "kick": 0.001,
                         "settle": {"tol": 3e-6, "window": 600, "every": 200,
                                    "min_dwell": 1000}}},
}


def _psi(tmp: Path, name: str) -> np.ndarray:
    spec = spec_from_dict(SHORT, name=name, source=tmp / f"{name}.yaml")
    r = run_experiment(spec, out_dir=tmp / name, timeout=120)
    assert set(r["exit_codes"].values()) == {0}
    return load_run(Path(r["bag"])).rows


def test_settling_is_deterministic_under_load(tmp_path):
    """Two runs, the second with both cores busy, record bit-identical psi(t) and w(t)."""
    quiet = _psi(tmp_path, "quiet")
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        loaded = _psi(tmp_path, "loaded")
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    assert quiet.shape == loaded.shape
    assert np.array_equal(quiet, loaded)
    # The levels did settle (the run ended before three full dwells).
    assert quiet[-1, 0] < 3 * 20000
