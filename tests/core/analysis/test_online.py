"""OnlineAnalyzer on synthetic staircases: split invariance, plateaus, boundaries, errors."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest

from seesaw_ros.analysis import (
    AnalysisSettings,
    BoundaryEstimate,
    CycleEstimate,
    OnlineAnalyzer,
    OnsetEvent,
    OnsetState,
    PlateauReport,
    analyze,
)
from seesaw_ros.errors import AnalysisError
from tests.core.analysis.helpers import assert_identical, assert_plain_types
from tests.core.analysis.synthetic import EPS, Stream, paper_ell, paper_sigma, staircase

# Twenty times the paper's eps, so that growth, saturation and collapse fit in a short
# stream; the amplitude law is still the no-absorber one, with its boundary at U = 1.
FAST = 20 * EPS
sigma_fast = functools.partial(paper_sigma, eps=FAST)
ell_fast = functools.partial(paper_ell, eps=FAST)
UP = [0.8, 0.9, 1.1, 1.2, 1.3]
LEVELS = UP + UP[-2::-1]


@pytest.fixture(scope="module")
def stairs() -> Stream:
    """Up to 1.3 and back, 2000 tau plateaus, 20 tau ramps, kicks and a beating mode."""
    return staircase([(u, 2000.0) for u in LEVELS], sigma=sigma_fast, ell=ell_fast,
                     kick=1e-3, ramp_tau=20.0, second_ratio=2.0)


@pytest.fixture(scope="module")
def whole(stairs: Stream) -> list:
    a = OnlineAnalyzer()
    return a.feed(*stairs.columns()) + a.finish()


def feed_in_blocks(s: Stream, cuts: np.ndarray, settings: AnalysisSettings | None = None
                   ) -> list:
    a = OnlineAnalyzer(settings)
    out = []
    edges = np.concatenate(([0], np.unique(cuts), [s.t.size]))
    for i, j in itertools.pairwise(edges):
        out += a.feed(*(c[i:j] for c in s.columns()))
    return out + a.finish()


def random_cuts(s: Stream, seed: int) -> np.ndarray:
    """Random cuts, plus single-sample blocks around every plateau start."""
    rng = np.random.default_rng(seed)
    cuts = np.cumsum(rng.integers(1, 3000, 200))
    around = [np.arange(p - 4, p + 5) for p in s.plateau_starts[1:]]
    cuts = np.concatenate([cuts, *around])
    return cuts[(cuts > 0) & (cuts < s.t.size)]


def test_stream_exercises_every_record_and_state(whole: list) -> None:
    """The staircase gives every record type, every transition and both methods."""
    kinds = [str(o.kind) for o in whole if isinstance(o, OnsetEvent)]
    assert kinds == ["growing", "galloping", "decaying", "restabilized"]
    methods = [o.method for o in whole if isinstance(o, BoundaryEstimate)]
    assert methods == ["plateau_sigma_interp", "amplitude_collapse"]
    assert len([o for o in whole if isinstance(o, PlateauReport)]) == len(LEVELS)
    assert_plain_types(whole)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_block_splits_give_bit_identical_outputs(stairs: Stream, whole: list,
                                                 seed: int) -> None:
    """Random block sizes, and single samples across plateau edges: outputs are == ."""
    assert_identical(feed_in_blocks(stairs, random_cuts(stairs, seed)), whole)


def test_single_sample_blocks(stairs: Stream) -> None:
    """Feeding one sample at a time over the first two plateaus changes nothing."""
    n = stairs.plateau_starts[2] + 100
    part = Stream(*(c[:n] for c in stairs.columns()), stairs.plateau_starts[:3])
    ref = analyze(part.as_dict()).outputs
    assert_identical(feed_in_blocks(part, np.arange(1, n)), list(ref))


def test_linear_rates_and_saturated_amplitudes(stairs: Stream, whole: list) -> None:
    """Linear plateaus give sigma(U) within 1 % (the cubic term at A <= 0.02 lowers the
    rate by up to 3.6 % at U = 1.1, 0.6 % on average; measured 0.6 %). Saturated plateaus
    give the exact envelope averaged over the steady window within 1e-5, and at the top
    (U = 1.3, converged) the Landau amplitude sqrt(sigma/ell) within 1e-5."""
    reports = [o for o in whole if isinstance(o, PlateauReport)]
    assert [r.u for r in reports] == LEVELS
    assert [r.leg for r in reports] == ["flat"] + ["up"] * 4 + ["down"] * 4
    for r in reports:
        if r.regime == "linear":
            assert r.growth_rate == pytest.approx(sigma_fast(r.u), rel=1e-2)
        elif r.regime == "saturated":
            window = (stairs.t >= r.t1 - AnalysisSettings().steady_window_tau) & (
                stairs.t <= r.t1)
            assert r.amplitude == pytest.approx(np.mean(stairs.envelope[window]), rel=1e-5)
            assert abs(r.growth_rate) < 2e-4
        assert r.frequency == pytest.approx(1.0, abs=1e-6)
    top = reports[len(UP) - 1]
    assert (top.u, top.regime) == (1.3, "saturated")
    assert top.amplitude == pytest.approx(math.sqrt(sigma_fast(1.3) / ell_fast(1.3)), rel=1e-5)
    assert [r.regime for r in reports].count("linear") == 5
    first, last = reports[0], reports[-1]
    assert (first.t0, first.t1) == (0.0, 2000.0 - 0.125)
    assert last.t1 == (len(LEVELS) * 16000 + (len(LEVELS) - 1) * 160 - 1) * 0.125


def test_boundary_is_not_where_galloping_becomes_visible(whole: list) -> None:
    """Galloping is first seen on a later plateau (bifurcation delay); the onset estimate
    from the linear rates is at U = 1 within 1e-3 (measured 3e-4), and the collapse on the
    way down is bracketed by 0.9 and 1.1."""
    seen = next(o for o in whole if isinstance(o, OnsetEvent) and o.kind == "galloping")
    onset, collapse = [o for o in whole if isinstance(o, BoundaryEstimate)]
    assert seen.u >= 1.2
    assert onset.u == pytest.approx(1.0, abs=1e-3)
    assert onset.u_stderr < 1e-3
    assert (onset.kind, onset.direction, onset.u_lo, onset.u_hi) == ("onset", "up", 0.9, 1.1)
    # Going down through U = 1 the trivial state regains stability; the cycle shrank into
    # the Hopf point (no fold), so it is a restabilization, not a collapse.
    assert (collapse.kind, collapse.direction, collapse.u_lo, collapse.u_hi, collapse.u) == (
        "restabilization", "down", 0.9, 1.1, 1.0)


def test_outputs_are_in_stream_order(whole: list) -> None:
    """Cycles come in time order and each plateau report after its own cycles."""
    t_cycles = [o.t for o in whole if isinstance(o, CycleEstimate)]
    assert np.all(np.diff(t_cycles) > 0)
    last_t = -math.inf
    for o in whole:
        if isinstance(o, CycleEstimate):
            last_t = o.t
        elif isinstance(o, PlateauReport):
            assert o.t1 >= last_t - 0.125


def test_ramps_and_short_runs_are_not_plateaus() -> None:
    """Only runs of constant wind lasting min_plateau_tau are reported."""
    s = staircase([(0.9, 500.0), (0.95, 50.0), (1.0, 500.0)], ramp_tau=30.0)
    reports = analyze(s.as_dict()).plateaus
    assert [(r.u, r.t0) for r in reports] == [(0.9, 0.0), (1.0, 610.0)]
    assert reports[1].leg == "up"


def test_cycles_spanning_a_plateau_edge_are_left_out() -> None:
    """With no settling, a doubling of psi at the wind change leaves no mixed cycle in
    the second plateau: its amplitudes are all the same (spread < 1e-5)."""
    t = np.arange(0.0, 600.0, 0.125)
    u = np.where(t < 300.0, 1.0, 1.5)
    psi = np.where(t < 300.0, 0.01, 0.02) * np.cos(t + 0.1)
    z = np.zeros_like(t)
    r = analyze((t, psi, z, z, z, u), AnalysisSettings(settle_tau=0.0))
    second = r.plateaus[1]
    assert second.amplitude == pytest.approx(0.02, rel=1e-5)
    assert second.amplitude_std < 1e-5 * 0.02
    assert abs(second.growth_rate) < 1e-8


@pytest.mark.parametrize("bad", [math.nan, math.inf, 11.0])
def test_divergence(bad: float) -> None:
    """A non-finite or out-of-bound sample ends the analysis with 'diverged', closing
    the open plateau at the last good sample; later blocks give nothing."""
    s = staircase([(0.9, 1000.0), (0.95, 1000.0)])
    psi = s.psi.copy()
    k = s.plateau_starts[1] + 1000
    psi[k] = bad
    cols = (s.t, psi, s.dpsi, s.w, s.dw, s.u)
    a = OnlineAnalyzer()
    out = a.feed(*cols)
    ev = [o for o in out if isinstance(o, OnsetEvent)]
    assert [(str(e.kind), e.t, e.u) for e in ev] == [("diverged", s.t[k], 0.95)]
    reports = [o for o in out if isinstance(o, PlateauReport)]
    assert [(r.u, r.t1, str(r.final_state)) for r in reports] == [
        (0.9, s.t[s.plateau_starts[1] - 1], "quiet"), (0.95, s.t[k - 1], "diverged")]
    assert out.index(ev[0]) < out.index(reports[1])
    assert a.state is OnsetState.DIVERGED and a.latest.state is OnsetState.DIVERGED
    assert a.feed(s.t[-1:] + 1.0, *(c[-1:] for c in cols[1:])) == []
    assert a.finish() == []
    assert_identical(feed_in_blocks(Stream(*cols, s.plateau_starts),
                                    np.array([k - 1, k, k + 1, 3000])), out)


@pytest.mark.parametrize("column", ["dpsi", "w", "dw"])
def test_any_non_finite_state_diverges(column: str) -> None:
    """psi', w and w' are checked too."""
    s = staircase([(0.9, 300.0)]).as_dict()
    s[column] = s[column].copy()
    s[column][1000] = math.nan
    assert analyze(s).events[-1].kind is OnsetState.DIVERGED


def test_latest_and_state_follow_the_cycles(stairs: Stream) -> None:
    """latest holds the last cycle's numbers; before any cycle it is all NaN."""
    a = OnlineAnalyzer()
    assert math.isnan(a.latest.amplitude) and a.latest.state is OnsetState.QUIET
    end = stairs.plateau_starts[4]
    out = a.feed(*(c[:end] for c in stairs.columns()))
    last = [o for o in out if isinstance(o, CycleEstimate)][-1]
    assert a.state is OnsetState.GALLOPING
    assert a.latest[:4] == (last.t, last.u, last.amplitude, last.frequency)
    assert a.latest.growth_rate == pytest.approx(0.0, abs=1e-4)
    assert a.latest.state is OnsetState.GALLOPING


