"""Arguments reach the nodes exactly as given, through ``seesaw-rig up`` and real DDS.

Before, string parameters were passed as unquoted YAML: ``--record 'runs/x #1'`` recorded
into ``runs/x``, and every JSON object given to ``--experiment`` killed the wind node.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

from seesaw_ros.cli.bag import _recorded_json
from tests.ros.rig import namespace

#: Spaces, '#', ':', both quotes, braces, brackets and non-ASCII in one name.
HOSTILE = "runs/x #1: 'q' \"d\" {b} [é]"


def test_up_passes_json_experiment_record_path_and_typed_set_verbatim(tmp_path):
    """``up --experiment JSON --record PATH --set Q:=1.022 --set real_time_factor:=0``.

    The experiment runs under its exact name, the bag lands at exactly PATH, and the
    simulator takes the alias Q and an integer for its double parameter.
    """
    from seesaw_ros.nodes.client import RigClient

    ns = namespace()
    name = "é #1: {x} 'q' [a, b]"
    command = {"action": "start", "name": name,
               "profile": {"type": "staircase", "u_start": 0.6, "u_stop": 1.0, "step": 0.4,
                           "dwell": 300, "kick": 0.001}}
    bag = tmp_path / HOSTILE
    cmd = [sys.executable, "-m", "seesaw_ros.cli", "up", "--namespace", ns,
           "--set", "Q:=1.022", "--set", "real_time_factor:=0",
           "--experiment", json.dumps(command, ensure_ascii=False),
           "--record", str(bag), "--log-dir", str(tmp_path / "logs")]
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    up = subprocess.Popen(cmd, env=env, cwd=tmp_path, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)
    try:
        with RigClient(ns) as client:
            finished = client.spin_until(
                lambda: any(p.get("event") == "finished" for p in client.progress)
                or up.poll() is not None, 90.0)
            assert up.poll() is None, up.communicate()
            assert finished, client.progress
    finally:
        if up.poll() is None:
            up.send_signal(signal.SIGINT)
        try:
            out, err = up.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            up.kill()
            out, err = up.communicate()
    assert up.returncode == 0, (out, err)
    assert (bag / "metadata.yaml").is_file(), sorted(p.name for p in tmp_path.rglob("*"))
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == [bag.name]
    started = [p for p in _recorded_json(str(bag), "wind/progress")
               if p.get("event") == "started"]
    assert [p["name"] for p in started] == [name]
    params = [s["params"] for s in _recorded_json(str(bag), "simulator/status")]
    assert params and all(p["q"] == 1.022 for p in params)

