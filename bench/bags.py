"""Bag I/O throughput: bare rosbags Writer vs BagWriter, read loops, the live rig.

Run from the repository root::

    python bench/bags.py                 # core benchmarks, then the live-rig figures
    python bench/bags.py --only write    # core benchmarks whose names contain 'write'
    python bench/bags.py --no-rig        # core benchmarks only (no ROS needed)

Workloads are realistic rig traffic, serialized once up front so only bag
I/O is timed:

- ``state``: std_msgs/Float64MultiArray blocks of 512 samples x 6 columns
  (24.7 KB each);
- ``small``: sensor_msgs/JointState and rosgraph_msgs/Clock alternating
  (about 100 B each).

Each benchmark is a function ``(workload, workdir) -> Result`` registered in
`BENCHMARKS`.

The live-rig figures (`rig_figures`) run real node processes over localhost DDS:

- ``recorder``: recorder + simulator + wind (`seesaw_ros.launcher.Rig`) record the
  paper's Q = 1.022 sweep (U 3 -> 10 -> 3, step 0.25, dwell 2000 tau, kick 0.001) at
  ``real_time_factor`` 0. Messages and bytes (bag files on disk) are the bag's, over
  the experiment's wall time (start command sent -> ``finished`` on ``wind/progress``).
  Zero loss is checked: the bag's state count equals the simulator's ``sent['state']``.
  This is the rate the whole rig sustains, simulator included; the recorder's own
  ceiling is nearer the ``write BagWriter`` core figures.
- ``recorder ceiling``: the recorder alone (state only) flooded by a looping rate-0
  replay of that bag for ~7 s: its received bytes per wall second from its
  ``recorder/status``, zero loss checked against the replay's published count.
- ``bare rosbags.Writer``: rosbags' Writer on the same state blocks, as many bytes as
  the ceiling run wrote (the recorder's goal is >= 50 % of this).
- ``replay``: the replay node (rate 0, state only) into a plain rclpy subscriber in
  this process that deserializes every block and counts its samples; timed from the
  first block received to the last (that first block is not counted), median of runs.
- ``export``: `export_state` of that bag's state topic to NPZ and to CSV; bytes and
  MB/s are the output file's.

Numbers are wall-clock on this machine and vary with disk and load. The table is
followed by one JSON line with every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from seesaw_ros.bag import Bag, BagWriter, export_state, open_bag, serialize
from seesaw_ros.bag.typestore import typestore

#: The paper's restabilization experiment (Q = 1.022), as in ``bag make-examples``.
PAPER_SWEEP = {"type": "sweep", "u_lo": 3.0, "u_hi": 10.0, "step": 0.25, "dwell": 2000,
               "kick": 0.001}
PAPER_SIMULATOR = {"preset": "paper-q1022", "real_time_factor": 0.0}
#: Replay goal: state samples per wall second delivered to one rclpy subscriber.
REPLAY_TARGET_SAMPLES_PER_S = 1e6
#: Recorder goal: its own ceiling as a share of bare rosbags write on the same blocks.
RECORDER_TARGET_SHARE = 0.5


class Message(NamedTuple):
    """A pre-serialized message."""

    topic: str
    msgtype: str
    timestamp_ns: int
    data: bytes


class Workload(NamedTuple):
    """Messages to write and their total payload."""

    name: str
    messages: list[Message]

    @property
    def payload_bytes(self) -> int:
        return sum(len(m.data) for m in self.messages)


class Result(NamedTuple):
    """One timed run."""

    benchmark: str
    workload: str
    messages: int
    payload_bytes: int
    seconds: float

    @property
    def messages_per_s(self) -> float:
        return self.messages / self.seconds

    @property
    def mb_per_s(self) -> float:
        return self.payload_bytes / self.seconds / 1e6


def state_workload(blocks: int = 2000, samples: int = 512) -> Workload:
    """Float64MultiArray blocks of `samples` x (t, psi, dpsi, w, dw, u), 0.01 tau apart."""
    t_ = typestore().types
    rng = np.random.default_rng(2003)
    messages = []
    for k in range(blocks):
        t = (k * samples + np.arange(samples)) * 0.01
        table = np.column_stack([t, *rng.standard_normal((4, samples)), np.full(samples, 4.5)])
        layout = t_["std_msgs/msg/MultiArrayLayout"](
            dim=[
                t_["std_msgs/msg/MultiArrayDimension"](
                    label="samples", size=samples, stride=samples * 6
                ),
                t_["std_msgs/msg/MultiArrayDimension"](label="t,psi,dpsi,w,dw,u", size=6, stride=6),
            ],
            data_offset=0,
        )
        msg = t_["std_msgs/msg/Float64MultiArray"](layout=layout, data=table.ravel())
        ns = round(t[-1] * 1e9)
        messages.append(
            Message(
                "/rig/state", "std_msgs/msg/Float64MultiArray", ns, serialize(msg, msg.__msgtype__)
            )
        )
    return Workload("state", messages)


def small_workload(count: int = 100_000) -> Workload:
    """JointState and Clock messages alternating, 10 ms of sim time apart."""
    t_ = typestore().types
    messages = []
    for i in range(count):
        ns = i * 10_000_000
        stamp = t_["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        if i % 2:
            msg = t_["rosgraph_msgs/msg/Clock"](clock=stamp)
            topic = "/clock"
        else:
            msg = t_["sensor_msgs/msg/JointState"](
                header=t_["std_msgs/msg/Header"](stamp=stamp, frame_id="seesaw"),
                name=["psi", "w"],
                position=np.array([np.sin(i * 1e-2), 0.1 * np.cos(i * 1e-2)]),
                velocity=np.array([np.cos(i * 1e-2), -1e-3 * np.sin(i * 1e-2)]),
                effort=np.array([], dtype=np.float64),
            )
            topic = "/rig/joint_states"
        messages.append(Message(topic, msg.__msgtype__, ns, serialize(msg, msg.__msgtype__)))
    return Workload("small", messages)


def _topics(workload: Workload) -> dict[str, str]:
    return {m.topic: m.msgtype for m in workload.messages}


def _rosbags_writer(storage: StoragePlugin) -> Callable[[Workload, Path], float]:
    def run(workload: Workload, workdir: Path) -> float:
        store = typestore()
        start = time.perf_counter()
        with Writer(workdir / "bag", version=9, storage_plugin=storage) as writer:
            conns = {
                topic: writer.add_connection(topic, msgtype, typestore=store)
                for topic, msgtype in _topics(workload).items()
            }
            for m in workload.messages:
                writer.write(conns[m.topic], m.timestamp_ns, m.data)
        return time.perf_counter() - start

    return run


def _bag_writer(**options: object) -> Callable[[Workload, Path], float]:
    def run(workload: Workload, workdir: Path) -> float:
        start = time.perf_counter()
        with BagWriter(workdir / "bag", **options) as writer:  # type: ignore[arg-type]
            handles = {t: writer.add_topic(t, mt) for t, mt in _topics(workload).items()}
            for m in workload.messages:
                writer.write(handles[m.topic], m.timestamp_ns, m.data)
        return time.perf_counter() - start

    return run


def _read_bag_raw(workload: Workload, workdir: Path) -> float:
    _bag_writer(storage="mcap", fsync_every_s=None)(workload, workdir)
    start = time.perf_counter()
    with open_bag(workdir / "bag") as bag:
        count = sum(1 for _ in bag)
    assert count == len(workload.messages)
    return time.perf_counter() - start


def _read_bag_deserialize(workload: Workload, workdir: Path) -> float:
    _bag_writer(storage="mcap", fsync_every_s=None)(workload, workdir)
    start = time.perf_counter()
    with open_bag(workdir / "bag") as bag:
        for message in bag:
            bag.deserialize(message)
    return time.perf_counter() - start


def _read_anyreader_raw(workload: Workload, workdir: Path) -> float:
    _bag_writer(storage="mcap", fsync_every_s=None)(workload, workdir)
    start = time.perf_counter()
    with AnyReader([workdir / "bag"], default_typestore=typestore()) as reader:
        count = sum(1 for _ in reader.messages())
    assert count == len(workload.messages)
    return time.perf_counter() - start


BENCHMARKS: dict[str, Callable[[Workload, Path], float]] = {
    "write rosbags.Writer mcap": _rosbags_writer(StoragePlugin.MCAP),
    "write rosbags.Writer sqlite3": _rosbags_writer(StoragePlugin.SQLITE3),
    "write BagWriter mcap": _bag_writer(storage="mcap"),
    "write BagWriter mcap fsync-every-flush": _bag_writer(storage="mcap", fsync_every_s=0),
    "write BagWriter mcap no-fsync": _bag_writer(storage="mcap", fsync_every_s=None),
    "write BagWriter mcap zstd": _bag_writer(storage="mcap", compression="zstd"),
    "write BagWriter sqlite3": _bag_writer(storage="sqlite3"),
    "write BagWriter sqlite3 fsync-every-flush": _bag_writer(storage="sqlite3", fsync_every_s=0),
    "write BagWriter sqlite3 zstd": _bag_writer(storage="sqlite3", compression="zstd"),
    "read open_bag raw": _read_bag_raw,
    "read open_bag + deserialize": _read_bag_deserialize,
    "read rosbags.AnyReader raw": _read_anyreader_raw,
}


class Figure(NamedTuple):
    """One live-rig figure: what moved, how much, in how many wall seconds."""

    name: str
    messages: int
    samples: int
    nbytes: int
    seconds: float
    note: str = ""

    @property
    def messages_per_s(self) -> float:
        return self.messages / self.seconds

    @property
    def samples_per_s(self) -> float:
        return self.samples / self.seconds

    @property
    def mb_per_s(self) -> float:
        return self.nbytes / self.seconds / 1e6

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "messages": self.messages, "samples": self.samples,
                "bytes": self.nbytes, "seconds": round(self.seconds, 4),
                "messages_per_s": round(self.messages_per_s, 1),
                "samples_per_s": round(self.samples_per_s, 1),
                "mb_per_s": round(self.mb_per_s, 3), "note": self.note}


class RigBenchError(RuntimeError):
    """The live rig did not do what a figure needs (so there is no honest figure)."""


def _namespace(tag: str) -> str:
    return f"/bench_{tag}_{os.getpid()}"


def _bag_bytes(bag: Path) -> int:
    return sum(p.stat().st_size for p in bag.iterdir() if p.is_file())


def _state_topic(b: Bag) -> str:
    """The name of a rig bag's state topic (``.../state``, Float64MultiArray)."""
    return next(n for n, t in b.topics.items()
                if n.rsplit("/", 1)[-1] == "state" and t.msgtype.endswith("Float64MultiArray"))


