"""One bad message never takes a node down: malformed input on every topic the rig (and its
client) subscribes to, while an experiment runs, changes nothing and is counted."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from seesaw_ros.launcher import rig_environment

from .rig import running_rig, samples, wait_matched

pytestmark = pytest.mark.ros

STAIRS = {"type": "staircase", "levels": [0.6, 1.0, 1.4], "dwell": 1500, "kick": 0.001}
#: Paced so the 4500 tau experiment takes about 6 s, while the bad messages go out.
PARAMS = {"simulator": {"q": 1.022, "real_time_factor": 750.0}}
HUGE = "[" * 1_000_000  # 1 MB: nests too deep to parse

NOT_JSON = ["", "garbage{", "[]", "[1, 2]", '"text"', "null", "42", '{"t": NaN}', HUGE]
BAD_JSON = {
    # Nodes' inputs.
    "wind/schedule": [*NOT_JSON, "{}", '{"times": "abc", "values": []}',
                      '{"times": [0, 1], "values": [0]}', '{"times": [0], "values": [1e999]}'],
    "simulator/status": [*NOT_JSON, "{}", '{"state": 1, "t": 0, "u": 0}',
                         '{"state": "idle", "t": "late", "u": 0, "variant": "x", "sent": {}}'],
    # The client's inputs (analysis/events crashed `seesaw-rig status` and `wind`).
    "wind/status": [*NOT_JSON, '{"accepted": "yes", "t": 0}'],
    "wind/progress": [*NOT_JSON, '{"event": 3, "t": 0}'],
    "analysis/events": [*NOT_JSON, '{"type": "transition"}'],
    "analysis/plateaus": [*NOT_JSON, '{"type": "plateau", "u": "high"}'],
    "recorder/status": [*NOT_JSON, '{"received": []}'],
}
#: State blocks as (layout sizes, data): the layout disagrees with the data, a value is not
#: finite, times go back, or it is huge and shapeless.
BAD_STATE = [([7, 6], np.arange(6.0)), ([], np.arange(7.0)), ([2, 5], np.arange(10.0)),
             ([1, 6], np.array([1e3, math.nan, 0, 0, 0, 0.6])),
             ([2, 6], np.array([2e3, 0, 0, 0, 0, 1, 1e3, 0, 0, 0, 0, 1.0])),
             ([3], np.arange(3.0)), ([200_000, 1], np.zeros(200_000))]
#: simulator/wind blocks: the layout is not (rows, 2), a value is not finite, times go back.
BAD_WIND = [([3, 6], np.arange(6.0)), ([2, 2], np.arange(3.0)), ([1, 2], np.array([1.0, math.inf])),
            ([2, 2], np.array([5e3, 1.0, 4e3, 1.0])), ([4], np.arange(4.0))]
BAD_APPLIED = [math.nan, math.inf, -1.0, 1e6]
#: Negative seconds killed every sim-time node. Best effort: each goes out 5 times.
BAD_CLOCK = [(-1, 0), (5, 2_000_000_000)] * 5
BAD_ESTIMATE = [[1.0, 2.0], [math.nan] * 6, [1.0, 0.5, 0, 0, 0, 99.0]]
#: Subscriptions on each topic the test publishes to: the rig's nodes' (the recorder records
#: every topic, /clock besides its own clock) and the client's (c: its inputs, state).
READERS = {"wind/schedule": 2,  # simulator, recorder
           "simulator/status": 3,  # wind, recorder, c
           "state": 3,  # analysis, recorder, c
           "simulator/wind": 2,  # analysis, recorder
           "wind/applied": 2,  # wind, recorder
           "/clock": 4,  # wind, analysis, recorder (its clock and its recording)
           **{t: 2 for t in ("wind/status", "wind/progress", "analysis/events",
                             "analysis/plateaus", "recorder/status",
                             "analysis/estimate")}}  # recorder, c
BAD_COMMANDS = ["[]", "", '{"action": "start", "profile": {"type": "constant", "u": NaN}}']


def _reference(profile: dict, q: float):
    """The clean run computed with the pure core: samples and analysis payloads."""
    from seesaw_ros.analysis import (
        AnalysisSettings,
        BoundaryEstimate,
        OnsetEvent,
        PlateauReport,
    )
    from seesaw_ros.analysis.payload import record_payload
    from seesaw_ros.analysis.stream import StateStream
    from seesaw_ros.model.parameters import preset
    from seesaw_ros.model.simulator import Simulator
    from seesaw_ros.wind.profiles import profile_from_dict

    prof = profile_from_dict(profile, where="profile")
    sim = Simulator(preset("paper").replace(q=q), schedule=prof.schedule(0.0, 0.0))
    rows = sim.advance(round(prof.duration * sim.options.sample_rate)).samples
    stream = StateStream(AnalysisSettings())
    out = stream.feed(rows) + stream.finish()
    plateaus = [record_payload(r) for r in out if isinstance(r, PlateauReport)]
    events = [record_payload(r) for r in out if isinstance(r, (OnsetEvent, BoundaryEstimate))]
    return rows, json.loads(json.dumps(plateaus)), json.loads(json.dumps(events))


def test_malformed_messages_on_every_input_change_nothing_and_are_counted(tmp_path):
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension, String

    from seesaw_ros.nodes.common import topic_qos

    ref_rows, ref_plateaus, ref_events = _reference(STAIRS, 1.022)
    params = {**PARAMS, "recorder": {"output": str(tmp_path / "bag")}}
    nodes = ("simulator", "wind", "analysis", "recorder")
    with running_rig(tmp_path, nodes=nodes, parameters=params, collect_state=True) as (rig, c):
        ns = rig.namespace.rstrip("/")
        diags: dict[str, dict[str, str]] = {}
        c.node.create_subscription(
            DiagnosticArray, "/diagnostics",
            lambda m: diags.update({s.name: {kv.key: kv.value for kv in s.values}
                                    for s in m.status}), topic_qos("/diagnostics"))
        pubs = {name: c.node.create_publisher(String, name, topic_qos(name)) for name in BAD_JSON}
        pubs["state"] = c.node.create_publisher(Float64MultiArray, "state", topic_qos("state"))
        pubs["simulator/wind"] = c.node.create_publisher(Float64MultiArray, "simulator/wind",
                                                         topic_qos("simulator/wind"))
        pubs["wind/applied"] = c.node.create_publisher(Float64, "wind/applied",
                                                       topic_qos("wind/applied"))
        pubs["analysis/estimate"] = c.node.create_publisher(
            Float64MultiArray, "analysis/estimate", topic_qos("analysis/estimate"))
        pubs["/clock"] = c.node.create_publisher(Clock, f"{ns}/clock", topic_qos("/clock"))
        c.wait_for_publishers(("wind/status", "wind/progress", "simulator/status"))
        # A bad message sent before its publisher matched a node's subscription would be lost
        # on the way (volatile topics), not dropped by the node: wait for every reader.
        wait_matched(c, {pubs[t]: n for t, n in READERS.items()})
        answer = c.send({"action": "start", "name": "hostile", "profile": STAIRS}, timeout=30)
        assert answer["accepted"], answer

        def block(sizes, data):
            msg = Float64MultiArray(data=[float(x) for x in data])
            msg.layout.dim = [MultiArrayDimension(label="x", size=s, stride=s) for s in sizes]
            return msg

        # Interleaved with the run, in rounds, so each message meets a running rig.
        batches = [
            *[("/clock", Clock(clock=Time(sec=s, nanosec=n))) for s, n in BAD_CLOCK],
            *[("state", block(*b)) for b in BAD_STATE],
            *[("simulator/wind", block(*b)) for b in BAD_WIND],
            *[("wind/applied", Float64(data=u)) for u in BAD_APPLIED],
            *[("analysis/estimate", Float64MultiArray(data=d)) for d in BAD_ESTIMATE],
            *[(name, String(data=t)) for name, texts in BAD_JSON.items() for t in texts],
        ]
        for i, (name, msg) in enumerate(batches):
            pubs[name].publish(msg)
            if i % 4 == 3:
                c.spin_until(lambda: False, 0.03)
        replies = [c.send(text) for text in BAD_COMMANDS]
        assert not any(r["accepted"] for r in replies), replies
        assert not [e for e in c.progress if e.get("id") == answer["id"]
                    and e["event"] == "finished"], "the bad messages came too late"

        end = c.wait_finished(timeout=120)
        assert end["event"] == "finished"
        levels = answer["levels"]
        assert c.spin_until(lambda: len(c.plateaus) >= levels, 20.0)
        assert c.spin_until(lambda: len(samples(c)) >= len(ref_rows), 20.0)
        # The same run as the clean one computed offline: bit-identical state, equal results.
        assert np.array_equal(samples(c), ref_rows)
        assert c.plateaus == ref_plateaus
        assert c.spin_until(lambda: len(c.events) >= len(ref_events), 10.0)
        assert c.events == ref_events

        # Every node counted what it dropped (reliable topics: every one).
        sent = {name: sum(1 for n, _ in batches if n == name) for name in pubs}
        # RigClient.send puts a fence before text that cannot carry an id.
        fences = sum(1 for t in BAD_COMMANDS if not t.lstrip().startswith("{"))
        names = {node: f"{ns}/{node}" for node in ("seesaw_simulator", "seesaw_wind",
                                                   "seesaw_analysis", "seesaw_recorder")}

        expected = {("seesaw_simulator", "wind/schedule"): sent["wind/schedule"],
                    ("seesaw_analysis", "state"): sent["state"],
                    ("seesaw_analysis", "simulator/wind"): sent["simulator/wind"],
                    ("seesaw_wind", "wind/applied"): sent["wind/applied"],
                    ("seesaw_wind", "wind/command"): len(BAD_COMMANDS) + fences,
                    ("seesaw_recorder", "wind/schedule"): sent["wind/schedule"]}

        def miscounted() -> dict[tuple[str, str], tuple[str | None, int]]:
            """(node, topic): (counted, sent) where the two differ."""
            got = {k: diags.get(names[k[0]], {}).get(f"rejected/{k[1]}") for k in expected}
            return {k: (got[k], n) for k, n in expected.items() if got[k] != str(n)}

        assert c.spin_until(lambda: not miscounted(), 10.0), miscounted()
        # Keep-last-1 and best-effort topics may lose any one message on the way (on a loaded
        # machine, every one of a burst): send one more bad message at a time until each node
        # has counted one, so that the count, not the delivery, is what is tested.
        lossy = (("seesaw_wind", "simulator/status"), ("seesaw_wind", "/clock"),
                 ("seesaw_analysis", "/clock"), ("seesaw_recorder", "/clock"),
                 ("seesaw_recorder", "simulator/status"))
        again = {"/clock": Clock(clock=Time(sec=-1, nanosec=0)),
                 "simulator/status": String(data=BAD_JSON["simulator/status"][0])}

        def lossy_counted() -> bool:
            return all(int(diags.get(names[n], {}).get(f"rejected/{t}", "0")) >= 1
                       for n, t in lossy)

        for _ in range(30):
            if lossy_counted():
                break
            for topic, msg in again.items():
                pubs[topic].publish(msg)
                sent[topic] += 1
            c.spin_until(lossy_counted, 1.5)  # /diagnostics come at 1 Hz
        d = {k: diags[v] for k, v in names.items()}
        for node, topic in lossy:
            assert 1 <= int(d[node][f"rejected/{topic}"]) <= sent[topic], (node, topic, d[node])
        for topic in ("wind/status", "wind/progress", "analysis/events", "analysis/plateaus",
                      "recorder/status", "analysis/estimate"):
            assert c.inputs.rejected[topic] >= 1, (topic, c.inputs.rejected)
        for topic in ("wind/status", "wind/progress", "analysis/events", "analysis/plateaus"):
            assert c.inputs.rejected[topic] == sent[topic], (topic, c.inputs.rejected)

        # The CLI's own client survives the latched bad events too.
        st = subprocess.run([sys.executable, "-m", "seesaw_ros.cli", "status", "--namespace",
                             ns], check=False, env=rig_environment(), capture_output=True,
                            text=True, timeout=60)
        assert st.returncode == 0 and "Traceback" not in st.stderr, st.stderr
        assert "simulator: idle" in st.stdout, st.stdout
    # Logged, but rate-limited: the 13 bad schedules, sent one after another, gave one line.
    log = (tmp_path / "logs" / "simulator.log").read_text()
    lines = [x for x in log.splitlines() if "rejected a message on wind/schedule" in x]
    assert len(lines) == 1 and "(1 so far)" in lines[0], lines
