"""Growth rate of an envelope: least-squares slope of ln(amplitude) against time.

For an envelope A(t) = A0*exp(sigma*t) sampled once per cycle, the slope of ln A is sigma
exactly; a constant bias of the amplitude estimator (half peak-to-peak of a changing
envelope is cosh(sigma*T/2) times the midpoint value) only moves the intercept.

The standard error is the ordinary least-squares one, inflated for serial correlation of
the residuals. Residuals of an envelope are not independent: leftover beating of a second
mode and the slowly drifting sub-sample phase of the extrema make smooth, correlated
wiggles, for which the plain formula is too optimistic. With lag-1 autocorrelation r of
the residuals, the variance is multiplied by (1 + r) / (1 - r) (the AR(1) rule, r
clipped to [0, 0.95]).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from seesaw_ros.errors import AnalysisError

#: Upper clip of the residual autocorrelation used to inflate the error.
MAX_AUTOCORRELATION = 0.95


class GrowthFit(NamedTuple):
    """Result of a log-linear envelope fit.

    Attributes:
        slope: growth rate sigma in 1/tau (negative: decay).
        stderr: its standard error, inflated for correlated residuals.
        intercept: ln(amplitude) of the fitted line at ``t_ref``.
        t_ref: mean time of the fitted points.
        n: number of points.
        autocorrelation: lag-1 autocorrelation of the residuals (0 if they vanish).
    """

    slope: float
    stderr: float
    intercept: float
    t_ref: float
    n: int
    autocorrelation: float


def fit_growth_rate(t: np.ndarray, amplitude: np.ndarray) -> GrowthFit:
    """Fit ln(amplitude) = intercept + slope * (t - t_ref) by least squares.

    Args:
        t: strictly increasing times, at least 3.
        amplitude: positive, finite amplitudes at those times.

    Raises:
        AnalysisError: fewer than 3 points, mismatched lengths, non-increasing times or
            non-positive / non-finite amplitudes.
    """
    t = np.asarray(t, dtype=np.float64)
    a = np.asarray(amplitude, dtype=np.float64)
    if t.ndim != 1 or t.shape != a.shape:
        msg = f"growth fit needs matching 1-D times and amplitudes, got {t.shape}, {a.shape}"
        raise AnalysisError(msg)
    n = t.size
    if n < 3:
        msg = f"growth fit needs at least 3 points, got {n}"
        raise AnalysisError(msg)
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        msg = "growth fit needs finite, strictly increasing times"
        raise AnalysisError(msg)
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        bad = a[~(np.isfinite(a) & (a > 0))][0]
        msg = f"growth fit needs positive, finite amplitudes, got {float(bad)!r}"
        raise AnalysisError(msg)
    y = np.log(a)
    t_ref = float(np.mean(t))
    x = t - t_ref
    y_ref = float(np.mean(y))
    sxx = float(np.dot(x, x))
    slope = float(np.dot(x, y - y_ref)) / sxx
    resid = y - y_ref - slope * x
    ssr = float(np.dot(resid, resid))
    if n > 3 and ssr > 0.0:
        r = float(np.dot(resid[1:], resid[:-1])) / ssr
        r = min(max(r, 0.0), MAX_AUTOCORRELATION)
    else:
        r = 0.0
    variance = ssr / (n - 2) / sxx * (1.0 + r) / (1.0 - r)
    return GrowthFit(slope, math.sqrt(variance), y_ref, t_ref, n, r)