def _state_counts(bag: Path) -> tuple[str, int, int]:
    """(recorded state topic, state messages, state samples) of a rig bag."""
    with open_bag(bag) as b:
        name = _state_topic(b)
        messages = samples = 0
        for message in b.messages(topics=[name]):
            messages += 1
            samples += int(b.deserialize(message).layout.dim[0].size)
    return name, messages, samples


def _checked_recording(codes: dict[str, int], logs: Path, bag: Path, sent: int,
                       sender: str) -> int:
    """The state samples in ``bag``, once every node exited 0 and it holds all ``sent``
    state blocks that ``sender`` reported."""
    if any(code != 0 for code in codes.values()):
        raise RigBenchError(f"rig nodes exited with {codes}; logs in {logs}")
    _, in_bag, samples = _state_counts(bag)
    if in_bag != sent:
        raise RigBenchError(f"recorder lost state blocks: bag has {in_bag}, {sender} sent {sent}")
    return samples


def record_figure(workdir: Path, *, compression: str = "", timeout: float = 600.0) -> Figure:
    """Recorder throughput on the paper sweep, with zero loss checked; bag at workdir/rec."""
    from seesaw_ros.launcher import Rig
    from seesaw_ros.nodes.client import RigClient, RigClientError

    bag = workdir / "rec"
    ns = _namespace("rec")
    recorder: dict[str, object] = {"output": str(bag)}
    if compression:
        recorder["compression"] = compression
    rig = Rig(nodes=("recorder", "simulator", "wind"), namespace=ns,
              parameters={"recorder": recorder, "simulator": PAPER_SIMULATOR},
              log_dir=workdir / "rec_logs")
    rig.start()
    try:
        with RigClient(ns, name="seesaw_bench_client") as c:
            from std_msgs.msg import String

            from seesaw_ros.nodes.common import topic_qos
            rec: list[dict] = []
            c.node.create_subscription(String, "recorder/status",
                                       lambda m: rec.append(json.loads(m.data)),
                                       topic_qos("recorder/status"))
            if not c.spin_until(lambda: c.node.count_subscribers("state") >= 1, 30.0):
                raise RigBenchError("the recorder did not subscribe to state")
            t0 = time.perf_counter()
            answer = c.send({"action": "start", "name": "bench", "profile": PAPER_SWEEP},
                            timeout=30)
            if not answer.get("accepted"):
                raise RigBenchError(f"the wind node refused the sweep: {answer}")
            c.wait_finished(timeout=timeout, command_id=answer["id"])
            wall = time.perf_counter() - t0
            try:
                sent = int(c.wait_for_final_counts(30.0)["sent"]["state"])
            except RigClientError as exc:
                raise RigBenchError(str(exc)) from None
            c.spin_until(lambda: bool(rec) and rec[-1]["received"]["state"] >= sent, 30.0)
    finally:
        codes = rig.stop()
    state_samples = _checked_recording(codes, workdir / "rec_logs", bag, sent, "simulator")
    with open_bag(bag) as b:
        total = b.message_count
    return Figure(f"recorder live rig mcap{' ' + compression if compression else ''}", total,
                  state_samples, _bag_bytes(bag), wall,
                  f"zero loss: {sent} state blocks in bag == sent")


