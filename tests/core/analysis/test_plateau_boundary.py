"""Plateau reports from known cycle sequences, and boundary estimates between plateaus."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.analysis.boundary import boundary_between, kind_along_u
from seesaw_ros.analysis.plateau import (
    MAX_PLATEAU_CYCLES, PlateauCycles, leg_between, plateau_report,
)
from seesaw_ros.analysis.records import CycleEstimate, OnsetState, PlateauReport
from seesaw_ros.analysis.settings import AnalysisSettings

S = AnalysisSettings()
PERIOD = 2 * math.pi


def cycles(t0: float, t1: float, law) -> list[CycleEstimate]:
    """One cycle per period over [t0, t1] with amplitude law(t_mid)."""
    tm = np.arange(t0 + PERIOD, t1 - PERIOD, PERIOD)
    return [CycleEstimate(float(x + PERIOD / 4), float(x), float(law(x)), 0.0, PERIOD, 1.0,
                          1.1) for x in tm]


def report(law, *, t0: float = 1000.0, t1: float = 4000.0, **kw) -> PlateauReport:
    kw.setdefault("final_state", OnsetState.QUIET)
    return plateau_report(u=1.1, t0=t0, t1=t1, leg="up", cycles=cycles(t0, t1, law),
                          settings=S, **kw)


def test_linear_plateau_skips_the_settling_time() -> None:
    """A decay at -1e-4 after settling is found exactly, whatever happens before."""
    def law(t: float) -> float:
        return 1e-3 * math.exp(-1e-4 * (t - 1000.0)) * (3.0 if t < 1000.0 + S.settle_tau else 1.0)
    r = report(law)
    assert r.regime == "linear"
    assert r.growth_rate == pytest.approx(-1e-4, abs=1e-13)
    assert r.growth_rate_stderr < 1e-12
    assert r.n_cycles == len([c for c in cycles(1000.0, 4000.0, law)
                              if c.t_mid >= 1000.0 + S.settle_tau])
    steady = [law(c.t_mid) for c in cycles(1000.0, 4000.0, law)
              if c.t_mid >= 4000.0 - S.steady_window_tau]
    assert r.amplitude == pytest.approx(np.mean(steady), rel=1e-12)
    assert r.amplitude_std == pytest.approx(np.std(steady, ddof=1), rel=1e-9)
    assert r.frequency == pytest.approx(1.0, rel=1e-12)
    assert (r.u, r.t0, r.t1, r.leg, r.final_state) == (1.1, 1000.0, 4000.0, "up",
                                                       OnsetState.QUIET)


def test_linear_rate_comes_from_the_small_amplitude_part_only() -> None:
    """Growth at 2e-3 below linear_amplitude_max, then at 5e-4: the rate is 2e-3."""
    t_cross = 1400.0 + math.log(S.linear_amplitude_max / 1e-3) / 2e-3

    def law(t: float) -> float:
        if t < t_cross:
            return 1e-3 * math.exp(2e-3 * (t - 1400.0))
        return S.linear_amplitude_max * math.exp(5e-4 * (t - t_cross))
    r = report(law)
    assert r.regime == "linear"
    assert r.growth_rate == pytest.approx(2e-3, rel=1e-9)


@pytest.mark.parametrize(("law", "regime"), [
    (lambda t: 0.2, "saturated"),
    (lambda t: 0.2 * (1 + 1e-6 * math.sin(t / 50)), "saturated"),
    (lambda t: 0.05 * math.exp(4e-4 * (t - 1000.0)), "nonlinear"),
    (lambda t: 0.2 * math.exp(-3e-4 * (t - 1000.0)), "nonlinear"),
])
def test_large_oscillations_are_not_linear(law, regime: str) -> None:
    """A limit cycle is 'saturated' (rate ~0); a large changing one is 'nonlinear'."""
    r = report(law)
    assert r.regime == regime
    assert math.isfinite(r.growth_rate)


def test_short_plateau_is_unresolved() -> None:
    """Fewer than min_fit_cycles settled cycles: NaN rate and steady values."""
    r = report(lambda t: 1e-3, t0=1000.0, t1=1000.0 + S.settle_tau + 30.0)
    assert r.regime == "unresolved" and r.n_cycles == 0
    assert math.isnan(r.growth_rate) and math.isnan(r.growth_rate_stderr)
    empty = plateau_report(u=1.0, t0=0.0, t1=150.0, leg="flat", cycles=[],
                           final_state=OnsetState.QUIET, settings=S)
    assert math.isnan(empty.amplitude) and math.isnan(empty.frequency)


def test_leg() -> None:
    """The leg compares with the previous plateau's wind; the first plateau is flat."""
    assert [leg_between(None, 1.0), leg_between(1.0, 1.1), leg_between(1.1, 1.0),
            leg_between(1.0, 1.0)] == ["flat", "up", "down", "flat"]


