"""Periodic orbits and Floquet multipliers, checked against the slow flow and simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters, preset
from seesaw_ros.model.options import SimulatorOptions
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.theory.asymptotic import amplitude_no_absorber
from seesaw_ros.theory.continuation import limit_cycle_branches
from seesaw_ros.theory.direct import _refined
from seesaw_ros.theory.orbits import Model, collocation_orbit, periodic_orbit
from seesaw_ros.wind.schedule import WindSchedule

PAPER = preset("paper")
Q1022 = ModelParameters(q=1.022)
Q1022_ETA7_0 = ModelParameters(q=1.022, eta7=0.0)


def _peaks(p, u, variant, state0, duration):
    """Times and refined values of the maxima of psi in a simulation at constant wind."""
    sim = Simulator(p, variant=variant, options=SimulatorOptions(sample_rate=16.0),
                    schedule=WindSchedule.constant(u), initial=np.asarray(state0, float))
    c = sim.run(duration)
    psi, t = c.column("psi"), c.column("t")
    d = np.diff(psi)
    i = np.nonzero((d[:-1] > 0.0) & (d[1:] <= 0.0))[0] + 1
    return t[i], _refined(psi, i)


def _measured_rate(p, u, variant, orbit, delta, duration, skip):
    """Growth rate per tau of the peak deviation from the cycle, fitted after ``skip``."""
    x0 = np.asarray(orbit.state0) * (1.0 + delta)
    t, peaks = _peaks(p, u, variant, x0, duration)
    dev = np.abs(peaks) - orbit.amplitude  # peaks of a cycle seen at its maximum
    keep = t > skip
    return np.polyfit(t[keep], np.log(np.abs(dev[keep])), 1)[0]


@pytest.mark.parametrize("u", [1.5, 3.0, 6.0])
def test_no_absorber_multiplier_matches_slow_flow(u):
    """The slow flow dA/deta = -(a/2) A + (b/2) A^3, a = beta1 (1 - U), has the stable point
    A0^2 = a/b (3.44); linearized there d(dA)/deta = (-a/2 + 3 b A0^2 / 2) dA = a dA, so
    the nontrivial multiplier is mu = exp(eps beta1 (1 - U) T) to first order in eps. The
    averaging error is O(eps) relative in the rate: within 1 % of 1 - mu."""
    p = PAPER
    a0 = amplitude_no_absorber(p, u)
    o = periodic_orbit(p, u, variant="no_absorber", state0=[a0, 0.0, 0.0, 0.0])
    (mu,) = o.multipliers
    slow = math.exp(p.eps * p.beta1 * (1.0 - u) * o.period)
    assert abs(mu.imag) == 0.0
    assert abs(mu.real - slow) < 0.01 * (1.0 - slow)
    assert o.stable
    assert o.amplitude == pytest.approx(a0, rel=2e-3)  # (3.44) to O(eps)


def test_no_absorber_multiplier_matches_simulation():
    """The deviation of the peaks from the cycle decays at ln(mu)/T per tau (1 %)."""
    p, u = PAPER, 3.0
    o = periodic_orbit(p, u, variant="no_absorber",
                       state0=[amplitude_no_absorber(p, u), 0.0, 0.0, 0.0])
    rate = _measured_rate(p, u, "no_absorber", o, 0.02, 1500.0, 0.0)
    assert rate == pytest.approx(math.log(abs(o.multipliers[0])) / o.period, rel=0.01)


def _unstable_guess(u):
    """State on the unstable eta7 = 0 cycle near ``u``, from the branch of the Hopf point 5.953."""
    (b,) = limit_cycle_branches(Q1022_ETA7_0, u_range=(5.9, 6.8)).branches
    q = min((q for q in b.points if not q.stable), key=lambda q: abs(q.u - u))
    return q.state0, q.period


@pytest.mark.parametrize(("p", "u", "guess"), [(Q1022, 5.0, None), (Q1022_ETA7_0, 6.2, "branch")])
def test_full_multiplier_matches_simulation(p, u, guess):
    """Stable (preset, U = 5) and unstable (eta7 = 0, U = 6.2, the cycle between the
    subcritical Hopf point and the fold) cycles: the slowest deviation grows or decays at
    ln|mu|/T, measured after the absorber's pair (|mu| ~ 0.92) has died out (2 %)."""
    x0, t0 = ([0.19, 0.0, 0.0, 0.0], 2 * math.pi) if guess is None else _unstable_guess(u)
    o = periodic_orbit(p, u, state0=x0, period=t0)
    slow = math.log(o.max_multiplier) / o.period
    assert abs(slow) < 5e-3 / o.period  # within a few 1e-3 of the unit circle
    duration = min(3.0 / abs(slow), 20000.0)
    rate = _measured_rate(p, u, "full", o, 1e-3 if slow > 0 else 0.02, duration, 500.0)
    assert rate == pytest.approx(slow, rel=0.02)
    assert o.stable == (slow < 0.0)


