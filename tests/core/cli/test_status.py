"""``seesaw-rig status`` output and ``up --params-file`` names, without a rig."""

from __future__ import annotations

import io

import pytest

from seesaw_ros.cli.rig import check_ros_params_file
from seesaw_ros.cli.status import event_line, follow, format_report
from seesaw_ros.errors import ParameterError

TRANSITION = {"kind": "growing", "previous": "quiet", "t": 2443.840785033042, "u": 5.8,
              "amplitude": 0.020252763889003933, "type": "transition"}
BOUNDARY = {"u": 5.472799921894539, "direction": "up", "kind": "onset", "u_lo": 5.0,
            "u_hi": 5.8, "sigma_lo": -0.00083, "sigma_hi": 0.00057,
            "method": "plateau_sigma_interp", "u_stderr": 0.0011269750162296475, "t": 3200.0,
            "type": "boundary"}


def test_events_read_as_lines():
    """Transitions and boundaries are one readable line each; an unknown shape is its JSON."""
    assert event_line(TRANSITION) == "tau 2443.84, U = 5.8: quiet -> growing (amplitude 0.02025)"
    assert event_line(BOUNDARY) == ("tau 3200: onset boundary U = 5.4728 +- 0.0011 (up leg, "
                                    "bracket 5..5.8, plateau_sigma_interp)")
    assert event_line({"type": "boundary", "u": None}).startswith("tau ?: None boundary U = ?")
    assert event_line({"x": 1}) == '{"x": 1}'


class _Client:
    """What ``follow`` reads of a RigClient: data attributes, node names and spinning."""

    def __init__(self, stop):
        self.sim_status = {"state": "running", "t": 0.0, "u": 1.0, "variant": "full"}
        self.estimate = None
        self.progress, self.events, self.predictions = [], [TRANSITION], []
        self.stop = stop
        self.node = type("N", (), {"get_namespace": lambda s: "/r", "get_name": lambda s: "me"})()

    def node_names(self):
        return [("/r", "seesaw_simulator"), ("/r", "me"), ("/r", "tool"), ("/x", "seesaw_wind")]

    def spin_until(self, done, timeout):
        if timeout > 0:  # follow's wait between frames (gather's waits get timeout 0 here)
            self.sim_status = {**self.sim_status, "t": self.sim_status["t"] + 10.0}
            self.stop.frames += 1
            self.stop.requested = self.stop.frames >= 3
        return done()


class _Stop:
    requested = False
    frames = 0


class _Tty(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize("tty", [True, False])
def test_follow_redraws_on_a_terminal_and_appends_otherwise(tty):
    """On a TTY each frame moves the cursor up over the last and clears; else plain appends."""
    stop = _Stop()
    out = _Tty() if tty else io.StringIO()
    follow(_Client(stop), "/r", interval=0.1, timeout=0.0, as_json=False, stop=stop, out=out)
    text = out.getvalue()
    frames = [ln for ln in text.splitlines() if "simulator: running" in ln]
    assert len(frames) == 3 and "tau = 20" in frames[-1]
    assert text.count("rig /r: nodes /r/seesaw_simulator") == 3
    assert "other nodes: /r/tool" in text and "/r/me" not in text and "seesaw_wind" not in text
    if tty:
        assert text.count("\x1b[4F\x1b[J") == 2 and "---" not in text
    else:
        assert "\x1b" not in text and text.count("--- ") == 3


def test_format_report_without_nodes_says_so():
    """An empty namespace is one line saying so."""
    rep = {"namespace": "/r", "nodes": [], "other_nodes": [], "simulator": None,
           "analysis": None, "wind": None, "events": []}
    assert format_report(rep) == ["no rig nodes found in namespace /r"]


def test_format_report_shows_the_latest_prediction():
    """The last analysis/prediction payload of type 'prediction' is one readable line."""
    rep = {"namespace": "/r", "nodes": ["/r/seesaw_analysis"], "other_nodes": [],
           "simulator": None, "analysis": None, "wind": None, "events": [],
           "prediction": {"type": "prediction", "predicted_u": 5.4631, "low": 5.41,
                          "high": None, "method": "damping_trend", "after_u": 4.8,
                          "margin": 0.121}}
    assert format_report(rep)[-1] == ("  prediction: critical U = 5.4631 [5.4100, inf] "
                                      "(damping_trend, after U = 4.8, margin 12.1 %)")


@pytest.mark.parametrize(("text", "match"), [
    ("seesaw_simulator:\n  ros__parameters:\n    lookahead_min: 3.0\n",
     r"seesaw_simulator: unknown parameter 'lookahead_min' of the simulator node; it is a "
     r"parameter of the wind node"),
    ("/rig1/seesaw_analysis:\n  ros__parameters:\n    amplitude_on: -1\n",
     r"'amplitude_on' = -1.0 is out of range"),
    ("/**:\n  ros__parameters:\n    use_sim_time: true\n    amplitude_onn: 3.0\n",
     r"unknown parameter 'amplitude_onn' \(did you mean 'amplitude_on' or .*\): no rig node"),
])
def test_ros_params_files_are_checked_by_name_and_value(tmp_path, text, match):
    """Names a node does not have, and bad values, fail before any node starts."""
    f = tmp_path / "p.yaml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(ParameterError, match=match):
        check_ros_params_file(str(f))


def test_ros_params_files_take_aliases_and_other_nodes_entries(tmp_path):
    """Aliases, integers for doubles, rclpy's own names and foreign nodes pass."""
    f = tmp_path / "p.yaml"
    f.write_text("seesaw_simulator:\n  ros__parameters:\n    Q: 1.3\n    real_time_factor: 500\n"
                 "    use_sim_time: false\n/**:\n  ros__parameters:\n    lookahead_min: 3\n"
                 "other_node:\n  ros__parameters:\n    anything: 1\n", encoding="utf-8")
    check_ros_params_file(str(f))
