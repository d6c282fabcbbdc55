"""A small rclpy client of a running rig: send wind commands, follow progress, read status."""

from __future__ import annotations

import itertools
import json
import os
import time
import uuid
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.subscription import Subscription
from std_msgs.msg import Float64MultiArray, String

from seesaw_ros.errors import SeesawError
from seesaw_ros.nodes.common import Inputs, json_data, topic_qos
from seesaw_ros.validate import estimate_row
from seesaw_ros.wind.commands import command_id

#: Events that end an experiment on ``wind/progress``.
END_EVENTS = ("finished", "stopped", "replaced")


class RigClientError(SeesawError):
    """The rig did not answer in time or refused a command."""


class RigClient:
    """Talks to the rig in ``namespace``. A context manager that owns its rclpy context.

    Every command it sends carries an id of its own, which the wind node echoes in the
    answer and in the experiment's progress events: :meth:`send` returns the answer to
    this command and :meth:`wait_finished` follows this experiment, whatever else is in
    the (latched) history or comes from other clients. Every message received is
    validated first; a malformed one is logged, counted in ``inputs.rejected`` and
    dropped.
    """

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
        #: analysis/prediction payloads: identifications and predictions, in order.
        self.predictions: list[dict] = []
        self.recorder: list[dict] = []
        self.sim_status: dict | None = None
        self.estimate: dict | None = None
        #: id of the last experiment this client started (the answer said accepted).
        self.started_id: str | None = None
        self._ids = (f"{name}-{os.getpid()}-{uuid.uuid4().hex[:8]}-{n}"
                     for n in itertools.count(1))
        self._subs: dict[str, Subscription] = {}
        self.inputs = Inputs(self.node)

        def sub(topic: str, callback: Callable) -> None:
            self._subs[topic] = self.inputs.subscribe(String, topic, callback, json_data(topic))

        sub("wind/status", self.status.append)
        sub("wind/progress", self.progress.append)
        sub("analysis/events", self.events.append)
        sub("analysis/plateaus", self.plateaus.append)
        sub("analysis/prediction", self.predictions.append)
        sub("simulator/status", self._on_sim_status)
        sub("recorder/status", self.recorder.append)
        self._subs["analysis/estimate"] = self.inputs.subscribe(
            Float64MultiArray, "analysis/estimate", self._on_estimate,
            lambda m: estimate_row("analysis/estimate", m.data))
        self._pub = self.node.create_publisher(String, "wind/command", topic_qos("wind/command"))

    def _on_sim_status(self, status: dict) -> None:
        self.sim_status = status

    def _on_estimate(self, row: dict) -> None:
        self.estimate = row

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

    def _tagged(self, command: dict[str, Any] | str) -> tuple[str, str | None]:
        """The text to publish for ``command`` and the id its answer will carry.

        A dict gets an ``id`` unless it has one; text that is a JSON object without one
        gets it as its first key, where the wind node finds it even if the rest is not
        valid JSON. Other text (an array, a bad id) cannot carry one: None.
        """
        if not isinstance(command, str):
            command = dict(command)
            command.setdefault("id", next(self._ids))
            text = json.dumps(command)
            return text, command_id(text)
        cid = command_id(command)
        if cid is not None:
            return command, cid
        try:
            has_id = "id" in json.loads(command)
        except (ValueError, RecursionError, TypeError):
            has_id = False
        body = command.lstrip()
        if has_id or not body.startswith("{"):
            return command, None
        cid = next(self._ids)
        rest = body[1:]
        return f'{{"id":"{cid}"{"" if rest.lstrip().startswith("}") else ","}{rest}', cid

    def _answer(self, done: Callable[[], dict | None], timeout: float) -> dict:
        found: list[dict] = []

        def seen() -> bool:
            answer = done()
            if answer is not None:
                found.append(answer)
            return bool(found)

        if not self.spin_until(seen, timeout):
            msg = f"the wind node did not answer the command within {timeout:g} s"
            raise RigClientError(msg)
        return found[0]

    def answer(self, cid: str) -> dict | None:
        """The wind node's answer to the command with id ``cid``, if it has come."""
        return next((a for a in self.status if a.get("id") == cid), None)

    def publish(self, command: dict[str, Any] | str) -> str | None:
        """Publish a wind command without waiting; returns the id its answer will carry.

        None for text that cannot carry an id (see :meth:`send`). Call
        :meth:`wait_for_wind_node` first: a command sent before discovery is lost.
        """
        text, cid = self._tagged(command)
        self._pub.publish(String(data=text))
        return cid

    def send(self, command: dict[str, Any] | str, *, timeout: float = 10.0) -> dict:
        """Send a wind command and return the wind node's answer to *this* command.

        The answer is the one with this command's id. Text that cannot carry an id (not a
        JSON object) is preceded by a fence, a tagged command the node refuses: its
        answer is the first one after the fence's that echoes the text.
        """
        text, cid = self._tagged(command)
        self.wait_for_wind_node(timeout)
        fence = None
        if cid is None:
            fence = self.publish({"action": "fence"})
        self._pub.publish(String(data=text))
        if cid is not None:
            answer = self._answer(lambda: self.answer(cid), timeout)
        else:
            def after_fence() -> dict | None:
                i = next((i for i, a in enumerate(self.status) if a.get("id") == fence), None)
                if i is None:
                    return None
                return next((a for a in self.status[i + 1:]
                             if a.get("command") == text[:500]), None)

            answer = self._answer(after_fence, timeout)
        if answer.get("accepted") and answer.get("action") == "start":
            self.started_id = answer.get("id")
        return answer

    def wait_finished(self, *, timeout: float, on_progress: Callable[[dict], None] | None = None,
                      command_id: str | None = None) -> dict:
        """Follow the experiment of ``command_id`` on ``wind/progress`` until it ends.

        Args:
            timeout: seconds to wait at most.
            on_progress: called with each of its events, in order.
            command_id: id of the start command; default: the last this client started.

        Returns:
            Its 'finished', 'stopped' or 'replaced' event.
        """
        cid = command_id or self.started_id
        if cid is None:
            msg = "no experiment to wait for: this client has started none (give command_id)"
            raise RigClientError(msg)
        shown = 0
        end: list[dict] = []

        def done() -> bool:
            nonlocal shown
            while shown < len(self.progress) and not end:
                ev = self.progress[shown]
                shown += 1
                if ev.get("id") != cid:
                    continue  # another command's experiment
                if on_progress:
                    on_progress(ev)
                if ev.get("event") in END_EVENTS:
                    end.append(ev)
            return bool(end)

        if not self.spin_until(done, timeout):
            msg = f"the experiment did not finish within {timeout:g} s"
            raise RigClientError(msg)
        return end[0]

    def wait_for_final_counts(self, timeout: float = 20.0) -> dict:
        """The simulator's status with its final ``sent`` counts, once it is idle at the end.

        The first 'idle' status goes out just before the end-of-schedule block; this waits
        for two more, the periodic (1 s) ones, whose counts include every block.
        """
        if not self.spin_until(lambda: (self.sim_status or {}).get("state") == "idle", timeout):
            msg = f"the simulator did not go idle within {timeout:g} s: {self.sim_status}"
            raise RigClientError(msg)
        first = self._sent_status()
        if not self.spin_until(lambda: self._sent_status() >= first + 2, 10.0):
            msg = "the simulator sent no status after going idle"
            raise RigClientError(msg)
        return dict(self.sim_status or {})

    def _sent_status(self) -> int:
        """How many status messages the simulator says it has sent (its last status)."""
        return int((self.sim_status or {})["sent"]["simulator/status"])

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
