"""Continued branches of cycles against long direct simulations, special points, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.asymptotic import amplitude_no_absorber
from seesaw_ros.theory.continuation import limit_cycle_branches
from seesaw_ros.theory.direct import settled_amplitude
from seesaw_ros.theory.linear import stability_boundaries
from seesaw_ros.theory.orbits import Model, periodic_orbit

Q1000 = ModelParameters(q=1.0)
Q1022 = ModelParameters(q=1.022)
Q1022_ETA7_0 = ModelParameters(q=1.022, eta7=0.0)


@pytest.fixture(scope="module")
def preset_1022():
    return limit_cycle_branches(Q1022, u_range=(3.0, 7.0))


@pytest.fixture(scope="module")
def eta7_0():
    return limit_cycle_branches(Q1022_ETA7_0, u_range=(3.0, 7.0))


def _nearest(bs, u):
    pts = [q for b in bs.branches for q in b.points if q.stable]
    return min(pts, key=lambda q: abs(q.u - u))


def _check_against_simulation(p, bs, winds, variant="full"):
    """Each U: three runs, from 0.4, 0.7 and 1.3 times a state on the cycle, settle within 0.5 %.

    The run lasts 12 e-folds of the slowest multiplier, ln|mu|/T, and at least 4000 tau: from
    0.4 times the cycle the approach starts slower than the linearized rate.
    """
    for u in winds:
        (amp,) = bs.stable_amplitudes_at(u)
        q = _nearest(bs, u)
        dwell = max(12.0 * q.period / -math.log(q.max_multiplier), 4000.0)
        for f in (0.4, 0.7, 1.3):
            s = settled_amplitude(p, u, state0=np.multiply(q.state0, f), duration=dwell,
                                  variant=variant)
            assert s.status == "ok"
            assert s.amplitude == pytest.approx(amp, rel=5e-3), (u, f)


def test_preset_1022_branch_matches_simulation(preset_1022):
    """Q = 1.022 (eta7 = eta1/eta3): six winds across 4.1-5.9, both sides of the peak."""
    _check_against_simulation(Q1022, preset_1022, [4.3, 4.6, 4.9, 5.3, 5.6, 5.8])


def test_q1_branch_matches_simulation():
    """Q = 1: the branch born at 5.463, six winds up to 9."""
    bs = limit_cycle_branches(Q1000, u_range=(5.0, 9.0))
    _check_against_simulation(Q1000, bs, [5.6, 6.0, 6.5, 7.0, 8.0, 9.0])


def test_reduced_branch_matches_simulation():
    """The reduced model (3.29)-(3.30) at Q = 1.022: three winds of its first branch."""
    bs = limit_cycle_branches(Q1022, variant="reduced", u_range=(3.0, 7.0))
    _check_against_simulation(Q1022, bs, [4.3, 5.0, 5.7], variant="reduced")


def test_no_absorber_branch_matches_simulation_and_a0():
    """No absorber: the branch from U = 1 matches simulation and (3.44) within 0.5 %."""
    p = Q1000
    bs = limit_cycle_branches(p, variant="no_absorber", u_range=(0.5, 6.0))
    winds = [1.5, 2.0, 3.0, 4.0, 5.0, 6.0]
    _check_against_simulation(p, bs, winds, variant="no_absorber")
    for u in winds:
        assert bs.stable_amplitudes_at(u)[0] == pytest.approx(amplitude_no_absorber(p, u),
                                                              rel=5e-3)


def test_preset_branch_returns_to_trivial_state(preset_1022):
    """The 4.048 branch ends at the restabilizing Hopf point 5.953, which starts no branch."""
    hopf = [b.u for b in stability_boundaries(Q1022, u_max=7.0)]
    (b,) = preset_1022.branches
    assert b.end == "hopf"
    assert [s.type for s in b.special] == ["hopf", "hopf"]
    assert [s.u for s in b.special] == pytest.approx(hopf, abs=1e-9)
    assert all(q.stable for q in b.points)
    assert max(q.amplitude for q in b.points) == pytest.approx(0.19, abs=0.01)
    assert preset_1022.safe_wind == pytest.approx(hopf[0], abs=1e-9)
    assert preset_1022.stable_amplitudes_at(6.2) == []
    assert preset_1022.folds() == []


def test_eta7_0_fold(eta7_0):
    """eta7 = 0: one fold of cycles, located to 1e-4 (the multiplier is 1 there and a twice
    finer step moves it by less than 1e-5); stable below it, unstable back to 5.953."""
    (fold,) = eta7_0.folds()
    assert 6.5 < fold.u < 6.9
    assert abs(fold.multipliers[0] - 1.0) < 1e-5
    finer = limit_cycle_branches(Q1022_ETA7_0, u_range=(5.9, 7.0), max_step=0.025)
    assert finer.folds()[0].u == pytest.approx(fold.u, abs=1e-5)
    (b,) = eta7_0.branches
    assert [s.type for s in b.special] == ["hopf", "fold", "hopf"]
    # Independently, at fixed U: cycles exist 2e-5 below the fold and none 2e-5 above it.
    q = min(b.points, key=lambda q: abs(q.u - fold.u) + abs(q.amplitude - fold.amplitude))
    below = periodic_orbit(Q1022_ETA7_0, fold.u - 2e-5, state0=q.state0, period=q.period)
    assert below.amplitude == pytest.approx(fold.amplitude, abs=2e-3)
    with pytest.raises(TheoryError, match="did not converge"):
        periodic_orbit(Q1022_ETA7_0, fold.u + 2e-5, state0=q.state0, period=q.period)
    assert len(eta7_0.stable_amplitudes_at(6.2)) == 1
    assert eta7_0.stable_amplitudes_at(fold.u + 1e-3) == []


def _final_amplitude(p, u, state0, duration):
    return settled_amplitude(p, u, state0=state0, duration=duration).amplitude


def test_eta7_0_fold_against_simulation(eta7_0):
    """Started on the branch 0.02 below the fold the seesaw keeps galloping at the branch
    amplitude; started from the fold's cycle 0.02 above it the galloping decays."""
    (fold,) = eta7_0.folds()
    (b,) = eta7_0.branches
    at_fold = min(b.points, key=lambda q: abs(q.u - fold.u))
    below = fold.u - 0.02
    (amp_below,) = eta7_0.stable_amplitudes_at(below)
    near = min((q for q in b.points if q.stable), key=lambda q: abs(q.u - below))
    assert _final_amplitude(Q1022_ETA7_0, below, near.state0, 60000.0) == pytest.approx(
        amp_below, rel=5e-3)
    above = _final_amplitude(Q1022_ETA7_0, fold.u + 0.02, at_fold.state0, 60000.0)
    assert above < 0.1 * fold.amplitude


