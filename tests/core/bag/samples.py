"""Deterministic rig-like messages for bag tests, and the child process of the SIGKILL test.

Run as a script, it records up to CHILD_LIMIT messages into a bag, printing
``wrote i`` after each `write` returns and ``flushed n`` whenever the writer's
flushed count changes, then sleeps without closing the bag (the parent kills it).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from seesaw_ros.bag.typestore import serialize, typestore

STATE = "std_msgs/msg/Float64MultiArray"
JOINTS = "sensor_msgs/msg/JointState"
CLOCK = "rosgraph_msgs/msg/Clock"
STRING = "std_msgs/msg/String"
DIAG = "diagnostic_msgs/msg/DiagnosticArray"
FLOAT = "std_msgs/msg/Float64"

TOPICS = {
    "/rig/state": STATE,
    "/rig/joint_states": JOINTS,
    "/clock": CLOCK,
    "/rig/metadata": STRING,
    "/diagnostics": DIAG,
    "/rig/wind": FLOAT,
}

STEP_NS = 1_000_000
CHILD_LIMIT = 100_000


class Written(NamedTuple):
    """One message as handed to the writer."""

    topic: str
    msgtype: str
    timestamp_ns: int
    data: bytes


def _types() -> Any:
    return typestore().types


def _time(ns: int) -> Any:
    return _types()["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def state_message(i: int, n: int = 8) -> Any:
    """A state block of `n` samples x (t, psi, dpsi, w, dw, u), values depending on `i`."""
    t_ = _types()
    t = (i * n + np.arange(n)) * 0.01
    block = np.column_stack(
        [t, np.sin(t), np.cos(t), 0.1 * np.sin(2 * t), 0.2 * np.cos(2 * t), 4.5 + 0 * t]
    )
    layout = t_["std_msgs/msg/MultiArrayLayout"](
        dim=[
            t_["std_msgs/msg/MultiArrayDimension"](label="samples", size=n, stride=n * 6),
            t_["std_msgs/msg/MultiArrayDimension"](label="t,psi,dpsi,w,dw,u", size=6, stride=6),
        ],
        data_offset=0,
    )
    return t_[STATE](layout=layout, data=block.ravel())


def make_message(msgtype: str, i: int, ns: int) -> Any:
    """A message of `msgtype` whose content depends on `i` and stamp `ns`."""
    t_ = _types()
    header = t_["std_msgs/msg/Header"](stamp=_time(ns), frame_id="seesaw")
    if msgtype == STATE:
        return state_message(i)
    if msgtype == JOINTS:
        return t_[JOINTS](
            header=header,
            name=["psi", "w"],
            position=np.array([np.sin(i * 0.1), 0.1 * np.cos(i * 0.1)]),
            velocity=np.array([np.cos(i * 0.1), -0.01 * np.sin(i * 0.1)]),
            effort=np.array([], dtype=np.float64),
        )
    if msgtype == CLOCK:
        return t_[CLOCK](clock=_time(ns))
    if msgtype == STRING:
        return t_[STRING](data=f'{{"run": "test", "i": {i}}}')
    if msgtype == DIAG:
        status = t_["diagnostic_msgs/msg/DiagnosticStatus"](
            level=i % 3,
            name="seesaw/simulator",
            message="ok" if i % 3 == 0 else "warn",
            hardware_id="virtual",
            values=[
                t_["diagnostic_msgs/msg/KeyValue"](key="galloping", value=str(i % 2 == 0)),
                t_["diagnostic_msgs/msg/KeyValue"](key="i", value=str(i)),
            ],
        )
        return t_[DIAG](header=header, status=[status])
    if msgtype == FLOAT:
        return t_[FLOAT](data=1.0 + i / 7)
    raise AssertionError(msgtype)


def stream(count: int | None = None) -> Iterator[Written]:
    """The test stream: even i on the state topic, odd i cycling the others, stamped i * STEP_NS."""
    topics = list(TOPICS.items())
    i = 0
    while count is None or i < count:
        topic, msgtype = topics[0] if i % 2 == 0 else topics[1 + (i // 2) % (len(topics) - 1)]
        ns = i * STEP_NS
        yield Written(topic, msgtype, ns, serialize(make_message(msgtype, i, ns), msgtype))
        i += 1


def write_stream(writer: Any, messages: list[Written]) -> None:
    """Add every topic of the stream and write `messages`."""
    handles = {name: writer.add_topic(name, msgtype) for name, msgtype in TOPICS.items()}
    for m in messages:
        writer.write(handles[m.topic], m.timestamp_ns, m.data)


def _child(argv: list[str]) -> None:
    from seesaw_ros.bag.writer import BagWriter

    path, storage, compression, flush_ns, flush_bytes = argv
    writer = BagWriter(
        path,
        storage=storage,
        compression=None if compression == "none" else compression,
        flush_every_ns=int(flush_ns),
        flush_every_bytes=int(flush_bytes),
        custom_metadata={"experiment": "sigkill"},
        fsync_every_s=None,
    )
    handles = {name: writer.add_topic(name, msgtype) for name, msgtype in TOPICS.items()}
    flushed = 0
    out = sys.stdout
    for i, m in enumerate(stream(CHILD_LIMIT)):
        writer.write(handles[m.topic], m.timestamp_ns, m.data)
        out.write(f"wrote {i}\n")
        if writer.flushed_message_count != flushed:
            flushed = writer.flushed_message_count
            out.write(f"flushed {flushed}\n")
        out.flush()
    time.sleep(600)


if __name__ == "__main__":
    _child(sys.argv[1:])
