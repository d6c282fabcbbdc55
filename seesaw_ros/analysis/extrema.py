"""Cycle extrema of a sampled signal, found incrementally with 3-point parabolic refinement.

A maximum is a sample where the signal stops rising and starts falling; equal neighbours
(exact ties) are skipped over, so maxima and minima strictly alternate. Its time and value
come from the parabola through the sample and its two neighbours, which at 50 samples per
cycle is exact to about 1e-5 of the amplitude. The signal is assumed smooth (a simulated
state, not a noisy measurement): noise would add spurious extrema.

Results depend only on the samples, never on how the stream is split into blocks: the
detector carries the last two samples and the direction of the last change, and every
number is computed element by element from the same three samples.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from seesaw_ros.analysis.records import CycleEstimate


class Extrema(NamedTuple):
    """Extrema found in one block, in order.

    Attributes:
        index: global index of the extremum's sample (0 = first sample ever pushed).
        t: interpolated time.
        value: interpolated value.
        kind: +1 for a maximum, -1 for a minimum.
    """

    index: np.ndarray  # type: ignore[assignment]  # shadows tuple.index, as the data's name
    t: np.ndarray
    value: np.ndarray
    kind: np.ndarray


def parabolic_vertex(t0: np.ndarray, t1: np.ndarray, t2: np.ndarray,
                     y0: np.ndarray, y1: np.ndarray, y2: np.ndarray,
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Vertex (time, value) of the parabola through three points, elementwise.

    ``t0 < t1 < t2`` and ``y1`` must be an extremum of the three (``y1 >= y0, y2`` or
    ``y1 <= y0, y2``, with a strict inequality on at least one side); the vertex time is
    then within [t0, t2].
    """
    a = t0 - t1
    b = t2 - t1
    p = y0 - y1
    q = y2 - y1
    c2 = (q / b - p / a) / (b - a)
    c1 = q / b - c2 * b
    x = np.clip(-c1 / (2.0 * c2), a, b)
    return t1 + x, y1 + 0.5 * c1 * x


class ExtremumDetector:
    """Finds local extrema of a signal pushed in blocks of any size."""

    def __init__(self) -> None:
        self._t = np.empty(0)
        self._y = np.empty(0)
        self._sign = 0
        self._count = 0

    @property
    def count(self) -> int:
        """Samples pushed so far."""
        return self._count

    def push(self, t: np.ndarray, y: np.ndarray) -> Extrema:
        """Add samples; return the extrema they complete.

        An extremum at sample ``j`` is reported by the push that contains sample
        ``j + 1``. ``t`` must continue strictly increasing (checked by the caller).
        """
        n_old = self._t.size
        tt = np.concatenate((self._t, t))
        yy = np.concatenate((self._y, y))
        base = self._count - n_old
        self._count += t.size
        self._t, self._y = tt[-2:].copy(), yy[-2:].copy()
        if yy.size < 2:
            return _empty()
        s = np.sign(np.diff(yy))
        pos = np.arange(s.size)
        last_nonzero = np.maximum.accumulate(np.where(s != 0, pos, -1))
        filled = np.where(last_nonzero >= 0, s[np.maximum(last_nonzero, 0)], self._sign)
        before = np.concatenate(((self._sign,), filled[:-1]))
        # Diff m joins samples m and m+1 of yy; the diffs between carried samples were
        # already examined by the previous push.
        first_new = max(n_old - 1, 0)
        self._sign = int(filled[-1])
        hit = (s != 0) & (before == -s)
        hit[:first_new] = False
        j = np.nonzero(hit)[0]
        if j.size == 0:
            return _empty()
        tv, yv = parabolic_vertex(tt[j - 1], tt[j], tt[j + 1], yy[j - 1], yy[j], yy[j + 1])
        kind = np.where(s[j] < 0, 1, -1).astype(np.int8)
        return Extrema(j + base, tv, yv, kind)


def _empty() -> Extrema:
    return Extrema(np.empty(0, np.int64), np.empty(0), np.empty(0), np.empty(0, np.int8))


class Cycle(NamedTuple):
    """A cycle estimate with the global sample range it was computed from."""

    estimate: CycleEstimate
    first_index: int
    last_index: int


class CycleAssembler:
    """Turns alternating extrema into cycles: previous maximum, minimum, maximum."""

    def __init__(self) -> None:
        self._max: tuple[int, float, float] | None = None
        self._min: tuple[int, float, float] | None = None

    def add(self, kind: int, index: int, t: float, value: float, u: float) -> Cycle | None:
        """Take the next extremum; return the cycle it closes, if it is a maximum."""
        if kind < 0:
            self._min = (index, t, value)
            return None
        prev, low = self._max, self._min
        self._max, self._min = (index, t, value), None
        if prev is None or low is None:
            return None
        period = t - prev[1]
        amplitude = 0.5 * (value - low[2])
        estimate = CycleEstimate(
            t=t, t_mid=0.5 * (low[1] + t), amplitude=amplitude,
            offset=0.5 * (value + low[2]), period=period,
            frequency=2.0 * math.pi / period, u=u)
        return Cycle(estimate, prev[0] - 1, index + 1)
