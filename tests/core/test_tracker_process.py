"""The modal tracker's child process, which the analysis node feeds (no ROS needed)."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from seesaw_ros.analysis.modal_stream import ModalTracker, modal_payload
from seesaw_ros.model.parameters import preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.nodes.tracker_process import TrackerProcess
from seesaw_ros.wind.profiles import profile_from_dict


def _blocks() -> list[tuple[np.ndarray, np.ndarray]]:
    """Three 500 tau plateaus in 5 % gusts, in blocks of 400 rows with their applied wind,
    then the end marker."""
    prof = profile_from_dict({"type": "staircase", "levels": [3.0, 3.3, 3.6], "dwell": 500,
                              "kick": 0.001, "turbulence": {"intensity": 0.05,
                                                            "time_scale": 10.0, "seed": 3}})
    run = Simulator(preset("paper-q1022"), schedule=prof.schedule(0.0, 0.0)).run(1500)
    rows, wind = run.samples, run.wind
    return [(rows[i:i + 400], wind[i:i + 400]) for i in range(0, len(rows), 400)] + \
        [(rows[:0], wind[:0])]


def test_the_child_gives_the_tracker_outputs_of_the_inline_calls_in_order() -> None:
    """Same payloads, same order as feeding the tracker in the caller's thread; a restart
    starts a fresh tracker there too."""
    blocks = _blocks()
    inline = ModalTracker()
    expected = [modal_payload(r) for b in blocks for r in inline.feed(*b)] + \
        [modal_payload(r) for r in inline.finish()]
    fresh = ModalTracker()
    expected += [modal_payload(r) for r in fresh.feed(*blocks[0])]
    got: list[dict] = []
    calls: list[int] = []

    def deliver(out: list) -> None:
        calls.append(len(out))
        got.extend(modal_payload(r) for r in out)

    child = TrackerProcess(deliver, name="t")
    for b in blocks:
        child.feed(*b)
    child.finish()
    child.restart()
    child.feed(*blocks[0])
    child.close()
    child.check()
    assert [p["type"] for p in expected].count("identification") >= 2
    assert got == expected
    assert len(calls) == len(blocks) + 3  # one answer per call, the restart's empty
    assert child.pending == 0
    child.close()  # idempotent


def test_a_failing_call_stops_it_and_check_raises_in_the_owner() -> None:
    got: list[list] = []
    child = TrackerProcess(got.append, name="ident")
    rows = _blocks()[0][0]
    child.feed(rows, np.zeros(3))  # wind of the wrong length: the tracker raises
    child.feed(rows, None)
    child.close()
    with pytest.raises(RuntimeError, match=r"ident process failed: .*AnalysisError"):
        child.check()
    assert got == []
    child.feed(rows, None)  # dropped: it has stopped
    assert child.pending == 0


def test_a_child_that_dies_is_reported_not_waited_for() -> None:
    child = TrackerProcess(lambda out: None, name="ident")
    os.kill(child._proc.pid, signal.SIGKILL)
    child.feed(_blocks()[0][0], None)
    child.close(timeout=5.0)
    with pytest.raises(RuntimeError, match="exited with code -9"):
        child.check()


def test_the_stop_signals_do_not_stop_the_child() -> None:
    """A Ctrl-C reaches the whole process group: the child keeps the queued work."""
    got: list[list] = []
    child = TrackerProcess(got.append, name="t")
    blocks = _blocks()
    child.feed(*blocks[0])
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        os.kill(child._proc.pid, sig)
    for b in blocks[1:]:
        child.feed(*b)
    child.close()
    child.check()
    assert len(got) == len(blocks)
