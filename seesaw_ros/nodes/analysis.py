"""Analysis node: online amplitude, frequency and growth rate, onset events, diagnostics."""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, String

from seesaw_ros.analysis import (
    AnalysisSettings, BoundaryEstimate, OnsetEvent, OnsetState, PlateauReport,
)
from seesaw_ros.analysis.envelope import load_compiled
from seesaw_ros.analysis.modal_stream import modal_payload, prediction_text
from seesaw_ros.analysis.payload import record_payload
from seesaw_ros.analysis.stream import StateStream
from seesaw_ros.analysis.wind_join import WindJoin
from seesaw_ros.errors import SeesawError
from seesaw_ros.nodes.parameters import declare_node_parameters
from seesaw_ros.nodes.tracker_process import TrackerProcess
from seesaw_ros.nodes.common import (
    Inputs, diagnostic, estimate_message, json_message, log_info, run_node,
    state_samples, topic_qos, use_sim_time, wind_samples,
)

#: Numeric codes of the onset states in ``analysis/estimate`` (column ``state``).
STATE_CODES = {s: i for i, s in enumerate(OnsetState)}


class AnalysisNode(Node):
    """Feeds ``state`` blocks to :class:`~seesaw_ros.analysis.OnlineAnalyzer`.

    Its results depend only on the samples, never on arrival times, so a replayed bag
    gives the same events as the live run (see :class:`~seesaw_ros.analysis.stream.StateStream`
    for runs, end markers and restarts).

    The modal identification (``analysis/prediction``) runs in a child process
    (:class:`~seesaw_ros.nodes.tracker_process.TrackerProcess`) fed in the order the blocks
    arrive, so the state callback (onset analysis, estimates) never waits for it, and the
    two run on separate cores; it publishes the same payloads in the same order as if it
    ran in the callback, and :meth:`close` publishes all of them before it returns.
    """

    def __init__(self) -> None:
        super().__init__("seesaw_analysis")
        self.inputs = Inputs(self)
        use_sim_time(self, self.inputs)
        values = declare_node_parameters(self, "analysis")
        # Modal identification per plateau and the onset prediction (analysis/prediction).
        identification = bool(values.pop("identification"))
        self.settings = AnalysisSettings.from_dict(values)
        self.stream = StateStream(self.settings)
        self.join = WindJoin()
        # The tracker's calls (feed, finish) in arrival order, in its own process.
        self.identify = TrackerProcess(self._publish_modal) if identification else None
        # The compiled envelope fit (0.3 s from numba's cache) loads now, not mid-run.
        load_compiled()
        self.pub_est = self.create_publisher(Float64MultiArray, "analysis/estimate",
                                             topic_qos("analysis/estimate"))
        self.pub_events = self.create_publisher(String, "analysis/events",
                                                topic_qos("analysis/events"))
        self.pub_plateaus = self.create_publisher(String, "analysis/plateaus",
                                                  topic_qos("analysis/plateaus"))
        self.pub_prediction = self.create_publisher(String, "analysis/prediction",
                                                    topic_qos("analysis/prediction"))
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics",
                                              topic_qos("/diagnostics"))
        # The wind first, so that it is matched by the time the simulator sees 'state' matched.
        self.inputs.subscribe(Float64MultiArray, "simulator/wind", self._on_wind, wind_samples)
        self.inputs.subscribe(Float64MultiArray, "state", self._on_state, state_samples)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.received = 0
        self.samples = 0
        self.sent = {"analysis/estimate": 0, "analysis/events": 0, "analysis/plateaus": 0,
                     "analysis/prediction": 0, "/diagnostics": 0}
        self._prediction: dict = {}
        self._last_diag = 0.0
        self._last_state = self.analyzer.state
        # Heartbeat on the wall clock: sim time stands still while the simulator waits.
        self.create_timer(1.0, self._diagnostics, clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def analyzer(self):
        """The analyzer of the current run."""
        return self.stream.analyzer

    def _on_set_parameters(self, params) -> SetParametersResult:
        changes = {p.name: p.value for p in params if p.name in AnalysisSettings().to_dict()}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            new = self.settings.replace(**changes)
        except (SeesawError, TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.settings = new
        self.stream = StateStream(new)
        if self.identify is not None:
            self.identify.restart()
        self.join = WindJoin()
        self.get_logger().info("analysis settings changed: analysis restarted")
        return SetParametersResult(successful=True)

    def _on_state(self, s) -> None:
        self._check_identification()
        self.received += 1
        self.samples += len(s)
        if self.identify is not None:
            self._feed_modal(self.join.state(s))
        self._publish(self.stream.feed(s))
        if not len(s):
            return
        lt = self.analyzer.latest
        self.pub_est.publish(estimate_message((s[-1, 0], s[-1, 5], lt.amplitude, lt.frequency,
                                               lt.growth_rate, STATE_CODES[lt.state])))
        self.sent["analysis/estimate"] += 1
        if self.analyzer.state != self._last_state:
            self._last_state = self.analyzer.state
            self._diagnostics()

    def _publish(self, outputs) -> None:
        for rec in outputs:
            if isinstance(rec, PlateauReport):
                self.pub_plateaus.publish(json_message(record_payload(rec)))
                self.sent["analysis/plateaus"] += 1
            elif isinstance(rec, (OnsetEvent, BoundaryEstimate)):
                self.pub_events.publish(json_message(record_payload(rec)))
                self.sent["analysis/events"] += 1
                if isinstance(rec, OnsetEvent):
                    log_info(self, f"{rec.previous.value} -> {rec.kind.value} at "
                                   f"U = {rec.u:g}, tau = {rec.t:g}")
                else:
                    log_info(self, f"{rec.kind} boundary U = {rec.u:.4f} "
                                   f"({rec.method}, {rec.direction} leg)")

    def _on_wind(self, w) -> None:
        if self.identify is not None:
            self._feed_modal(self.join.wind(w))

    def _feed_modal(self, pairs) -> None:
        assert self.identify is not None
        for rows, wind in pairs:
            self.identify.feed(rows, wind)

    def _check_identification(self) -> None:
        if self.identify is not None:
            self.identify.check()

    def _publish_modal(self, outputs) -> None:
        for rec in outputs:
            payload = modal_payload(rec)
            self.pub_prediction.publish(json_message(payload))
            self.sent["analysis/prediction"] += 1
            if payload["type"] == "prediction":
                self._prediction = payload
                log_info(
                    self, f"prediction after U = {payload['after_u']:g}: {payload['status']}"
                    + (f", critical U = {payload['predicted_u']:.4f} ({payload['method']})"
                       if payload["predicted_u"] is not None else ""))

    def close(self) -> None:
        """Publish the last plateau of an unfinished run on shutdown, and every
        identification still queued."""
        self._publish(self.stream.finish())
        if self.identify is not None:
            self._feed_modal(self.join.flush())
            self.identify.finish()
            self.identify.close()
            self.identify.check()

    def _diagnostics(self) -> None:
        self._check_identification()
        state = self.analyzer.state
        lt = self.analyzer.latest
        galloping = state in (OnsetState.GALLOPING, OnsetState.GROWING)
        level = {OnsetState.DIVERGED: DiagnosticStatus.ERROR,
                 OnsetState.GALLOPING: DiagnosticStatus.WARN}.get(state, DiagnosticStatus.OK)
        self.sent["/diagnostics"] += 1
        values = {"state": state.value, "galloping": str(state == OnsetState.GALLOPING).lower(),
                  "amplitude": f"{lt.amplitude:.6g}", "frequency": f"{lt.frequency:.6g}",
                  "growth_rate": f"{lt.growth_rate:.6g}", "u": f"{lt.u:.6g}",
                  "t": f"{lt.t:.6g}", "received/state": self.received,
                  "prediction": prediction_text(self._prediction),
                  "received/samples": self.samples,
                  "unmatched/simulator/wind": self.join.unmatched,
                  "identification/pending": self.identify.pending if self.identify else 0,
                  **{f"sent/{k}": v for k, v in self.sent.items()},
                  **self.inputs.diagnostic_values()}
        text = f"{state.value}" + (" (oscillation growing or galloping)" if galloping else "")
        self.pub_diag.publish(diagnostic(self, level=level, message=text, values=values))
        self._last_diag = time.monotonic()


def main(args=None) -> int:
    """Console entry point ``seesaw-analysis``."""
    return run_node(AnalysisNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
