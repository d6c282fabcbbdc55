"""Parameters through ROS's own services, and ``seesaw-rig status``, on one live rig.

The rig is started by ``seesaw-rig up --set Q:=1.3 --set real_time_factor:=500`` (an alias
and an integer for a double, both once broken) and shared by the tests of this module.
"""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time

import pytest

from seesaw_ros.launcher import rig_environment
from seesaw_ros.node_parameters import NODE_NAMES, RCLPY_PARAMETERS, specs
from tests.ros.rig import namespace

pytestmark = pytest.mark.ros

UP_SETS = ("Q:=1.3", "real_time_factor:=500", "amplitude_on=0.06")


def _cli(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "seesaw_ros.cli", *args], env=rig_environment(),
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """``seesaw-rig up`` with the three default nodes: (namespace, its stdout so far)."""
    tmp = tmp_path_factory.mktemp("up")
    ns = namespace()
    out = tmp / "up.out"
    cmd = [sys.executable, "-m", "seesaw_ros.cli", "up", "--namespace", ns,
           "--log-dir", str(tmp / "logs")]
    for item in UP_SETS:
        cmd += ["--set", item]
    with open(out, "w", encoding="utf-8") as f:
        up = subprocess.Popen(cmd, env=rig_environment(), stdout=f, stderr=subprocess.STDOUT,
                              stdin=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60.0
        while "simulator:" not in out.read_text() and up.poll() is None:
            assert time.monotonic() < deadline, out.read_text()
            time.sleep(0.1)
        assert up.poll() is None, out.read_text()
        yield ns, out
    finally:
        if up.poll() is None:
            up.send_signal(signal.SIGINT)
        try:
            up.wait(timeout=60)
        except subprocess.TimeoutExpired:
            up.kill()
            up.wait()
    assert up.returncode == 0, out.read_text()


def _call(client, node: str, srv_type, name: str, request):
    ns = client.node.get_namespace().rstrip("/")
    cli = client.node.create_client(srv_type, f"{ns}/{node}/{name}")
    try:
        assert cli.wait_for_service(timeout_sec=20.0), f"{node}/{name}"
        fut = cli.call_async(request)
        assert client.spin_until(fut.done, 20.0), f"{node}/{name} did not answer"
        return fut.result()
    finally:
        client.node.destroy_client(cli)


def _value(msg):
    from rclpy.parameter import parameter_value_to_python

    return msg.type, parameter_value_to_python(msg)


def _set(client, node: str, name: str, value):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    return _call(client, node, SetParameters, "set_parameters", req).results[0]


def _get(client, node: str, *names: str):
    from rcl_interfaces.srv import GetParameters

    res = _call(client, node, GetParameters, "get_parameters", GetParameters.Request(names=names))
    return [_value(v) for v in res.values]


def test_parameters_are_declared_described_enforced_and_aliases_work(rig):
    """Read back through the ROS parameter services: values given by alias and as integer,
    descriptors with descriptions and ranges, refusals of out-of-range and read-only values,
    and aliases and integers in set requests too."""
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import DescribeParameters, ListParameters

    from seesaw_ros.nodes.client import RigClient

    ns, out = rig
    echo = out.read_text()
    assert "q=1.3" in echo and "real_time_factor=500.0" in echo, echo
    assert "analysis: amplitude_on=0.06" in echo and "wind: defaults" in echo, echo
    double = ParameterType.PARAMETER_DOUBLE
    with RigClient(ns) as c:
        for short in ("simulator", "wind", "analysis"):
            names = _call(c, NODE_NAMES[short], ListParameters, "list_parameters",
                          ListParameters.Request()).result.names
            assert set(names) - set(RCLPY_PARAMETERS) == set(specs(short)), short
        sim = NODE_NAMES["simulator"]
        assert _get(c, sim, "q", "real_time_factor") == [(double, 1.3), (double, 500.0)]
        assert _get(c, NODE_NAMES["analysis"], "amplitude_on") == [(double, 0.06)]

        desc = _call(c, sim, DescribeParameters, "describe_parameters",
                     DescribeParameters.Request(names=["q", "sample_rate", "batch_size"]))
        q, rate, batch = desc.descriptors
        assert q.description.startswith("model: absorber tuning Q") and not q.read_only
        assert (q.floating_point_range[0].from_value, q.floating_point_range[0].to_value) == (
            0.0, math.inf)
        assert "> 0" in q.additional_constraints and "alias: Q" in q.additional_constraints
        assert rate.read_only and rate.type == double
        assert (batch.integer_range[0].from_value, batch.integer_range[0].to_value) == (
            1, 1_000_000)

        refused = {"batch_size": 0, "sample_rate": 4.0, "q": 0.0, "variant": "ful"}
        reasons = {k: _set(c, sim, k, v) for k, v in refused.items()}
        assert not any(r.successful for r in reasons.values()), reasons
        assert "out of range" in reasons["batch_size"].reason
        assert "read-only" in reasons["sample_rate"].reason
        assert "'q' = 0.0 is out of range (allowed: Q > 0)" in reasons["q"].reason
        assert "'ful'" in reasons["variant"].reason and "full" in reasons["variant"].reason
        assert not _set(c, NODE_NAMES["wind"], "lookahead_min", 5.0).successful
        assert _get(c, sim, "batch_size", "sample_rate") == [
            (ParameterType.PARAMETER_INTEGER, 8192), (double, 8.0)]

        assert _set(c, sim, "Q", 1.25).successful
        assert _set(c, sim, "real_time_factor", 400).successful
        assert _get(c, sim, "q", "real_time_factor") == [(double, 1.25), (double, 400.0)]
        assert c.spin_until(lambda: (c.sim_status or {}).get("params", {}).get("q") == 1.25,
                            10.0), c.sim_status
        assert c.sim_status["real_time_factor"] == 400.0


def test_status_reads_as_lines_or_json_and_follows_until_ctrl_c(rig):
    """``status`` shows rig nodes only (not itself) and readable event lines; a start on an
    idle rig does not claim to replace one; ``--follow --json`` appends one JSON report per
    update and ends cleanly on SIGINT."""
    from seesaw_ros.nodes.client import RigClient

    ns, _ = rig
    with RigClient(ns) as c:
        assert _set(c, NODE_NAMES["simulator"], "real_time_factor", 0).successful
        c.wait_for_simulator_ready()
        first = c.send({"action": "start", "profile": {"type": "constant", "u": 0.8}})
        assert first["accepted"] and "replaces" not in first["summary"], first
        second = c.send({"action": "start", "profile": {
            "type": "staircase", "levels": [0.8, 1.6], "dwell": 1500, "kick": 0.01}})
        assert second["summary"].endswith("(replaces a running experiment)"), second
        c.wait_finished(timeout=60.0)
        assert c.spin_until(lambda: any(e.get("type") == "boundary" for e in c.events), 20.0)

        text = _cli("status", "--namespace", ns)
        assert text.returncode == 0, text.stderr
        events = [ln for ln in text.stdout.splitlines() if ln.startswith("  event: ")]
        assert events and not any("{" in ln for ln in events), text.stdout
        assert any(" boundary U = " in ln and "(up leg, bracket 0.8..1.6" in ln
                   for ln in events), text.stdout
        assert "seesaw_rig_status" not in text.stdout
        assert text.stdout.startswith(f"rig {ns}: nodes {ns}/seesaw_analysis, "
                                      f"{ns}/seesaw_simulator, {ns}/seesaw_wind\n")

        follow = subprocess.Popen(
            [sys.executable, "-m", "seesaw_ros.cli", "status", "--namespace", ns, "--follow",
             "--json", "--interval", "0.2"], env=rig_environment(), stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True)
        try:
            reports = []
            deadline = time.monotonic() + 60.0
            while len(reports) < 2 and time.monotonic() < deadline:
                line = follow.stdout.readline()
                if not line:
                    break
                reports.append(json.loads(line))
            follow.send_signal(signal.SIGINT)
            _, err = follow.communicate(timeout=30)
        finally:
            if follow.poll() is None:
                follow.kill()
                follow.communicate()
    assert follow.returncode == 0 and "Traceback" not in err, err
    assert len(reports) == 2, reports
    rig_nodes = {f"{ns}/{n}" for n in ("seesaw_simulator", "seesaw_wind", "seesaw_analysis")}
    for report in reports:
        assert set(report["nodes"]) == rig_nodes
        assert not any("seesaw_rig_status" in n for n in report["other_nodes"])
        assert any(e["type"] == "boundary" for e in report["events"])
    assert f"{ns}/seesaw_rig_client" in reports[-1]["other_nodes"], reports[-1]


@pytest.fixture
def context():
    """An rclpy context of this test's own (localhost discovery, the run's domain)."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=[])
    try:
        yield ctx
    finally:
        rclpy.shutdown(context=ctx)


def _node(context, short: str, **overrides):
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    return Node(NODE_NAMES[short], namespace=namespace(), context=context,
                parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])


def test_overrides_resolve_aliases_and_integers_and_refuse_stray_names(context):
    """In a node: an alias and an integer override become the parameter and a double; a
    name no rig node has fails after the node is built (its own declarations count), one
    of another node's (a ``/**`` params file) passes."""
    from seesaw_ros.errors import ParameterError
    from seesaw_ros.nodes.parameters import check_overrides, declare_node_parameters

    node = _node(context, "simulator", Q=1.3, real_time_factor=500, c3=4, lookahead_min=3.0)
    try:
        values = declare_node_parameters(node, "simulator")
        assert (values["q"], values["real_time_factor"], values["cn"]) == (1.3, 500.0, [-3.0, 4.0])
        assert type(values["real_time_factor"]) is float
        assert node.get_parameter("q").value == 1.3 and not node.has_parameter("Q")
        check_overrides(node)
    finally:
        node.destroy_node()
    node = _node(context, "wind", lookahed_min=3.0, extra=1)
    try:
        declare_node_parameters(node, "wind")
        node.declare_parameter("extra", 0)
        with pytest.raises(ParameterError, match=r"'lookahed_min' of the wind node \(did you "
                                                 r"mean 'lookahead_min'"):
            check_overrides(node)
    finally:
        node.destroy_node()
