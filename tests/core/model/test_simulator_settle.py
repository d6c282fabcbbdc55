"""The simulator's settle decisions and state settings: pure functions of the trajectory."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from seesaw_ros.model.parameters import PRESETS
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.profiles import after_settled, profile_from_dict
from seesaw_ros.wind.schedule import StateSet

#: eta7 = 0 at Q = 1.022: the large cycle near U = 5, which a level reaches in ~1e4 tau.
PARAMS = dataclasses.replace(PRESETS["paper-q1022"], eta7=0.0)
STAIRS = {"type": "staircase", "levels": [5.0, 5.2, 5.4], "dwell": 20000, "kick": 0.001,
          "settle": {"tol": 3e-6, "window": 600, "every": 200, "min_dwell": 1000}}
START = (0.30, 0.0, 5.0, 4.0)


def _drive(chunk: int):
    """Run the staircase like the rig does: the wind side ends each settled level."""
    prof = profile_from_dict(STAIRS)
    sched = prof.schedule(0.0, 5.0)
    sched = dataclasses.replace(sched, states=(StateSet(0.0, START),))
    end = prof.duration
    sim = Simulator(PARAMS, schedule=sched.with_horizon(end))
    rows, decisions = [], []
    while True:
        n = min(chunk, sim.available())
        if n:
            rows.append(sim.advance(n).samples)
        elif sim.holding():
            decisions.append(sim.settled)
            assert sim.available() == 0
            sched = after_settled(sched, prof, *sim.settled)
            assert after_settled(sched, prof, *sim.settled) is None  # a repeat changes nothing
            end = sched.end
            sim.set_schedule(sched.with_horizon(end))
            assert not sim.holding()
        else:
            break
    return np.concatenate(rows), decisions, sched


def test_levels_end_at_check_points_the_same_for_any_chunking() -> None:
    """Chunks of 777 samples and of 100000 give the same decisions and bit-identical
    samples; each level ends one sample after a check point, earlier than its dwell, and
    the run equals a plain run of the final schedule (no settle rules)."""
    a, dec_a, sched = _drive(100_000)
    b, dec_b, _ = _drive(777)
    assert dec_a == dec_b
    assert np.array_equal(a, b)
    assert len(dec_a) >= 2
    rule = sched.plateaus[0].settle
    for (t0, at), p in zip(dec_a, sched.plateaus, strict=False):
        assert at - 0.125 in rule.check_times(t0, t0 + STAIRS["dwell"])
        assert p.t1 == at
    assert a[-1, 0] == sched.end < profile_from_dict(STAIRS).duration
    plain = dataclasses.replace(sched, plateaus=tuple(dataclasses.replace(p, settle=None)
                                                      for p in sched.plateaus))
    sim = Simulator(PARAMS, schedule=plain.with_horizon(plain.end))
    assert np.array_equal(sim.advance(sim.available()).samples, a)


def test_the_state_setting_applies_at_its_time() -> None:
    """The first sample is one step of the model from the set state, not from zero."""
    prof = profile_from_dict({"type": "constant", "u": 5.0})
    sched = dataclasses.replace(prof.schedule(0.0, 5.0), states=(StateSet(0.0, START),))
    sim = Simulator(PARAMS, schedule=sched)
    ref = Simulator(PARAMS, schedule=prof.schedule(0.0, 5.0), initial=np.array(START))
    assert np.array_equal(sim.advance(100).samples, ref.advance(100).samples)


def test_without_a_settled_level_nothing_holds() -> None:
    """A level that never settles runs its whole dwell."""
    prof = profile_from_dict({**STAIRS, "levels": [5.0], "dwell": 1500,
                              "settle": {"tol": 1e-12, "min_dwell": 1000}})
    sim = Simulator(PARAMS, schedule=prof.schedule(0.0, 5.0).with_horizon(1500.0),
                    initial=np.array(START))
    out = sim.run(1500.0)
    assert sim.settled is None and not sim.holding()
    assert out.samples[-1, 0] == pytest.approx(1500.0)
