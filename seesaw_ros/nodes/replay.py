"""Replay node: plays a recorded bag back onto the graph and owns ``/clock`` meanwhile.

Recorded topic names are made relative again by stripping the recording namespace
(``seesaw/namespace`` in the bag's custom metadata), so a bag recorded in one rig's
namespace replays into the namespace of this node. The recorded ``/clock`` is not
replayed; ``/clock`` is regenerated from the record timestamps, published before the
first message of each new timestamp, so subscribers see sim time as it was recorded.

With parameter ``progress`` > 0 the node prints one progress line to stdout every
``progress`` wall seconds (``seesaw-rig replay`` passes it through to the terminal)::

    replay: tau 1234.5 (41.2 % of the bag), 310 messages sent, 3.0 s

Progress is printed, not published, so the replay adds no topic to the rig's contract.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from typing import Any

import rclpy
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_srvs.srv import SetBool

from seesaw_ros.bag import Bag, BagMessage, open_bag
from seesaw_ros.errors import BagError, ParameterError
from seesaw_ros.nodes.common import qos, run_node
from seesaw_ros.nodes.parameters import declare_node_parameters
from seesaw_ros.nodes.recorder import message_class
from seesaw_ros.topics import TOPICS, QosSpec, parse_remaps

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
_DEFAULT_QOS = QosSpec(reliable=True, depth=100)
# rate 0: wall time per tick, and messages between waits for every subscriber's ack, so a
# KEEP_LAST writer never overwrites a sample a reliable reader has not yet taken.
_TICK_S, _ACK_EVERY = 0.02, 50


def relative_name(recorded: str, namespace: str) -> str:
    """A recorded topic name relative to the recording namespace (absolute if outside)."""
    ns = namespace.rstrip("/")
    if ns and recorded.startswith(ns + "/"):
        return recorded[len(ns) + 1:]
    return recorded


class ReplayNode(Node):
    """Publishes the messages of ``bag`` paced by their timestamps, then exits.

    ``rate`` scales playback speed (0: as fast as subscribers take it). ``topics``
    selects recorded topics by relative or recorded name; ``remap`` renames them
    (``old:=new``, on relative names). ``start_offset`` (tau) skips the start of the bag.
    ``wait_for_subscribers`` names topics that must have ``min_subscribers`` subscribers
    before playback begins. Service ``replay/pause`` (std_srvs/SetBool) pauses and resumes
    and answers how many messages went out (msgs_docs/services/replay__pause.md).
    ``progress`` (wall seconds, 0: none) is the period of the stdout progress lines.
    """

    def __init__(self) -> None:
        super().__init__("seesaw_replay")
        # This node is the clock source: its timers must run on wall time.
        self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, False)])
        self.bag: Bag | None = None
        values = declare_node_parameters(self, "replay")
        path = values["bag"]
        self.rate = values["rate"]
        wanted = list(values["topics"] or ())
        remaps = parse_remaps(list(values["remap"] or ()))
        offset = values["start_offset"]
        self.loop = values["loop"]
        self.wait_for = list(values["wait_for_subscribers"] or ())
        self.min_subscribers = values["min_subscribers"]
        progress = values["progress"]
        if not path:
            msg = "parameter 'bag' (bag directory or file) is required"
            raise ParameterError(msg)
        self.bag = open_bag(path)
        namespace = self.bag.custom_metadata.get("seesaw/namespace", "/")
        specs = {t.name: t.qos for t in TOPICS}
        self.pubs: dict[str, Any] = {}
        self.names: dict[str, str] = {}
        for name, info in self.bag.topics.items():
            rel = relative_name(name, namespace)
            if info.msgtype == CLOCK_TYPE:
                continue
            if wanted and rel not in wanted and name not in wanted:
                continue
            target = remaps.get(rel, rel)
            self.names[name] = target
            self.pubs[name] = self.create_publisher(
                message_class(info.msgtype), target, qos(specs.get(rel, _DEFAULT_QOS)))
        unknown = sorted(set(wanted) - set(self.names) - {
            relative_name(n, namespace) for n in self.names})
        if unknown:
            msg = f"{path}: no topic {unknown} to replay (topics: {sorted(self.bag.topics)})"
            raise ParameterError(msg)
        missing = sorted(set(self.wait_for) - set(self.names.values()))
        if missing:
            msg = f"wait_for_subscribers names topics that are not replayed: {missing}"
            raise ParameterError(msg)
        start = self.bag.start_ns
        self.start_ns = None if start is None else start + int(round(offset * 1e9))
        self.pub_clock = self.create_publisher(Clock, "/clock", qos(
            next(t.qos for t in TOPICS if t.name == "/clock")))
        self.create_service(SetBool, "replay/pause", self._on_pause)
        self.paused = False
        self.published = 0
        self.exit_code = 0
        self._running = False
        self._total_printed = False
        self.loops = 0
        self._restart()
        self._running = True
        steady = RosClock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.005, self._tick, clock=steady)
        self.progress = progress
        if progress > 0.0:
            self.create_timer(progress, self._report, clock=steady)

    def _restart(self) -> None:
        assert self.bag is not None
        self._iter: Iterator[BagMessage] = self.bag.messages(
            topics=list(self.pubs), start_ns=self.start_ns)
        self._next: BagMessage | None = None
        self._advance()
        self._t0_ns = self._next.timestamp_ns if self._next is not None else 0
        self._wall0: float | None = None
        self._clock_ns = -1
        self._since_ack = 0

    def _on_pause(self, req, resp):
        if bool(req.data) != self.paused:
            self.paused = bool(req.data)
            if not self.paused and self._wall0 is not None:
                self._wall0 = time.monotonic() - self._paused_at_elapsed
            elif self._wall0 is not None:
                self._paused_at_elapsed = time.monotonic() - self._wall0
        resp.success = True
        # Nothing is published while paused, so the count is the exact stream prefix sent.
        resp.message = f"{'paused' if self.paused else 'resumed'} after {self.published} messages"
        return resp

    def _ready(self) -> bool:
        by_target = {t: self.pubs[n] for n, t in self.names.items()}
        return all(by_target[t].get_subscription_count() >= self.min_subscribers
                   for t in self.wait_for)

    def _tick(self) -> None:
        if self.paused:
            return
        if self._wall0 is None:
            if not self._ready():
                return
            self._wall0 = time.monotonic()
        deadline = time.monotonic() + _TICK_S
        while self._next is not None:
            message = self._next
            if self.rate > 0.0:
                due = self._wall0 + (message.timestamp_ns - self._t0_ns) * 1e-9 / self.rate
                if time.monotonic() < due:
                    return
            elif time.monotonic() > deadline:
                return
            self._publish(message)
            if not self._advance():
                return
        self._finish()

    def _advance(self) -> bool:
        """Read the next message into ``_next``; on damaged data stop after one line.

        Raising from a timer callback would make rclpy print a FATAL stack dump; instead
        what was published is delivered, one ``error:`` line says where playback stopped,
        and the node exits with :attr:`exit_code` 1.
        """
        try:
            self._next = next(self._iter, None)
        except BagError as exc:
            self._next = None
            if not self._running:  # still in __init__: run_node prints it, exit 2
                raise
            self._wait_acked(seconds=5.0)
            self._total_printed = True
            self.exit_code = 1
            print(f"error: {str(exc).rstrip('.')}; replay stopped after {self.published} "
                  "messages (seesaw-rig bag recover salvages the intact rest)", file=sys.stderr)
            rclpy.shutdown()
            return False
        return True

    def _publish(self, message: BagMessage) -> None:
        if message.timestamp_ns > self._clock_ns:
            self._clock_ns = message.timestamp_ns
            ns = message.timestamp_ns
            clock = Clock()
            clock.clock.sec, clock.clock.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
            self.pub_clock.publish(clock)
        self.pubs[message.topic].publish(bytes(message.data))
        self.published += 1
        self._since_ack += 1
        if self.rate == 0.0 and self._since_ack >= _ACK_EVERY:
            self._wait_acked()

    def progress_line(self) -> str:
        """Where playback is: tau of the last message sent, % of the bag's span, count."""
        assert self.bag is not None
        start, end = self.bag.start_ns or 0, self.bag.end_ns or 0
        at = max(self._clock_ns, start)
        share = 100.0 * (at - start) / (end - start) if end > start else 100.0
        if self._wall0 is None:
            state = "waiting for subscribers" if not self.paused else "paused"
        else:
            state = "paused" if self.paused else f"{time.monotonic() - self._wall0:.1f} s"
        loop = f", loop {self.loops + 1}" if self.loop else ""
        return (f"replay: tau {at * 1e-9:.6g} ({share:.1f} % of the bag), "
                f"{self.published} messages sent{loop}, {state}")

    def _report(self) -> None:
        print(self.progress_line(), flush=True)

    def _wait_acked(self, seconds: float = 10.0) -> None:
        self._since_ack = 0
        for pub in self.pubs.values():
            pub.wait_for_all_acked(Duration(seconds=seconds))

    def _finish(self) -> None:
        self._wait_acked()
        self.loops += 1
        if self.loop:
            self._restart()
            return
        if self.progress > 0.0:
            self._report()
        self._print_total()
        # Ending the context ends rclpy.spin, and run_node returns 0.
        rclpy.shutdown()

    def _print_total(self) -> None:
        if not self._total_printed:
            self._total_printed = True
            print(f"replay: published {self.published} messages", file=sys.stderr)

    def close(self) -> None:
        """Deliver what was published, print the total (also when stopped mid-bag or
        looping), close the bag."""
        if not self._total_printed and (self._wall0 is not None or self.published):
            # Stopped by a signal (the end of the bag already waited and printed): messages
            # still unacknowledged would die with the writers.
            self._wait_acked(seconds=5.0)
            self._print_total()
        if self.bag is not None:
            self.bag.close()
            self.bag = None


def main(args=None) -> int:
    """Console entry point ``seesaw-replay``."""
    return run_node(ReplayNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