def plateau(u: float, sigma: float, *, regime: str = "linear", se: float = 1e-6,
            final: OnsetState = OnsetState.QUIET, leg: str = "up") -> PlateauReport:
    return PlateauReport(u, 0.0, 1.0, leg, 0.01, 0.0, sigma, se, 1.0, 100, regime, final)


def linear_sigma(u: float) -> float:
    return 3e-3 * (u - 1.0237)


@pytest.mark.parametrize(("u_a", "u_b", "leg", "kind"), [(0.9, 1.1, "up", "onset"),
                                                          (1.1, 0.9, "down", "restabilization")])
def test_sigma_interpolation_finds_the_zero_of_a_linear_rate(u_a: float, u_b: float,
                                                             leg: str, kind: str) -> None:
    """For sigma linear in U, the estimate is its zero (1.0237) on either leg; going down
    through it the trivial state regains stability."""
    b = boundary_between(plateau(u_a, linear_sigma(u_a)), plateau(u_b, linear_sigma(u_b),
                                                                  leg=leg))
    assert b.u == pytest.approx(1.0237, abs=1e-12)
    assert (b.kind, b.direction, b.method, b.u_lo, b.u_hi) == (
        kind, leg, "plateau_sigma_interp", 0.9, 1.1)
    assert kind_along_u(b.kind, b.direction) == "onset"
    assert (b.sigma_lo, b.sigma_hi) == (linear_sigma(0.9), linear_sigma(1.1))


def test_sigma_interpolation_error_matches_monte_carlo() -> None:
    """u_stderr agrees with the spread of u under normal errors of the rates (5 %)."""
    lo, hi = plateau(4.0, -2e-4, se=3e-5), plateau(4.2, 1e-4, se=5e-5)
    b = boundary_between(lo, hi)
    rng = np.random.default_rng(3)
    s_lo = -2e-4 + 3e-5 * rng.standard_normal(200_000)
    s_hi = 1e-4 + 5e-5 * rng.standard_normal(200_000)
    ok = (s_lo < 0) & (s_hi > 0)
    u = (4.0 * s_hi[ok] - 4.2 * s_lo[ok]) / (s_hi[ok] - s_lo[ok])
    spread = np.subtract(*np.percentile(u, [84.13, 15.87])) / 2
    assert b.u_stderr == pytest.approx(spread, rel=0.05)


def test_kind_is_named_along_the_leg() -> None:
    """sigma going + to - with increasing U is a restabilization on the way up and an
    onset on the way down (the trivial state loses stability as the wind falls)."""
    for a, b, kind in ((plateau(8.4, 2e-4), plateau(8.6, -1e-4), "restabilization"),
                       (plateau(8.6, -1e-4, leg="down"), plateau(8.4, 2e-4, leg="down"),
                        "onset")):
        est = boundary_between(a, b)
        assert est.kind == kind
        assert kind_along_u(est.kind, est.direction) == "restabilization"
        assert est.u == pytest.approx(8.4 + 0.2 * 2 / 3, abs=1e-12)


@pytest.mark.parametrize(("a", "b"), [
    (plateau(0.9, -1e-4), plateau(1.1, -1e-5)),
    (plateau(0.9, -1e-4), plateau(1.1, 1e-4, regime="nonlinear")),
    (plateau(0.9, -1e-4, regime="saturated"), plateau(1.1, 1e-4)),
    (plateau(0.9, -1e-4), plateau(1.1, math.nan, regime="unresolved")),
    (plateau(1.0, -1e-4), plateau(1.0, 1e-4, leg="flat")),
    (plateau(1.2, 0.0, regime="saturated", final=OnsetState.GALLOPING),
     plateau(1.1, 0.0, regime="saturated", final=OnsetState.GALLOPING, leg="down")),
])
def test_no_boundary(a: PlateauReport, b: PlateauReport) -> None:
    """No sign change, a non-linear rate, or same wind: no estimate."""
    assert boundary_between(a, b) is None


@pytest.mark.parametrize(("u_a", "u_b", "kind", "leg"), [
    (1.1, 0.9, "restabilization", "down"), (8.0, 8.6, "restabilization", "up")])
