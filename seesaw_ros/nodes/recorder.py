"""Recorder node: writes the rig's topics, as received CDR bytes, to a rosbag2 bag.

Record timestamps are sim time. A state block is stamped with the time of its last
sample, read from its CDR bytes, so its stamp does not depend on when it arrived; an
empty block (the simulator's end marker) is stamped after the block it closes, so a bag
read in timestamp order keeps it last. Other messages get the node clock (fed by
``/clock``); those that arrive before the first ``/clock`` (latched ones) are held and
written stamped at the first sim time seen, so a bag never contains time-0 stamps from a
node that had not heard the clock yet.
"""

from __future__ import annotations

import json
import re
import sys
import threading
from typing import Any

import builtin_interfaces.msg
import diagnostic_msgs.msg
import geometry_msgs.msg
import rosgraph_msgs.msg
import sensor_msgs.msg
import std_msgs.msg
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile
from rclpy.serialization import deserialize_message
from std_msgs.msg import String

from seesaw_ros import __version__
from seesaw_ros.bag import BagWriter, TopicHandle
from seesaw_ros.bag.export import last_sample_time
from seesaw_ros.distro import running_distro
from seesaw_ros.errors import ParameterError
from seesaw_ros.nodes.common import (
    Inputs, diagnostic, json_message, qos, run_node, topic_qos, use_sim_time,
)
from seesaw_ros.nodes.parameters import declare_node_parameters
from seesaw_ros.topics import TOPICS, QosSpec, TopicSpec, recorded_topics
from seesaw_ros.validate import json_object
from seesaw_ros.wind.turbulence import turbulence_record

#: Topics whose payload also goes into the bag's custom metadata.
METADATA_TOPICS = ("simulator/status", "wind/schedule")

_NEVER = {"sec": 2147483647, "nsec": 4294967295}
_NAME = re.compile(r"^[A-Z][A-Za-z0-9]*$")
#: The interface packages whose messages the recorder and replay may handle, by name.
INTERFACE_PACKAGES = {m.__name__.split(".")[0]: m for m in (
    builtin_interfaces.msg, diagnostic_msgs.msg, geometry_msgs.msg, rosgraph_msgs.msg,
    sensor_msgs.msg, std_msgs.msg)}


def message_class(msgtype: str) -> type:
    """The rclpy message class of a ROS type name: ``std_msgs/msg/String`` -> String.

    Only the interface packages of :data:`INTERFACE_PACKAGES`, imported above, are looked
    up: a type name comes from a bag or a parameter, and importing a module by that name
    would run whatever package of that name is on ``sys.path`` (``python -m`` puts the
    working directory first).
    """
    parts = msgtype.split("/") if isinstance(msgtype, str) else []
    if len(parts) != 3 or parts[1] != "msg" or not _NAME.match(parts[2]):
        msg = f"message type {msgtype!r} is not of the form 'package/msg/Name'"
        raise ParameterError(msg)
    module = INTERFACE_PACKAGES.get(parts[0])
    if module is None:
        msg = (f"message type {msgtype!r} is not from one of the rig's interface packages "
               f"({', '.join(sorted(INTERFACE_PACKAGES))}); it cannot be published")
        raise ParameterError(msg)
    cls = getattr(module, parts[2], None)
    if not isinstance(cls, type) or not hasattr(cls, "get_fields_and_field_types"):
        msg = f"message type {msgtype!r} is not a message of the installed {parts[0]}"
        raise ParameterError(msg)
    return cls


def bag_qos(spec: QosSpec) -> list[dict[str, Any]]:
    """The offered-QoS entry of a rig topic in rosbag2 YAML form."""
    return [{
        "history": "keep_all" if spec.depth == 0 else "keep_last", "depth": spec.depth,
        "reliability": "reliable" if spec.reliable else "best_effort",
        "durability": "transient_local" if spec.transient_local else "volatile",
        "deadline": dict(_NEVER), "lifespan": dict(_NEVER), "liveliness": "automatic",
        "liveliness_lease_duration": dict(_NEVER), "avoid_ros_namespace_conventions": False,
    }]


