"""Wind node: turns experiment commands into a wind schedule published ahead of time."""

from __future__ import annotations

import json
import math

from rclpy.node import Node
from rclpy.parameter import Parameter
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from std_msgs.msg import Float64, String

from seesaw_ros.errors import WindSpecError
from seesaw_ros.nodes.common import OK_LEVEL, diagnostic, json_message, run_node, topic_qos
from seesaw_ros.wind.commands import command_schedule, describe, parse_command
from seesaw_ros.wind.schedule import WindSchedule


class WindNode(Node):
    """Publishes the wind schedule of the current experiment on ``wind/schedule``.

    Commands arrive as JSON on ``wind/command`` (schema: msgs_docs/wind_command_schema.md)
    or at start-up in the ``experiment`` parameter. A valid command starts at the current
    sim time from the wind currently applied; an invalid one is answered on
    ``wind/status`` with the reason and leaves the running experiment untouched. The
    schedule's horizon is the experiment's end, so the simulator idles when it is done
    (a ``constant`` profile has no end).
    """

    def __init__(self) -> None:
        super().__init__("seesaw_wind")
        self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        startup = self.declare_parameter("experiment", "").value
        self.pub_schedule = self.create_publisher(String, "wind/schedule",
                                                  topic_qos("wind/schedule"))
        self.pub_status = self.create_publisher(String, "wind/status", topic_qos("wind/status"))
        self.pub_progress = self.create_publisher(String, "wind/progress",
                                                  topic_qos("wind/progress"))
        self.create_subscription(String, "wind/command", self._on_command,
                                 topic_qos("wind/command"))
        self.create_subscription(Float64, "wind/applied", self._on_applied,
                                 topic_qos("wind/applied"))
        self.create_subscription(String, "simulator/status", self._on_sim_status,
                                 topic_qos("simulator/status"))
        self.sim_idle_at: float | None = None
        self.u_applied = 0.0
        self.name: str | None = None
        self.schedule: WindSchedule | None = None
        self.level = -1
        self.finished = True
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics",
                                              topic_qos("/diagnostics"))
        self.sent = {"wind/schedule": 0, "wind/status": 0, "wind/progress": 0, "/diagnostics": 0}
        self.create_timer(1.0, self._diagnostics, clock=Clock(clock_type=ClockType.STEADY_TIME))
        if startup:
            self._start(parse_command(startup), source="parameter")  # raises: exit 2
        self.create_timer(0.02, self._progress)

    def now_tau(self) -> float:
        """Sim time in tau."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _publish(self, pub, topic: str, payload: dict) -> None:
        pub.publish(json_message(payload))
        self.sent[topic] += 1

    def _on_applied(self, msg: Float64) -> None:
        self.u_applied = float(msg.data)

    def _on_sim_status(self, msg: String) -> None:
        st = json.loads(msg.data)
        self.sim_idle_at = float(st["t"]) if st.get("state") == "idle" else None

    def _on_command(self, msg: String) -> None:
        try:
            self._start(parse_command(msg.data), source="topic")
        except WindSpecError as exc:
            self._publish(self.pub_status, "wind/status", {
                "accepted": False, "reason": str(exc), "t": self.now_tau(),
                "running": self.name, "command": msg.data[:500]})
            self.get_logger().warning(f"rejected wind command: {exc}")

    def _start(self, cmd, *, source: str) -> None:
        t0 = self.now_tau()
        running = None if self.finished else (self.name or "")
        schedule = command_schedule(cmd, t0=t0, u_now=self.u_applied, running=running)
        end = schedule.end if cmd.action == "stop" else t0 + cmd.profile.duration
        if math.isfinite(end):
            schedule = WindSchedule(schedule.times, schedule.values, kicks=schedule.kicks,
                                    plateaus=schedule.plateaus, horizon=max(end, schedule.end))
        if not self.finished and self.name is not None:
            self._publish(self.pub_progress, "wind/progress", {
                "event": "replaced" if cmd.action == "start" else "stopped",
                "name": self.name, "t": t0, "u": self.u_applied})
        self.schedule, self.level = schedule, -1
        self.name = cmd.name if cmd.action == "start" else None
        self.finished = cmd.action == "stop"
        self._publish(self.pub_schedule, "wind/schedule", schedule.to_dict())
        self._publish(self.pub_status, "wind/status", {
            "accepted": True, "action": cmd.action, "name": cmd.name, "t": t0,
            "source": source, "summary": describe(cmd), "end": end if math.isfinite(end) else None,
            "levels": len(schedule.plateaus)})
        if cmd.action == "start":
            self._publish(self.pub_progress, "wind/progress", {
                "event": "started", "name": cmd.name, "t": t0, "u": self.u_applied,
                "levels": len(schedule.plateaus), "end": end if math.isfinite(end) else None})
        self.get_logger().info(f"{describe(cmd)} at tau = {t0:g}")

    def _diagnostics(self) -> None:
        running = not self.finished and self.schedule is not None
        self.sent["/diagnostics"] += 1
        values = {"experiment": self.name or "", "running": str(running).lower(),
                  "level": self.level + 1, "u_applied": f"{self.u_applied:.6g}",
                  **{f"sent/{k}": v for k, v in self.sent.items()}}
        text = f"running {self.name or '(unnamed)'}" if running else "idle"
        self.pub_diag.publish(diagnostic(self, level=OK_LEVEL, message=text, values=values))

    def _progress(self) -> None:
        if self.finished or self.schedule is None:
            return
        t = self.now_tau()
        plateaus = self.schedule.plateaus
        level = max((i for i, p in enumerate(plateaus) if p.t0 <= t), default=-1)
        # Every level is reported once, in order, even when sim time jumped past several.
        while self.level < level:
            self.level += 1
            p = plateaus[self.level]
            self._publish(self.pub_progress, "wind/progress", {
                "event": "level", "name": self.name, "index": self.level,
                "levels": len(plateaus), "u": p.u, "leg": p.leg, "t": p.t0})
        # The simulator stops on its last sample at or before the horizon.
        idle = self.sim_idle_at is not None and self.sim_idle_at >= self.schedule.horizon - 1.0
        if t >= self.schedule.horizon or idle:
            self.finished = True
            self._publish(self.pub_progress, "wind/progress", {
                "event": "finished", "name": self.name, "t": t, "u": self.u_applied})


def main(args=None) -> int:
    """Console entry point ``seesaw-wind``."""
    return run_node(WindNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
