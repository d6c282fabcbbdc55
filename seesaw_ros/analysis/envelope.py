"""Running envelope of cycle amplitudes: a trailing peak and a beat-proof slope.

Two modes at close frequencies beat: the cycle amplitude swings with the beat period
(about 230 tau for the paper's absorber), and any short-window slope of it swings in sign
with it. Both quantities here are taken from the *running peak* instead, the largest cycle
amplitude over the trailing ``envelope_window_tau``. Once that window spans a beat period,
a steady beat gives a flat peak, while a pure exponential keeps its exact rate (the peak is
the newest cycle when growing, the oldest when decaying).

The slope is the least-squares slope of ln(peak) over the trailing ``slope_window_tau``,
using only cycles at least ``settle_tau`` after the last restart (a plateau start, a kick,
or a gap in the oscillation) and only once a whole peak window fits after that.
"""

from __future__ import annotations

import math
from collections import deque
from typing import NamedTuple

import numpy as np
from numba import njit

from seesaw_ros.analysis.settings import AnalysisSettings


class EnvelopeSample(NamedTuple):
    """Envelope after one cycle.

    Attributes:
        peak: largest cycle amplitude over the trailing envelope window (all cycles).
        slope: running envelope growth rate in 1/tau, NaN while settling.
    """

    peak: float
    slope: float


class _WindowMax:
    """Maximum of (t, value) pairs over a trailing time window (monotonic deque)."""

    def __init__(self, width: float) -> None:
        self.width = width
        self._q: deque[tuple[float, float]] = deque()
        self.first_t = math.nan

    def clear(self) -> None:
        self._q.clear()
        self.first_t = math.nan

    def add(self, t: float, value: float) -> float:
        if math.isnan(self.first_t):
            self.first_t = t
        q = self._q
        while q and q[-1][1] <= value:
            q.pop()
        q.append((t, value))
        while q[0][0] < t - self.width:
            q.popleft()
        return q[0][1]


@njit(cache=True)
def _push_slope(ts: np.ndarray, ys: np.ndarray, lo: int, hi: int, t: float, value: float,
                width: float, min_points: int) -> tuple[int, int, float]:
    """Append (t, ln value) at ``hi``, drop points older than ``t - width`` from ``lo``;
    return the new (lo, hi) and the least-squares slope of the window (NaN below
    ``min_points``). Two passes over the window (means, then centred sums), in order."""
    ts[hi] = t
    ys[hi] = math.log(value)
    hi += 1
    while ts[lo] < t - width:
        lo += 1
    n = hi - lo
    if n < min_points:
        return lo, hi, math.nan
    tm = 0.0
    ym = 0.0
    for i in range(lo, hi):
        tm += ts[i]
        ym += ys[i]
    tm /= n
    ym /= n
    sxy = 0.0
    sxx = 0.0
    for i in range(lo, hi):
        dx = ts[i] - tm
        sxy += dx * (ys[i] - ym)
        sxx += dx * dx
    return lo, hi, sxy / sxx


class _SlopeWindow:
    """Least-squares slope of ln(value) against t over a trailing time window.

    Called once per cycle on windows of tens of cycles; the points live in numpy
    buffers and the fit runs compiled (numba). With Python float sums this fit was two
    thirds of the analysis: the pipeline experiment (912 000 samples, 18 000 cycles)
    took 0.46 s to analyse, now 0.16 s.
    """

    def __init__(self, width: float, min_points: int) -> None:
        self.width = float(width)
        self.min_points = int(min_points)
        self._ts = np.empty(256)
        self._ys = np.empty(256)
        self._lo = self._hi = 0

    def clear(self) -> None:
        self._lo = self._hi = 0

    def add(self, t: float, value: float) -> float:
        if self._hi == self._ts.size:
            n = self._hi - self._lo
            size = self._ts.size * (2 if 2 * n > self._ts.size else 1)
            ts, ys = np.empty(size), np.empty(size)
            ts[:n] = self._ts[self._lo:self._hi]
            ys[:n] = self._ys[self._lo:self._hi]
            self._ts, self._ys, self._lo, self._hi = ts, ys, 0, n
        self._lo, self._hi, slope = _push_slope(self._ts, self._ys, self._lo, self._hi,
                                                t, value, self.width, self.min_points)
        return slope


def load_compiled() -> None:
    """Load (or compile once, then cache on disk) the slope kernel now, not mid-run."""
    _SlopeWindow(1.0, 3).add(0.0, 1.0)


class Envelope:
    """Per-cycle running peak and slope, restartable at plateau starts and kicks."""

    def __init__(self, settings: AnalysisSettings) -> None:
        self._s = settings
        self._peak = _WindowMax(settings.envelope_window_tau)
        self._settled_peak = _WindowMax(settings.envelope_window_tau)
        self._slope = _SlopeWindow(settings.slope_window_tau, settings.min_fit_cycles)
        self._settled_from = math.inf

    def restart(self, t: float) -> None:
        """Forget the slope history; cycles count again from ``t + settle_tau``."""
        self._settled_peak.clear()
        self._slope.clear()
        self._settled_from = t + self._s.settle_tau

    def update(self, t: float, amplitude: float) -> EnvelopeSample:
        """Add the cycle amplitude at time ``t`` (times increasing, amplitude > 0)."""
        peak = self._peak.add(t, amplitude)
        if t < self._settled_from:
            return EnvelopeSample(peak, math.nan)
        settled = self._settled_peak.add(t, amplitude)
        if t - self._settled_peak.first_t < self._s.envelope_window_tau:
            return EnvelopeSample(peak, math.nan)
        return EnvelopeSample(peak, self._slope.add(t, settled))
