"""Recorder and replay on the live rig: zero loss, metadata, replay equivalence, bag CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from seesaw_ros.cli import main as cli_main
from seesaw_ros.distro import running_distro

from .rig import STAIRCASE, run_experiment, running_rig

pytestmark = pytest.mark.ros

@pytest.fixture(scope="module")
def live(tmp_path_factory):
    """One recorded live run: (tmp dir, bag dir, last simulator status, events, plateaus)."""
    tmp = tmp_path_factory.mktemp("live")
    bag = tmp / "bag"
    with running_rig(tmp, nodes=("recorder", "simulator", "wind", "analysis"),
                     parameters={"recorder": {"output": str(bag)},
                                 "simulator": {"variant": "no_absorber"}}) as (_, c):
        recorder = c.recorder
        # The recorder must have matched the state publisher before any state flows.
        assert c.spin_until(lambda: c.node.count_subscribers("state") >= 2, 20.0)
        run_experiment(c, STAIRCASE)
        status = c.wait_for_final_counts()
        events, plateaus = list(c.events), list(c.plateaus)
        sent = status["sent"]["state"]
        assert c.spin_until(lambda: recorder and recorder[-1]["received"]["state"] >= sent, 10.0)
        received = recorder[-1]["received"]
    assert received["state"] == sent, (received, status["sent"])
    return tmp, bag, status, events, plateaus


def test_bag_has_every_state_message_and_metadata(live):
    """Zero loss: the bag holds exactly the simulator's sent['state'] state blocks."""
    from rosbags.highlevel import AnyReader

    _, bag, status, _, plateaus = live
    assert plateaus, "the live run produced no plateau"
    with AnyReader([bag]) as reader:
        counts = {}
        stamps = []
        for conn, t, _ in reader.messages():
            name = conn.topic.rsplit("/", 1)[-1]
            counts[name] = counts.get(name, 0) + 1
            if conn.topic.endswith("/state"):
                stamps.append(t)
        topics = {c.topic.split("/", 2)[-1] if c.topic.count("/") > 1 else c.topic
                  for c in reader.connections}
    assert counts["state"] == status["sent"]["state"] > 0
    assert {"simulator/status", "wind/schedule"} <= topics
    assert min(stamps) > 0  # nothing stamped before the first /clock
    assert np.all(np.diff(stamps) >= 0)
    from seesaw_ros.bag import open_bag
    with open_bag(bag) as b:
        custom = b.custom_metadata
    assert json.loads(custom["seesaw/variant"]) == "no_absorber"
    assert json.loads(custom["seesaw/params"]) == status["params"]
    assert json.loads(custom["seesaw/version"]) == status["version"]
    schedule = json.loads(custom["seesaw/wind_schedule"])
    assert len(schedule["plateaus"]) == 3


def test_replay_gives_the_same_analysis(live, tmp_path):
    """Analysis of the replayed bag (rate 0) equals the live analysis, payload for payload."""
    _, bag, _, events, plateaus = live
    # Only the analysis' inputs: the recorded analysis output would be published again.
    params = {"replay": {"bag": str(bag), "rate": 0.0, "wait_for_subscribers": ["state"],
                         "topics": ["state", "wind/schedule", "simulator/status"]}}
    with running_rig(tmp_path, nodes=("analysis", "replay"), parameters=params) as (rig, c):
        done = c.spin_until(lambda: len(c.plateaus) >= len(plateaus)
                            and rig.procs["replay"].poll() is not None, 120.0)
        assert done, (len(c.plateaus), rig.failed())
        c.spin_until(lambda: len(c.events) >= len(events), 5.0)
        assert rig.procs["replay"].returncode == 0
        assert c.plateaus == plateaus
        assert c.events == events


