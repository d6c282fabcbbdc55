"""Live view node: streams the rig to the Foxglove app over a Foxglove WebSocket server.

A thin rclpy shell around ``seesaw_ros.live``: it subscribes to ``state``,
``analysis/estimate`` and ``analysis/events`` and logs typed JSON rows on the channels of
``seesaw_ros.live.CHANNELS`` (stamped with sim time), which the Foxglove app shows with the
shipped layout (``seesaw_ros/foxglove_layout.json``). ``seesaw-rig up --foxglove`` starts
it, bound to 127.0.0.1 unless ``--network``.
"""

from __future__ import annotations

import time
from typing import Any

import foxglove
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, String

from seesaw_ros import live
from seesaw_ros.errors import ParameterError
from seesaw_ros.nodes.common import Inputs, json_data, run_node, state_samples, use_sim_time
from seesaw_ros.nodes.parameters import declare_node_parameters
from seesaw_ros.validate import estimate_row


class LiveViewNode(Node):
    """Subscribes to the rig and logs decimated rows to a Foxglove WebSocket server."""

    def __init__(self) -> None:
        super().__init__("seesaw_live_view")
        self.inputs = Inputs(self)
        use_sim_time(self, self.inputs)
        values = declare_node_parameters(self, "live_view")
        host, port = values["host"], values["port"]
        self.decimator = live.Decimator(values["display_rate"], values["max_rate"])
        self.fox = foxglove.Context()
        ns = self.get_namespace()
        self.channels = {
            name: foxglove.Channel(live.channel_topic(ns, name), schema=schema,
                                   context=self.fox)
            for name, schema in live.CHANNELS.items()}
        try:
            self.server = foxglove.start_server(name=f"seesaw_ros {ns}", host=str(host),
                                                port=int(port), context=self.fox)
        except Exception as exc:  # noqa: BLE001 - the SDK raises its own error types
            msg = (f"live view: cannot start the Foxglove server on {host}:{port}: {exc}; "
                   "pick another --port")
            raise ParameterError(msg) from None
        self.port = self.server.port
        self.get_logger().info(f"Foxglove server listening on ws://{host}:{self.port}")
        self.inputs.subscribe(Float64MultiArray, "state", self._on_state, state_samples)
        self.inputs.subscribe(Float64MultiArray, "analysis/estimate", self._on_estimate,
                              lambda m: estimate_row("analysis/estimate", m.data))
        self.inputs.subscribe(String, "analysis/events", self._on_event,
                              json_data("analysis/events"))

    def _log(self, name: str, row: dict[str, Any]) -> None:
        self.channels[name].log(row, log_time=live.time_ns(row["t"]))

    def _on_state(self, samples: Any) -> None:
        if not len(samples):  # the end-of-schedule marker: the next run starts afresh
            self.decimator.reset()
            return
        for row in live.state_rows(self.decimator.select(samples, time.monotonic())):
            self._log("live/state", row)
        self._log("live/wind", {"t": float(samples[-1, 0]), "u": float(samples[-1, 5])})

    def _on_estimate(self, estimate: dict[str, float]) -> None:
        self._log("live/estimate", live.estimate_row(estimate))

    def _on_event(self, event: dict[str, Any]) -> None:
        self._log("live/events", live.event_row(event))

    def close(self) -> None:
        """Stop the WebSocket server (its clients see the connection close)."""
        self.server.stop()


def main(args: list[str] | None = None) -> int:
    """Console entry point ``seesaw-live-view``."""
    return run_node(LiveViewNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