def replay_figure(bag: Path, workdir: Path, *, timeout: float = 300.0) -> Figure:
    """Replay rate 0 of the bag's state topic into one rclpy subscriber in this process."""
    os.environ.update(_rig_env())
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Float64MultiArray

    from seesaw_ros.launcher import Rig
    from seesaw_ros.nodes.common import topic_qos

    _, want_messages, want_samples = _state_counts(bag)
    ns = _namespace("replay")
    context = rclpy.Context()
    rclpy.init(context=context, args=[])
    node = rclpy.create_node("seesaw_bench_sink", namespace=ns, context=context,
                             start_parameter_services=False)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    got = {"messages": 0, "samples": 0, "bytes": 0, "first": 0.0, "last": 0.0,
           "first_samples": 0}

    def on_state(msg: Float64MultiArray) -> None:
        now = time.perf_counter()
        n = int(msg.layout.dim[0].size)
        if got["messages"] == 0:
            got["first"], got["first_samples"] = now, n
        got["messages"] += 1
        got["samples"] += n
        got["bytes"] += 8 * len(msg.data)
        got["last"] = now

    node.create_subscription(Float64MultiArray, "state", on_state, topic_qos("state"))
    rig = Rig(nodes=("replay",), namespace=ns, log_dir=workdir / "replay_logs",
              parameters={"replay": {"bag": str(bag), "rate": 0.0, "topics": ["state"],
                                     "wait_for_subscribers": ["state"]}})
    rig.start()
    try:
        deadline = time.monotonic() + timeout
        while got["messages"] < want_messages and time.monotonic() < deadline:
            if rig.procs["replay"].poll() is not None and got["messages"] < want_messages:
                # Exited: take what is still queued, then stop waiting.
                executor.spin_once(timeout_sec=0.5)
                if rig.procs["replay"].poll() is not None:
                    break
            executor.spin_once(timeout_sec=0.05)
    finally:
        codes = rig.stop()
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    if got["messages"] != want_messages or got["samples"] != want_samples:
        msg = (f"replay delivered {got['messages']}/{want_messages} blocks, "
               f"{got['samples']}/{want_samples} samples (replay exit {codes})")
        raise RigBenchError(msg)
    # Timed from the first block's arrival: that block's samples are not in the interval.
    seconds = got["last"] - got["first"]
    if want_messages < 2 or seconds <= 0:
        raise RigBenchError(f"too few state blocks ({want_messages}) to time a replay")
    return Figure("replay rate 0 -> rclpy subscriber", got["messages"] - 1,
                  got["samples"] - got["first_samples"], got["bytes"], seconds,
                  f"all {want_messages} blocks / {want_samples} samples received")


