"""WindSchedule: interpolation, steps, holds, validation and the dict round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.schedule import Kick, Plateau, WindSchedule


def test_at_matches_numpy_interp_between_breakpoints() -> None:
    """Between distinct breakpoints U(t) is linear; numpy.interp is the reference (1e-15 rel)."""
    times = (0.0, 10.0, 25.0, 40.0, 100.0)
    values = (0.0, 2.0, 2.0, 7.5, 1.0)
    s = WindSchedule(times, values)
    t = np.random.default_rng(3).uniform(0.0, 100.0, 500)
    np.testing.assert_allclose(s.at(t), np.interp(t, times, values), rtol=1e-15, atol=1e-15)
    assert s.at(17.5) == pytest.approx(2.0, abs=1e-15)
    assert s.at(5.0) == pytest.approx(1.0, abs=1e-15)


def test_two_equal_times_make_a_step_and_the_later_value_applies() -> None:
    """At a step time the after-step value applies; just before, the before-step value."""
    s = WindSchedule((0.0, 10.0, 10.0, 20.0), (1.0, 1.0, 3.0, 3.0))
    assert s.at(10.0) == 3.0
    assert s.at(math.nextafter(10.0, 0.0)) == 1.0
    assert s.at(15.0) == 3.0


def test_holds_first_value_before_and_last_value_after() -> None:
    """Outside its breakpoints the schedule holds its end values."""
    s = WindSchedule((5.0, 15.0), (1.0, 2.0))
    assert s.at(0.0) == 1.0
    assert s.at(1e9) == 2.0
    assert s.end == 15.0


def test_array_in_array_out_and_scalar_in_float_out() -> None:
    """at() keeps the shape of its argument and returns a float for a scalar."""
    s = WindSchedule((0.0, 1.0), (0.0, 1.0))
    assert isinstance(s.at(0.5), float)
    out = s.at(np.array([[0.0, 0.25], [0.5, 1.0]]))
    assert out.shape == (2, 2)
    np.testing.assert_array_equal(out, [[0.0, 0.25], [0.5, 1.0]])


def test_kicks_are_sorted_and_arrays_exposed() -> None:
    """Kicks come out sorted by time; t_array and u_array mirror the breakpoints."""
    s = WindSchedule((0.0, 2.0), (1.0, 1.0), kicks=(Kick(2.0, 0.1), Kick(1.0, -0.1)))
    assert [k.t for k in s.kicks] == [1.0, 2.0]
    np.testing.assert_array_equal(s.t_array, [0.0, 2.0])
    np.testing.assert_array_equal(s.u_array, [1.0, 1.0])


def test_constant() -> None:
    """constant(u) holds u everywhere and declares one flat plateau to infinity."""
    s = WindSchedule.constant(2.5)
    assert s.at(0.0) == 2.5 and s.at(1e6) == 2.5
    assert s.plateaus == (Plateau(0.0, math.inf, 2.5, "flat"),)


@pytest.mark.parametrize(("times", "values", "horizon", "match"), [
    ((), (), math.inf, "non-empty"),
    ((0.0, 1.0), (1.0,), math.inf, "matching"),
    ((0.0, math.nan), (1.0, 1.0), math.inf, "finite"),
    ((0.0, 1.0), (1.0, math.inf), math.inf, "finite"),
    ((-1.0, 1.0), (1.0, 1.0), math.inf, "non-decreasing"),
    ((0.0, 2.0, 1.0), (1.0, 1.0, 1.0), math.inf, "non-decreasing"),
    ((0.0, 1.0), (1.0, -0.5), math.inf, r"U must be >= 0, got -0\.5"),
    ((1.0, 5.0), (1.0, 1.0), 0.5, "horizon 0.5 is before its first breakpoint 1.0"),
    ((0.0, 5.0), (1.0, 1.0), math.nan, "horizon nan"),
])
def test_rejects_malformed(times: tuple, values: tuple, horizon: float, match: str) -> None:
    """Each malformed schedule is refused with a message that says what is wrong."""
    with pytest.raises(WindSpecError, match=match):
        WindSchedule(times, values, horizon=horizon)


def test_dict_round_trip() -> None:
    """from_dict(to_dict(s)) == s, finite and infinite horizon alike."""
    s = WindSchedule((0.0, 10.0, 10.0), (0.0, 1.0, 2.0), kicks=(Kick(10.0, 0.01),),
                     plateaus=(Plateau(10.0, 20.0, 2.0, "up"),), horizon=20.0)
    assert WindSchedule.from_dict(s.to_dict()) == s
    c = WindSchedule.constant(1.0)
    assert c.to_dict()["horizon"] is None
    assert WindSchedule.from_dict(c.to_dict()) == c


@pytest.mark.parametrize("d", [{"values": [1.0]}, {"times": [0.0], "values": [1.0],
                                                    "kicks": [[1.0]]}])
def test_from_dict_rejects_malformed(d: dict) -> None:
    """A missing key or a short kick record is a WindSpecError, not a KeyError."""
    with pytest.raises(WindSpecError, match="malformed wind schedule"):
        WindSchedule.from_dict(d)


def test_splice_keeps_the_past_and_takes_the_new_future() -> None:
    """splice(new, at): the old breakpoints and kicks before ``at``, then the new schedule."""
    old = WindSchedule((0.0, 100.0), (1.0, 3.0), kicks=(Kick(0.0, 0.1), Kick(80.0, 0.2)),
                       horizon=40.0)
    new = WindSchedule((50.0, 60.0), (float(old.at(50.0)), 5.0), kicks=(Kick(50.0, 0.3),))
    s = old.splice(new, 50.0)
    assert s.times == (0.0, 50.0, 60.0) and s.values == (1.0, 2.0, 5.0)
    assert [k.t for k in s.kicks] == [0.0, 50.0]
    ts = [0.0, 10.0, 49.9, 50.0, 55.0, 70.0]
    assert [s.at(t) for t in ts[:3]] == [old.at(t) for t in ts[:3]]
    assert s.at(55.0) == pytest.approx(3.5, rel=1e-15) and s.at(70.0) == 5.0
    assert s.horizon == math.inf and old.with_horizon(90.0).horizon == 90.0
    rolling = old.with_horizon(90.0, final=False)
    assert WindSchedule.from_dict(rolling.to_dict()) == rolling and not rolling.final
    with pytest.raises(WindSpecError, match=r"must start at 45\.0, starts at 50\.0"):
        old.splice(new, 45.0)
