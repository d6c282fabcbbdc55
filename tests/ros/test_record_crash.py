"""Crash safety of the real recorder node: SIGINT/TERM/HUP finalize, SIGKILL is recoverable.

The rig runs a long staircase at ``real_time_factor`` 20000 so the experiment is still
running when the recorder gets the signal.
"""

from __future__ import annotations

import json
import signal
from contextlib import contextmanager

import pytest

from seesaw_ros.bag import open_bag
from seesaw_ros.launcher import Rig

from .rig import namespace

pytestmark = pytest.mark.ros

#: 16 levels x 20000 tau = 320000 tau: 16 wall seconds at real_time_factor 20000.
LONG = {"type": "staircase", "u_start": 0.5, "u_stop": 2.0, "step": 0.1, "dwell": 20000,
        "kick": 0.001}


@contextmanager
def recording_rig(tmp_path, bag):
    """Recorder, simulator and wind in a namespace of their own; yields (rig, client, statuses).

    Unlike `running_rig` it does not require exit code 0 of the recorder, which the test
    kills itself.
    """
    from seesaw_ros.nodes.client import RigClient

    rig = Rig(nodes=("recorder", "simulator", "wind"), namespace=namespace(),
              parameters={"recorder": {"output": str(bag)},
                          "simulator": {"variant": "no_absorber", "real_time_factor": 20000.0}},
              log_dir=tmp_path / "logs")
    rig.start()
    try:
        with RigClient(rig.namespace) as client:
            statuses = client.recorder
            assert client.spin_until(lambda: client.node.count_subscribers("state") >= 1, 20.0)
            answer = client.send({"action": "start", "name": "crash", "profile": LONG},
                                 timeout=30)
            assert answer["accepted"], answer
            # Mid-run: the recorder has reported several flushed state blocks.
            assert client.spin_until(
                lambda: statuses and statuses[-1]["received"]["state"] >= 20
                and statuses[-1]["flushed"] > 0, 30.0), statuses[-1:]
            yield rig, client, statuses
    finally:
        rig.stop()


def _stop_recorder(rig: Rig, client, statuses: list[dict],
                   sig: signal.Signals) -> tuple[int, dict]:
    """Signal the recorder mid-run; (exit code, its last status before the signal)."""
    proc = rig.procs["recorder"]
    assert proc.poll() is None
    assert client.spin_until(lambda: (client.sim_status or {}).get("state") == "running",
                             10.0), client.sim_status
    last = statuses[-1]
    proc.send_signal(sig)
    code = proc.wait(timeout=30)
    return code, last


def _read(bag):
    """(per-topic counts, connection topics) via AnyReader, deserializing every message."""
    from rosbags.highlevel import AnyReader

    counts: dict[str, int] = {}
    with AnyReader([bag]) as reader:
        topics = {c.topic for c in reader.connections}
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    return counts, topics


def _relative(name: str, ns: str) -> str:
    """Contract name of a recorded topic: the launcher remaps /clock to <ns>/clock."""
    if name == f"{ns}/clock":
        return "/clock"
    return name[len(ns) + 1:] if name.startswith(ns + "/") else name


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP],
                         ids=["SIGINT", "SIGTERM", "SIGHUP"])
def test_sigint_sigterm_and_sighup_finalize_the_bag(tmp_path, sig):
    """Exit 0, metadata.yaml + footers: AnyReader reads every topic and every message."""
    from seesaw_ros.topics import TOPICS

    bag = tmp_path / "bag"
    with recording_rig(tmp_path, bag) as (rig, client, statuses):
        code, last = _stop_recorder(rig, client, statuses, sig)
        ns = rig.namespace
    assert code == 0, (tmp_path / "logs" / "recorder.log").read_text()[-2000:]
    assert (bag / "metadata.yaml").exists()
    counts, topics = _read(bag)
    assert {_relative(t, ns) for t in topics} == {t.name for t in TOPICS}
    rel = {_relative(t, ns): n for t, n in counts.items()}
    # Everything received up to the last status is in the bag, and more arrived after it.
    for name, n in last["received"].items():
        assert rel.get(name, 0) >= n, (name, rel.get(name), n)
    assert sum(rel.values()) >= last["written"]
    log = (tmp_path / "logs" / "recorder.log").read_text()
    closed = [ln for ln in log.splitlines() if ln.startswith("recorder: closed")]
    assert closed and closed[-1].endswith(f"with {sum(rel.values())} messages"), closed


def test_sigkill_leaves_a_bag_that_recover_restores_up_to_the_last_flush(tmp_path, capsys):
    """After SIGKILL: no metadata.yaml; bag recover keeps >= the last reported flushed count.

    The bound (see `seesaw_ros.bag.writer`): only messages written after the last flush
    are lost, that is at most 1 tau of sim time or 4 MiB, and the recorder flushes
    every 0.5 wall seconds as well. The last status before the kill reported
    ``flushed``; every one of those messages must come back.
    """
    from rosbags.highlevel import AnyReader

    from seesaw_ros.cli import main as cli_main

    bag = tmp_path / "bag"
    with recording_rig(tmp_path, bag) as (rig, client, statuses):
        code, last = _stop_recorder(rig, client, statuses, signal.SIGKILL)
        ns = rig.namespace
        params = client.sim_status["params"]
    assert code == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(Exception):  # noqa: B017, PT011 - rosbags refuses an unfinished bag
        with AnyReader([bag]) as reader:
            list(reader.messages())
    out = tmp_path / "recovered"
    assert cli_main(["bag", "recover", str(bag), str(out)]) == 0
    assert "recovered" in capsys.readouterr().out
    counts, _topics = _read(out)
    total = sum(counts.values())
    assert total >= last["flushed"] > 0, (total, last)
    rel = {_relative(t, ns): n for t, n in counts.items()}
    assert rel["state"] >= 1
    # Recovered state blocks are whole and in sim-time order.
    with AnyReader([out]) as reader:
        conns = [c for c in reader.connections if c.topic == f"{ns}/state"]
        stamps = []
        for conn, t, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            assert len(msg.data) == msg.layout.dim[0].size * msg.layout.dim[1].size
            stamps.append(t)
    assert stamps == sorted(stamps)
    # The parameters were written durably at the start, so the recovered bag has them, and
    # compare works on it.
    with open_bag(out) as recovered:
        assert json.loads(recovered.custom_metadata["seesaw/params"]) == params
    assert cli_main(["compare", str(out), "--out", str(tmp_path / "cmp")]) == 0
    assert (tmp_path / "cmp").is_dir()