def _state_messages(bag: Path) -> list[Message]:
    """The bag's state messages, raw, as a workload for the bare writer."""
    with open_bag(bag) as b:
        name = _state_topic(b)
        return [Message(name, m.msgtype, m.timestamp_ns, bytes(m.data))
                for m in b.messages(topics=[name])]


def bare_write_figure(source: Path, workdir: Path, *, volume: int, repeats: int) -> Figure:
    """rosbags' own Writer (MCAP, no compression) on the rig's real state blocks.

    The messages are those of the live-rig bag (8192 samples, ~390 KB each), written as
    many times over as it takes to reach `volume` bytes, the size of the bag the
    recorder wrote: a few hundred MB fit the page cache and write at memory speed, a few
    GB are held to the disk's speed by the kernel's dirty-page limits, for any writer.
    Best of `repeats`, each after an `os.sync()`. The recorder is measured against this.
    """
    messages = _state_messages(source)
    _, _, samples = _state_counts(source)
    passes = max(1, -(-volume // sum(len(m.data) for m in messages)))
    workload = Workload("state8k", messages * passes)

    def once() -> float:
        path = _fresh(workdir, "bare")
        os.sync()
        return _rosbags_writer(StoragePlugin.MCAP)(workload, path)

    best = min(once() for _ in range(repeats))
    shutil.rmtree(workdir / "bare", ignore_errors=True)
    return Figure("bare rosbags.Writer mcap", len(workload.messages), samples * passes,
                  workload.payload_bytes, best,
                  f"the rig's state blocks ("
                  f"{workload.payload_bytes / len(workload.messages) / 1e3:.0f} KB mean), "
                  f"{passes} passes, best of {repeats}")


def _fresh(workdir: Path, tag: str) -> Path:
    path = workdir / tag
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True)
    return path


def recorder_ceiling_figure(source: Path, workdir: Path, *, seconds: float = 6.0,
                            timeout: float = 120.0) -> Figure:
    """The recorder's own ceiling: a looping rate-0 replay of `source`'s state floods it.

    No simulator, so the rig's production rate is out of the way. The rate is the
    recorder's received bytes between its first and last ``recorder/status`` of the
    window (one per wall second); zero loss is checked after the replay stops: the
    replay's published count == the recorder's received count == the bag's count.
    """
    from std_msgs.msg import String

    from seesaw_ros.launcher import Rig
    from seesaw_ros.nodes.client import RigClient
    from seesaw_ros.nodes.common import topic_qos

    bag = workdir / "ceiling"
    ns = _namespace("ceiling")
    logs = workdir / "ceiling_logs"
    rig = Rig(nodes=("recorder", "replay"), namespace=ns, log_dir=logs, parameters={
        "recorder": {"output": str(bag), "topics": ["state"]},
        "replay": {"bag": str(source), "rate": 0.0, "topics": ["state"], "loop": True,
                   "wait_for_subscribers": ["state"]}})
    rig.start()
    window: list[tuple[float, int, int]] = []
    try:
        with RigClient(ns, name="seesaw_bench_ceiling") as c:
            status: list[dict] = []

            def on_status(m: String) -> None:
                st = json.loads(m.data)
                status.append(st)
                got = st["received"].get("state", 0)
                if got:
                    window.append((time.perf_counter(), got, st["received_bytes"]["state"]))

            c.node.create_subscription(String, "recorder/status", on_status,
                                       topic_qos("recorder/status"))
            if not c.spin_until(lambda: bool(window) and window[-1][0] - window[0][0] >= seconds,
                                timeout):
                raise RigBenchError(f"the recorder received nothing within {timeout:g} s; "
                                    f"logs in {logs}")
            replay = rig.procs["replay"]
            replay.send_signal(signal.SIGINT)
            replay.wait(timeout=30)
            text = (logs / "replay.log").read_text()
            found = re.findall(r"replay: published (\d+) messages", text)
            if replay.returncode != 0 or not found:
                raise RigBenchError(f"the replay did not stop cleanly: {text[-500:]}")
            sent = int(found[-1])
            if not c.spin_until(lambda: status[-1]["received"].get("state", 0) >= sent, timeout):
                raise RigBenchError(f"recorder received {status[-1]['received']} of {sent}")
    finally:
        codes = rig.stop()
    _checked_recording(codes, logs, bag, sent, "replay")
    (t0, n0, b0), (t1, n1, b1) = window[0], window[-1]
    _, per_pass, samples = _state_counts(source)
    return Figure("recorder ceiling (replay flood)", n1 - n0,
                  round((n1 - n0) * samples / per_pass), b1 - b0, t1 - t0,
                  f"zero loss: {sent} blocks in bag == replay sent; samples at the "
                  "source's mean block size")


def _rig_env() -> dict[str, str]:
    from seesaw_ros.launcher import rig_environment

    return rig_environment()


def export_figures(bag: Path, workdir: Path, *, repeats: int) -> list[Figure]:
    """`export_state` of the bag's state topic to NPZ and to CSV, best of `repeats`."""
    name, messages, samples = _state_counts(bag)
    figures = []
    for fmt in ("npz", "csv"):
        best = float("inf")
        size = 0
        for _ in range(repeats):
            out = workdir / f"state.{fmt}"
            start = time.perf_counter()
            result = export_state(bag, name, out=out, fmt=fmt)
            best = min(best, time.perf_counter() - start)
            if result.rows != samples:
                msg = f"export {fmt} wrote {result.rows} rows, the bag has {samples} samples"
                raise RigBenchError(msg)
            size = out.stat().st_size
            out.unlink()
        figures.append(Figure(f"bag export state -> {fmt}", messages, samples, size, best,
                              f"{size / 1e6:.1f} MB file"))
    return figures


def rig_figures(*, repeats: int, compression: str = "") -> list[Figure]:
    """Recorder, replay and export figures on one live-rig recording of the paper sweep."""
    workdir = Path(tempfile.mkdtemp(prefix="seesaw_bench_rig_"))
    try:
        rec = record_figure(workdir, compression=compression)
        bag = workdir / "rec"
        # A replay of this bag lasts a fraction of a second: the median of several runs.
        replays = sorted((replay_figure(bag, workdir) for _ in range(max(repeats, 3))),
                         key=lambda f: f.samples_per_s)
        replay = replays[len(replays) // 2]
        replay = replay._replace(note=f"{replay.note}; median of {len(replays)} runs "
                                      f"({replays[0].samples_per_s:.3g}.."
                                      f"{replays[-1].samples_per_s:.3g} samples/s)")
        os.sync()
        ceiling = recorder_ceiling_figure(bag, workdir)
        volume = _bag_bytes(workdir / "ceiling")
        shutil.rmtree(workdir / "ceiling")
        bare = bare_write_figure(bag, workdir, volume=volume, repeats=repeats)
        return [rec, ceiling, bare, replay, *export_figures(bag, workdir, repeats=repeats)]
    finally:
        shutil.rmtree(workdir, ignore_errors=True)

def run(names: list[str], workloads: list[Workload], *, repeats: int) -> list[Result]:
    """Best of `repeats` runs of each benchmark on each workload, in fresh directories."""
    results = []
    for workload in workloads:
        for name in names:
            best = float("inf")
            for _ in range(repeats):
                workdir = Path(tempfile.mkdtemp(prefix="seesaw_bench_"))
                try:
                    best = min(best, BENCHMARKS[name](workload, workdir))
                finally:
                    shutil.rmtree(workdir)
            results.append(
                Result(name, workload.name, len(workload.messages), workload.payload_bytes, best)
            )
    return results


def main(argv: list[str] | None = None) -> None:
    """Parse options, run, print a table of core results, then the rig figures and JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="", help="run benchmarks whose name contains this")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--blocks", type=int, default=2000, help="state blocks (24.7 KB each)")
    parser.add_argument("--small", type=int, default=100_000, help="small messages")
    parser.add_argument("--no-rig", action="store_true",
                        help="skip the live-rig recorder/replay/export figures")
    parser.add_argument("--rig-compression", choices=("", "zstd"), default="",
                        help="recorder compression for the live-rig run (default: none)")
    args = parser.parse_args(argv)
    names = [n for n in BENCHMARKS if args.only in n]
    workloads = [state_workload(args.blocks), small_workload(args.small)]
    print(f"{'benchmark':<42} {'workload':<8} {'msgs':>8} {'s':>8} {'msg/s':>10} {'MB/s':>8}")
    results = run(names, workloads, repeats=args.repeats)
    for r in results:
        print(
            f"{r.benchmark:<42} {r.workload:<8} {r.messages:>8} {r.seconds:>8.3f} "
            f"{r.messages_per_s:>10.0f} {r.mb_per_s:>8.1f}"
        )
    figures = [] if args.no_rig else rig_figures(repeats=args.repeats,
                                                 compression=args.rig_compression)
    if figures:
        print()
        print(f"{'live rig (paper Q=1.022 sweep)':<36} {'msgs':>7} {'samples':>9} {'s':>7} "
              f"{'msg/s':>9} {'samples/s':>11} {'MB/s':>7}  note")
        for f in figures:
            print(f"{f.name:<36} {f.messages:>7} {f.samples:>9} {f.seconds:>7.3f} "
                  f"{f.messages_per_s:>9.0f} {f.samples_per_s:>11.0f} {f.mb_per_s:>7.1f}  "
                  f"{f.note}")
        ceiling = next(f for f in figures if f.name.startswith("recorder ceiling"))
        bare = next(f for f in figures if f.name.startswith("bare"))
        share = ceiling.mb_per_s / bare.mb_per_s
        verdict = "meets" if share >= RECORDER_TARGET_SHARE else "misses"
        print(f"recorder {verdict} the {RECORDER_TARGET_SHARE:.0%} of bare rosbags goal "
              f"({ceiling.mb_per_s:.0f} of {bare.mb_per_s:.0f} MB/s = {share:.0%})")
        replay = next(f for f in figures if f.name.startswith("replay"))
        verdict = "meets" if replay.samples_per_s >= REPLAY_TARGET_SAMPLES_PER_S else "misses"
        print(f"replay {verdict} the {REPLAY_TARGET_SAMPLES_PER_S:.0e} samples/s goal "
              f"({replay.samples_per_s:.3g} samples/s)")
    print(json.dumps({
        "core": [{"benchmark": r.benchmark, "workload": r.workload, "messages": r.messages,
                  "seconds": round(r.seconds, 4), "messages_per_s": round(r.messages_per_s, 1),
                  "mb_per_s": round(r.mb_per_s, 3)} for r in results],
        "rig": [f.to_dict() for f in figures],
    }, separators=(",", ":")))


if __name__ == "__main__":
    main()
