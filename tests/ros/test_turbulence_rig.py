"""Turbulent wind on the live rig: the same seed records the same psi(t), and the bag says so."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.bag import open_bag

from .rig import running_rig, samples

pytestmark = pytest.mark.ros

TURB = {"intensity": 0.05, "time_scale": 5.0, "seed": 42, "buffeting": {"intensity": 0.05}}
#: No kick: the gusts alone move the seesaw out of its rest state.
PROFILE = {"type": "staircase", "levels": [5.0, 5.5], "dwell": 600, "kick": 0.0,
           "turbulence": TURB}


def test_same_seed_gives_bit_identical_psi_and_the_bag_records_the_seed(tmp_path: Path) -> None:
    """The experiment twice on one rig, each from rest: identical rows from each start.

    Each run counts its gusts from its own start, which lies wherever the rolling horizon
    was (so the state blocks are cut differently); the bag lists both, with their origins.
    """
    bag = tmp_path / "bag"
    runs = []
    with running_rig(tmp_path, nodes=("recorder", "simulator", "wind"), collect_state=True,
                     parameters={"recorder": {"output": str(bag)},
                                 "simulator": {"q": 1.0, "beta2": 0.028}}) as (_, c):
        assert c.spin_until(lambda: c.node.count_subscribers("state") >= 2, 20.0)
        for _ in range(2):
            answer = c.send({"action": "start", "name": "gusty", "profile": PROFILE,
                             "initial": {"psi": 0.0}}, timeout=30)
            assert answer["accepted"], answer
            c.wait_finished(timeout=120, command_id=answer["id"])
            t0, n = answer["t"], round((answer["end"] - answer["t"]) * 8)
            c.spin_until(lambda t0=t0, n=n: np.count_nonzero(samples(c)[:, 0] > t0) >= n, 20.0)
            rows = samples(c)
            runs.append((t0, rows[rows[:, 0] > t0][:n]))
    (t_a, a), (t_b, b) = runs
    assert t_b > t_a and a.shape == b.shape == (1200 * 8, 6)
    assert np.array_equal(a[:, 1:], b[:, 1:]) and np.array_equal(a[:, 0] - t_a, b[:, 0] - t_b)
    assert np.abs(a[:, 1]).max() > 1e-4
    with open_bag(bag) as reader:
        record = json.loads(reader.custom_metadata["seesaw/turbulence"])
    assert [(r["spec"]["seed"], r["origin"]) for r in record["experiments"]] == [
        (42, t_a), (42, t_b)]
    assert record["experiments"][0]["time_scales"][0][1] == 5.0
    assert "von_karman" in record["spectrum"]
