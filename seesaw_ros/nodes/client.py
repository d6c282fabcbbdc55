"""A small rclpy client of a running rig: send wind commands, follow progress, read status."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.subscription import Subscription
from std_msgs.msg import Float64MultiArray, String

from seesaw_ros.errors import SeesawError
from seesaw_ros.nodes.common import topic_qos
from seesaw_ros.topics import ESTIMATE_COLUMNS


class RigClientError(SeesawError):
    """The rig did not answer in time or refused a command."""


class RigClient:
    """Talks to the rig in ``namespace``. A context manager that owns its rclpy context."""

    def __init__(self, namespace: str = "/", *, name: str = "seesaw_rig_client") -> None:
        self._context = rclpy.Context()
        rclpy.init(context=self._context, args=[])
        ns = "/" + namespace.strip("/")
        self.node = Node(name, namespace=ns, context=self._context,
                         start_parameter_services=False)
        self._exec = SingleThreadedExecutor(context=self._context)
        self._exec.add_node(self.node)
        self.status: list[dict] = []
        self.progress: list[dict] = []
        self.events: list[dict] = []
        self.plateaus: list[dict] = []
        self.recorder: list[dict] = []
        self.sim_status: dict | None = None
        self.estimate: dict | None = None
        self._subs: dict[str, Subscription] = {}

        def sub(msg_type: type, topic: str, callback: Callable) -> None:
            self._subs[topic] = self.node.create_subscription(msg_type, topic, callback,
                                                              topic_qos(topic))

        sub(String, "wind/status", lambda m: self.status.append(json.loads(m.data)))
        sub(String, "wind/progress", lambda m: self.progress.append(json.loads(m.data)))
        sub(String, "analysis/events", lambda m: self.events.append(json.loads(m.data)))
        sub(String, "analysis/plateaus", lambda m: self.plateaus.append(json.loads(m.data)))
        sub(String, "simulator/status", self._on_sim_status)
        sub(String, "recorder/status", lambda m: self.recorder.append(json.loads(m.data)))
        sub(Float64MultiArray, "analysis/estimate", self._on_estimate)
        self._pub = self.node.create_publisher(String, "wind/command", topic_qos("wind/command"))

    def _on_sim_status(self, msg: String) -> None:
        self.sim_status = json.loads(msg.data)

    def _on_estimate(self, msg: Float64MultiArray) -> None:
        self.estimate = dict(zip(ESTIMATE_COLUMNS, msg.data[-len(ESTIMATE_COLUMNS):]))

    def spin_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Process callbacks until ``done()`` or ``timeout`` seconds; returns ``done()``."""
        deadline = time.monotonic() + timeout
        while not done():
            left = deadline - time.monotonic()
            if left <= 0:
                return done()
            self._exec.spin_once(timeout_sec=min(0.05, left))
        return True

    def wait_for_publishers(self, topics: Sequence[str], timeout: float = 30.0) -> None:
        """Block until DDS has matched this client's subscription on each of ``topics``.

        The ROS graph can list a node's publisher well before DDS has matched it with a
        subscription here (a missed discovery announcement is repeated only every few
        seconds). Until then nothing arrives, and a transient-local topic's whole history
        comes at once when the match happens: an experiment timed from before the match
        seemed to take 3 s longer.
        """
        unknown = sorted(set(topics) - set(self._subs))
        if unknown:
            msg = f"the client does not subscribe to {unknown} (it does to {sorted(self._subs)})"
            raise RigClientError(msg)

        def matched() -> bool:
            return all(self._subs[t].get_publisher_count() > 0 for t in topics)

        if not self.spin_until(matched, timeout):
            missing = [t for t in topics if self._subs[t].get_publisher_count() == 0]
            msg = f"no publisher matched {missing} within {timeout:g} s (is that node up?)"
            raise RigClientError(msg)

    def wait_for_simulator_ready(self, timeout: float = 30.0) -> None:
        """Block until the simulator has every consumer matched (it then only needs wind)."""
        def ready() -> bool:
            st = self.sim_status
            return st is not None and st.get("waiting_for") != "subscribers"

        if not self.spin_until(ready, timeout):
            msg = (f"the simulator did not see its subscribers within {timeout:g} s "
                   f"(status: {self.sim_status})")
            raise RigClientError(msg)

    def wait_for_wind_node(self, timeout: float = 10.0) -> None:
        """Block until the wind node subscribes to the command topic."""
        if not self.spin_until(lambda: self._pub.get_subscription_count() > 0, timeout):
            msg = (f"no wind node listens on {self.node.get_namespace().rstrip('/')}"
                   f"/wind/command (is the rig up, with the same ROS_DOMAIN_ID?)")
            raise RigClientError(msg)

    def send(self, command: dict[str, Any] | str, *, timeout: float = 10.0) -> dict:
        """Send a wind command and return the wind node's accept/reject answer."""
        text = command if isinstance(command, str) else json.dumps(command)
        self.wait_for_wind_node(timeout)
        seen = len(self.status)
        self._pub.publish(String(data=text))
        if not self.spin_until(lambda: len(self.status) > seen, timeout):
            msg = "the wind node did not answer the command"
            raise RigClientError(msg)
        return self.status[-1]

    def wait_finished(self, *, timeout: float, on_progress: Callable[[dict], None] | None = None,
                      start: int = 0) -> dict:
        """Follow ``wind/progress`` from index ``start`` until an experiment finishes."""
        shown = start

        def done() -> bool:
            nonlocal shown
            while shown < len(self.progress):
                ev = self.progress[shown]
                shown += 1
                if on_progress:
                    on_progress(ev)
                if ev.get("event") in ("finished", "stopped", "replaced"):
                    return True
            return False

        if not self.spin_until(done, timeout):
            msg = f"the experiment did not finish within {timeout:g} s"
            raise RigClientError(msg)
        return self.progress[shown - 1]

    def wait_for_final_counts(self, timeout: float = 20.0) -> dict:
        """The simulator's status with its final ``sent`` counts, once it is idle at the end.

        The first 'idle' status goes out just before the end-of-schedule block; this waits
        for two more, the periodic (1 s) ones, whose counts include every block.
        """
        if not self.spin_until(lambda: (self.sim_status or {}).get("state") == "idle", timeout):
            msg = f"the simulator did not go idle within {timeout:g} s: {self.sim_status}"
            raise RigClientError(msg)
        first = self.sim_status["sent"]["simulator/status"]
        if not self.spin_until(
                lambda: self.sim_status["sent"]["simulator/status"] >= first + 2, 10.0):
            msg = "the simulator sent no status after going idle"
            raise RigClientError(msg)
        return dict(self.sim_status)

    def node_names(self) -> list[tuple[str, str]]:
        """(namespace, name) of every node in the graph."""
        return [(ns, n) for n, ns in self.node.get_node_names_and_namespaces()]

    def close(self) -> None:
        """Destroy the node and the context."""
        self._exec.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self._context)

    def __enter__(self) -> RigClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
