"""The example bags under ``bags/`` (``make bags``): complete state, provenance, metadata."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.bag import export_state, open_bag
from seesaw_ros.cli.bag import EXAMPLE_NAMESPACE, EXAMPLES

BAGS = Path(__file__).resolve().parents[2] / "bags"


@pytest.mark.parametrize("example", EXAMPLES, ids=[e.name for e in EXAMPLES])
def test_example_bag_metadata_and_every_sample(example, tmp_path):
    """Provenance and model in custom metadata; state covers the schedule at 8 samples/tau."""
    bag = BAGS / example.name
    if not (bag / "metadata.yaml").exists():
        pytest.skip(f"{bag} not generated (run `make bags`)")
    with open_bag(bag) as b:
        custom = b.custom_metadata
        storage = {f.suffix for f in b.files}
    assert storage == {".mcap"}
    assert custom["seesaw/command"].startswith("seesaw-rig bag make-examples")
    assert custom["seesaw/recorder_version"] == json.loads(custom["seesaw/version"])
    assert custom["seesaw/namespace"] == EXAMPLE_NAMESPACE
    params = json.loads(custom["seesaw/params"])
    if "preset" in example.simulator:
        assert params["q"] == 1.022
    else:
        assert json.loads(custom["seesaw/variant"]) == example.simulator["variant"]
    schedule = json.loads(custom["seesaw/wind_schedule"])
    end = schedule["times"][-1]
    result = export_state(bag, f"{EXAMPLE_NAMESPACE}/state", out=tmp_path / "s.npz", fmt="npz")
    with np.load(result.path) as z:
        t = z["t"]
    # Every sample, no gap: t = k/8 for k = 1 .. 8*end (exact binary fractions).
    np.testing.assert_array_equal(t, np.arange(1, int(end * 8) + 1) / 8.0)
