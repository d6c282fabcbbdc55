"""Amplitude and frequency of a settled oscillation in a stretch of samples (pure numpy)."""

from __future__ import annotations

import math

import numpy as np

from seesaw_ros.analysis.extrema import ExtremumDetector


def steady_oscillation(t: np.ndarray, psi: np.ndarray) -> tuple[float, float]:
    """(amplitude, angular frequency) over the samples: half peak-to-peak of the interpolated
    extrema and the mean spacing of the maxima; (0, nan) without a full cycle."""
    ex = ExtremumDetector().push(t, psi)
    top, bottom = ex.value[ex.kind > 0], ex.value[ex.kind < 0]
    if top.size < 2 or bottom.size < 1:
        return 0.0, math.nan
    t_max = ex.t[ex.kind > 0]
    return 0.5 * (top.mean() - bottom.mean()), 2 * math.pi / float(np.diff(t_max).mean())
