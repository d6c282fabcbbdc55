"""The envelope profile's closed loop, run in the pure core."""

from __future__ import annotations

import json

import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.experiments.clearance import run_envelope
from seesaw_ros.theory.linear import growth_rate, stability_boundaries
from seesaw_ros.wind.commands import parse_command
from seesaw_ros.wind.envelope import Envelope, EnvelopeLoop
from seesaw_ros.wind.turbulence import Turbulence
from tests.core.analysis.helpers import ONSET_CASES, optimum

CASES = ONSET_CASES
GUSTS = Turbulence(0.05, 1, time_scale=10.0)


def _envelope(uc: float, turbulence: Turbulence | None = None) -> Envelope:
    # Levels every 2 % of the onset from 80 % of it; the cap far above.
    step = round(0.02 * uc, 3)
    return Envelope(round(0.8 * uc, 3), round(1.5 * uc, 3), step, 500.0, kick=0.001,
                    turbulence=turbulence)


@pytest.mark.parametrize("gusts", [None, GUSTS], ids=["smooth", "gusts"])
@pytest.mark.parametrize("case", list(CASES))
def test_envelope_stops_below_the_onset_within_5_percent(case, gusts):
    """Kicked levels of 500 tau, smooth or in 5 % gusts: it stops 3-5 % below the linear
    onset (3.98-4.03 % measured)."""
    p, variant = CASES[case]()
    uc = stability_boundaries(p, u_max=12.0, variant=variant)[0].u
    run = run_envelope(p, _envelope(uc, gusts), variant=variant)
    assert run.stopped is not None and run.stopped.status == "ok"
    assert run.highest_u < uc
    assert run.highest_u >= 0.95 * uc
    assert run.stopped.u > 0.97 * run.stopped.predicted_u
    assert all(d.cleared for d in run.decisions[:-1])


def test_at_the_optimum_gusts_stop_the_envelope_at_the_cliff_near_5():
    """Finding: the optimal tuning's margin nearly vanishes near U = 5 (sigma ~ -2e-7 /tau).
    From 4.2 in smooth wind the state-matrix fit sees past it and clears to 4 % below the
    onset 8.413; in 5 % gusts the fit's noise exceeds that margin, the predicted crossing
    falls at the cliff, and the envelope stops there, far below the onset (safe, not
    within 5 %)."""
    p = optimum()
    uc = 8.413
    smooth = run_envelope(p, Envelope(4.2, 8.4, 0.168, 500.0, kick=0.001))
    assert smooth.stopped is not None and smooth.stopped.status == "ok"
    assert 0.95 * uc <= smooth.highest_u < uc
    gusty = run_envelope(p, Envelope(4.2, 8.4, 0.168, 500.0, kick=0.001, turbulence=GUSTS))
    assert gusty.stopped is not None
    assert gusty.highest_u < 5.0
    assert 4.9 < gusty.stopped.predicted_u < 5.1
    # There the trivial state is within 2e-6 /tau of instability: the cliff, not an error.
    assert -2e-6 < growth_rate(p, gusty.stopped.predicted_u).sigma < 0


def test_loop_gates_the_schedule_and_stops_with_a_hold():
    prof = Envelope(1.0, 2.0, 0.25, 500.0, hold=300.0)
    sched = prof.schedule(0.0, 1.0)
    loop = EnvelopeLoop(prof, sched)
    assert len(sched.plateaus) == 5
    assert loop.gate() == sched.plateaus[1].t1 - 1.0
    # Prediction after level 0: still insufficient, level 2 cleared.
    d = loop.update({"type": "prediction", "after_u": 1.0, "t": 499.875,
                     "status": "insufficient", "predicted_u": None})
    assert d is not None and d.cleared and d.level == 2
    assert loop.gate() == sched.plateaus[2].t1 - 1.0
    # A stale or foreign prediction decides nothing.
    assert loop.update({"type": "prediction", "after_u": 1.0, "t": 499.875,
                        "status": "ok", "predicted_u": 9.0}) is None
    d = loop.update({"type": "prediction", "after_u": 1.25, "t": 999.875, "status": "ok",
                     "predicted_u": 1.7})
    assert d is not None and not d.cleared and d.level == 3
    new = loop.schedule
    assert new.end == sched.plateaus[2].t1 + 300.0
    assert new.plateaus[-1].u == 1.5 and new.plateaus[-1].t1 == new.end
    assert loop.gate() == float("inf")


def test_ramp_down_returns_to_the_start():
    prof = Envelope(1.0, 2.0, 0.25, 500.0, after="ramp_down", hold=200.0)
    loop = EnvelopeLoop(prof, prof.schedule(0.0, 1.0))
    loop.update({"type": "prediction", "after_u": 1.0, "t": 499.875, "status": "unstable",
                 "predicted_u": None})
    assert loop.schedule.values[-1] == 1.0
    assert loop.schedule.end == 1200.0
    assert [p.u for p in loop.schedule.plateaus] == [1.0, 1.25]


@pytest.mark.parametrize(("extra", "match"), [
    ({"fraction": 1.5}, r"profile.fraction must be in \(0, 1\], got 1.5"),
    ({"after": "land"}, "profile.after must be one of hold, ramp_down, got 'land'"),
    ({"dwell": 100}, "profile.dwell must be >= 500 tau"),
    ({"u_max": 2.0}, "profile.u_max = 2.0 must be > u_start = 3.0"),
    ({"gust": 1}, "profile.gust is not a key of a"),
])
def test_bad_envelope_commands_are_named(extra, match):
    prof = {"type": "envelope", "u_start": 3.0, "u_max": 8.0, "step": 0.25, "dwell": 1000,
            **extra}
    with pytest.raises(WindSpecError, match=match):
        parse_command(json.dumps({"action": "start", "profile": prof}))
