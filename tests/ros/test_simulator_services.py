"""Simulator services and divergence over real DDS: pause, kick, reset, ERROR diagnostics."""

import pytest

from .rig import running_rig

pytestmark = pytest.mark.ros


def _call(client, srv_type, name, request):
    ns = client.node.get_namespace().rstrip("/")
    cli = client.node.create_client(srv_type, f"{ns}/{name}")
    assert cli.wait_for_service(timeout_sec=10.0)
    fut = cli.call_async(request)
    assert client.spin_until(fut.done, 10.0)
    return fut.result()


def _status(client, pred, timeout=10.0):
    assert client.spin_until(lambda: client.sim_status is not None and pred(client.sim_status),
                             timeout), client.sim_status
    return client.sim_status


def test_pause_kick_reset_and_divergence(tmp_path):
    """Pause stops time, kick is refused after divergence, which reports ERROR, reset recovers."""
    from diagnostic_msgs.msg import DiagnosticArray
    from std_srvs.srv import SetBool, Trigger

    from seesaw_ros.nodes.common import topic_qos

    params = {"simulator": {"variant": "no_absorber", "cn": [-3.0, -5.867], "psi_max": 2.0,
                            "real_time_factor": 2000.0, "initial": "psi=0.01"}}
    with running_rig(tmp_path, nodes=("simulator", "wind"), parameters=params) as (_, c):
        diags = []
        c.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append,
                                   topic_qos("/diagnostics"))
        assert c.send({"action": "start", "profile": {"type": "constant", "u": 0.5}})["accepted"]
        _status(c, lambda s: s["state"] == "running" and s["t"] > 0)
        assert _call(c, SetBool, "simulator/pause", SetBool.Request(data=True)).success
        t_paused = _status(c, lambda s: s["state"] == "paused")["t"]
        c.spin_until(lambda: False, 1.0)
        assert c.sim_status["t"] == t_paused
        assert _call(c, SetBool, "simulator/pause", SetBool.Request(data=False)).success
        assert _call(c, Trigger, "simulator/kick", Trigger.Request()).success
        # A destabilising cubic C_N at U = 3 grows without bound: the run must diverge.
        assert c.send({"action": "start", "profile": {"type": "constant", "u": 3.0}})["accepted"]
        st = _status(c, lambda s: s["state"] == "diverged", timeout=60.0)
        assert c.spin_until(lambda: any(d.status[0].level == b"\x02" and
                                        "seesaw_simulator" in d.status[0].name for d in diags), 5)
        kick = _call(c, Trigger, "simulator/kick", Trigger.Request())
        assert not kick.success and "reset" in kick.message
        assert _call(c, Trigger, "simulator/reset", Trigger.Request()).success
        after = _status(c, lambda s: s["state"] == "running")
        assert after["t"] >= st["t"]  # time keeps running after a reset