def reader_qos(spec: QosSpec) -> QoSProfile:
    """The recorder's subscription QoS: the topic's, but with KEEP_ALL history.

    A reliable KEEP_LAST writer may drop a sample once its reader has acknowledged it,
    and the reader acknowledges when the sample enters its own history. With the
    topic's depth on the reader side a burst larger than that depth, arriving while
    the recorder is busy writing, would overwrite unread samples; KEEP_ALL keeps every
    sample until the recorder's callback has taken it (memory grows instead).
    """
    profile = qos(spec)
    profile.history = HistoryPolicy.KEEP_ALL
    return profile


def block_stamp_ns(data: bytes, clock_ns: int, last_ns: int) -> int:
    """Record stamp of a state block in ns.

    A block with samples: the sim time of its last sample. An empty block (end marker, or
    one the layout does not describe): the node clock ``clock_ns``, but at least 1 ns
    after ``last_ns``, the stamp of the state block before it (0: none yet). The clock
    comes on another topic and may lag the state; a marker stamped before the block it
    closes would, read back in timestamp order, end the run one block early and start a
    spurious second run with the last block.
    """
    t = last_sample_time(data)
    if t is not None:
        return int(round(t * 1e9))
    return max(clock_ns, last_ns + 1) if last_ns else clock_ns


