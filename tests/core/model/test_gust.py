"""Gust series: realized variance and spectrum against the targets, and determinism.

One record of 2^22 half-steps (131072 tau at the default step) serves the variance and
the spectrum checks: for T_L = 10 tau it spans about 13000 integral time scales.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest
from scipy.signal import welch

from seesaw_ros.model.gust import GustGenerator, unit_series
from seesaw_ros.model.parameters import preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.profiles import profile_from_dict
from seesaw_ros.wind.schedule import GustSegment
from seesaw_ros.wind.turbulence import Buffeting, Turbulence, von_karman_psd

HALF = 1.0 / 32.0  # half of the default RK4 step 1/16
TL = 10.0


@pytest.fixture(scope="module")
def record() -> np.ndarray:
    xi, _ = unit_series(Turbulence(0.05, 11, time_scale=TL), 2**22, half_step=HALF)
    return xi


def test_realized_variance_is_one_within_5_percent(record: np.ndarray) -> None:
    """The unit-variance gust of a long record has variance 1 within 5 % (measured 0.997)."""
    assert abs(record.var() - 1.0) < 0.05


def test_welch_psd_follows_von_karman_per_octave_over_two_decades(record: np.ndarray) -> None:
    """Each octave band from f_c/4 to 1.5 cycles/tau (2.4 decades) is within 20 % of the target.

    f_c = 1 / (sqrt(70.8) T_L) is the corner of the von Karman spectrum.
    """
    f, s = welch(record, fs=1.0 / HALF, nperseg=2**16)
    fc = 1.0 / (np.sqrt(70.8) * TL)
    edges = fc / 4.0 * 2.0 ** np.arange(20)
    edges = edges[edges <= 1.5]
    assert np.log10(edges[-1] / edges[0]) >= 2.0
    for lo, hi in pairwise(edges):
        band = (f >= lo) & (f < hi)
        ratio = s[band].mean() / von_karman_psd(f[band], TL).mean()
        assert abs(ratio - 1.0) < 0.2, (lo, hi, ratio)


def test_white_noise_and_buffeting_have_unit_variance_and_are_independent() -> None:
    """The white gust and the buffeting series each have variance 1 and do not correlate."""
    spec = Turbulence(0.05, 3, model="white", buffeting=Buffeting(0.1, 5.0))
    xi, b = unit_series(spec, 2**20, half_step=HALF)
    assert abs(xi.var() - 1.0) < 0.05
    assert abs(b.var() - 1.0) < 0.05
    assert abs(np.corrcoef(xi, b)[0, 1]) < 0.01
    # The buffeting is a one-pole low-pass: lag-one correlation exp(-bandwidth * step).
    lag1 = np.corrcoef(b[:-1], b[1:])[0, 1]
    assert abs(lag1 - np.exp(-5.0 * HALF)) < 0.01


def test_same_seed_is_bit_identical_however_cut_and_another_seed_differs() -> None:
    """Blocks of any size give the same values as one block; another seed gives others."""
    spec = Turbulence(0.05, 5, time_scale=3.0, buffeting=Buffeting(0.1))
    segs = (GustSegment(2.0, spec, 2.0, 3.0), GustSegment(40.0, spec, 2.0, 1.5))
    whole = GustGenerator(HALF).block(segs, 0, 4000)
    for size in (1, 7, 333):
        gen = GustGenerator(HALF)
        parts = [gen.block(segs, j, min(size, 4000 - j)) for j in range(0, 4000, size)]
        fu = np.concatenate([parts[0][0][:1], *(p[0][1:] for p in parts)])
        fb = np.concatenate([parts[0][1][:1], *(p[1][1:] for p in parts)])
        assert np.array_equal(fu, whole[0]) and np.array_equal(fb, whole[1])
    # Before the origin the wind is smooth; a request that goes back recomputes exactly.
    assert not whole[0][:64].any() and whole[0][64:].all()
    gen = GustGenerator(HALF)
    gen.block(segs, 0, 3000)
    assert np.array_equal(gen.block(segs, 1000, 3000)[0], whole[0][1000:])
    other = GustGenerator(HALF).block(
        tuple(GustSegment(g.t, Turbulence(0.05, 6, time_scale=3.0, buffeting=Buffeting(0.1)),
                          g.origin, g.time_scale) for g in segs), 0, 4000)
    assert not np.array_equal(other[0], whole[0]) and not np.array_equal(other[1], whole[1])


def _run(seed: int, *chunks: int) -> np.ndarray:
    prof = profile_from_dict({"type": "staircase", "levels": [4.5, 5.5], "dwell": 400,
                              "turbulence": {"intensity": 0.05, "time_scale": 5.0,
                                             "seed": seed, "buffeting": {"intensity": 0.05}}})
    sim = Simulator(preset("paper-q1022"), schedule=prof.schedule(0.0, 0.0),
                    initial=np.array([0.0, 0.0, 0.0, 0.0]))
    return np.vstack([sim.advance(n).samples for n in chunks])


def test_simulator_runs_are_a_pure_function_of_the_seed() -> None:
    """Same seed: bit-identical psi(t) in one advance or in odd chunks; another seed differs.

    The state starts at exactly zero with no kick, so all motion comes from the gusts.
    """
    one = _run(7, 6400)
    assert np.array_equal(one, _run(7, 1, 999, 3000, 2400))
    assert np.abs(one[:, 1]).max() > 1e-4
    assert not np.array_equal(one[:, 1], _run(8, 6400)[:, 1])
    # The u column is the mean wind the schedule gives: the plateaus stay exact.
    assert set(np.unique(one[:, 5])) == {4.5, 5.5}


def test_the_applied_wind_is_the_mean_times_the_gust_factor_at_each_sample() -> None:
    """Chunk.wind: U (1 + I_u xi) at the sample's half-step (the last RK4 stage's wind),
    the same however the run is cut; in smooth wind it is the U column itself."""
    spec = Turbulence(0.05, 4, time_scale=10.0)
    sch = profile_from_dict({"type": "staircase", "levels": [2.0, 3.0], "dwell": 100.0,
                             "turbulence": spec.to_dict()}).schedule(0.0, 2.0)
    whole = Simulator(preset("paper"), schedule=sch).run(200.0)
    n = len(whole.samples)
    fu, _ = GustGenerator(1.0 / 32.0).block(sch.gusts, 0, 4 * n)
    assert np.array_equal(whole.wind, whole.samples[:, 5] * (1.0 + fu[4::4]))
    assert np.std(fu) == pytest.approx(0.05, rel=0.5)
    sim = Simulator(preset("paper"), schedule=sch)
    cut = np.concatenate([sim.advance(k).wind for k in (1, 250, 799, n - 1050)])
    assert np.array_equal(cut, whole.wind)
    smooth = Simulator(preset("paper"), schedule=profile_from_dict(
        {"type": "staircase", "levels": [2.0], "dwell": 10.0}).schedule(0.0, 2.0)).run(10.0)
    assert np.array_equal(smooth.wind, smooth.samples[:, 5])
