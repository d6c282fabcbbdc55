"""The online analyzer: state samples in, cycles, onset events, plateaus and boundaries out.

Split invariance: the outputs are exactly (bit for bit) the same however the stream is cut
into blocks, which makes a live run and the replay of its bag agree. Everything is decided
per sample index: block-level numpy work is element by element, and what happens at a
sample happens in a fixed order (wind change, then plateau confirmation, then the extremum
that sample completes). Nothing depends on wall-clock time.

Order of outputs: the order in which the stream determines them. A cycle is known one
sample after its closing maximum, a plateau report at the first sample of different wind
(or at :meth:`OnlineAnalyzer.finish`), a boundary right after the report that completes it.
"""

from __future__ import annotations

import math

import numpy as np

from seesaw_ros.analysis.boundary import JumpWatch, boundary_between
from seesaw_ros.analysis.envelope import Envelope
from seesaw_ros.analysis.extrema import CycleAssembler, ExtremumDetector
from seesaw_ros.analysis.onset import OnsetMachine
from seesaw_ros.analysis.plateau import PlateauCycles, leg_between, plateau_report
from seesaw_ros.analysis.records import (
    Latest,
    OnsetState,
    Output,
    PlateauReport,
)
from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.errors import AnalysisError

COLUMNS = ("t", "psi", "dpsi", "w", "dw", "u")

_CHANGE, _CONFIRM, _EXTREMUM = 0, 1, 2