class RecorderNode(Node):
    """Subscribes raw to the selected rig topics and writes them to ``output``.

    Publishes per-topic received counts on ``recorder/status`` (latched JSON) every wall
    second and flushes the bag every 0.5 wall seconds, so a killed recorder loses at most
    about half a second of data (see `seesaw_ros.bag.writer` for the exact bound).
    """

    def __init__(self, *, quiet: bool = False, **node_options: Any) -> None:
        # node_options (context, namespace, parameter_overrides, ...) let a process that
        # already runs rclpy record in its own context (the study coordinator does);
        # quiet: no 'closed ...' line on stderr (it would interleave with the caller's).
        super().__init__("seesaw_recorder", **node_options)
        self.quiet = quiet
        # Every message is written as received; a malformed one on a metadata topic is
        # counted (rejected/<topic>) and sets no metadata, a bad /clock is not followed.
        self.inputs = Inputs(self)
        use_sim_time(self, self.inputs)
        self.writer: BagWriter | None = None
        values = declare_node_parameters(self, "recorder")
        output, storage, version = values["output"], values["storage"], values["version"]
        compression, regex = values["compression"], values["regex"]
        names = list(values["topics"] or ())
        exclude = set(values["exclude"] or ())
        split_bytes, split_tau = values["split_max_bytes"], values["split_max_duration"]
        overwrite = values["overwrite"]
        # Provenance: the command that asked for this recording (seesaw/command).
        command = values["command_line"]
        if not output:
            msg = "parameter 'output' (bag directory) is required"
            raise ParameterError(msg)
        specs = recorded_topics(names, regex=regex, exclude=exclude)
        self.namespace = self.get_namespace()
        self.writer = BagWriter(
            output, storage=storage, version=version, compression=compression or None,
            split_max_bytes=split_bytes or None,
            split_max_duration_ns=int(round(split_tau * 1e9)) or None, overwrite=overwrite,
            ros_distro=running_distro(),
            custom_metadata={"seesaw/namespace": self.namespace,
                             "seesaw/recorder_version": __version__,
                             **({"seesaw/command": command} if command else {})})
        self._lock = threading.Lock()
        self.received: dict[str, int] = {}
        self.received_bytes: dict[str, int] = {}
        self._pending: list[tuple[TopicHandle, bytes]] = []
        self._last_state_ns = 0
        self._subs = []
        for spec in specs:
            if spec.name in METADATA_TOPICS:
                self.inputs.rejected[spec.name] = 0
            fqn = self.resolve_topic_name(spec.name)
            handle = self.writer.add_topic(fqn, spec.msgtype, qos=bag_qos(spec.qos))
            self.received[spec.name] = 0
            self.received_bytes[spec.name] = 0
            self._subs.append(self.create_subscription(
                message_class(spec.msgtype), spec.name,
                lambda data, s=spec, h=handle: self._on_message(s, h, data),
                reader_qos(spec.qos), raw=True))
        self.pub_status = self.create_publisher(String, "recorder/status", qos(
            next(t.qos for t in TOPICS if t.name == "recorder/status")))
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics",
                                              topic_qos("/diagnostics"))
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.5, self._flush, clock=wall)
        self.create_timer(1.0, self._report, clock=wall)
        self.get_logger().info(f"recording {len(specs)} topics to {output}")

    def _on_message(self, spec: TopicSpec, handle: TopicHandle, data: bytes) -> None:
        if self.writer is None or self.writer.closed:
            return
        now = self.get_clock().now().nanoseconds
        if spec.name == "state":
            now = self._last_state_ns = block_stamp_ns(data, now, self._last_state_ns)
        with self._lock:
            self.received[spec.name] += 1
            self.received_bytes[spec.name] += len(data)
            if now <= 0:
                self._pending.append((handle, data))
            else:
                for held, held_data in self._pending:
                    self.writer.write(held, now, held_data)
                self._pending.clear()
                self.writer.write(handle, now, data)
        if spec.name in METADATA_TOPICS:
            self._metadata(spec.name, data)

    def _metadata(self, name: str, data: bytes) -> None:
        payload = self.inputs.check(
            name, lambda d: json_object(name, deserialize_message(d, String).data), data)
        if self.inputs.rejected_value(payload):
            return
        assert self.writer is not None
        if not isinstance(payload, dict):
            return
        if name == "simulator/status":
            # Durable: written into the bag at once (a few hundred bytes, and only when they
            # change), so a bag recovered after SIGKILL or SIGHUP still has them.
            for key in ("params", "variant", "version"):
                if key in payload:
                    self.writer.set_custom_metadata(f"seesaw/{key}", json.dumps(payload[key]),
                                                    durable=True)
        else:
            self.writer.set_custom_metadata("seesaw/wind_schedule", json.dumps(payload))
            # Seeds and spectra: durable, so the gusts can be regenerated from any bag.
            record = turbulence_record(payload.get("gusts") or [])
            if record is not None:
                self.writer.set_custom_metadata("seesaw/turbulence", json.dumps(record),
                                                durable=True)

    def status(self) -> dict[str, Any]:
        """Received messages per topic, the bag path, messages written and flushed.

        ``flushed`` counts the messages a `recover_bag` restores after a SIGKILL.
        """
        assert self.writer is not None
        with self._lock:
            return {"output": str(self.writer.path), "received": dict(self.received),
                    "received_bytes": dict(self.received_bytes),
                    "written": self.writer.message_count,
                    "flushed": self.writer.flushed_message_count, "held": len(self._pending),
                    "t": self.get_clock().now().nanoseconds * 1e-9}

    def _flush(self) -> None:
        if self.writer is not None and not self.writer.closed:
            self.writer.flush()

    def _report(self) -> None:
        if self.writer is not None and not self.writer.closed:
            st = self.status()
            self.pub_status.publish(json_message(st))
            ok = diagnostic_msgs.msg.DiagnosticStatus.OK
            self.pub_diag.publish(diagnostic(self, level=ok, message="recording",
                                              values={"written": st["written"],
                                                      "held": st["held"],
                                                      **self.inputs.diagnostic_values()}))

    def close(self) -> None:
        """Write out held messages (at time 0 if no clock ever came) and finalize the bag."""
        if self.writer is None or self.writer.closed:
            return
        with self._lock:
            for held, held_data in self._pending:
                self.writer.write(held, 0, held_data)
            self._pending.clear()
        written = self.writer.close()
        if self.quiet:
            return
        # The ROS context may be shut down already (SIGINT), so no rosout here.
        print(f"recorder: closed {written.path} with {written.message_count} messages",
              file=sys.stderr)


def main(args=None) -> int:
    """Console entry point ``seesaw-recorder``."""
    return run_node(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