def test_monodromy_matches_flow_differences():
    """Variational monodromy against central differences of the whole flow (1e-7)."""
    m = Model(Q1022)
    o = periodic_orbit(Q1022, 4.5, state0=[0.15, 0.0, 0.0, 0.0])
    x0 = np.asarray(o.state0)
    shot = m.shoot(x0, o.period, 4.5)
    fd = np.empty((4, 4))
    for j in range(4):
        d = np.zeros(4)
        d[j] = 1e-5
        fd[:, j] = (m.shoot(x0 + d, o.period, 4.5).end - m.shoot(x0 - d, o.period, 4.5).end) / 2e-5
    assert np.max(np.abs(shot.monodromy - fd)) < 1e-7
    du = (m.shoot(x0, o.period, 4.5 + 1e-5).end - m.shoot(x0, o.period, 4.5 - 1e-5).end) / 2e-5
    assert np.max(np.abs(shot.d_du - du)) < 1e-7


def test_multipliers_converge_in_steps():
    """256 steps per period: multipliers within 1e-8 and amplitude within 1e-6 of 1024."""
    coarse = periodic_orbit(Q1022, 4.5, state0=[0.15, 0.0, 0.0, 0.0])
    fine = periodic_orbit(Q1022, 4.5, state0=[0.15, 0.0, 0.0, 0.0], n_steps=1024)
    assert np.max(np.abs(np.subtract(coarse.multipliers, fine.multipliers))) < 1e-8
    assert coarse.amplitude == pytest.approx(fine.amplitude, rel=1e-6)


def test_orbit_is_periodic_and_phase_fixed():
    """The converged state returns to itself after one period, with psi' = 0 there."""
    o = periodic_orbit(Q1022, 4.5, state0=[0.15, 0.0, 0.0, 0.0])
    shot = Model(Q1022).shoot(np.asarray(o.state0), o.period, 4.5)
    assert o.state0[1] == 0.0
    assert np.max(np.abs(shot.end - np.asarray(o.state0))) < 1e-9


def test_bad_orbit_input():
    """No cycle where the trivial state is the only attractor; unknown variants refused."""
    with pytest.raises(TheoryError, match="did not converge"):
        periodic_orbit(Q1022, 3.0, state0=[0.1, 0.0, 0.0, 0.0])
    with pytest.raises(TheoryError, match="variant 'linear'"):
        periodic_orbit(Q1022, 4.5, variant="linear", state0=[0.1, 0.0, 0.0, 0.0])
    with pytest.raises(TheoryError, match="converged to the trivial state"):
        collocation_orbit(Q1022, 4.5, state0=[0.15, 0.0, -2.5, -2.0])


@pytest.mark.parametrize(("variant", "p", "u", "a"), [("full", Q1022, 4.5, 0.15),
                                                      ("reduced", Q1022, 5.0, 0.19),
                                                      ("no_absorber", PAPER, 3.0, 0.53)])
def test_collocation_agrees_with_shooting(variant, p, u, a):
    """solve_bvp (an independent discretization) against shooting: amplitude within 1e-6,
    period within 1e-7, multipliers within 1e-7 (measured 2e-8 on the absorber pair)."""
    o = periodic_orbit(p, u, variant=variant, state0=[a, 0.0, 0.0, 0.0])
    c = collocation_orbit(p, u, variant=variant, state0=o.state0, period=o.period)
    assert c.amplitude == pytest.approx(o.amplitude, rel=1e-6)
    assert c.period == pytest.approx(o.period, abs=1e-7)
    assert np.max(np.abs(np.subtract(c.multipliers, o.multipliers))) < 1e-7
