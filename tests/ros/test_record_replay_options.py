"""Replay options on a live-recorded bag: ``start_offset`` skips plateaus, ``remap`` renames.

References come from the bag itself, read with `open_bag` (no ROS): the state blocks at
or after the offset, and `StateStream` (the analysis core) run over exactly those blocks.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from .rig import STAIRCASE, running_rig, samples

pytestmark = pytest.mark.ros

@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """(bag dir, recorded state blocks as [(stamp_ns, rows)], the recorded wind schedule)."""
    from seesaw_ros.bag import open_bag
    from seesaw_ros.nodes.common import state_samples

    tmp = tmp_path_factory.mktemp("options")
    bag = tmp / "bag"
    params = {"recorder": {"output": str(bag)},
              "simulator": {"variant": "no_absorber", "real_time_factor": 0.0,
                            "batch_size": 1024}}
    with running_rig(tmp, nodes=("recorder", "simulator", "wind"), parameters=params) as (_, c):
        recorder = c.recorder
        assert c.spin_until(lambda: c.node.count_subscribers("state") >= 1, 20.0)
        answer = c.send({"action": "start", "name": "options", "profile": STAIRCASE}, timeout=30)
        assert answer["accepted"], answer
        c.wait_finished(timeout=120, command_id=answer["id"])
        sent = c.wait_for_final_counts()["sent"]["state"]
        # Let the recorder's backlog drain before the rig stops.
        assert c.spin_until(lambda: bool(recorder) and recorder[-1]["received"]["state"] >= sent,
                            60.0), (recorder[-1:], sent)
    with open_bag(bag) as b:
        name = next(n for n in b.topics if n.endswith("/state"))
        blocks = [(m.timestamp_ns, state_samples(b.deserialize(m)))
                  for m in b.messages(topics=[name])]
        start_ns = b.start_ns
        schedule = json.loads(b.custom_metadata["seesaw/wind_schedule"])
    assert len(blocks) == sent
    return bag, start_ns, blocks, schedule


def _restamped(bag, out):
    """The bag's state topic, each block stamped with its last sample's time.

    The recorder stamps with its sim clock on receipt; unpaced (real_time_factor 0) its
    clock runs ahead of its state backlog and many blocks share one stamp, which makes
    no offset land between plateaus. A paced run at ~1000 blocks per wall second is more
    than the recorder keeps up with. So the offset test replays this copy: the recorded
    CDR bytes, stamped as a recorder that keeps pace would stamp them.
    """
    from seesaw_ros.bag import BagWriter, open_bag
    from seesaw_ros.nodes.common import state_samples

    with open_bag(bag) as b:
        name = next(n for n in b.topics if n.endswith("/state"))
        ns = b.custom_metadata["seesaw/namespace"]
        with BagWriter(out, custom_metadata={"seesaw/namespace": ns}) as w:
            handle = w.add_topic(name, b.topics[name].msgtype)
            stamp = 0
            for m in b.messages(topics=[name]):
                rows = state_samples(b.deserialize(m))
                if len(rows):
                    stamp = int(round(rows[-1, 0] * 1e9))
                w.write(handle, stamp, bytes(m.data))
    return out


def _core_plateaus(blocks) -> list[dict]:
    """Plateau reports of the analysis core over `blocks`, in the node's JSON form."""
    from seesaw_ros.analysis import PlateauReport
    from seesaw_ros.analysis.stream import StateStream
    from seesaw_ros.analysis.payload import record_payload

    stream = StateStream()
    out = [r for _, rows in blocks for r in stream.feed(rows)] + stream.finish()
    return [json.loads(json.dumps(record_payload(r), allow_nan=False))
            for r in out if isinstance(r, PlateauReport)]


