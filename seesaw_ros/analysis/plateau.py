"""Per-plateau report: steady amplitude, frequency and the growth rate, with its regime.

A plateau is a maximal run of samples with bit-identical wind ``u`` lasting at least
``min_plateau_tau``. Only cycles computed entirely from the plateau's own samples count.
The first ``settle_tau`` is skipped: kicks at the plateau start excite every mode, and the
absorber-like one needs that long to die out.

Growth rate: if at least ``min_fit_cycles`` consecutive settled cycles are no larger than
``linear_amplitude_max``, the fit uses the longest such run and the rate is the linear
rate of the trivial state (regime 'linear'); this is the only rate the boundary estimate
trusts. Otherwise every settled cycle is fitted and the rate is just the envelope slope of
a large oscillation ('saturated' or 'nonlinear'). A plateau that ends on a limit cycle
(steady amplitude >= ``amplitude_on``, flat envelope) is 'saturated' even when it grew
there from its kick; its linear rate is then kept, with ``linear_growth`` set.

Memory: a plateau keeps three floats per cycle (:class:`PlateauCycles`), and at most the
newest :data:`MAX_PLATEAU_CYCLES` cycles. That covers the longest finite profile the wind
node accepts (1e7 tau) down to a period of 4.8 tau, so no finite plateau loses a cycle;
an endless plateau (a constant wind left on) is reported from its newest cycles only.
"""

from __future__ import annotations

import array
import math
from collections.abc import Sequence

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


#: Cycles a plateau keeps for its report, the newest (~50 MB at most; 2**21 cycles of
#: 6.3 tau are 1.3e7 tau).
MAX_PLATEAU_CYCLES = 2**21


class PlateauCycles:
    """The (t_mid, amplitude, period) of a plateau's cycles: the newest ``limit`` of them.

    Holds 24 bytes per cycle (a list of :class:`CycleEstimate` held ~300) and trims the
    oldest cycles once it holds ``limit + limit // 8``, so memory stays bounded on an
    endless plateau.

    Args:
        limit: cycles kept; :data:`MAX_PLATEAU_CYCLES` when omitted.
    """

    def __init__(self, limit: int = MAX_PLATEAU_CYCLES) -> None:
        if limit < 1:
            msg = f"limit must be a positive number of cycles, got {limit!r}"
            raise ValueError(msg)
        self.limit = int(limit)
        self.count = 0
        self._cols = (array.array("d"), array.array("d"), array.array("d"))

    def __len__(self) -> int:
        """Cycles held (at most ``limit`` once trimmed by :meth:`columns`)."""
        return min(len(self._cols[0]), self.limit)

    def append(self, cycle: CycleEstimate) -> None:
        """Add the next cycle; ``count`` counts every cycle ever added."""
        t_mid, amplitude, period = self._cols
        t_mid.append(cycle.t_mid)
        amplitude.append(cycle.amplitude)
        period.append(cycle.period)
        self.count += 1
        if len(t_mid) >= self.limit + max(1, self.limit // 8):
            for col in self._cols:
                del col[:len(col) - self.limit]

    def columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Copies of the t_mid, amplitude and period of the newest ``limit`` cycles."""
        return tuple(np.frombuffer(col, dtype=np.float64)[-self.limit:].copy()
                     for col in self._cols)


def plateau_report(*, u: float, t0: float, t1: float, leg: str,
                   cycles: Sequence[CycleEstimate] | PlateauCycles, final_state: OnsetState,
                   settings: AnalysisSettings) -> PlateauReport:
    """Summarize the cycles of one plateau ``[t0, t1]`` (all computed inside it)."""
    s = settings
    if isinstance(cycles, PlateauCycles):
        tm_all, amp_all, period_all = cycles.columns()
    else:
        tm_all, amp_all, period_all = (
            np.array([getattr(c, k) for c in cycles], dtype=np.float64)
            for k in ("t_mid", "amplitude", "period"))
    settled = tm_all >= t0 + s.settle_tau
    tm, amp = tm_all[settled], amp_all[settled]
    steady = tm >= t1 - s.steady_window_tau
    n_steady = int(np.count_nonzero(steady))
    amplitude = float(np.mean(amp[steady])) if n_steady else math.nan
    amplitude_std = float(np.std(amp[steady], ddof=1)) if n_steady >= 2 else math.nan
    periods = period_all[settled][steady]
    frequency = 2.0 * math.pi / float(np.mean(periods)) if n_steady else math.nan

    # Saturated: the plateau ends on a limit cycle, whatever it did before.
    saturated = (amplitude >= s.amplitude_on and n_steady >= 3
                 and abs(fit_growth_rate(tm[steady], amp[steady]).slope)
                 <= s.saturation_rate_max)
    run = _longest_run(amp <= s.linear_amplitude_max)
    linear_growth = False
    if run.stop - run.start >= s.min_fit_cycles:
        fit = fit_growth_rate(tm[run], amp[run])
        regime, linear_growth = ("saturated", True) if saturated else ("linear", False)
    elif tm.size >= s.min_fit_cycles:
        fit = fit_growth_rate(tm, amp)
        regime = "saturated" if saturated else "nonlinear"
    else:
        fit = None
        regime = "unresolved"
    return PlateauReport(
        u=u, t0=t0, t1=t1, leg=leg, amplitude=amplitude, amplitude_std=amplitude_std,
        growth_rate=fit.slope if fit else math.nan,
        growth_rate_stderr=fit.stderr if fit else math.nan,
        frequency=frequency, n_cycles=fit.n if fit else 0, regime=regime,
        final_state=final_state, linear_growth=linear_growth)