def test_bag_cli_info_export_and_errors(live, tmp_path, capsys):
    """bag info lists the state topic; export writes every sample; a missing bag is exit 2.

    The bag records the distribution the recorder runs on."""
    _, bag, _status, _, _ = live
    meta = yaml.safe_load((bag / "metadata.yaml").read_text(encoding="utf-8"))
    assert meta["rosbag2_bagfile_information"]["ros_distro"] == running_distro() != ""
    assert cli_main(["bag", "info", str(bag)]) == 0
    assert "state" in capsys.readouterr().out
    out = tmp_path / "state.npz"
    assert cli_main(["bag", "export", str(bag), "--topic", "state", "--format", "npz",
                     "--out", str(out)]) == 0
    capsys.readouterr()
    with np.load(out) as z:
        t = z["t"]
    assert len(t) > 0
    assert np.all(np.diff(t) > 0)
    csv = tmp_path / "status.csv"
    assert cli_main(["bag", "export", str(bag), "--topic", "simulator/status",
                     "--out", str(csv)]) == 0
    assert csv.read_text().splitlines()[0].startswith("timestamp_ns")
    capsys.readouterr()
    missing = tmp_path / "nope"
    assert cli_main(["bag", "info", str(missing)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nope" in err, err
    assert cli_main(["replay", str(missing)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nope" in err, err


def test_record_and_replay_refuse_bad_input_with_exit_2(live, tmp_path):
    """An existing bag without --overwrite, a missing bag, bad parameters: exit 2, one line."""
    import subprocess

    from seesaw_ros.launcher import node_command, rig_environment

    _, bag, _, _, _ = live
    cases = {
        "existing bag": (node_command("recorder", parameters={"output": str(bag)}), "exists"),
        "missing output": (node_command("recorder"), "output"),
        "unknown topic": (node_command("recorder", parameters={
            "output": str(tmp_path / "b"), "topics": ["nope"]}), "nope"),
        "missing bag": (node_command("replay", parameters={"bag": str(tmp_path / "x")}), "x"),
        "bad rate": (node_command("replay", parameters={"bag": str(bag), "rate": -1.0}),
                     "rate"),
    }
    # All at once: each is a node start-up (imports, rclpy) that ends at its parameters.
    procs = {what: subprocess.Popen(cmd, env=rig_environment(), stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
             for what, (cmd, _) in cases.items()}
    try:
        stderr = {what: proc.communicate(timeout=60)[1] for what, proc in procs.items()}
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    for what, (_, word) in cases.items():
        errors = [ln for ln in stderr[what].splitlines() if ln.startswith("error:")]
        assert procs[what].returncode == 2, (what, stderr[what])
        assert len(errors) == 1 and word in errors[0], (what, stderr[what])
        assert "Traceback" not in stderr[what], (what, stderr[what])
    assert not (tmp_path / "b").exists()


def test_paused_replay_holds_and_resumes_to_the_same_analysis(live, tmp_path):
    """While replay/pause is set no state block arrives; the resumed run analyses the same.

    The pause answer says how many messages went out; the state blocks among that many
    first messages of the replayed stream (bag order) are exactly what arrives, and then
    nothing more while paused.
    """
    import re

    from std_srvs.srv import SetBool

    from seesaw_ros.bag import open_bag

    _, bag, _, _, plateaus = live
    replayed = ("state", "wind/schedule", "simulator/status")
    params = {"replay": {"bag": str(bag), "rate": 2000.0, "wait_for_subscribers": ["state"],
                         "min_subscribers": 2, "topics": list(replayed)}}
    with open_bag(bag) as b:
        names = [t for t in b.topics if t.endswith(tuple("/" + r for r in replayed))]
        assert len(names) == len(replayed), sorted(b.topics)
        is_state = [m.topic.endswith("/state") for m in b.messages(topics=names)]
    with running_rig(tmp_path, nodes=("analysis", "replay"), parameters=params,
                     collect_state=True) as (rig, c):
        pause = c.node.create_client(SetBool, "replay/pause")
        assert pause.wait_for_service(timeout_sec=20.0)

        def call(value: bool) -> str:
            future = pause.call_async(SetBool.Request(data=value))
            assert c.spin_until(future.done, 10.0)
            assert future.result().success
            return future.result().message

        assert c.spin_until(lambda: len(c.blocks) >= 1, 30.0)
        reply = call(True)
        answer = re.fullmatch(r"paused after (\d+) messages", reply)
        assert answer, reply
        sent = int(answer.group(1))
        assert 0 < sent < len(is_state)
        held = sum(is_state[:sent])
        assert c.spin_until(lambda: len(c.blocks) >= held, 20.0)  # those in flight land
        c.spin_until(lambda: False, 1.5)
        # Unpaused, about 1125 tau per block at rate 2000 would bring 2 or more blocks here.
        assert len(c.blocks) == held
        assert rig.procs["replay"].poll() is None
        assert call(False) == f"resumed after {sent} messages"
        assert c.spin_until(lambda: rig.procs["replay"].poll() is not None
                            and len(c.plateaus) >= len(plateaus), 60.0)
        assert rig.procs["replay"].returncode == 0
        assert c.plateaus == plateaus


def test_sqlite3_zstd_split_recording_keeps_every_state_block(tmp_path):
    """sqlite3 + zstd, split every 1000 tau: several files, together every state block."""
    from rosbags.highlevel import AnyReader

    bag = tmp_path / "split"
    params = {"recorder": {"output": str(bag), "storage": "sqlite3", "compression": "zstd",
                           "split_max_duration": 1000.0, "topics": ["state", "/clock"]},
              "simulator": {"variant": "no_absorber"}}
    with running_rig(tmp_path, nodes=("recorder", "simulator", "wind"),
                     parameters=params) as (_, c):
        assert c.spin_until(lambda: c.node.count_subscribers("state") >= 1, 20.0)
        answer = c.send({"action": "start", "name": "split", "profile": STAIRCASE}, timeout=30)
        assert answer["accepted"], answer
        c.wait_finished(timeout=120, command_id=answer["id"])
        sent = c.wait_for_final_counts()["sent"]["state"]
    files = sorted(bag.glob("*.db3"))
    assert len(files) >= 3, files
    with AnyReader([bag]) as reader:
        topics = {conn.topic.rsplit("/", 1)[-1] for conn in reader.connections}
        n = sum(1 for conn, _, _ in reader.messages() if conn.topic.endswith("/state"))
    assert topics == {"state", "clock"}
    assert n == sent
