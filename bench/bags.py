"""Bag I/O throughput: bare rosbags Writer vs BagWriter, and read loops.

Run from the repository root::

    python bench/bags.py                 # all core benchmarks
    python bench/bags.py --only write    # names containing 'write'

Workloads are realistic rig traffic, serialized once up front so only bag
I/O is timed:

- ``state``: std_msgs/Float64MultiArray blocks of 512 samples x 6 columns
  (24.7 KB each);
- ``small``: sensor_msgs/JointState and rosgraph_msgs/Clock alternating
  (about 100 B each).

Each benchmark is a function ``(workload, workdir) -> Result`` registered in
`BENCHMARKS`; the ROS recorder and replay benchmarks can be added the same way.
Numbers are wall-clock on this machine and vary with disk and load.
"""

from __future__ import annotations

import argparse
import shutil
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

from seesaw_ros.bag import BagWriter, open_bag, serialize
from seesaw_ros.bag.typestore import typestore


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
    """Parse options, run, print a table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="", help="run benchmarks whose name contains this")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--blocks", type=int, default=2000, help="state blocks (24.7 KB each)")
    parser.add_argument("--small", type=int, default=100_000, help="small messages")
    args = parser.parse_args(argv)
    names = [n for n in BENCHMARKS if args.only in n]
    workloads = [state_workload(args.blocks), small_workload(args.small)]
    print(f"{'benchmark':<42} {'workload':<8} {'msgs':>8} {'s':>8} {'msg/s':>10} {'MB/s':>8}")
    for r in run(names, workloads, repeats=args.repeats):
        print(
            f"{r.benchmark:<42} {r.workload:<8} {r.messages:>8} {r.seconds:>8.3f} "
            f"{r.messages_per_s:>10.0f} {r.mb_per_s:>8.1f}"
        )


if __name__ == "__main__":
    main()
