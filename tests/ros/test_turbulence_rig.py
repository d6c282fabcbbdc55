"""Turbulent wind on the live rig: the same seed records the same psi(t), and the bag says so."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.bag import open_bag
from seesaw_ros.compare.load import load_run
from seesaw_ros.experiments.runner import run_experiment
from seesaw_ros.experiments.spec import spec_from_dict

from .rig import run_experiment as rig_experiment
from .rig import running_rig, samples

pytestmark = pytest.mark.ros

TURB = {"intensity": 0.05, "time_scale": 5.0, "seed": 42, "buffeting": {"intensity": 0.05}}
#: No kick: the gusts alone move the seesaw out of its rest state.
GUSTY = {"description": "two levels in 5 % von Karman gusts with buffeting, no kick",
         "model": {"preset": "paper", "overrides": {"q": 1.0, "beta2": 0.028}},
         "wind": {"profile": {"type": "staircase", "levels": [5.0, 5.5], "dwell": 600,
                              "kick": 0.0, "turbulence": TURB}}}


def test_same_seed_gives_bit_identical_psi_and_the_bag_records_the_seed(tmp_path: Path) -> None:
    """A recorded run and a live one with another block size give identical state rows."""
    spec = spec_from_dict(GUSTY, name="gusty", source=tmp_path / "gusty.yaml")
    r = run_experiment(spec, out_dir=tmp_path / "run", timeout=120)
    assert set(r["exit_codes"].values()) == {0}
    recorded = load_run(Path(r["bag"])).rows
    params = {"simulator": {"q": 1.0, "beta2": 0.028, "batch_size": 333}}
    with running_rig(tmp_path / "live", parameters=params, collect_state=True) as (_, c):
        answer = rig_experiment(c, spec.command()["profile"])
        n = int(answer["end"]) * 8
        c.spin_until(lambda: len(samples(c)) >= n, 20.0)
        live = samples(c)
    assert recorded.shape == live.shape == (1200 * 8, 6)
    assert np.array_equal(recorded, live)
    assert np.abs(live[:, 1]).max() > 1e-4
    with open_bag(Path(r["bag"])) as bag:
        record = json.loads(bag.custom_metadata["seesaw/turbulence"])
    (run,) = record["experiments"]
    assert run["spec"]["seed"] == 42 and run["time_scales"][0][1] == 5.0
    assert "von_karman" in record["spectrum"]
