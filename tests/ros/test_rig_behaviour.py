"""The live rig's behaviour: determinism, rejection of bad input, clean start and stop."""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from seesaw_ros.launcher import rig_environment
from seesaw_ros.testing.processes import alive, child_pids

from .rig import namespace, run_experiment, running_rig, samples

pytestmark = pytest.mark.ros

SWEEP = {"type": "sweep", "u_lo": 3.0, "u_hi": 6.0, "step": 0.5, "dwell": 1000, "kick": 0.001}


def test_two_identical_runs_record_identical_state(tmp_path):
    """The same experiment twice gives bit-identical state samples, whatever the timing."""
    runs = []
    for i in range(2):
        params = {"simulator": {"q": 1.022, "batch_size": 4096 * (i + 1)}}
        with running_rig(tmp_path / str(i), parameters=params, collect_state=True) as (_, c):
            answer = run_experiment(c, SWEEP)
            # The last state blocks may land after 'finished' (another topic).
            n = int(answer["end"]) * 8
            c.spin_until(lambda c=c, n=n: len(samples(c)) >= n, 20.0)
            runs.append(samples(c))
    assert runs[0].shape == (n, 6)
    assert np.array_equal(runs[0], runs[1])


def _set_parameter(client, node: str, name: str, value: float):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    ns = client.node.get_namespace().rstrip("/")
    cli = client.node.create_client(SetParameters, f"{ns}/{node}/set_parameters")
    assert cli.wait_for_service(timeout_sec=10.0)
    req = SetParameters.Request(parameters=[Parameter(
        name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
    fut = cli.call_async(req)
    client.spin_until(fut.done, 10.0)
    return fut.result().results[0]


def test_bad_commands_and_parameters_are_rejected_while_the_experiment_runs(tmp_path):
    """Malformed, unknown, NaN and absurd commands and bad parameters change nothing."""
    params = {"simulator": {"q": 1.022, "real_time_factor": 20000.0}}
    with running_rig(tmp_path, parameters=params) as (_, c):
        answer = c.send({"action": "start", "name": "keep", "profile": SWEEP}, timeout=30)
        assert answer["accepted"]
        bad = ['{"action": "start", "profile": ', '[1, 2]',
               '{"action": "start", "profile": {"type": "constant", "u": NaN}}',
               '{"action": "start", "profile": {"type": "constant", "u": -1}}',
               '{"action": "start", "profile": {"type": "constant", "u": 1e6}}',
               '{"action": "start", "colour": "red", "profile": {"type": "constant", "u": 1}}',
               '{"action": "start", "profile": {"type": "staircase", "levels": [1.0],'
               ' "dwell": 1e12}}']
        for text in bad:
            reply = c.send(text, timeout=10)
            assert reply["accepted"] is False and reply["reason"], reply
        assert _set_parameter(c, "seesaw_simulator", "beta2", -0.5).successful is False
        res = _set_parameter(c, "seesaw_simulator", "eps", float("nan"))
        assert res.successful is False and "eps" in res.reason
        assert _set_parameter(c, "seesaw_analysis", "amplitude_on", -1.0).successful is False
        end = c.wait_finished(timeout=120)
        assert end["event"] == "finished" and end["name"] == "keep"
        assert not [p for p in c.progress if p["event"] in ("replaced", "stopped")]
        # 'finished' follows the simulator's idle status, but this client may run the
        # progress callback first when both are ready in the same wake-up.
        assert c.spin_until(lambda: c.sim_status["state"] == "idle", 5.0), c.sim_status
        assert c.sim_status["params"]["beta2"] == 0.028


def test_bad_startup_parameter_exits_nonzero_with_a_reason():
    """A node given an invalid parameter exits 2 and says which parameter and why."""
    env = rig_environment()
    out = subprocess.run([sys.executable, "-m", "seesaw_ros.nodes.simulator", "--ros-args",
                          "-r", f"__ns:={namespace()}", "-p", "beta2:=-1.0"],
                         env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert "'beta2' = -1.0 is out of range" in out.stderr


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_up_stops_every_child(sig):
    """``seesaw-rig up`` starts three node processes; SIGINT or SIGTERM leaves none behind
    (and whatever is left when the test fails is killed by PID; SIGHUP and a background
    start are in test_signals.py)."""
    env = rig_environment()
    proc = subprocess.Popen([sys.executable, "-m", "seesaw_ros.cli", "up", "--namespace",
                             namespace()], env=env, stdout=subprocess.PIPE, text=True)
    kids: list[int] = []
    try:
        line = proc.stdout.readline()
        assert "rig up" in line and "LOCALHOST" in line
        kids = child_pids(proc.pid)
        assert len(kids) == 3
        time.sleep(2.0)
        proc.send_signal(sig)
        assert proc.wait(timeout=30) == 0
        assert "rig down" in proc.stdout.read()
        for pid in kids:
            assert not alive(pid)  # gone, or a zombie
    finally:
        for pid in kids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
        proc.communicate(timeout=30)


def test_wind_and_status_commands(tmp_path):
    """``seesaw-rig wind --wait`` drives an experiment; ``status`` reports the rig."""
    env = rig_environment()
    with running_rig(tmp_path) as (rig, _):
        ns = rig.namespace
        out = subprocess.run([sys.executable, "-m", "seesaw_ros.cli", "wind", "--namespace", ns,
                              "--wait", "--kick", "0.001", "staircase", "0.5", "1.5",
                              "--step", "0.5", "--dwell", "500"],
                             env=env, capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        assert "level 3/3: U = 1.5 (up)" in out.stdout and "finished" in out.stdout
        st = subprocess.run([sys.executable, "-m", "seesaw_ros.cli", "status", "--namespace", ns,
                             "--json"], env=env, capture_output=True, text=True, timeout=60)
        assert st.returncode == 0, st.stderr
        report = json.loads(st.stdout)
        assert {n.rsplit("/", 1)[1] for n in report["nodes"]} == {
            "seesaw_simulator", "seesaw_wind", "seesaw_analysis"}
        assert report["simulator"]["state"] == "idle"
        assert report["simulator"]["u"] == 1.5
        bad = subprocess.run([sys.executable, "-m", "seesaw_ros.cli", "wind", "--namespace", ns,
                              "constant", "-- -3"], env=env, capture_output=True, text=True,
                             timeout=60)
        assert bad.returncode != 0


def test_a_command_after_an_open_ended_wind_starts_on_time_with_its_kick(tmp_path):
    """A staircase sent while a constant wind runs starts at its reported time, kick included."""
    params = {"simulator": {"variant": "no_absorber"}}
    with running_rig(tmp_path, parameters=params, collect_state=True) as (_, c):
        assert c.send({"action": "start", "profile": {"type": "constant", "u": 0.5}})["accepted"]
        assert c.spin_until(lambda: len(samples(c)) > 80000, 30.0)  # well past 10^4 tau
        answer = c.send({"action": "start", "profile": {
            "type": "staircase", "levels": [1.5], "dwell": 500, "kick": 0.01}})
        assert answer["accepted"]
        t0 = answer["t"]
        c.wait_finished(timeout=60)
        # 'finished' and the state blocks travel on different topics: on a loaded machine
        # the last blocks can still be on their way, so wait for the sample at the end.
        c.spin_until(lambda: samples(c)[-1, 0] >= t0 + 500.0 - 1e-9, 20.0)
        rows = samples(c)
        assert np.all(np.diff(rows[:, 0]) > 0)
        before, after = rows[rows[:, 0] < t0], rows[rows[:, 0] >= t0]
        assert np.all(before[:, 5] == 0.5) and np.all(after[:, 5] == 1.5)
        assert after[-1, 0] == pytest.approx(t0 + 500.0, abs=1e-9)
        # The kick acts at t0: the sample stamped t0 closes the interval before it, the next
        # one carries psi' ~ 0.01 (the state was exactly at rest until then).
        assert np.all(before[:, 1:5] == 0.0) and np.all(after[0, 1:5] == 0.0)
        assert after[1, 2] == pytest.approx(0.01, rel=0.01)


def test_client_waits_for_dds_matches_of_the_topics_it_follows(tmp_path):
    """wait_for_publishers returns once DDS matched each named subscription, and names the
    topics no node publishes (here no analysis node runs) when it gives up."""
    from seesaw_ros.nodes.client import RigClientError

    with running_rig(tmp_path, nodes=("wind",)) as (_, c):
        c.wait_for_publishers(("wind/status", "wind/progress"), timeout=20.0)
        assert c._subs["wind/progress"].get_publisher_count() == 1
        with pytest.raises(RigClientError, match=r"analysis/plateaus"):
            c.wait_for_publishers(("wind/progress", "analysis/plateaus"), timeout=1.0)
        with pytest.raises(RigClientError, match=r"does not subscribe to \['state'\]"):
            c.wait_for_publishers(("state",), timeout=1.0)
