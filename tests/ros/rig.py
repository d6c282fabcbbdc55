"""Helpers for tests that run the real rig: node processes over real DDS, localhost only."""

from __future__ import annotations

import itertools
import os
import uuid
from contextlib import contextmanager

import numpy as np

from seesaw_ros.launcher import Rig

_count = itertools.count()

#: A short three-level staircase (U = 0.6, 1.0, 1.4) the record/replay tests share.
STAIRCASE = {"type": "staircase", "u_start": 0.6, "u_stop": 1.4, "step": 0.4, "dwell": 1500,
             "kick": 0.001}


def namespace() -> str:
    """A namespace of this test's own, so tests never see each other's rigs."""
    return f"/t{os.getpid()}_{next(_count)}_{uuid.uuid4().hex[:4]}"


@contextmanager
def running_rig(tmp_path, *, nodes=("simulator", "wind", "analysis"), parameters=None,
                collect_state: bool = False):
    """Start the rig in its own namespace and yield (rig, client)."""
    from seesaw_ros.nodes.client import RigClient
    from seesaw_ros.nodes.common import state_samples
    from std_msgs.msg import Float64MultiArray

    ns = namespace()
    rig = Rig(nodes=nodes, namespace=ns, parameters=parameters or {}, log_dir=tmp_path / "logs",
              extra_state_subscribers=int(collect_state))
    rig.start()
    try:
        with RigClient(ns) as client:
            client.blocks = []
            if "analysis" in nodes:
                # Volatile: a run of a few ms (a divergence) publishes all its estimates
                # before a late match (seen on Jazzy under load: the client got none).
                client.wait_for_publishers(["analysis/estimate"])
            if collect_state:
                sub = client.inputs.subscribe(Float64MultiArray, "state", client.blocks.append,
                                              state_samples)
                assert client.spin_until(lambda: sub.get_publisher_count() > 0, 20.0)
            yield rig, client
    finally:
        codes = rig.stop()
        assert all(c == 0 for c in codes.values()), (codes, _logs(tmp_path))


def _logs(tmp_path) -> str:
    return "\n".join(f"--- {p.name}\n{p.read_text()[-2000:]}"
                     for p in sorted((tmp_path / "logs").glob("*.log")))


def samples(client) -> np.ndarray:
    """All state rows the client received, in order."""
    rows = [b for b in client.blocks if len(b)]
    return np.vstack(rows) if rows else np.empty((0, 6))


def wait_matched(client, readers, timeout: float = 20.0) -> None:
    """Block until each publisher in ``readers`` ({publisher: n}) has matched n subscriptions.

    A publisher made a moment ago is matched with the rig's subscriptions only as discovery
    goes on (the wind node's often a second or more later under load), and a volatile
    topic's sample published before a reader matched never reaches it.
    """
    def short() -> dict[str, tuple[int, int]]:
        return {p.topic_name: (p.get_subscription_count(), n) for p, n in readers.items()
                if p.get_subscription_count() < n}

    assert client.spin_until(lambda: not short(), timeout), (
        f"publishers not matched within {timeout:g} s (topic: (matched, expected)): {short()}")


def run_experiment(client, profile: dict, *, timeout: float = 120.0, settle: float = 1.0):
    """Start ``profile``, wait for it to finish and for the analysis to close its plateau."""
    answer = client.send({"action": "start", "name": "test", "profile": profile}, timeout=30)
    assert answer["accepted"], answer
    client.wait_finished(timeout=timeout, command_id=answer["id"])
    levels = answer["levels"]
    client.spin_until(lambda: len(client.plateaus) >= levels, settle + 10.0)
    return answer
