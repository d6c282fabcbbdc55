"""A diverged simulator refuses new experiments until reset; after it the analysis starts afresh."""

import pytest

from .rig import running_rig

pytestmark = pytest.mark.ros

#: A destabilising cubic C_N: at U = 3 the oscillation grows without bound (from psi =
#: 0.01 it passes psi_max = 2 at tau = 2308.75, computed offline), at U = 0.5 it decays.
DIVERGING = {"simulator": {"variant": "no_absorber", "cn": [-3.0, -5.867], "psi_max": 2.0,
                           "initial": "psi=0.01"},
             # Below the simulator's psi_max, so the analysis sees the divergence too.
             "analysis": {"psi_bound": 1.5}}
#: Diverges on the first level; after a reset the rest of it is too short to diverge again,
#: and the schedule goes on without an end of schedule (no end marker) in between.
STAIRS = {"type": "staircase", "levels": [3.0, 0.5], "dwell": 3500}


def test_start_is_refused_while_diverged_and_analysis_recovers_after_reset(tmp_path):
    from diagnostic_msgs.msg import DiagnosticArray
    from std_srvs.srv import Trigger

    from seesaw_ros.analysis import OnsetState
    from seesaw_ros.nodes.common import topic_qos

    diverged = float(list(OnsetState).index(OnsetState.DIVERGED))
    with running_rig(tmp_path, parameters=DIVERGING) as (rig, c):
        ns = rig.namespace.rstrip("/")
        wind_seen: list[str] = []  # the simulator state in each wind diagnostics
        c.node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: wind_seen.extend(
            kv.value for s in m.status if s.name == f"{ns}/seesaw_wind"
            for kv in s.values if kv.key == "simulator"), topic_qos("/diagnostics"))

        def wind_node_sees(diverged: bool) -> bool:
            """Wait for a wind heartbeat saying it saw the simulator diverged (or not)."""
            n = len(wind_seen)
            return c.spin_until(lambda: len(wind_seen) > n and (
                wind_seen[-1] == "diverged") == diverged, 10.0)

        assert c.send({"action": "start", "profile": STAIRS})["accepted"]
        assert c.spin_until(lambda: (c.sim_status or {}).get("state") == "diverged", 60.0)
        assert c.spin_until(lambda: (c.estimate or {}).get("state") == diverged, 20.0), c.estimate
        assert wind_node_sees(diverged=True), wind_seen[-3:]
        refused = c.send({"action": "start", "name": "again",
                          "profile": {"type": "constant", "u": 0.5}})
        assert refused["accepted"] is False
        assert "diverged at tau" in refused["reason"] and "simulator/reset" in refused["reason"]
        cli = c.node.create_client(Trigger, f"{ns}/simulator/reset")
        assert cli.wait_for_service(timeout_sec=10.0)
        fut = cli.call_async(Trigger.Request())
        assert c.spin_until(fut.done, 10.0) and fut.result().success
        assert c.spin_until(lambda: c.sim_status["state"] != "diverged", 10.0)
        # The analysis closed the diverged run on the reset's end marker and analyzes the
        # rest of the staircase as a new run: its estimates no longer say 'diverged'.
        t_reset = c.sim_status["t"]
        assert c.spin_until(lambda: c.estimate["t"] > t_reset + 100, 30.0), c.estimate
        assert c.estimate["state"] != diverged, c.estimate
        # The wind node learns of the reset from the simulator's next status, which travels
        # on another topic than a command; once it has, a start is taken again.
        assert wind_node_sees(diverged=False), wind_seen[-3:]
        accepted = c.send({"action": "start", "name": "after-reset",
                           "profile": {"type": "constant", "u": 0.5}})
        assert accepted["accepted"], accepted
