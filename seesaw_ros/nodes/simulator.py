"""Simulator node: integrates the model along the commanded wind and owns sim time."""

from __future__ import annotations

import math
import time

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray, String
from std_srvs.srv import SetBool, Trigger

from seesaw_ros import __version__
from seesaw_ros.errors import SeesawError
from seesaw_ros.model.gust import unit_series
from seesaw_ros.model.options import SimulatorOptions, parse_state
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.nodes.common import (
    Inputs, diagnostic, json_message, run_node,
    state_message, topic_qos, wind_message,
)
from seesaw_ros.topics import topic
from seesaw_ros.validate import wind_schedule
from seesaw_ros.nodes.parameters import (
    declare_node_parameters, model_changes, model_parameters,
)
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.turbulence import Buffeting, Turbulence

_NUMERIC = ("sample_rate", "max_step", "psi_max")


#: Blocks the simulator publishes on 'state' before it waits until every reliable
#: subscriber has acknowledged them: half the topic's history depth. A subscriber slower
#: than the integrator (a recorder on a loaded machine) then never has a block dropped
#: from the publisher's history before it got it; the integrator waits for it instead.
ACK_WINDOW = topic("state").qos.depth // 2
#: Longest single wait for the acknowledgments (wall s); the executor serves the node's
#: other callbacks between waits.
ACK_WAIT_S = 0.1


