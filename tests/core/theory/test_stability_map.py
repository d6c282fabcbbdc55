"""The nonlinear part of the (Q, U) picture: folds, hysteresis shading, safe wind,
sensitivity to the couplings the paper does not give."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.bifurcation_map import (
    BOTH,
    GALLOPING,
    FoldCurve,
    MAP_OPTIONS,
    REST,
    branch_set,
    eta_sensitivity,
    first_root,
    robust_safe_wind,
    safe_wind,
    stability_map,
    worst_case,
)
from seesaw_ros.theory.bifurcation_map import _refine_curve_ends
from seesaw_ros.theory.continuation import limit_cycle_branches
from seesaw_ros.theory.direct import settled_amplitude
from seesaw_ros.theory.optimum import first_instability

Q1022 = preset("paper-q1022")
ETA7_0 = Q1022.replace(eta7=0.0)
#: A square-prism-like C_N (c3 < 0, c5 > 0): the first Hopf point is subcritical.
QUINTIC = [-3.0, -5.867, 40.0]


def test_safe_wind_equals_the_onset_without_a_fold_below_it():
    """Preset, Q = 1.022: no fold at all, safe wind = first instability 4.048 (1e-9)."""
    bs = branch_set(Q1022)
    assert bs.folds() == []
    assert safe_wind(Q1022) == pytest.approx(first_instability(Q1022).u, abs=1e-9)


def test_eta7_0_fold_is_above_the_onset_so_the_safe_wind_stays_there():
    """eta7 = 0, Q = 1.022: the fold near 6.72 lies above U2 = 5.953 (hysteresis on a rising
    wind), so the lowest stable cycle is still born at U1 = 4.048."""
    folds = branch_set(ETA7_0).folds()
    assert [round(f.u, 2) for f in folds] == [6.72]
    assert safe_wind(ETA7_0) == pytest.approx(first_instability(ETA7_0).u, abs=1e-9)


def _slow_flow_fold(p):
    """Lowest U at which the averaged no-absorber amplitude equation has a cycle."""
    th = np.linspace(0.0, 2 * math.pi, 2049)[:-1]

    def growth(a, u):
        mu = -p.beta1 * u / p.c1
        s, ds = a * np.cos(th), -a * np.sin(th)
        al = s - ds / mu
        cn = sum(c * al ** (2 * k + 1) for k, c in enumerate(p.cn))
        f = -p.beta1 * ds + mu * mu * cn
        return -float(np.mean(f * np.sin(th))) / a

    def u_of(a):
        return brentq(lambda u: growth(a, u), 0.3, 3.0, xtol=1e-12)

    res = minimize_scalar(u_of, bounds=(0.02, 0.3), method="bounded",
                          options={"xatol": 1e-8})
    return res.fun


def test_safe_wind_below_the_onset_where_a_fold_carries_the_branch_down():
    """Quintic C_N: subcritical first Hopf. Without absorber the safe wind is the slow-flow
    fold (abs 2e-5; measured 2e-6) below U = 1; with the absorber at Q = 1.022 it is the
    branch's fold, below U1 = 4.048."""
    p = preset("paper").replace(cn=QUINTIC)
    s0 = safe_wind(p, variant="no_absorber", u_range=(0.0, 3.0))
    assert s0 < 1.0 - 0.02
    assert s0 == pytest.approx(_slow_flow_fold(p), abs=2e-5)
    pq = p.replace(q=1.022)
    bs = branch_set(pq)
    s = safe_wind(pq)
    assert s < first_instability(pq).u - 0.1
    assert s == pytest.approx(bs.folds()[0].u, abs=1e-9)


def test_map_shades_the_hysteresis_between_the_middle_hopf_point_and_the_fold():
    """eta7 = 0, Q = 1.022: galloping on (U1, U2), both on (U2, fold), rest on (fold, U3)."""
    m = stability_map(ETA7_0, q_range=(1.0216, 1.0224), n_q=3, u_range=(3.0, 9.0), n_u=121)
    i = m.q.index(1.022)
    fold = branch_set(ETA7_0).folds()[0].u
    h = sorted(m.hopf.boundaries_at(1.022))
    u = np.asarray(m.u)
    reg = np.asarray(m.region[i])
    margin = 0.06
    assert np.all(reg[(u > h[0] + margin) & (u < h[1] - margin)] == GALLOPING)
    assert np.all(reg[(u > h[1] + margin) & (u < fold - margin)] == BOTH)
    assert np.all(reg[(u > fold + margin) & (u < h[2] - margin)] == REST)
    assert np.all(reg[u < h[0] - margin] == REST)
    assert m.safe_wind[i] == pytest.approx(h[0], abs=1e-6)
    assert any(1.022 in f.q and f.u[f.q.index(1.022)] == pytest.approx(fold, abs=1e-9)
               for f in m.folds)


def test_map_rejects_what_it_cannot_draw():
    with pytest.raises(TheoryError, match="needs the absorber"):
        stability_map(Q1022, variant="no_absorber")
    with pytest.raises(TheoryError, match="u_range"):
        stability_map(Q1022, q_range=(1.0, 1.01), n_q=2, u_range=(5.0, 4.0))


