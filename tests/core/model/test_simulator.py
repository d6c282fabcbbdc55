"""The simulator object: chunking, determinism, kicks, low wind, divergence, A0."""

import math

import numpy as np
import pytest

from seesaw_ros.errors import ParameterError, SimulationError
from seesaw_ros.model.parameters import preset
from seesaw_ros.model.options import SimulatorOptions, parse_state
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.schedule import Kick, WindSchedule

P = preset("paper").replace(Q=1.022)
SWEEP = WindSchedule((0, 500, 500, 1500, 2500), (3.0, 3.0, 5.0, 9.0, 9.0),
                     kicks=(Kick(0.0, 0.01), Kick(500.0, 0.01), Kick(777.77, -0.02)))


def peak_amplitude(x):
    """Half peak-to-peak of 3-point parabolic extrema over a window (independent helper)."""
    i = np.arange(1, x.size - 1)
    peaks = i[((x[i] > x[i - 1]) & (x[i] >= x[i + 1])) | ((x[i] < x[i - 1]) & (x[i] <= x[i + 1]))]
    a, b, c = x[peaks - 1], x[peaks], x[peaks + 1]
    ext = b - 0.25 * (a - c) ** 2 / (a - 2 * b + c)
    return 0.5 * (ext[ext > 0].mean() - ext[ext < 0].mean())


def test_chunked_advance_equals_one_long_advance():
    """Any split of the run into chunks gives bit-identical samples."""
    one = Simulator(P, schedule=SWEEP).advance(20000).samples
    sim = Simulator(P, schedule=SWEEP)
    parts, rng = [], np.random.default_rng(3)
    left = 20000
    while left:
        n = int(min(left, rng.integers(1, 3000)))
        parts.append(sim.advance(n).samples)
        left -= n
    assert np.array_equal(one, np.vstack(parts))


def test_same_inputs_give_bit_identical_output():
    """Two simulators with the same inputs agree exactly, including time stamps."""
    a = Simulator(P, schedule=SWEEP, initial=[0.01, 0, 0, 0]).run(2000)
    b = Simulator(P, schedule=SWEEP, initial=[0.01, 0, 0, 0]).run(2000)
    assert np.array_equal(a.samples, b.samples)
    np.testing.assert_allclose(a.column("t"), np.arange(1, 16001) / 8.0, rtol=0, atol=1e-9)
    assert a.column("u")[-1] == 9.0


def test_kicks_apply_at_the_first_sample_at_or_after_their_time():
    """A schedule kick changes psi' by its size at its sample, and only there."""
    quiet = WindSchedule.constant(0.5)
    kicked = WindSchedule.constant(0.5, kicks=(Kick(10.0, 0.05),))
    a = Simulator(P, schedule=quiet).run(20).samples
    b = Simulator(P, schedule=kicked).run(20).samples
    assert np.array_equal(a, b[:, :]) is False
    assert np.array_equal(a[:79], b[:79])  # samples up to tau = 9.875 untouched
    assert np.all(a[79:, 1:5] == 0.0) and b[80, 2] != 0.0
    sim = Simulator(P, schedule=quiet)
    sim.advance(80)
    sim.kick(0.05)
    np.testing.assert_array_equal(sim.advance(80).samples, b[80:])


@pytest.mark.parametrize("schedule", [
    WindSchedule.constant(0.0, kicks=(Kick(0.0, 0.5),)),
    WindSchedule((0.0, 3000.0), (0.0, 3.0), kicks=(Kick(0.0, 0.5),)),
])
def test_zero_wind_and_ramps_from_zero_stay_finite(schedule):
    """At U = 0 and on a ramp starting at 0 the run stays finite (low-wind rule)."""
    for variant in ("full", "reduced", "linear", "no_absorber"):
        c = Simulator(P, variant=variant, schedule=schedule).run(3000)
        assert c.status == "ok" and np.all(np.isfinite(c.samples))


def test_divergence_ends_the_run_without_non_finite_samples():
    """An unbounded model stops at |psi| > psi_max with status diverged, and stays stopped."""
    hard = P.replace(cn=[-3.0, -5.867])  # destabilising cubic: no limit cycle
    sim = Simulator(hard, variant="no_absorber", schedule=WindSchedule.constant(4.0),
                    initial=[0.5, 0, 0, 0], options=SimulatorOptions(psi_max=5.0))
    c = sim.run(100000)
    assert c.status == "diverged" and sim.status == "diverged"
    assert 0 < len(c.samples) < 800000 and np.all(np.isfinite(c.samples))
    assert np.abs(c.column("psi")).max() <= 5.0
    assert sim.advance(10).samples.shape == (0, 6)
    sim.reset()
    assert sim.status == "ok" and sim.time == 0.0


def test_schedule_horizon_is_respected():
    """The simulator refuses to integrate past the schedule's horizon."""
    s = WindSchedule((0.0, 10.0), (1.0, 2.0), horizon=10.0)
    sim = Simulator(P, schedule=s)
    assert sim.available() == 80
    sim.advance(80)
    with pytest.raises(SimulationError, match=r"covers 0 more samples"):
        sim.advance(1)
    with pytest.raises(SimulationError, match=r"no wind schedule"):
        Simulator(P).advance(1)


def test_parse_state_and_options():
    """Initial states parse with omitted parts zero; bad input names the component."""
    assert parse_state("psi=0.5,w=0.1").tolist() == [0.5, 0.0, 0.1, 0.0]
    with pytest.raises(ParameterError, match=r"unknown state component 'theta'"):
        parse_state("theta=1")
    with pytest.raises(ParameterError, match=r"'psi' needs a number"):
        parse_state("psi=x")
    with pytest.raises(ParameterError, match=r"'sample_rate' = -1"):
        SimulatorOptions(sample_rate=-1)
    assert SimulatorOptions(sample_rate=8, max_step=1 / 16).steps_per_sample == 2


@pytest.mark.parametrize("u", [1.5, 2.0, 3.0])
def test_no_absorber_amplitude_matches_a0(u):
    """Steady amplitude without absorber is A0 of (3.44) within 0.5 %."""
    b1, c1, c3 = P.beta1, P.c1, P.c3
    a0 = math.sqrt(4 * b1**2 * c1 * u * (1 - u) / (3 * c3 * (c1**2 + b1**2 * u**2)))
    c = Simulator(P, variant="no_absorber", schedule=WindSchedule.constant(u),
                  initial=[0.2, 0, 0, 0]).run(30000)
    amp = peak_amplitude(c.column("psi")[-8000:])
    assert amp == pytest.approx(a0, rel=5e-3)