def _stamp(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


class SimulatorNode(Node):
    """Integrates along the wind schedule from ``wind/schedule`` and publishes the state.

    It waits (publishing ``/clock`` at its current time) until the schedule covers the
    next sample, and marks the end of a schedule with an empty state block, so a run is a
    pure function of parameters, initial state and schedule.
    ``real_time_factor`` 0 runs as fast as possible; 1.0 is real time. A reset puts the
    state back to the initial state but keeps time running, so ``/clock`` never goes back.
    """

    def __init__(self) -> None:
        super().__init__("seesaw_simulator")
        values = declare_node_parameters(self, "simulator")
        self.params = model_parameters(values)
        variant = values["variant"]
        opts = {k: values[k] for k in _NUMERIC}
        self.batch = values["batch_size"]
        self.rtf = values["real_time_factor"]
        self.js_period = 1.0 / values["joint_state_rate"]
        self.kick_size = values["kick_size"]
        initial = parse_state(values["initial"])
        # Integrate only once this many subscribers are matched on 'state' and on
        # 'wind/applied', so nothing published is lost to discovery still in progress
        # (the launcher sets both from the nodes it starts).
        self.min_subscribers = {"state": values["min_state_subscribers"],
                                "wind/applied": values["min_applied_subscribers"]}
        self.sim = Simulator(self.params, variant=variant,
                             options=SimulatorOptions(**opts), initial=initial)
        # Load the compiled kernel now (about 1 s from numba's cache), not on the first batch.
        Simulator(self.params, variant=variant, options=self.sim.options,
                  schedule=WindSchedule.constant(0.0)).advance(1)
        # And the gust kernel, so a first turbulent experiment does not wait for it either.
        unit_series(Turbulence(0.01, 0, time_scale=1.0, buffeting=Buffeting(0.01)), 2,
                    half_step=0.5 * self.sim.options.step)
        self.paused = False
        self._unacked = 0
        self.ack_waits = 0
        self.sent = {"state": 0, "simulator/wind": 0, "/clock": 0, "joint_states": 0,
                     "wind/applied": 0,
                     "simulator/status": 0, "/diagnostics": 0}

        self.pub_state = self.create_publisher(Float64MultiArray, "state", topic_qos("state"))
        self.pub_wind = self.create_publisher(Float64MultiArray, "simulator/wind",
                                              topic_qos("simulator/wind"))
        self.pub_clock = self.create_publisher(Clock, "/clock", topic_qos("/clock"))
        self.pub_js = self.create_publisher(JointState, "joint_states", topic_qos("joint_states"))
        self.pub_u = self.create_publisher(Float64, "wind/applied", topic_qos("wind/applied"))
        self.pub_status = self.create_publisher(String, "simulator/status",
                                                topic_qos("simulator/status"))
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics",
                                              topic_qos("/diagnostics"))
        self.inputs = Inputs(self)
        self.inputs.subscribe(String, "wind/schedule", self._on_schedule,
                              lambda m: wind_schedule(m.data))
        self.create_service(Trigger, "simulator/reset", self._on_reset)
        self.create_service(SetBool, "simulator/pause", self._on_pause)
        self.create_service(Trigger, "simulator/kick", self._on_kick)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._wall_ref = time.monotonic()
        self._sim_ref = self.sim.time
        self._last_js = 0.0
        self._last_status = 0.0
        self._last_state: tuple[str, str | None] = ("", None)
        self._end_marked = True
        self._matched = False
        # The loop timer runs only while there is work; waiting or idle it is cancelled
        # (a 1 ms timer alone kept half a core busy in rclpy's executor) and woken by the
        # inputs below or by the 20 ms poll, which also sees subscribers match and paces
        # real-time runs.
        self._loop = self.create_timer(0.001, self._step)
        self.create_timer(0.02, self._wake)
        self._publish_clock()
        self._report(force=True)

    # --- parameters ------------------------------------------------------------------
    def _on_set_parameters(self, params) -> SetParametersResult:
        # rclpy has checked types, ranges and read-only, and the shared callback open
        # bounds and choices; what is left is the model as a whole and the variant.
        try:
            new = model_changes(self.sim.params, params)
            values = {p.name: p.value for p in params}
            if "variant" in values:
                Simulator(self.sim.params, variant=values["variant"])
            batch = int(values.get("batch_size", self.batch))
            rtf = float(values.get("real_time_factor", self.rtf))
            jsr = float(values.get("joint_state_rate", 1.0 / self.js_period))
            kick = float(values.get("kick_size", self.kick_size))
            for key, topic in (("min_state_subscribers", "state"),
                               ("min_applied_subscribers", "wind/applied")):
                if key in values:
                    self.min_subscribers[topic] = int(values[key])
                    self._matched = False
        except (SeesawError, TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if new is not None:
            self.sim.params = new
        if "variant" in values:
            self.sim.set_variant(values["variant"])
        if rtf != self.rtf:
            self._wall_ref, self._sim_ref = time.monotonic(), self.sim.time
        self.batch, self.rtf, self.js_period, self.kick_size = batch, rtf, 1.0 / jsr, kick
        self._report(force=True)
        self._wake()
        return SetParametersResult(successful=True)

    # --- inputs ----------------------------------------------------------------------
    def _on_schedule(self, schedule: WindSchedule) -> None:
        self.sim.set_schedule(schedule)
        self._wall_ref, self._sim_ref = time.monotonic(), self.sim.time
        self._report()
        self._wake()

    def _on_reset(self, _req, resp):
        if not self._end_marked:
            # The run ends here: an analyzer closes it and starts afresh with the new one
            # (after a divergence it would otherwise go on saying 'diverged').
            self._mark_end()
        self.sim.reset(time=self.sim.time)
        resp.success, resp.message = True, f"state reset at tau = {self.sim.time:g}"
        self._report(force=True)
        self._wake()
        return resp

    def _on_pause(self, req, resp):
        self.paused = bool(req.data)
        self._wall_ref, self._sim_ref = time.monotonic(), self.sim.time
        resp.success = True
        resp.message = ("paused" if self.paused else "resumed") + f" at tau = {self.sim.time:g}"
        self._report(force=True)
        self._wake()
        return resp

    def _on_kick(self, _req, resp):
        if self.sim.status == "diverged":
            resp.success, resp.message = False, "diverged: reset first"
            return resp
        self.sim.kick(self.kick_size)
        resp.success = True
        resp.message = f"kicked dpsi += {self.kick_size:g} at tau = {self.sim.time:g}"
        return resp

    # --- the loop --------------------------------------------------------------------
    def run_state(self) -> str:
        """One word for what the simulator is doing."""
        if self.sim.status == "diverged":
            return "diverged"
        if self.paused:
            return "paused"
        if self.sim.schedule is None or not self._subscribers_matched():
            return "waiting"
        if self.sim.available() > 0:
            return "running"
        # At the horizon of a rolling schedule more will come: wait; at a final one: done.
        # A settled level waits for the rest of the experiment, even in a final schedule.
        return "idle" if self.sim.schedule.final and not self.sim.holding() else "waiting"

    def _subscribers_matched(self) -> bool:
        if self._matched:
            return True
        counts = {"state": self.pub_state.get_subscription_count(),
                  "wind/applied": self.pub_u.get_subscription_count()}
        self._matched = all(counts[k] >= n for k, n in self.min_subscribers.items())
        return self._matched

    def _wake(self) -> None:
        if self._loop.is_canceled():
            self._loop.reset()

    def _step(self) -> None:
        # Several batches per timer tick (at most ~20 ms), so the timer's period does not
        # idle the integrator; services and the schedule are still served between ticks.
        deadline = time.monotonic() + 0.02
        while True:
            if not self._advance_once():
                self._loop.cancel()
                return
            if time.monotonic() >= deadline:
                return

    def _advance_once(self) -> bool:
        """Advance and publish one batch; False when there is nothing to do now."""
        state = self.run_state()
        if state != "running":
            if state == "idle" and not self._end_marked:
                self._mark_end()
            self._report()
            return False
        n = min(self.batch, self.sim.available())
        if self.rtf > 0.0:
            target = self._sim_ref + (time.monotonic() - self._wall_ref) * self.rtf
            due = math.floor((target - self.sim.time) * self.sim.options.sample_rate)
            # Paced: a block per ~20 ms of wall time at most, not thousands of tiny ones.
            enough = min(n, max(1, math.ceil(0.02 * self.rtf * self.sim.options.sample_rate)))
            if due < enough:
                return False
            n = min(n, due)
        if self._unacked >= ACK_WINDOW:
            if not self._all_acked():
                self.ack_waits += 1
                return True
            self._unacked = 0
        chunk = self.sim.advance(n)
        if len(chunk.samples):
            self._unacked += 1
            self._end_marked = False
            # The wind first: the analysis holds a state block until its wind is there.
            self.pub_wind.publish(wind_message(chunk.samples[:, 0], chunk.wind))
            self.sent["simulator/wind"] += 1
            self.pub_state.publish(state_message(chunk.samples))
            self.sent["state"] += 1
            self.pub_u.publish(Float64(data=float(chunk.samples[-1, 5])))
            self.sent["wind/applied"] += 1
            self._publish_clock()
            now = time.monotonic()
            if now - self._last_js >= self.js_period:
                self._last_js = now
                row = chunk.samples[-1]
                js = JointState(name=["psi", "w"], position=[row[1], row[3]],
                                velocity=[row[2], row[4]])
                js.header.stamp = _stamp(row[0])
                self.pub_js.publish(js)
                self.sent["joint_states"] += 1
        if self.sim.holding():
            # The level settled: say so at once (reliable status), the wind node answers
            # with the rest of the experiment from this time.
            self._report(force=True)
            return False
        if chunk.status == "diverged":
            self.get_logger().error(f"diverged at tau = {self.sim.time:g}: |psi| > "
                                    f"{self.sim.options.psi_max:g} or non-finite state")
            self._report(force=True)
            return False
        self._report()
        return True

    def _all_acked(self) -> bool:
        wait = Duration(nanoseconds=int(ACK_WAIT_S * 1e9))
        return all(pub.wait_for_all_acked(wait) for pub in (self.pub_state, self.pub_wind))

    def _mark_end(self) -> None:
        # End-of-run marker: an empty block, in order with the data, so an analyzer
        # closes its last plateau the same way live and in replay.
        self.pub_state.publish(state_message(np.empty((0, 6))))
        self.sent["state"] += 1
        self._end_marked = True

    def _publish_clock(self) -> None:
        self.pub_clock.publish(Clock(clock=_stamp(self.sim.time)))
        self.sent["/clock"] += 1

    def status(self) -> dict:
        """The simulator's status as a JSON-ready mapping."""
        return {
            "state": self.run_state(), "waiting_for": self.waiting_for(),
            "t": self.sim.time, "u": self.sim.wind(),
            "variant": self.sim.variant, "params": self.sim.params.to_dict(),
            "sample_rate": self.sim.options.sample_rate, "step": self.sim.options.step,
            "real_time_factor": self.rtf, "version": __version__, "sent": dict(self.sent),
            "settled": list(self.sim.settled) if self.sim.settled else None,
        }

    def waiting_for(self) -> str | None:
        """What a waiting simulator needs: 'schedule', 'subscribers', 'settle' or 'horizon'."""
        if self.run_state() != "waiting":
            return None
        if not self._subscribers_matched():
            return "subscribers"
        if self.sim.schedule is None:
            return "schedule"
        return "settle" if self.sim.holding() else "horizon"

    def _report(self, *, force: bool = False) -> None:
        now = time.monotonic()
        state = (self.run_state(), self.waiting_for())
        if not force and state == self._last_state and now - self._last_status < 1.0:
            return
        if state != self._last_state or force:
            if state[0] in ("waiting", "idle", "paused"):
                self._publish_clock()
        self._last_state, self._last_status = state, now
        st = self.status()
        self.sent["simulator/status"] += 1
        self.sent["/diagnostics"] += 1
        st["sent"] = dict(self.sent)
        self.pub_status.publish(json_message(st))
        run_state = state[0]
        level = {"diverged": DiagnosticStatus.ERROR,
                 "waiting": DiagnosticStatus.WARN}.get(run_state, DiagnosticStatus.OK)
        text = {"diverged": f"diverged at tau = {self.sim.time:g}; call simulator/reset",
                "waiting": f"waiting for {st['waiting_for']}"}.get(run_state, run_state)
        values = {"state": run_state, "t": f"{self.sim.time:.6g}", "u": f"{self.sim.wind():.6g}",
                  "variant": self.sim.variant, "waits/acknowledgment": self.ack_waits,
                  **{f"sent/{k}": v for k, v in self.sent.items()},
                  **self.inputs.diagnostic_values()}
        self.pub_diag.publish(diagnostic(self, level=level, message=text, values=values))


def main(args=None) -> int:
    """Console entry point ``seesaw-simulator``."""
    return run_node(SimulatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