def block(n: int = 4, t0: float = 0.0) -> list[np.ndarray]:
    t = t0 + 0.125 * np.arange(n)
    return [t, np.cos(t), -np.sin(t), np.zeros(n), np.zeros(n), np.ones(n)]


@pytest.mark.parametrize(("mutate", "match"), [
    (lambda b: b.__setitem__(2, b[2][:-1]), "'dpsi' has 3 samples"),
    (lambda b: b.__setitem__(3, np.zeros((4, 1))), "'w' must be 1-D"),
    (lambda b: b.__setitem__(0, np.array([0.0, 0.1, 0.1, 0.2])), r"t\[1\] = 0.1"),
    (lambda b: b.__setitem__(0, np.array([0.0, math.nan, 0.1, 0.2])), r"t\[1\] = nan"),
    (lambda b: b.__setitem__(5, np.array([1.0, 1.0, math.inf, 1.0])), r"u\[2\] = inf"),
    (lambda b: b.__setitem__(1, ["a", "b", "c", "d"]), "'psi' is not numeric"),
])
def test_bad_blocks(mutate, match: str) -> None:
    """Malformed blocks are typed errors that name the column or sample."""
    b = block()
    mutate(b)
    with pytest.raises(AnalysisError, match=match):
        OnlineAnalyzer().feed(*b)


def test_time_must_increase_across_blocks_and_feed_ends_at_finish() -> None:
    """A block starting at or before the previous one's end, or after finish, fails."""
    a = OnlineAnalyzer()
    a.feed(*block())
    with pytest.raises(AnalysisError, match="increase across blocks"):
        a.feed(*block(t0=0.375))
    assert a.feed(*block(0)) == []
    a.finish()
    with pytest.raises(AnalysisError, match="already finished"):
        a.feed(*block(t0=1.0))
    assert a.finish() == []


def test_settings_type_is_checked() -> None:
    """Passing something else than AnalysisSettings is a typed error."""
    with pytest.raises(AnalysisError, match="AnalysisSettings"):
        OnlineAnalyzer({"settle_tau": 1.0})
