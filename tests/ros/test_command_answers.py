"""Each wind command gets its own answer: ids on commands, answers and progress events."""

import subprocess
import sys

import pytest

from seesaw_ros.launcher import rig_environment

from .rig import running_rig

pytestmark = pytest.mark.ros

FAST = {"simulator": {"q": 1.022}}


def _cli_wind(ns: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "seesaw_ros.cli", "wind", "--namespace", ns,
                           *args], check=False, env=rig_environment(), capture_output=True,
                          text=True, timeout=120)


def test_quick_alternating_good_and_bad_commands_each_get_their_own_answer(tmp_path):
    """A fresh client per command (as the CLI is) gets the answer to its command, although
    the latched history of earlier answers is still arriving when it sends."""
    from seesaw_ros.nodes.client import RigClient

    with running_rig(tmp_path, nodes=("simulator", "wind"), parameters=FAST) as (rig, c):
        for i in range(8):
            good = i % 2 == 0
            u = 0.5 + 0.1 * i if good else 99.0
            with RigClient(rig.namespace, name=f"seesaw_rig_client_{i}") as fresh:
                answer = fresh.send({"action": "start", "name": f"cmd-{i}",
                                     "profile": {"type": "constant", "u": u}})
            assert answer["accepted"] is good, (i, answer)
            if good:
                assert answer["name"] == f"cmd-{i}" and f"U={u:g}" in answer["summary"]
            else:
                assert "must be <= U_MAX" in answer["reason"] and f"cmd-{i}" in answer["command"]
        # The same through the CLI, which prints the answer and exits 0 or 2 by it.
        ok = _cli_wind(rig.namespace, "--name", "cli-good", "constant", "0.25")
        bad = _cli_wind(rig.namespace, "--name", "cli-bad", "constant", "99")
        ok2 = _cli_wind(rig.namespace, "--name", "cli-good2", "constant", "0.3")
        assert ok.returncode == 0 and "accepted: start 'cli-good'" in ok.stdout, ok
        assert bad.returncode == 2 and "U_MAX" in bad.stderr and "accepted" not in bad.stdout
        assert ok2.returncode == 0 and "accepted: start 'cli-good2'" in ok2.stdout, ok2
        # Every answer carries its command's id, and no two commands share one.
        assert c.spin_until(lambda: len(c.status) >= 11, 10.0)
        ids = [a["id"] for a in c.status]
        assert len(ids) == len(set(ids)) == 11


def test_wait_after_a_finished_experiment_waits_for_the_new_run(tmp_path):
    """``wind --wait`` follows its own run, not the levels of the one that finished before."""
    with running_rig(tmp_path, parameters=FAST) as (rig, c):
        first = c.send({"action": "start", "name": "first", "profile": {
            "type": "staircase", "levels": [0.4, 0.6], "dwell": 400}}, timeout=30)
        assert first["accepted"]
        assert c.wait_finished(timeout=60)["event"] == "finished"
        out = _cli_wind(rig.namespace, "--wait", "--name", "second", "staircase", "0.8", "1.2",
                        "--step", "0.2", "--dwell", "400")
        assert out.returncode == 0, out.stderr
        levels = [line.strip() for line in out.stdout.splitlines()
                  if line.startswith("  level")]
        assert [line.split(" (")[0] for line in levels] == [
            "level 1/3: U = 0.8", "level 2/3: U = 1", "level 3/3: U = 1.2"], out.stdout
        assert out.stdout.rstrip().splitlines()[-1].startswith("  finished at tau")
        # The CLI returned on the wind node's 'finished' of the second run.
        assert c.spin_until(lambda: any(a.get("name") == "second" for a in c.status), 10.0)
        second = next(a for a in c.status if a.get("name") == "second")
        assert c.wait_finished(timeout=10.0, command_id=second["id"])["event"] == "finished"


def test_a_burst_of_500_commands_is_answered_in_full_and_in_order(tmp_path):
    """500 starts published back to back: every one is answered (keep-all command topic)."""
    with running_rig(tmp_path, nodes=("simulator", "wind"), parameters=FAST) as (_, c):
        c.wait_for_wind_node()
        c.wait_for_publishers(("wind/status",))
        ids = [c.publish({"action": "start", "name": f"b{i}",
                          "profile": {"type": "constant", "u": 0.001 * i}}) for i in range(500)]
        wanted = set(ids)
        assert c.spin_until(lambda: wanted <= {a.get("id") for a in c.status}, 120.0), (
            f"{len(wanted - {a.get('id') for a in c.status})} of 500 commands unanswered")
        answers = [a for a in c.status if a.get("id") in wanted]
        assert [a["id"] for a in answers] == ids
        assert all(a["accepted"] for a in answers)
