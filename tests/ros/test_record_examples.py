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
    """Provenance and model in custom metadata; state covers the schedule sample by sample."""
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
    rate = example.simulator["sample_rate"]
    # Every sample, no gap: t = k/rate for k = 1 .. rate*end (exact binary fractions).
    np.testing.assert_array_equal(t, np.arange(1, int(end * rate) + 1) / rate)


def test_compare_on_the_example_bags_reproduces_the_live_run(tmp_path):
    """compare recomputes, from each bag's state alone, exactly the analysis the live node
    published while recording it, and the theory verdicts come out as the paper's case says."""
    from seesaw_ros.compare import compare_bags

    bags = [BAGS / e.name for e in EXAMPLES]
    if not all((b / "metadata.yaml").exists() for b in bags):
        pytest.skip("example bags not generated (run `make bags`)")
    doc = compare_bags(bags, out_dir=tmp_path)
    for bag in doc["bags"]:
        assert bag["cross_check"] and all(c["ok"] and c["recorded"] > 0
                                          for c in bag["cross_check"]), bag["cross_check"]
    by_bag = {b["name"]: b for b in doc["bags"]}
    assert by_bag["no-absorber"]["verdict"]["linear"]["status"] == "agrees"
    assert by_bag["no-absorber"]["verdict"]["asymptotic"]["status"] == "agrees"
    assert by_bag["restabilization"]["verdict"]["linear"]["status"] == "agrees"
    assert by_bag["restabilization"]["verdict"]["asymptotic"]["status"] == "disagrees"
    up = sorted(o["u"] for o in doc["onsets"] if o["direction"] == "up" and o["kind"] == "onset"
                and o.get("bag", "restabilization") == "restabilization" and o["u"] > 2)
    assert up == pytest.approx([4.048, 8.507], abs=0.1)