class OnlineAnalyzer:
    """Incremental analysis of the simulator's state stream.

    Feed blocks of samples with :meth:`feed`; call :meth:`finish` at the end of the run
    to close the last plateau. ``dpsi``, ``w`` and ``dw`` are checked for divergence only;
    the amplitude analysis uses ``psi``, and plateaus are found from ``u`` itself.

    A cycle whose maxima are more than ``max_period_tau`` apart (the signal was at rest)
    or whose amplitude is not positive is dropped and restarts the envelope. After a
    divergence the open plateau is reported at once and later blocks give nothing.

    Args:
        settings: thresholds and windows; the defaults when omitted.
    """

    def __init__(self, settings: AnalysisSettings | None = None) -> None:
        self.settings = settings if settings is not None else AnalysisSettings()
        if not isinstance(self.settings, AnalysisSettings):
            msg = f"settings must be AnalysisSettings, got {type(self.settings).__name__}"
            raise AnalysisError(msg)
        self._detector = ExtremumDetector()
        self._assembler = CycleAssembler()
        self._envelope = Envelope(self.settings)
        self._machine = OnsetMachine(self.settings)
        self._n = 0
        self._last_t = -math.inf
        self._last_u = math.nan
        self._last_changed = False
        self._run_u = math.nan
        self._run_start = -1
        self._run_t0 = math.nan
        self._run_cycles = PlateauCycles()
        self._previous: PlateauReport | None = None
        self._before: PlateauReport | None = None
        self._jumps = JumpWatch()
        self._previous_amplitude = math.nan
        self._finished = False
        self._latest = Latest(math.nan, math.nan, math.nan, math.nan, math.nan,
                              OnsetState.QUIET)

    @property
    def state(self) -> OnsetState:
        """Current onset state."""
        return self._machine.state

    @property
    def latest(self) -> Latest:
        """Last cycle amplitude, frequency, running growth rate and the state."""
        return self._latest

    @property
    def samples_seen(self) -> int:
        """Samples fed so far (including any after a divergence)."""
        return self._n

    def feed(self, t: np.ndarray, psi: np.ndarray, dpsi: np.ndarray, w: np.ndarray,
             dw: np.ndarray, u: np.ndarray) -> list[Output]:
        """Analyze the next block of samples; return what it determines, in order.

        Raises:
            AnalysisError: after :meth:`finish`; arrays not 1-D or of unequal length;
                ``t`` not finite and strictly increasing (also across blocks); ``u`` not
                finite.
        """
        if self._finished:
            msg = "analyzer already finished; start a new OnlineAnalyzer"
            raise AnalysisError(msg)
        cols = self._validate((t, psi, dpsi, w, dw, u))
        t, psi, dpsi, w, dw, u = cols
        n = t.size
        g0 = self._n
        self._n += n
        if n == 0 or self.state is OnsetState.DIVERGED:
            if n:
                self._last_t = float(t[-1])
            return []
        bad_mask = ~(np.isfinite(psi) & np.isfinite(dpsi) & np.isfinite(w) & np.isfinite(dw))
        bad_mask |= np.abs(psi) > self.settings.psi_bound
        bad = np.flatnonzero(bad_mask)
        good = int(bad[0]) if bad.size else n
        out: list[Output] = []
        if good:
            self._process(out, g0, t[:good], psi[:good], u[:good])
        if bad.size:
            last_good = float(t[good - 1]) if good else self._last_t
            self._diverge(out, float(t[good]), float(u[good]), last_good)
        self._last_t = float(t[-1])
        return out

    def finish(self) -> list[Output]:
        """Close the last plateau; further :meth:`feed` calls fail. Idempotent."""
        if self._finished:
            return []
        self._finished = True
        out: list[Output] = []
        if self.state is not OnsetState.DIVERGED:
            self._close_run(out, self._last_t)
        return out

    def _validate(self, cols: tuple[np.ndarray, ...]) -> list[np.ndarray]:
        arrays = []
        for name, c in zip(COLUMNS, cols, strict=True):
            try:
                a = np.asarray(c, dtype=np.float64)
            except (TypeError, ValueError):
                msg = f"column {name!r} is not numeric"
                raise AnalysisError(msg) from None
            if a.ndim != 1:
                msg = f"column {name!r} must be 1-D, got shape {a.shape}"
                raise AnalysisError(msg)
            arrays.append(a)
        n = arrays[0].size
        for name, a in zip(COLUMNS, arrays, strict=True):
            if a.size != n:
                msg = f"column {name!r} has {a.size} samples, 't' has {n}"
                raise AnalysisError(msg)
        t, u = arrays[0], arrays[5]
        if n:
            if not np.all(np.isfinite(t)):
                i = int(np.flatnonzero(~np.isfinite(t))[0])
                msg = f"time must be finite, got t[{i}] = {float(t[i])!r}"
                raise AnalysisError(msg)
            if t[0] <= self._last_t:
                msg = (f"time must increase across blocks: block starts at {float(t[0])!r} "
                       f"after {self._last_t!r}")
                raise AnalysisError(msg)
            steps = np.diff(t)
            if np.any(steps <= 0):
                i = int(np.flatnonzero(steps <= 0)[0])
                msg = (f"time must be strictly increasing, got t[{i}] = {float(t[i])!r}, "
                       f"t[{i + 1}] = {float(t[i + 1])!r}")
                raise AnalysisError(msg)
            if not np.all(np.isfinite(u)):
                i = int(np.flatnonzero(~np.isfinite(u))[0])
                msg = f"wind must be finite, got u[{i}] = {float(u[i])!r} at t = {float(t[i])!r}"
                raise AnalysisError(msg)
        return arrays

    def _process(self, out: list[Output], g0: int, t: np.ndarray, psi: np.ndarray,
                 u: np.ndarray) -> None:
        prev_u = np.concatenate(((self._last_u,), u[:-1]))
        changed = u != prev_u
        if g0 == 0:
            changed[0] = True
        prev_changed = np.concatenate(((self._last_changed,), changed[:-1]))
        change_at = np.flatnonzero(changed)
        confirm_at = np.flatnonzero(prev_changed & ~changed)
        ext = self._detector.push(t, psi)
        detect_at = ext.index + 1 - g0
        where = np.concatenate((change_at, confirm_at, detect_at))
        what = np.concatenate((np.full(change_at.size, _CHANGE),
                               np.full(confirm_at.size, _CONFIRM),
                               np.full(detect_at.size, _EXTREMUM)))
        # Position of an extremum within ``ext``; unused for the other kinds.
        pos = np.concatenate((np.zeros(change_at.size + confirm_at.size, np.int64),
                              np.arange(detect_at.size)))
        for k in np.lexsort((what, where)):
            i, kind, p = int(where[k]), int(what[k]), int(pos[k])
            if kind == _CHANGE:
                t_end = float(t[i - 1]) if i > 0 else self._last_t
                self._close_run(out, t_end)
                self._run_u, self._run_start, self._run_t0 = float(u[i]), g0 + i, float(t[i])
                self._run_cycles = PlateauCycles()
                if g0 + i == 0:
                    self._envelope.restart(float(t[0]))
            elif kind == _CONFIRM:
                self._envelope.restart(self._run_t0)
            else:
                j = i - 1
                u_j = float(u[j]) if j >= 0 else self._last_u
                self._extremum(out, int(ext.kind[p]), int(ext.index[p]), float(ext.t[p]),
                               float(ext.value[p]), u_j)
        self._last_u = float(u[-1])
        self._last_changed = bool(changed[-1])

    def _extremum(self, out: list[Output], kind: int, index: int, t: float, value: float,
                  u: float) -> None:
        cycle = self._assembler.add(kind, index, t, value, u)
        if cycle is None:
            return
        c = cycle.estimate
        if not (c.period <= self.settings.max_period_tau and c.amplitude > 0.0
                and math.isfinite(c.amplitude)):
            self._envelope.restart(c.t)
            self._previous_amplitude = math.nan
            return
        previous = self._previous_amplitude
        if not previous > 0.0 or abs(math.log(c.amplitude / previous)) > self.settings.jump_log:
            self._envelope.restart(c.t_mid)
        self._previous_amplitude = c.amplitude
        out.append(c)
        if cycle.first_index >= self._run_start:
            self._run_cycles.append(c)
        env = self._envelope.update(c.t_mid, c.amplitude)
        event = self._machine.update(t=c.t, u=c.u, amplitude=c.amplitude, peak=env.peak,
                                     slope=env.slope)
        if event is not None:
            out.append(event)
        self._latest = Latest(c.t, c.u, c.amplitude, c.frequency, env.slope,
                              self._machine.state)

    def _close_run(self, out: list[Output], t_end: float) -> None:
        if self._run_start < 0:
            return
        self._run_start = -1
        if t_end - self._run_t0 < self.settings.min_plateau_tau:
            return
        previous_u = self._previous.u if self._previous is not None else None
        report = plateau_report(
            u=self._run_u, t0=self._run_t0, t1=t_end, leg=leg_between(previous_u, self._run_u),
            cycles=self._run_cycles, final_state=self._machine.state, settings=self.settings)
        out.append(report)
        boundary = None
        if self._previous is not None:
            boundary = boundary_between(self._previous, report, before=self._before)
            if boundary is not None:
                out.append(boundary)
        jump = self._jumps.update(report, boundary)
        if jump is not None:
            out.append(jump)
        self._before, self._previous = self._previous, report

    def _diverge(self, out: list[Output], t: float, u: float, last_good: float) -> None:
        event = self._machine.diverge(t=t, u=u, amplitude=self._latest.amplitude)
        if event is not None:
            out.append(event)
        self._latest = self._latest._replace(state=self._machine.state)
        self._close_run(out, last_good)
