"""The envelope's closed loop through the live rig: analysis/prediction -> wind node."""

import pytest

from seesaw_ros.experiments.clearance import run_envelope
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.wind.profiles import profile_from_dict

from .rig import running_rig

pytestmark = pytest.mark.ros

#: Q = 1.022 (onset 4.048) in 2 % steps from 80 % of it, kicked, in 2 % gusts.
PROFILE = {"type": "envelope", "u_start": 3.24, "u_max": 6.0, "step": 0.081, "dwell": 500,
           "kick": 0.001, "turbulence": {"intensity": 0.02, "time_scale": 10.0, "seed": 5}}


def test_live_envelope_makes_the_pure_core_decisions(tmp_path):
    """Over DDS the wind node stops the envelope where the pure-core loop does, with the
    same predictions bit for bit, below the onset."""
    params = {"simulator": {"q": 1.022}}
    with running_rig(tmp_path, parameters=params) as (_, c):
        answer = c.send({"action": "start", "name": "envelope", "profile": PROFILE}, timeout=30)
        assert answer["accepted"], answer
        done = c.wait_finished(timeout=120.0, command_id=answer["id"])
        c.spin_until(lambda: len(c.plateaus) >= done["levels"], 20.0)
        c.spin_until(lambda: sum(p["type"] == "prediction" for p in c.predictions)
                     >= done["levels"], 20.0)
        decisions = [e for e in c.progress if e.get("event") == "envelope"]
    core = run_envelope(ModelParameters(q=1.022), profile_from_dict(PROFILE))
    live_preds = [p for p in c.predictions if p["type"] == "prediction"]
    assert live_preds == core.predictions
    assert [(d["level"], d["cleared"]) for d in decisions] == \
        [(d.level, d.cleared) for d in core.decisions]
    assert not decisions[-1]["cleared"]
    assert decisions[-1]["status"] == "ok"
    assert done["levels"] == len(c.plateaus) < answer["levels"]
    assert max(p["u"] for p in c.plateaus) == core.highest_u < 4.048
    # The state-matrix prediction, which pairs each state block with its simulator/wind
    # block (bit-equal to the core's, so the live pairing took every block's wind), stops
    # it within 5 % of the onset.
    assert live_preds[-1]["method"] == "state_matrix"
    assert core.highest_u >= 0.95 * 4.048
    # Each prediction is a line of the analysis node's log (written through rcutils without
    # rclpy's caller lookup, nodes.common.log_info), with its wind and number.
    lines = [ln for ln in (tmp_path / "logs" / "analysis.log").read_text().splitlines()
             if "prediction after U = " in ln]
    assert len(lines) == len(live_preds)
    assert lines[-1].startswith("[INFO]")
    assert lines[-1].endswith(f"after U = {live_preds[-1]['after_u']:g}: ok, critical U = "
                              f"{live_preds[-1]['predicted_u']:.4f} (state_matrix)")
