"""Per-plateau report: steady amplitude, frequency and the growth rate, with its regime.

A plateau is a maximal run of samples with bit-identical wind ``u`` lasting at least
``min_plateau_tau``. Only cycles computed entirely from the plateau's own samples count.
The first ``settle_tau`` is skipped: kicks at the plateau start excite every mode, and the
absorber-like one needs that long to die out.

Growth rate: if at least ``min_fit_cycles`` consecutive settled cycles are no larger than
``linear_amplitude_max``, the fit uses the longest such run and the rate is the linear
rate of the trivial state (regime 'linear'); this is the only rate the boundary estimate
trusts. Otherwise every settled cycle is fitted and the rate is just the envelope slope of
a large oscillation ('saturated' or 'nonlinear').
"""

from __future__ import annotations

import math

import numpy as np

from seesaw_ros.analysis.growth import fit_growth_rate
from seesaw_ros.analysis.records import CycleEstimate, OnsetState, PlateauReport
from seesaw_ros.analysis.settings import AnalysisSettings


def leg_between(previous_u: float | None, u: float) -> str:
    """'up', 'down' or 'flat' for a plateau at ``u`` after one at ``previous_u``."""
    if previous_u is None or u == previous_u:
        return "flat"
    return "up" if u > previous_u else "down"


def _longest_run(mask: np.ndarray) -> slice:
    """The first longest run of True in ``mask``."""
    best, start, best_start = 0, 0, 0
    for i, ok in enumerate(mask):
        if not ok:
            start = i + 1
        elif i + 1 - start > best:
            best, best_start = i + 1 - start, start
    return slice(best_start, best_start + best)


def plateau_report(*, u: float, t0: float, t1: float, leg: str,
                   cycles: list[CycleEstimate], final_state: OnsetState,
                   settings: AnalysisSettings) -> PlateauReport:
    """Summarize the cycles of one plateau ``[t0, t1]`` (all computed inside it)."""
    s = settings
    settled = [c for c in cycles if c.t_mid >= t0 + s.settle_tau]
    tm = np.array([c.t_mid for c in settled], dtype=np.float64)
    amp = np.array([c.amplitude for c in settled], dtype=np.float64)
    steady = tm >= t1 - s.steady_window_tau
    n_steady = int(np.count_nonzero(steady))
    amplitude = float(np.mean(amp[steady])) if n_steady else math.nan
    amplitude_std = float(np.std(amp[steady], ddof=1)) if n_steady >= 2 else math.nan
    periods = np.array([c.period for c in settled], dtype=np.float64)[steady]
    frequency = 2.0 * math.pi / float(np.mean(periods)) if n_steady else math.nan

    run = _longest_run(amp <= s.linear_amplitude_max)
    if run.stop - run.start >= s.min_fit_cycles:
        fit = fit_growth_rate(tm[run], amp[run])
        regime = "linear"
    elif tm.size >= s.min_fit_cycles:
        fit = fit_growth_rate(tm, amp)
        steady_flat = (n_steady >= 3 and abs(fit_growth_rate(tm[steady], amp[steady]).slope)
                       <= s.saturation_rate_max)
        regime = ("saturated" if amplitude >= s.amplitude_on and steady_flat
                  else "nonlinear")
    else:
        fit = None
        regime = "unresolved"
    return PlateauReport(
        u=u, t0=t0, t1=t1, leg=leg, amplitude=amplitude, amplitude_std=amplitude_std,
        growth_rate=fit.slope if fit else math.nan,
        growth_rate_stderr=fit.stderr if fit else math.nan,
        frequency=frequency, n_cycles=fit.n if fit else 0, regime=regime,
        final_state=final_state)