def test_start_offset_skips_the_first_plateaus(recorded, tmp_path):
    """Offset into plateau 2: only blocks stamped from there on play, no U=0.6 report.

    The offset is the record stamp of the first block starting past the middle of
    plateau 2 (start_offset counts record time, not sample time; see `_restamped`). The
    replayed analysis equals the core analysis of exactly the bag's blocks stamped at or after
    ``start + offset``, and its last plateau (U=1.4, wholly after the offset) equals the
    full-bag analysis of that plateau in U, t0, t1, amplitude and growth rate (exact:
    the same samples in the same order).
    """
    from seesaw_ros.wind.schedule import WindSchedule

    from seesaw_ros.bag import open_bag
    from seesaw_ros.nodes.common import state_samples

    recorded_bag, _, recorded_blocks, schedule = recorded
    bag = _restamped(recorded_bag, tmp_path / "restamped")
    with open_bag(bag) as b:
        start_ns = b.start_ns
        blocks = [(m.timestamp_ns, state_samples(b.deserialize(m))) for m in b]
    assert len(blocks) == len(recorded_blocks)
    plateaus = WindSchedule.from_dict(schedule).plateaus
    assert [p.u for p in plateaus] == pytest.approx([0.6, 1.0, 1.4], abs=1e-12)
    p1_end, p2_mid = plateaus[0].t1, 0.5 * (plateaus[1].t0 + plateaus[1].t1)
    stamps = [t for t, _ in blocks]
    k = next(i for i, (t, rows) in enumerate(blocks)
             if i > 0 and len(rows) and rows[0, 0] >= p2_mid and t > stamps[i - 1])
    offset = (stamps[k] - start_ns) * 1e-9
    from_ns = start_ns + int(round(offset * 1e9))
    kept = [(t, rows) for t, rows in blocks if t >= from_ns]
    assert 0 < len(kept) < len(blocks)
    # A block spans less than a plateau here, so no sample of plateau 1 is in `kept`.
    assert min(rows[0, 0] for _, rows in kept if len(rows)) > p1_end
    want = _core_plateaus(kept)
    full = {round(p["u"], 9): p for p in _core_plateaus(blocks)}

    params = {"replay": {"bag": str(bag), "rate": 0.0, "start_offset": offset,
                         "topics": ["state"], "wait_for_subscribers": ["state"],
                         "min_subscribers": 2}}
    with running_rig(tmp_path, nodes=("analysis", "replay"), parameters=params,
                     collect_state=True) as (rig, c):
        assert c.spin_until(lambda: rig.procs["replay"].poll() is not None
                            and len(c.plateaus) >= len(want), 60.0), (c.plateaus, want)
        c.spin_until(lambda: len(c.blocks) >= len(kept), 5.0)
        assert rig.procs["replay"].returncode == 0
        got_rows = samples(c)
        got_plateaus = list(c.plateaus)
    assert len(c.blocks) == len(kept)
    np.testing.assert_array_equal(got_rows, np.vstack([rows for _, rows in kept if len(rows)]))
    assert got_plateaus == want
    us = [round(p["u"], 9) for p in got_plateaus]
    assert 0.6 not in us and us[-1] == 1.4, us
    last, ref = got_plateaus[-1], full[1.4]
    for key in ("u", "t0", "t1", "amplitude", "growth_rate"):
        assert last[key] == ref[key], (key, last[key], ref[key])


def test_remap_state_to_state2_delivers_every_block_there(recorded, tmp_path):
    """``remap state:=state2``: a subscriber on state2 gets every recorded block, bit for bit,
    and nothing is published on ``state``."""
    from std_msgs.msg import Float64MultiArray

    from seesaw_ros.nodes.common import state_samples, topic_qos

    from seesaw_ros.cli.bag import replay_parameters

    bag, _, blocks, _ = recorded
    # The parameters `seesaw-rig replay BAG --rate 0 --topics state --remap state:=state2`
    # passes, plus a wait for this test's subscriber.
    params = {"replay": {**replay_parameters(str(bag), rate=0.0, topics=["state"],
                                             remap=["state:=state2"]),
                         "wait_for_subscribers": ["state2"]}}
    with running_rig(tmp_path, nodes=("replay",), parameters=params) as (rig, c):
        got: list[np.ndarray] = []
        c.node.create_subscription(Float64MultiArray, "state2",
                                   lambda m: got.append(state_samples(m)), topic_qos("state"))
        assert c.spin_until(lambda: c.node.count_publishers("state2") == 1, 20.0)
        assert c.node.count_publishers("state") == 0
        assert c.spin_until(lambda: rig.procs["replay"].poll() is not None
                            and len(got) >= len(blocks), 60.0), (len(got), len(blocks))
        assert rig.procs["replay"].returncode == 0
    assert len(got) == len(blocks)
    for (_, want), have in zip(blocks, got, strict=True):
        np.testing.assert_array_equal(have, want)


