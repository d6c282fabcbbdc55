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


from seesaw_ros.analysis.growth import log_slope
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


class Envelope:
    """Per-cycle running peak and slope, restartable at plateau starts and kicks."""

    def __init__(self, settings: AnalysisSettings) -> None:
        self._s = settings
        self._peak = _WindowMax(settings.envelope_window_tau)
        self._settled_peak = _WindowMax(settings.envelope_window_tau)
        self._t: deque[float] = deque()
        self._p: deque[float] = deque()
        self._settled_from = math.inf

    def restart(self, t: float) -> None:
        """Forget the slope history; cycles count again from ``t + settle_tau``."""
        self._settled_peak.clear()
        self._t.clear()
        self._p.clear()
        self._settled_from = t + self._s.settle_tau

    def update(self, t: float, amplitude: float) -> EnvelopeSample:
        """Add the cycle amplitude at time ``t`` (times increasing, amplitude > 0)."""
        peak = self._peak.add(t, amplitude)
        if t < self._settled_from:
            return EnvelopeSample(peak, math.nan)
        settled = self._settled_peak.add(t, amplitude)
        if t - self._settled_peak.first_t < self._s.envelope_window_tau:
            return EnvelopeSample(peak, math.nan)
        self._t.append(t)
        self._p.append(settled)
        while self._t[0] < t - self._s.slope_window_tau:
            self._t.popleft()
            self._p.popleft()
        if len(self._t) < self._s.min_fit_cycles:
            return EnvelopeSample(peak, math.nan)
        return EnvelopeSample(peak, log_slope(self._t, self._p))
