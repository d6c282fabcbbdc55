"""The Foxglove live view, checked with a real WebSocket client against the DDS topics."""

from __future__ import annotations

import json
import re
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from seesaw_ros import live
from seesaw_ros.cli.watch import History, status_line
from tests.ros.rig import running_rig, samples

pytestmark = pytest.mark.ros


#: The Foxglove SDK speaks foxglove.sdk.v1 (the successor of foxglove.websocket.v1, with
#: the same framing of the messages read here).
PROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
DISPLAY_RATE = 0.5  # rows per tau: 1500 rows for the 3000 tau run, within the server's backlog
#: Onset (growing, at about tau 2444) and its boundary (at tau 3200) of the paper preset.
PROFILE = {"type": "staircase", "levels": [5.0, 5.8], "dwell": 1500, "kick": 0.01}


def _port(log: Path, timeout: float = 30.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        text = log.read_text() if log.exists() else ""
        if m := re.search(r"ws://127\.0\.0\.1:(\d+)", text):
            return int(m.group(1))
        time.sleep(0.1)
    raise AssertionError(f"no Foxglove server address in {log}")


class Viewer:
    """A Foxglove WebSocket client that subscribes to every advertised channel."""

    def __init__(self, ws: Any) -> None:
        self.ws = ws
        assert self.ws.subprotocol in PROTOCOLS
        self.channels: dict[str, dict[str, Any]] = {}
        while len(self.channels) < len(live.CHANNELS):
            msg = json.loads(self.ws.recv(timeout=20))
            if msg["op"] == "advertise":
                self.channels.update({c["topic"]: c for c in msg["channels"]})
        self.topics = {c["id"]: t for t, c in self.channels.items()}
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": cid, "channelId": cid} for cid in self.topics]}))
        self.rows: dict[str, list[tuple[int, dict]]] = {t: [] for t in self.channels}
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        try:
            for frame in self.ws:
                if isinstance(frame, bytes) and frame[0] == 0x01:  # MessageData
                    sub, stamp = struct.unpack_from("<IQ", frame, 1)
                    self.rows[self.topics[sub]].append((stamp, json.loads(frame[13:])))
        except ConnectionClosed:  # the server stopped first
            pass

    def join(self) -> None:
        """After the connection closed: wait for the reader."""
        self._thread.join(10)


def test_foxglove_channels_carry_the_state_estimates_and_events(tmp_path: Path) -> None:
    """A WebSocket client subscribed to the live view gets typed channels whose rows are the
    DDS state decimated to the display rate, the wind, every estimate and every event; and
    ``seesaw-rig watch``, off a terminal, prints frames whose last one shows the last
    estimate and events."""
    from std_msgs.msg import Float64MultiArray

    from seesaw_ros.validate import estimate_row

    params = {"live_view": {"port": 0, "display_rate": DISPLAY_RATE, "max_rate": 1e5},
              "simulator": {"real_time_factor": 1500.0}}
    nodes = ("simulator", "wind", "analysis", "live_view")
    with running_rig(tmp_path, nodes=nodes, parameters=params, collect_state=True) as (_, client):
        estimates: list[dict] = []
        sub = client.inputs.subscribe(Float64MultiArray, "analysis/estimate", estimates.append,
                                      lambda m: estimate_row("analysis/estimate", m.data))
        assert client.spin_until(lambda: sub.get_publisher_count() > 0, 20.0)
        url = f"ws://127.0.0.1:{_port(tmp_path / 'logs' / 'live_view.log')}"
        ns = client.node.get_namespace()
        def subscribers(name: str) -> int:
            return client.node.count_subscribers(f"{ns.rstrip('/')}/{name}")

        out = tmp_path / "watch.txt"
        with out.open("w") as f:  # stdout is a file: frames as plain text
            watch = subprocess.Popen(
                [sys.executable, "-m", "seesaw_ros.cli", "watch", "--namespace", ns,
                 "--until-finished", "--interval", "0.3", "--timeout", "120"],
                stdout=f, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        try:
            with connect(url, subprotocols=PROTOCOLS, open_timeout=20) as ws:
                viewer = Viewer(ws)
                topic = {name: live.channel_topic(ns, name) for name in live.CHANNELS}
                for name, schema in live.CHANNELS.items():
                    channel = viewer.channels[topic[name]]
                    assert (channel["encoding"], channel["schemaEncoding"]) == ("json",
                                                                               "jsonschema")
                    assert json.loads(channel["schema"]) == schema
                # Every subscription is in the graph, the watch's too (it then sees the run):
                # state: analysis, live view, this client, watch; estimates: live view, and
                # this client and the watch twice each (a RigClient's own and one more).
                assert client.spin_until(lambda: subscribers("state") == 4
                                         and subscribers("analysis/estimate") == 5, 30.0)
                answer = client.send({"action": "start", "name": "live", "profile": PROFILE},
                                     timeout=30)
                assert answer["accepted"], answer
                client.wait_finished(timeout=120, command_id=answer["id"])
                end = 3000.0
                client.spin_until(lambda: estimates and estimates[-1]["t"] >= end, 30.0)
                client.spin_until(lambda: any(e["type"] == "boundary" for e in client.events), 10.0)
                deadline = time.monotonic() + 30
                while time.monotonic() < deadline and (
                        len(viewer.rows[topic["live/estimate"]]) < len(estimates)
                        or len(viewer.rows[topic["live/events"]]) < len(client.events)
                        or not viewer.rows[topic["live/state"]]
                        or viewer.rows[topic["live/state"]][-1][1]["t"] < end):
                    time.sleep(0.05)
            viewer.join()
            watch.wait(timeout=60)
        finally:
            if watch.poll() is None:
                watch.kill()
                watch.wait()
        state = samples(client)

    # State: exactly the first DDS sample of each 1/DISPLAY_RATE tau bin, values untouched.
    rows = viewer.rows[topic["live/state"]]
    t = state[:, 0]
    bins = np.floor(t * DISPLAY_RATE)
    first = state[np.r_[True, bins[1:] != bins[:-1]]]
    assert len(state) == 3000 * 8 and len(first) == 3000 * DISPLAY_RATE + 1  # t = 0.125 .. 3000
    got = np.array([[r["t"], r["psi"], r["w"], r["u"]] for _, r in rows])
    np.testing.assert_array_equal(got, first[:, [0, 1, 3, 5]])
    assert [stamp for stamp, _ in rows] == [live.time_ns(r["t"]) for _, r in rows]
    for _, row in rows[:5]:
        assert set(row) == set(live.STATE_SCHEMA["properties"])
    # Wind: the last sample of each block.
    winds = [r for _, r in viewer.rows[topic["live/wind"]]]
    assert winds and {w["u"] for w in winds} == {5.0, 5.8}
    assert {(w["t"], w["u"]) for w in winds} <= {(r[0], r[5]) for r in state}
    # Estimates: every one, the envelope and growth rate as on analysis/estimate.
    shown = [r for _, r in viewer.rows[topic["live/estimate"]]]
    assert len(shown) == len(estimates) >= 3
    for row, est in zip(shown, estimates):
        assert row == live.estimate_row(est)
    assert shown[-1]["amplitude"] > 0.01 and shown[-1]["state"] == "growing"
    # Events: every one, with its text line.
    events = [r for _, r in viewer.rows[topic["live/events"]]]
    assert [{k: v for k, v in e.items() if k != "text"} for e in events] == client.events
    assert [e["type"] for e in events] == ["transition", "boundary"]
    assert events[0]["text"] == "quiet -> growing at U = 5.8"
    # The terminal view: frames as plain text, the last with the last estimate and events.
    frames = out.read_text()
    assert watch.returncode == 0, frames[-3000:]
    assert frames.startswith("--- frame 1\n") and "\x1b[" not in frames
    last = frames.rsplit("--- frame ", 1)[1].splitlines()
    for title in ("psi (blocks) and w (dots)", "wind U", "amplitude envelope"):
        assert any(title in line for line in last)
    history = History(600.0)
    history.add_estimate(estimates[-1])
    assert last[-3] == status_line(history)
    assert last[-2:] == [f"event: {e['text']} (tau = {e['t']:.6g})" for e in events]