def test_replay_prints_progress_lines(recorded, tmp_path):
    """With ``progress`` set the node prints 'replay: tau ... (... % of the bag), N messages
    sent' lines; the last one (at the end of the bag) says 100.0 % and the total count."""
    import re
    import subprocess

    from seesaw_ros.bag import open_bag
    from seesaw_ros.launcher import node_command, rig_environment

    bag, _, _, _ = recorded
    with open_bag(bag) as b:
        total = sum(1 for m in b if not m.topic.endswith("/clock"))
        end_tau = b.end_ns * 1e-9
    from .rig import namespace
    cmd = node_command("replay", namespace=namespace(),
                       parameters={"bag": str(bag), "rate": 0.0, "progress": 0.5})
    proc = subprocess.run(cmd, env=rig_environment(), capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    pattern = re.compile(r"replay: tau (\S+) \((\S+) % of the bag\), (\d+) messages sent")
    lines = [pattern.match(ln) for ln in proc.stdout.splitlines()]
    assert lines and all(lines), proc.stdout
    tau, share, count = (float(lines[-1][1]), float(lines[-1][2]), int(lines[-1][3]))
    assert share == 100.0 and count == total
    assert tau == pytest.approx(end_tau, rel=1e-6)
    counts = [int(m[3]) for m in lines]
    assert counts == sorted(counts)


def test_loop_replays_the_bag_again_and_again_until_stopped(recorded, tmp_path):
    """``loop``: after the last block the bag starts over, bit for bit the same blocks, until
    the node is stopped (then it exits 0). Time goes back at each new pass, so the analysis
    core sees one run per pass and reports the same plateaus in each."""
    from std_msgs.msg import Float64MultiArray

    from seesaw_ros.analysis import PlateauReport
    from seesaw_ros.analysis.stream import StateStream
    from seesaw_ros.cli.bag import replay_parameters
    from seesaw_ros.nodes.common import state_samples, topic_qos

    bag, _, blocks, _ = recorded
    params = {"replay": {**replay_parameters(str(bag), rate=0.0, topics=["state"]),
                         "loop": True, "wait_for_subscribers": ["state"]}}
    with running_rig(tmp_path, nodes=("replay",), parameters=params) as (rig, c):
        got: list[np.ndarray] = []
        c.node.create_subscription(Float64MultiArray, "state",
                                   lambda m: got.append(state_samples(m)), topic_qos("state"))
        assert c.spin_until(lambda: len(got) >= 2 * len(blocks) + 3, 120.0), \
            (len(got), len(blocks))
        assert rig.procs["replay"].poll() is None  # still looping
        codes = rig.stop()
        assert codes["replay"] == 0, codes
        # Stopped mid-pass, it delivers what it published before exiting, and says how much.
        log = (tmp_path / "logs" / "replay.log").read_text()
        published = [int(x) for x in re.findall(r"replay: published (\d+) messages", log)]
        assert len(published) == 1, log
        assert c.spin_until(lambda: len(got) >= published[0], 20.0)
        assert len(got) == published[0]
    n = len(blocks)
    for k, have in enumerate(got[: 2 * n + 3]):
        np.testing.assert_array_equal(have, blocks[k % n][1])
    stream = StateStream()
    outputs = [o for rows in got[: 2 * n] for o in stream.feed(rows)] + stream.finish()
    assert stream.runs == 2
    plateaus = [o for o in outputs if isinstance(o, PlateauReport)]
    half = len(plateaus) // 2
    assert half >= 3 and plateaus[:half] == plateaus[half:]
