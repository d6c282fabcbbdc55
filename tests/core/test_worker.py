"""The ordered worker the analysis node runs its identification on (no ROS needed)."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from seesaw_ros.analysis.modal_stream import ModalTracker, modal_payload
from seesaw_ros.model.parameters import preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.nodes.worker import OrderedWorker
from seesaw_ros.wind.profiles import profile_from_dict


def _blocks() -> list[np.ndarray]:
    """Three 500 tau plateaus in 5 % gusts, in blocks of 400 rows, then the end marker."""
    prof = profile_from_dict({"type": "staircase", "levels": [3.0, 3.3, 3.6], "dwell": 500,
                              "kick": 0.001, "turbulence": {"intensity": 0.05,
                                                            "time_scale": 10.0, "seed": 3}})
    rows = Simulator(preset("paper-q1022"), schedule=prof.schedule(0.0, 0.0)).run(1500).samples
    return [rows[i:i + 400] for i in range(0, len(rows), 400)] + [rows[:0]]


def test_worker_gives_the_tracker_outputs_of_the_synchronous_calls_in_order() -> None:
    """Same payloads, same order as feeding the tracker in the caller's thread."""
    blocks = _blocks()
    sync = ModalTracker()
    expected = [modal_payload(r) for b in blocks for r in sync.feed(b)] + \
        [modal_payload(r) for r in sync.finish()]
    got: list[dict] = []
    worker = OrderedWorker(lambda out: got.extend(modal_payload(r) for r in out), name="t")
    tracker = ModalTracker()
    for b in blocks:
        worker.submit(tracker.feed, b)
    worker.submit(tracker.finish)
    worker.close()
    worker.check()
    assert [p["type"] for p in expected].count("identification") >= 2
    assert got == expected
    assert worker.pending == 0


def test_submit_does_not_wait_for_the_call_and_close_runs_what_is_queued() -> None:
    gate = threading.Event()
    got: list[int] = []
    worker = OrderedWorker(got.append, name="t")
    worker.submit(lambda: gate.wait() and 1)
    worker.submit(lambda x: x, 2)
    assert worker.pending == 2 and got == []  # the first call blocks; submit returned
    gate.set()
    worker.close()
    assert got == [1, 2] and worker.pending == 0
    worker.close()  # idempotent


def test_a_failing_call_stops_the_worker_and_check_raises_it_in_the_owner() -> None:
    got: list[int] = []
    worker = OrderedWorker(got.append, name="ident")

    def boom() -> int:
        raise ValueError("bad record")

    worker.submit(lambda: 1)
    worker.submit(boom)
    worker.submit(lambda: 3)
    worker.close()
    with pytest.raises(RuntimeError, match="'ident' failed: ValueError") as info:
        worker.check()
    assert isinstance(info.value.__cause__, ValueError)
    assert got == [1]
    worker.submit(lambda: 4)  # dropped: the worker has stopped
    assert worker.pending == 0 and got == [1]