def test_amplitude_collapse(u_a: float, u_b: float, kind: str, leg: str) -> None:
    """Galloping lost between two plateaus: the midpoint of the bracket; without the
    plateau before, the trivial state regained stability there."""
    gallop = plateau(u_a, -3e-5, regime="saturated", final=OnsetState.GALLOPING)
    for end in (OnsetState.DECAYING, OnsetState.RESTABILIZED):
        b = boundary_between(gallop, plateau(u_b, -1e-3, regime="nonlinear", final=end,
                                             leg=leg))
        assert (b.method, b.kind, b.direction) == ("amplitude_collapse", kind, leg)
        assert (b.u, b.u_lo, b.u_hi) == (0.5 * (u_a + u_b), min(u_a, u_b), max(u_a, u_b))
        assert math.isnan(b.u_stderr)
    assert boundary_between(gallop, plateau(u_b, 0.0, final=OnsetState.DIVERGED)) is None


def test_plateau_cycles_give_the_same_report_as_the_list() -> None:
    """The columnar buffer reports bit for bit what the list of cycles does."""
    rng = np.random.default_rng(7)
    cyc = cycles(1000.0, 9000.0, lambda t: 1e-3 * math.exp(2e-4 * (t - 1000.0)))
    cyc = [c._replace(amplitude=c.amplitude * (1 + 0.3 * rng.random()),
                      period=PERIOD * (1 + 1e-3 * rng.standard_normal())) for c in cyc]
    buf = PlateauCycles()
    for c in cyc:
        buf.append(c)
    kw = dict(u=1.1, t0=1000.0, t1=9000.0, leg="up", final_state=OnsetState.QUIET, settings=S)
    assert len(buf) == buf.count == len(cyc)
    assert plateau_report(cycles=buf, **kw) == plateau_report(cycles=cyc, **kw)


@pytest.mark.parametrize("limit", [1, 7, 64])
def test_plateau_cycles_keep_only_the_newest(limit: int) -> None:
    """An endless plateau holds at most limit * 9/8 cycles and reports its newest limit."""
    cyc = cycles(0.0, 3000.0, lambda t: 1e-3 * (2.0 + math.sin(t / 50.0)))
    buf = PlateauCycles(limit)
    for i, c in enumerate(cyc):
        buf.append(c)
        assert len(buf._cols[0]) <= limit + max(1, limit // 8)
        assert len(buf) == min(i + 1, limit)
    assert buf.count == len(cyc)
    kw = dict(u=1.1, t0=0.0, t1=3000.0, leg="flat", final_state=OnsetState.QUIET, settings=S)
    assert plateau_report(cycles=buf, **kw) == plateau_report(cycles=cyc[-limit:], **kw)


def test_plateau_cycles_limit_must_be_positive() -> None:
    with pytest.raises(ValueError, match="limit must be a positive number of cycles, got 0"):
        PlateauCycles(0)


def test_plateau_cycles_cover_the_longest_finite_profile() -> None:
    """No plateau of a finite profile the wind node accepts loses a cycle (period >= 4.8)."""
    from seesaw_ros.wind.profiles import MAX_DURATION

    assert MAX_PLATEAU_CYCLES * 4.8 >= MAX_DURATION


def _gallop(u: float, amplitude: float, leg: str = "up") -> PlateauReport:
    return PlateauReport(u, 0.0, 1.0, leg, amplitude, 0.0, 0.0, 1e-7, 1.0, 100, "saturated",
                         OnsetState.GALLOPING)


@pytest.mark.parametrize(("a1", "a2", "kind"), [
    # A^2 falls 0.0167 -> 0.0074 per 0.1: zero at 5.98, inside the bracket (Hopf point).
    (0.1292, 0.0861, "restabilization"),
    # A^2 falls 0.186 -> 0.178 per 0.1: zero near 8.9, far beyond (fold of cycles).
    (0.4313, 0.4216, "collapse"),
    # The amplitude still grew: the cycle vanished at a finite amplitude.
    (0.40, 0.42, "collapse")])
def test_a_lost_cycle_is_a_collapse_unless_it_shrank_to_zero(a1: float, a2: float,
                                                             kind: str) -> None:
    """A^2 of the last two galloping plateaus, extrapolated, tells a Hopf point from a fold."""
    before, previous = _gallop(5.8, a1), _gallop(5.9, a2)
    quiet = plateau(6.0, -1e-3, regime="nonlinear", final=OnsetState.RESTABILIZED)
    b = boundary_between(previous, quiet, before=before)
    assert (b.kind, b.method, b.u_lo, b.u_hi) == (kind, "amplitude_collapse", 5.9, 6.0)
    assert kind_along_u(b.kind, b.direction) == kind