def test_eta7_sensitivity_shows_both_pictures():
    """U = 4.52: amplitude about 0.15 with eta7 = eta1/eta3 and 0.23 with eta7 = 0 (the
    issue's figures, +-0.01); a fold only for eta7 = 0; the spread says so."""
    d = eta_sensitivity(Q1022, {"eta7": [0.0, Q1022.eta7]}, u_range=(0.0, 7.5))
    scan = d["scans"]["eta7"]
    first = d["probe_u"][0]
    assert first == pytest.approx(4.524, abs=1e-3)
    amp0, amp_preset = (r["amplitude_at_probe"][0] for r in scan["values"])
    assert amp0 == pytest.approx(0.23, abs=0.01)
    assert amp_preset == pytest.approx(0.15, abs=0.01)
    assert [len(r["folds"]) for r in scan["values"]] == [1, 0]
    sp = scan["spread"]
    assert sp["amplitude"][0]["relative"] == pytest.approx((amp0 - amp_preset) / amp0)
    assert sp["n_values_with_fold"] == 1
    with pytest.raises(TheoryError, match="only the couplings"):
        eta_sensitivity(Q1022, {"eta1": [0.0]})


def test_map_options_keep_amplitudes_and_folds():
    """The map's coarse continuation agrees with the default one: amplitudes 2e-4 relative,
    the fold within 1e-4 in U (the location tolerance the issue asks for)."""
    coarse = branch_set(ETA7_0)
    fine = limit_cycle_branches(ETA7_0, u_range=(0.0, 12.0))
    assert MAP_OPTIONS["max_step"] > 0.05
    for u in (4.5, 5.0, 5.5, 6.0, 6.5):
        assert coarse.stable_amplitudes_at(u) == pytest.approx(fine.stable_amplitudes_at(u),
                                                               rel=2e-4)
    assert coarse.folds()[0].u == pytest.approx(fine.folds()[0].u, abs=1e-4)


def test_worst_case_safe_wind_never_exceeds_the_worst_first_instability():
    """Over the 2 x 2 corners of the band around Q = 1.016, beta2 = 0.0314."""
    p = preset("paper").replace(q=1.016, beta2=0.0314)
    ws = robust_safe_wind(p, n=2)
    wl = worst_case(p, n=2)
    assert ws.value <= wl.value + 1e-9
    assert ws.value == pytest.approx(safe_wind(p.replace(q=ws.q, beta2=ws.beta2)), abs=1e-12)
    assert wl.value == pytest.approx(first_root(p.replace(q=wl.q, beta2=wl.beta2)), abs=1e-9)


def test_map_cells_agree_with_direct_simulation_at_another_tuning():
    """Preset, Q = 1.03: in a 'both' cell runs started 5 % off the continued cycle (both
    sides) come back to its amplitude (0.5 %; measured 3e-6) over 20 000 tau while the
    trivial state is stable; in a 'rest' cell just above the fold the cycle's state decays
    to rest."""
    p = preset("paper").replace(q=1.03)
    m = stability_map(p, q_range=(1.03, 1.0301), n_q=2, u_range=(8.0, 9.5), n_u=61)
    bs = branch_set(p)
    fold = bs.folds()[0].u
    u2 = bs.hopf_u[1]
    mid = 0.5 * (u2 + fold)
    c = min((c for b in bs.branches for c in b.points if c.stable), key=lambda c: abs(c.u - mid))
    region = dict(zip(m.u, m.region[0]))
    cell = min(region, key=lambda u: abs(u - c.u))
    assert region[cell] == BOTH
    above = min(u for u in region if u > fold + 0.05)
    assert region[above] == REST
    for f in (0.95, 1.05):
        on = settled_amplitude(p, c.u, state0=[f * x for x in c.state0], duration=20_000.0)
        assert on.amplitude == pytest.approx(c.amplitude, rel=5e-3)
    off = settled_amplitude(p, above, state0=list(c.state0), duration=20_000.0)
    assert off.amplitude < 1e-3 * c.amplitude


def test_fold_curve_ends_are_bisected_between_grid_points():
    """A fold that exists for Q >= 1.4 (at U = Q) seen on the grid 1, 2, 3: three steps
    (1.5 yes, 1.25 no, 1.375 no) put the curve's start at 1.5; no grid point beyond 3."""
    calls = []

    def folds_at(q):
        calls.append(q)
        return [(q, 0.1)] if q >= 1.4 else []

    c = FoldCurve(q=(2.0, 3.0), u=(2.0, 3.0), amplitude=(0.1, 0.1))
    r = _refine_curve_ends(c, [1.0, 2.0, 3.0], folds_at, 3)
    assert calls == [1.5, 1.25, 1.375]
    assert r.q == (1.5, 2.0, 3.0) and r.u == (1.5, 2.0, 3.0)
    assert _refine_curve_ends(c, [1.0, 2.0, 3.0], folds_at, 0) == c
