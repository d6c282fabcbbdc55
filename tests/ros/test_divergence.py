"""A diverged simulator refuses new experiments until reset; after it the analysis starts afresh."""

import pytest

from .rig import running_rig

pytestmark = pytest.mark.ros

#: A destabilising cubic C_N: at U = 3 the oscillation grows without bound.
DIVERGING = {"simulator": {"variant": "no_absorber", "cn": [-3.0, -5.867], "psi_max": 2.0,
                           "initial": "psi=0.01"},
             # Below the simulator's psi_max, so the analysis sees the divergence too.
             "analysis": {"psi_bound": 1.5}}


def test_start_is_refused_while_diverged_and_analysis_recovers_after_reset(tmp_path):
    from std_srvs.srv import Trigger

    from seesaw_ros.analysis import OnsetState

    diverged = float(list(OnsetState).index(OnsetState.DIVERGED))
    with running_rig(tmp_path, parameters=DIVERGING) as (rig, c):
        assert c.send({"action": "start", "profile": {"type": "constant", "u": 3.0}})["accepted"]
        assert c.spin_until(lambda: (c.sim_status or {}).get("state") == "diverged", 60.0)
        assert c.spin_until(lambda: (c.estimate or {}).get("state") == diverged, 20.0), c.estimate
        refused = c.send({"action": "start", "name": "again",
                          "profile": {"type": "constant", "u": 0.5}})
        assert refused["accepted"] is False
        assert "diverged at tau" in refused["reason"] and "simulator/reset" in refused["reason"]
        # A stop is still taken: hold U = 0.5, where the seesaw is stable.
        assert c.send({"action": "stop", "u": 0.5})["accepted"]
        ns = rig.namespace.rstrip("/")
        cli = c.node.create_client(Trigger, f"{ns}/simulator/reset")
        assert cli.wait_for_service(timeout_sec=10.0)
        fut = cli.call_async(Trigger.Request())
        assert c.spin_until(fut.done, 10.0) and fut.result().success
        assert c.spin_until(lambda: c.sim_status["state"] != "diverged", 10.0)
        # The analysis closed the diverged run on the reset's end marker and analyzes the
        # new one: its estimates no longer say 'diverged'.
        t_reset = c.sim_status["t"]
        assert c.spin_until(lambda: c.estimate["t"] > t_reset + 100, 30.0), c.estimate
        assert c.estimate["state"] != diverged
        accepted = c.send({"action": "start", "name": "after-reset",
                           "profile": {"type": "constant", "u": 0.5}})
        assert accepted["accepted"], accepted
