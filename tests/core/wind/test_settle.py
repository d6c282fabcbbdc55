"""Settling plateaus: the rule, its check points, the criterion and the schedule surgery."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.profiles import profile_from_dict
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.settle import SettleRule, envelope_slope, is_settled, settle_from_dict

SWEEP = {"type": "sweep", "u_lo": 4.0, "u_hi": 5.0, "step": 0.5, "dwell": 5000,
         "kick": 0.001, "settle": {"tol": 1e-6}}


def _signal(sigma: float, amplitude: float = 0.2, span: float = 600.0):
    t = np.arange(0.0, span, 0.125)
    return t, amplitude * np.exp(sigma * t) * np.cos(1.01 * t)


@pytest.mark.parametrize(("d", "match"), [
    ({}, r"settle\.tol is required"),
    ({"tol": -1.0}, r"settle\.tol must be a finite number > 0, got -1"),
    ({"tol": 1e-6, "window": 10.0}, r"settle\.window = 10\.0 tau holds fewer than 10"),
    ({"tol": 1e-6, "min_dwell": 100.0}, r"settle\.min_dwell = 100\.0 is shorter than"),
    ({"tol": 1e-6, "rest": -0.1}, r"settle\.rest must be a finite number >= 0"),
    ({"tol": 1e-6, "every": True}, r"settle\.every must be a finite number > 0, got True"),
    ({"tol": 1e-6, "max": 3}, r"settle\.max is not a key of a settle rule"),
])
def test_bad_rules_name_the_key(d: dict, match: str) -> None:
    """Every bad rule is a WindSpecError naming the key and the value."""
    with pytest.raises(WindSpecError, match=match):
        settle_from_dict(d)


def test_a_bad_rule_in_a_profile_names_its_path() -> None:
    """The message carries the profile's path."""
    bad = {**SWEEP, "settle": {"tol": 0}}
    with pytest.raises(WindSpecError, match=r"^wind\.profile\.settle\.tol must be"):
        profile_from_dict(bad, where="wind.profile")


def test_check_points_are_fixed_in_sim_time() -> None:
    """Checks at t0 + min_dwell + k*every, all before the level's longest end."""
    rule = SettleRule(tol=1e-6, window=600.0, every=200.0, min_dwell=1000.0)
    assert rule.check_times(10.0, 1810.0) == [1010.0, 1210.0, 1410.0, 1610.0]
    assert rule.check_times(0.0, 900.0) == []


def test_criterion_flat_growing_and_at_rest() -> None:
    """A flat envelope is settled, one growing at 1e-4 /tau is not; tiny motion is at rest
    only when the rule says so."""
    rule = SettleRule(tol=1e-6)
    t, flat = _signal(0.0)
    assert abs(envelope_slope(t, flat)[0]) < 1e-9
    assert is_settled(rule, t, flat)
    t, grow = _signal(1e-4)
    assert envelope_slope(t, grow)[0] == pytest.approx(1e-4, rel=1e-3)
    assert not is_settled(rule, t, grow)
    t, quiet = _signal(-1e-3, amplitude=1e-3)
    assert not is_settled(rule, t, quiet)
    assert is_settled(SettleRule(tol=1e-6, rest=0.01), t, quiet)
    assert not is_settled(SettleRule(tol=1e-6, rest=0.01), *_signal(1e-4, amplitude=0.05))


def test_schedule_round_trip_keeps_rules_and_states() -> None:
    """to_dict/from_dict keep each plateau's rule and the state settings."""
    prof = profile_from_dict(SWEEP)
    s = prof.schedule(10.0, 0.0)
    assert all(p.settle == SettleRule(tol=1e-6) for p in s.plateaus)
    assert WindSchedule.from_dict(s.to_dict()) == s
    d = s.to_dict()
    d["states"] = [[10.0, 0.1, 0.0, 1.5, 0.2]]
    again = WindSchedule.from_dict(d)
    assert again.states[0].state == (0.1, 0.0, 1.5, 0.2)
    assert WindSchedule.from_dict(again.to_dict()) == again
    d["states"] = [[10.0, 0.1, 0.0, math.inf, 0.2]]
    with pytest.raises(WindSpecError, match="4 finite values"):
        WindSchedule.from_dict(d)


def test_a_settled_level_ends_and_the_rest_moves_earlier() -> None:
    """Level 1 settled at 8000 instead of 10010: the later levels start 2010 earlier,
    with their kicks, legs and numbers unchanged; nothing before 8000 changes."""
    prof = profile_from_dict(SWEEP)
    s = prof.schedule(10.0, 0.0)
    cut = s.end_plateau(1, 8000.0, prof.rest(1, 8000.0))
    assert [(p.t0, p.t1, p.u, p.leg) for p in cut.plateaus] == [
        (10.0, 5010.0, 4.0, "up"), (5010.0, 8000.0, 4.5, "up"), (8000.0, 13000.0, 5.0, "up"),
        (13000.0, 18000.0, 4.5, "down"), (18000.0, 23000.0, 4.0, "down")]
    assert [k.t for k in cut.kicks] == [10.0, 5010.0, 8000.0, 13000.0, 18000.0]
    assert cut.end == s.end - 2010.0
    t = np.linspace(0.0, 7999.0, 5000)
    assert np.array_equal(cut.at(t), s.at(t))
    assert cut.at(8000.0) == 5.0
    with pytest.raises(WindSpecError, match=r"plateau 1 \[5010\.0, 10010\.0\) cannot end at"):
        s.end_plateau(1, 3000.0, prof.rest(1, 3000.0))


def test_the_rest_enters_the_next_level_by_the_transition() -> None:
    """With a transition, the rest ramps to the next level over it."""
    prof = profile_from_dict({**SWEEP, "transition": 50.0})
    rest = prof.rest(0, 3000.0)
    assert rest.times[:3] == (3000.0, 3050.0, 8050.0)
    assert rest.values[:3] == (4.0, 4.5, 4.5)
    assert rest.plateaus[0].leg == "up"


def test_envelope_slope_uses_the_analysis_cycles() -> None:
    """The array form gives the cycles CycleAssembler gives, so the same slope."""
    from seesaw_ros.analysis.extrema import CycleAssembler, ExtremumDetector
    from seesaw_ros.analysis.growth import fit_growth_rate

    t = np.arange(0.0, 600.0, 0.125)
    psi = 0.2 * np.exp(1e-4 * t) * np.cos(1.01 * t) + 0.01 * np.cos(1.03 * t + 1.0)
    ext = ExtremumDetector().push(t, psi)
    assembler, tm, amp = CycleAssembler(), [], []
    for kind, index, te, value in zip(ext.kind, ext.index, ext.t, ext.value, strict=True):
        cycle = assembler.add(int(kind), int(index), float(te), float(value), 0.0)
        if cycle is not None:
            tm.append(cycle.estimate.t_mid)
            amp.append(cycle.estimate.amplitude)
    sigma, largest, n = envelope_slope(t, psi)
    assert n == len(amp) == 95
    assert sigma == fit_growth_rate(np.array(tm), np.array(amp)).slope
    assert largest == max(amp)
