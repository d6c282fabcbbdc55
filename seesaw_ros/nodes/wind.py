"""Wind node: turns experiment commands into a wind schedule published ahead of time."""

from __future__ import annotations

import itertools
import math
import os
import time
import uuid
from pathlib import Path

from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.clock import Clock, ClockType
from std_msgs.msg import Float64, String

from seesaw_ros.errors import ParameterError, WindSpecError
from seesaw_ros.nodes.common import (
    Inputs, diagnostic, json_data, json_message, run_node, topic_qos, use_sim_time,
)
from seesaw_ros.nodes.parameters import declare_node_parameters
from seesaw_ros.validate import finite_number, ns_to_tau
from seesaw_ros.wind.envelope import Envelope, EnvelopeLoop
from seesaw_ros.wind.commands import command_id, command_schedule, describe, parse_command
from seesaw_ros.wind.fields import U_MAX
from seesaw_ros.wind.profiles import after_settled
from seesaw_ros.wind.schedule import WindSchedule


class WindNode(Node):
    """Publishes the wind schedule of the current experiment on ``wind/schedule``.

    Commands arrive as JSON on ``wind/command`` (schema: msgs_docs/wind_command_schema.md)
    or at start-up in the ``experiment`` parameter. A valid command starts at the current
    sim time from the wind currently applied; an invalid one is answered on
    ``wind/status`` with the reason and leaves the running experiment untouched.

    The published schedule is known only a rolling lookahead beyond the simulator's time
    (about ``lookahead_wall`` seconds of its observed speed, at least ``lookahead_min``
    tau, and never beyond the experiment's end, where the simulator then idles). A new
    command therefore starts exactly at the published horizon, which the simulator has not
    passed yet, and is spliced onto the old schedule there: nothing already integrated
    changes and no kick is lost.

    Every answer on ``wind/status`` and every ``wind/progress`` event carries the ``id``
    of its command (the sender's, or one made here), so a client waits for its own.

    A csv ``path`` in a command must name a file inside the ``csv_dir`` parameter (default:
    the node's working directory; symlinks and ``..`` are resolved before the check), and
    a rejection names the line and the problem, never the file's text.
    """

    def __init__(self) -> None:
        super().__init__("seesaw_wind")
        self.inputs = Inputs(self)
        # The node clock, and _advance_clock, follow each valid /clock message.
        use_sim_time(self, self.inputs, lambda t: self._advance_clock(t))
        values = declare_node_parameters(self, "wind")
        startup = values["experiment"]
        self.lookahead_wall = values["lookahead_wall"]
        self.lookahead_min = values["lookahead_min"]
        # The only directory csv paths of commands may name files in (default: the cwd).
        self.csv_dir = Path(values["csv_dir"] or os.getcwd())
        if not self.csv_dir.is_dir():
            msg = f"parameter 'csv_dir' = {str(self.csv_dir)!r} is not a directory"
            raise ParameterError(msg)
        self.lookahead = self.lookahead_min
        self._extended: tuple[float, float] | None = None  # (wall s, sim tau) then
        self.pub_schedule = self.create_publisher(String, "wind/schedule",
                                                  topic_qos("wind/schedule"))
        self.pub_status = self.create_publisher(String, "wind/status", topic_qos("wind/status"))
        self.pub_progress = self.create_publisher(String, "wind/progress",
                                                  topic_qos("wind/progress"))
        self.inputs.subscribe(String, "wind/command", self._on_command)
        self.inputs.subscribe(Float64, "wind/applied", self._on_applied,
                              lambda m: finite_number("wind/applied", m.data, low=0.0,
                                                      high=U_MAX))
        self.inputs.subscribe(String, "simulator/status", self._on_sim_status,
                              json_data("simulator/status"))
        # The envelope profile's closed loop: levels are cleared by the analysis' predictions.
        self.inputs.subscribe(String, "analysis/prediction", self._on_prediction,
                              json_data("analysis/prediction"))
        self.envelope: EnvelopeLoop | None = None
        # Ids of commands that came without one: unique to this node's run.
        self._ids = (f"wind-{os.getpid()}-{uuid.uuid4().hex[:6]}-{n}" for n in itertools.count(1))
        self.id: str | None = None  # the running (or last) experiment's command id
        self.sim_state: tuple[str, float] | None = None  # the simulator's (state, t)
        self.clock = 0.0
        self.end = math.inf
        self.horizon = -math.inf
        self.sim_idle_at: float | None = None
        self.u_applied = 0.0
        self.name: str | None = None
        self.profile = None
        self.schedule: WindSchedule | None = None
        self.level = -1
        self.finished = True
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics",
                                              topic_qos("/diagnostics"))
        self.sent = {"wind/schedule": 0, "wind/status": 0, "wind/progress": 0, "/diagnostics": 0}
        self.create_timer(1.0, self._diagnostics, clock=Clock(clock_type=ClockType.STEADY_TIME))
        if startup:
            cmd = parse_command(startup, csv_dir=self.csv_dir)  # raises: exit 2
            self._start(cmd, source="parameter", cid=cmd.id or next(self._ids))

    def now_tau(self) -> float:
        """Sim time in tau."""
        # Correctly rounded: a command must start exactly on the whole-tau horizon.
        return ns_to_tau(self.get_clock().now().nanoseconds)

    def _publish(self, pub, topic: str, payload: dict) -> None:
        pub.publish(json_message(payload))
        self.sent[topic] += 1

    def _on_applied(self, u: float) -> None:
        self.u_applied = u

    def _on_sim_status(self, st: dict) -> None:
        # Reliable, and sent on every state change: a simulator waiting at the horizon is
        # seen here even if the best-effort /clock that said so was lost.
        t = float(st["t"])
        self.sim_state = (st["state"], t)
        self.sim_idle_at = t if st["state"] == "idle" else None
        if st.get("settled"):
            self._on_settled(*map(float, st["settled"]))
        self._advance_clock(t)

    def _on_settled(self, t0: float, at: float) -> None:
        """The simulator found the level started at ``t0`` settled at ``at``: end it there.

        The later levels move earlier by what the level did not use of its dwell; the
        simulator waits at ``at`` for exactly this schedule. Repeated reports change nothing.
        """
        new = None if self.schedule is None else after_settled(self.schedule, self.profile,
                                                                   t0, at)
        if new is None:
            return
        self.schedule = new
        self.end = self.schedule.end
        self.horizon = min(self.horizon, self.end)
        self._publish_schedule()

    def _on_prediction(self, payload: dict) -> None:
        if self.envelope is None or self.finished:
            return
        d = self.envelope.update(payload)
        if d is None:
            return
        self._publish(self.pub_progress, "wind/progress", {
            "event": "envelope", "id": self.id, "name": self.name, "t": self.clock,
            "level": d.level, "u": d.u, "cleared": d.cleared, "status": d.status,
            "predicted_u": d.predicted_u})
        if not d.cleared:
            self.schedule = self.envelope.schedule
            self.end = self.schedule.end
            self.get_logger().info(f"envelope stopped before U = {d.u:g} ({d.status}, "
                                   f"predicted critical U = {d.predicted_u})")
        self._publish_schedule()

    def _on_command(self, msg: String) -> None:
        cid = command_id(msg.data) or next(self._ids)
        try:
            cmd = parse_command(msg.data, csv_dir=self.csv_dir)
            if cmd.action == "start" and self.sim_state and self.sim_state[0] == "diverged":
                text = (f"wind command: the simulator diverged at tau = {self.sim_state[1]:g}; "
                        "call simulator/reset before starting an experiment")
                raise WindSpecError(text)
            self._start(cmd, source="topic", cid=cid)
        except WindSpecError as exc:
            self._publish(self.pub_status, "wind/status", {
                "accepted": False, "id": cid, "reason": str(exc), "t": self.now_tau(),
                "running": self.name, "command": msg.data[:500]})
            self.inputs.reject("wind/command", exc)

    def _advance_clock(self, t: float) -> None:
        """Note the simulator's time; extend the rolling horizon when it comes near."""
        self.clock = max(self.clock, t)
        if self.schedule is not None and self.horizon < self.end and (
                self.clock + 0.5 * self.lookahead > self.horizon):
            self._publish_schedule()
        self._progress()

    def _publish_schedule(self) -> None:
        assert self.schedule is not None  # every caller has set one
        # Look about lookahead_wall seconds of the simulator's own speed ahead: a fast run
        # seldom waits for schedule, and a paced one takes a new command within that time.
        wall = time.monotonic()
        if self._extended is not None and wall > self._extended[0]:
            rate = max(0.0, self.clock - self._extended[1]) / (wall - self._extended[0])
            self.lookahead = max(self.lookahead_min, rate * self.lookahead_wall)
        self._extended = (wall, self.clock)
        # Whole tau: a command starts at the horizon, which is then on the sample grid.
        self.horizon = min(self.end, math.ceil(max(self.clock, self.horizon) + self.lookahead))
        if self.envelope is not None and not self.finished:
            # The simulator waits at the envelope's gate until a prediction clears more.
            self.horizon = min(self.horizon, max(self.envelope.gate(), self.clock))
        final = self.horizon >= self.end
        self._publish(self.pub_schedule, "wind/schedule",
                      self.schedule.with_horizon(self.horizon, final=final).to_dict())

    def _start(self, cmd, *, source: str, cid: str) -> None:
        # Start where the simulator cannot have been yet: the published horizon.
        t0 = max(self.now_tau(), self.clock,
                 self.horizon if math.isfinite(self.horizon) else -math.inf)
        running = None if self.finished else (self.name or "")
        u_now = self.u_applied if self.schedule is None else float(self.schedule.at(t0))
        new = command_schedule(cmd, t0=t0, u_now=u_now, running=running)
        end = new.end if cmd.action == "stop" else t0 + cmd.profile.duration
        if not self.finished and self.name is not None:
            self._publish(self.pub_progress, "wind/progress", {
                "event": "replaced" if cmd.action == "start" else "stopped",
                "id": self.id, "by": cid, "name": self.name, "t": t0, "u": u_now})
        self.schedule = new if self.schedule is None else self.schedule.splice(new, t0)
        self.end = max(end, new.end) if math.isfinite(end) else math.inf
        self.envelope = (EnvelopeLoop(cmd.profile, self.schedule)
                         if cmd.action == "start" and isinstance(cmd.profile, Envelope)
                         else None)
        self.level = -1
        self.name = cmd.name if cmd.action == "start" else None
        self.profile = cmd.profile
        self.finished = cmd.action == "stop"
        self.id = cid
        self._publish_schedule()
        self._publish(self.pub_status, "wind/status", {
            "accepted": True, "id": cid, "action": cmd.action, "name": cmd.name, "t": t0,
            "source": source, "summary": describe(cmd, running=running is not None),
            "end": self.end if math.isfinite(self.end) else None,
            "levels": len(new.plateaus)})
        if cmd.action == "start":
            self._publish(self.pub_progress, "wind/progress", {
                "event": "started", "id": cid, "name": cmd.name, "t": t0, "u": u_now,
                "levels": len(new.plateaus),
                "end": self.end if math.isfinite(self.end) else None})
        self.get_logger().info(f"{describe(cmd, running=running is not None)} at tau = {t0:g}")

    def _diagnostics(self) -> None:
        running = not self.finished and self.schedule is not None
        self.sent["/diagnostics"] += 1
        values = {"experiment": self.name or "", "running": str(running).lower(),
                  "level": self.level + 1, "u_applied": f"{self.u_applied:.6g}",
                  "simulator": self.sim_state[0] if self.sim_state else "",
                  **{f"sent/{k}": v for k, v in self.sent.items()},
                  **self.inputs.diagnostic_values()}
        text = f"running {self.name or '(unnamed)'}" if running else "idle"
        self.pub_diag.publish(diagnostic(self, level=DiagnosticStatus.OK, message=text,
                                         values=values))

    def _progress(self) -> None:
        # Driven by /clock and simulator/status as they come, not by a sim-time timer:
        # such a timer stands still with the clock, and an idle simulator sends no clock
        # (the 'finished' of a fast run came up to 2.5 s late).
        if self.finished or self.schedule is None:
            return
        t = max(self.now_tau(), self.clock)
        plateaus = self.schedule.plateaus
        level = max((i for i, p in enumerate(plateaus) if p.t0 <= t), default=-1)
        # Every level is reported once, in order, even when sim time jumped past several.
        while self.level < level:
            self.level += 1
            p = plateaus[self.level]
            self._publish(self.pub_progress, "wind/progress", {
                "event": "level", "id": self.id, "name": self.name, "index": self.level,
                "levels": len(plateaus), "u": p.u, "leg": p.leg, "t": p.t0})
        # Finished once the simulator is idle on its last sample (at or before the end),
        # not when /clock reaches the end: the last block would still be on its way, and
        # a client told 'finished' could see the simulator still running.
        idle = self.sim_idle_at is not None and self.sim_idle_at >= self.end - 1.0
        if idle:
            self.finished = True
            self._publish(self.pub_progress, "wind/progress", {
                "event": "finished", "id": self.id, "name": self.name, "t": t,
                "u": self.u_applied, "levels": len(plateaus)})


def main(args=None) -> int:
    """Console entry point ``seesaw-wind``."""
    return run_node(WindNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