def test_both_tangent_directions_give_the_same_cycles(preset_1022):
    """From -v the cycles are the same, seen at their minimum of psi: a cycle computed from
    a point of the branch started at the minimum has the same amplitude and period."""
    (b,) = preset_1022.branches
    q = b.points[len(b.points) // 2]
    m = Model(Q1022)
    from seesaw_ros.theory.orbits import periodic_orbit

    half = m.n_steps // 2
    shot = m.shoot(np.asarray(q.state0), q.period, q.u)
    i = int(np.argmin(shot.psi))
    assert abs(i - half) < m.n_steps // 8
    # state at the minimum, from half a period of the flow
    m2 = Model(Q1022, n_steps=m.n_steps)
    t_min = q.period * i / m.n_steps
    x_min = m2.shoot(np.asarray(q.state0), t_min, q.u).end
    x_min[1] = 0.0
    o = periodic_orbit(Q1022, q.u, state0=x_min, period=q.period)
    assert o.state0[0] < 0.0
    assert o.amplitude == pytest.approx(q.amplitude, rel=1e-8)
    assert o.period == pytest.approx(q.period, rel=1e-10)


def test_json_shape(preset_1022):
    """Top-level branches and safe_wind; points and special points carry the agreed keys."""
    d = preset_1022.to_dict()
    assert {"branches", "safe_wind"} <= set(d)
    b = d["branches"][0]
    assert {"from_hopf_u", "points", "special"} <= set(b)
    assert set(b["points"][0]) == {"u", "period", "amplitude", "amplitude_w", "stable",
                                   "max_multiplier"}
    assert {"type", "u", "amplitude", "period"} <= set(b["special"][0])


def test_bad_input():
    """A range without a Hopf point, a bad range or a variant without cycles: one line."""
    with pytest.raises(TheoryError, match=r"no Hopf point .* \[6, 8\]"):
        limit_cycle_branches(Q1022, u_range=(6.0, 8.0))
    with pytest.raises(TheoryError, match="u_range"):
        limit_cycle_branches(Q1022, u_range=(5.0, 4.0))
    with pytest.raises(TheoryError, match="variant 'linear'"):
        limit_cycle_branches(Q1022, variant="linear")


LOW_DAMPING = ModelParameters(q=1.02, beta2=0.01)


@pytest.fixture(scope="module")
def low_damping():
    return limit_cycle_branches(LOW_DAMPING, u_range=(7.0, 9.0), max_step=0.1)


def test_hopf_points_beyond_the_stability_boundaries(low_damping):
    """beta2 = 0.01: the trivial state is unstable on all of [7, 9], yet a second pair
    crosses the axis at two winds; both start or end branches."""
    assert stability_boundaries(LOW_DAMPING, u_max=9.0, u_lo=7.0) == ()
    assert low_damping.hopf_u == pytest.approx((7.29648, 7.64183), abs=1e-5)
    from seesaw_ros.theory.continuation import _axis_real_part

    for u in low_damping.hopf_u:
        assert abs(_axis_real_part(LOW_DAMPING, "full", u)) < 1e-9
    assert [b.from_hopf_u for b in low_damping.branches] == list(low_damping.hopf_u)


def _separation_rate(p, u, cycle, perturbed, duration, window):
    """Growth rate per tau of the windowed maximum of |w - w_cycle| between two runs."""
    from seesaw_ros.model.options import SimulatorOptions
    from seesaw_ros.model.simulator import Simulator
    from seesaw_ros.wind.schedule import WindSchedule

    runs = [Simulator(p, options=SimulatorOptions(sample_rate=4.0),
                      schedule=WindSchedule.constant(u), initial=np.asarray(x, float)
                      ).run(duration) for x in (cycle, perturbed)]
    t = runs[0].column("t")
    sep = np.abs(runs[1].column("w") - runs[0].column("w"))
    edges = np.arange(0.1 * duration, duration - window, window)
    mx = [sep[(t >= a) & (t < a + window)].max() for a in edges]
    return np.polyfit(edges + 0.5 * window, np.log(mx), 1)[0]


def test_torus_point(low_damping):
    """The branch from 7.296 is unstable by a complex pair (the trivial state's other pair)
    until a torus point near 8.42, located where that pair has |mu| = 1 (1e-6); in direct
    simulation a small deviation from the cycle along the pair's eigenvector grows (U = 8.0)
    or decays (U = 8.8) at ln|mu|/T (5 %)."""
    b = low_damping.branches[0]
    (torus,) = [s for s in b.special if s.type == "torus"]
    assert 8.3 < torus.u < 8.5
    assert min(abs(abs(m) - 1.0) for m in torus.multipliers if m.imag > 0) < 1e-6
    assert b.stable_amplitudes_at(torus.u - 0.01) == []
    assert len(b.stable_amplitudes_at(torus.u + 0.01)) == 1
    for u in (8.0, 8.8):
        q = min(b.points, key=lambda q: abs(q.u - u))
        o = periodic_orbit(LOW_DAMPING, q.u, state0=q.state0, period=q.period)
        (mu,) = [m for m in o.multipliers if m.imag > 0]
        expected = math.log(abs(mu)) / o.period
        # Perturb along the pair's eigenvector of the monodromy, so it alone is excited.
        lam, vec = np.linalg.eig(Model(LOW_DAMPING).shoot(o.state0, o.period, q.u).monodromy)
        v = vec[:, np.argmin(np.abs(lam - mu))]
        x0 = np.asarray(o.state0) + 1e-4 * np.real(v) / np.abs(v).max()
        rate = _separation_rate(LOW_DAMPING, q.u, o.state0, x0, 4.0 / abs(expected), 400.0)
        assert rate == pytest.approx(expected, rel=0.05)


@pytest.mark.slow
def test_multiplier_next_to_the_subcritical_hopf_point():
    """eta7 = 0, the unstable cycle at U ~ 5.970 (amplitude 0.055) has mu = 1 + 9.7e-5: in
    direct simulation a deviation along its eigenvector grows at ln(mu)/T = 1.56e-5 /tau
    (3 %; measured 1.5 % low, the deviation reaching 1e-2 of the amplitude by the end)."""
    (b,) = limit_cycle_branches(Q1022_ETA7_0, u_range=(5.9, 6.8)).branches
    q = min((q for q in b.points if not q.stable), key=lambda q: abs(q.max_multiplier - 1.0001))
    o = periodic_orbit(Q1022_ETA7_0, q.u, state0=q.state0, period=q.period)
    mu = o.multipliers[0]
    assert mu.imag == 0.0 and 5e-5 < mu.real - 1.0 < 2e-4
    expected = math.log(mu.real) / o.period
    lam, vec = np.linalg.eig(Model(Q1022_ETA7_0).shoot(o.state0, o.period, q.u).monodromy)
    v = np.real(vec[:, np.argmin(np.abs(lam - mu))])
    x0 = np.asarray(o.state0) + 1e-4 * v / np.abs(v).max()
    rate = _separation_rate(Q1022_ETA7_0, q.u, o.state0, x0, 4.0 / expected, 4000.0)
    assert rate == pytest.approx(expected, rel=0.03)
