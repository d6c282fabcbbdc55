"""Growth-rate estimator: exact exponentials, sampled sinusoids, and a two-mode beat."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.analysis.extrema import CycleAssembler, ExtremumDetector
from seesaw_ros.analysis.growth import fit_growth_rate
from seesaw_ros.errors import AnalysisError

DT = 0.125
OMEGA_1, OMEGA_2, ABSORBER_DECAY = 1.0023, 1.0296, 0.014


def cycle_envelope(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(t_mid, amplitude) of every cycle of a sampled signal."""
    e = ExtremumDetector().push(t, y)
    asm = CycleAssembler()
    cyc = [c.estimate for c in (asm.add(int(k), int(i), float(tt), float(v), 0.0)
                                for k, i, tt, v in zip(e.kind, e.index, e.t, e.value)) if c]
    return np.array([c.t_mid for c in cyc]), np.array([c.amplitude for c in cyc])


def test_noise_free_exponential_is_exact() -> None:
    """ln of exp(sigma t) on an uneven grid gives sigma and the intercept to 1e-12."""
    t = np.sort(np.random.default_rng(0).uniform(0.0, 3000.0, 200))
    fit = fit_growth_rate(t, 0.03 * np.exp(-2.5e-4 * t))
    assert fit.slope == pytest.approx(-2.5e-4, abs=1e-15)
    assert fit.intercept == pytest.approx(math.log(0.03) - 2.5e-4 * fit.t_ref, abs=1e-12)
    assert fit.stderr < 1e-15
    assert fit.n == 200


@pytest.mark.parametrize("sigma", [1e-2, 1e-3, 1e-4, 8.5e-5, -8.5e-5, -1e-3, -1e-2])
@pytest.mark.parametrize("omega", [0.97, 1.0, OMEGA_1])
def test_sampled_sinusoid(sigma: float, omega: float) -> None:
    """exp(sigma t) cos(omega t) at 8 samples/tau, 1000 tau: |error| < 1e-9 /tau.

    Measured errors are near 1e-10; the bound is 1 % of the smallest rate of interest
    divided by 1000. The stated error covers the actual one.
    """
    t = np.arange(0.0, 1000.0, DT)
    fit = fit_growth_rate(*cycle_envelope(t, 0.01 * np.exp(sigma * t) * np.cos(omega * t + 1.1)))
    assert abs(fit.slope - sigma) < 1e-9
    assert abs(fit.slope - sigma) < 3.0 * fit.stderr + 1e-12


@pytest.mark.parametrize("sigma", [1e-4, -1e-4, 1e-3, -2e-3, 1e-2])
@pytest.mark.parametrize("ratio", [1.0, 3.0])
@pytest.mark.parametrize("phase", [0.0, 1.0, 2.1, 4.0])
def test_two_mode_beat_after_settling(sigma: float, ratio: float, phase: float) -> None:
    """Main mode at 1.0023 plus an absorber-like mode at 1.0296 decaying at 0.014 /tau.

    Kicked to ``ratio`` times the main amplitude, the second mode beats with period
    230 tau. Fitting cycles after a 400 tau settle over a 1000 tau plateau, the error
    stays below 1.5e-5 /tau (measured up to 1.1e-5, at sigma = -2e-3 and ratio 3) and
    within 2 standard errors (measured at most 1.6).
    """
    t = np.arange(0.0, 1000.0, DT)
    y = (1e-3 * np.exp(sigma * t) * np.cos(OMEGA_1 * t)
         + ratio * 1e-3 * np.exp(-ABSORBER_DECAY * t) * np.cos(OMEGA_2 * t + phase))
    tm, amp = cycle_envelope(t, y)
    keep = tm >= 400.0
    fit = fit_growth_rate(tm[keep], amp[keep])
    assert abs(fit.slope - sigma) < 1.5e-5
    assert abs(fit.slope - sigma) < 2.0 * fit.stderr


def test_beat_without_settling_is_flagged_by_its_error() -> None:
    """Fitting straight through the beat is biased (by 5e-5 /tau, 3x the settled bound),
    but its stated error, inflated for the correlated residuals, covers the bias."""
    t = np.arange(0.0, 1000.0, DT)
    y = 1e-3 * np.cos(OMEGA_1 * t) + 1e-3 * np.exp(-ABSORBER_DECAY * t) * np.cos(OMEGA_2 * t)
    fit = fit_growth_rate(*cycle_envelope(t, y))
    assert abs(fit.slope) > 3e-5
    assert fit.autocorrelation > 0.5
    assert abs(fit.slope) < 3.0 * fit.stderr


@pytest.mark.parametrize(("t", "a", "match"), [
    ([0.0, 1.0], [1.0, 2.0], "at least 3"),
    ([0.0, 1.0, 1.0], [1.0, 2.0, 3.0], "increasing"),
    ([0.0, 1.0, 2.0], [1.0, 0.0, 3.0], "positive"),
    ([0.0, 1.0, 2.0], [1.0, math.nan, 3.0], "positive"),
    ([0.0, 1.0, 2.0], [1.0, 2.0], "matching"),
])
def test_bad_input(t: list[float], a: list[float], match: str) -> None:
    """Too few points, repeated times and non-positive amplitudes are typed errors."""
    with pytest.raises(AnalysisError, match=match):
        fit_growth_rate(np.array(t), np.array(a))
