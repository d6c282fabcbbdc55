"""The simulator object: advances (psi, psi', w, w') along a wind schedule, in chunks."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from seesaw_ros.errors import SimulationError
from seesaw_ros.model.equations import pack, variant_code
from seesaw_ros.model.gust import NO_GUST, GustGenerator
from seesaw_ros.model.integrator import COLUMNS, DIVERGED, integrate
from seesaw_ros.model.options import SimulatorOptions, parse_state
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.wind.schedule import WindSchedule
from seesaw_ros.wind.settle import is_settled

_SMOOTH = (np.empty(0), np.empty(0), 0, NO_GUST, 0)


class Chunk(NamedTuple):
    """Samples from one advance: rows of (t, psi, psi', w, w', U) and the run status.

    ``wind`` is the wind applied at each sample: U (1 + I_u xi) with the gust, what an
    anemometer reads; the rows' U column is the schedule's mean wind.
    """

    samples: np.ndarray
    status: str
    wind: np.ndarray

    def column(self, name: str) -> np.ndarray:
        """One named column (see :data:`seesaw_ros.model.integrator.COLUMNS`)."""
        return self.samples[:, COLUMNS.index(name)]


class Simulator:
    """Integrates one model variant along a wind schedule and emits samples.

    Time is kept as an integer step count, so chunked and single advances agree bit for
    bit. State settings and kicks in the schedule apply (in that order) at the first sample
    time at or after their time. After divergence the simulator stays ``diverged`` (no
    samples) until :meth:`reset`.

    On a settling plateau (see :mod:`seesaw_ros.wind.settle`) the simulator checks its own
    last samples at each of the rule's check points; at the first that is settled it
    records :attr:`settled` = (plateau start, end) with the end one sample after the
    check point, and advances no further than the check point until the schedule ends
    that plateau there (or no longer holds it): the decision is taken in sim time from
    the trajectory alone, and the run is the one a schedule with that end would give.

    Turbulence (the schedule's ``gusts``) is generated here, from its seed, as a function
    of the half-step index counted from the experiment's start (:mod:`seesaw_ros.model.gust`):
    the run stays a pure function of parameters, initial state and schedule.
    """

    def __init__(self, params: ModelParameters, *, variant: str = "full",
                 options: SimulatorOptions | None = None,
                 schedule: WindSchedule | None = None,
                 initial: np.ndarray | None = None) -> None:
        self.options = options or SimulatorOptions()
        self._variant = variant_code(variant)
        self.variant = variant
        self.params = params
        self._initial: np.ndarray = (parse_state(None) if initial is None
                                     else np.array(initial, float))
        self._schedule: WindSchedule | None = None
        self._gusts = GustGenerator(0.5 * self.options.step)
        self._hist: np.ndarray = np.full((0, 2), np.nan)
        self.reset(self._initial)
        if schedule is not None:
            self.set_schedule(schedule)

    # --- configuration ---------------------------------------------------------------
    @property
    def params(self) -> ModelParameters:
        """The model parameters in use."""
        return self._params

    @params.setter
    def params(self, value: ModelParameters) -> None:
        self._params = value
        self._p, self._cn = pack(value)

    def set_variant(self, variant: str) -> None:
        """Switch the model variant from now on."""
        self._variant = variant_code(variant)
        self.variant = variant

    def set_schedule(self, schedule: WindSchedule) -> None:
        """Use ``schedule`` from now on; its kicks before the current time are dropped."""
        self._schedule = schedule
        self._tb = schedule.t_array
        self._ub = schedule.u_array
        now = self.time
        self._kicks = [k for k in schedule.kicks if k.t >= now - 0.5 * self.options.step]
        self._states = [st for st in schedule.states if st.t >= now - 0.5 * self.options.step]
        rate = self.options.sample_rate
        self._checks = sorted(
            (math.ceil(c * rate - 1e-9), i) for i, p in enumerate(schedule.plateaus)
            if p.settle is not None for c in p.settle.check_times(p.t0, p.t1)
            if math.ceil(c * rate - 1e-9) > self._sample)
        window = max((p.settle.window for p in schedule.plateaus if p.settle is not None),
                     default=0.0)
        size = math.ceil(window * rate) + 1 if window else 0
        if size != self._hist.shape[0]:
            self._hist = np.full((size, 2), np.nan)
            self._hist_n = 0

    @property
    def schedule(self) -> WindSchedule | None:
        """The wind schedule in use (``None`` until one is set)."""
        return self._schedule

    # --- state -----------------------------------------------------------------------
    def reset(self, initial: np.ndarray | None = None, *, time: float = 0.0) -> None:
        """Back to the initial state (or ``initial``) at ``time``; clears divergence."""
        if initial is not None:
            self._initial = np.array(initial, dtype=np.float64)
        self._y = self._initial.copy()
        k = self.options.steps_per_sample
        self._sample = int(round(time * self.options.sample_rate))
        self._step = self._sample * k
        self.status = "ok"
        self.settled: tuple[float, float] | None = None
        self._hold_t = math.inf
        self._hist = np.full((0, 2), np.nan)
        self._hist_n = 0
        if self._schedule is not None:
            self.set_schedule(self._schedule)

    @property
    def state(self) -> np.ndarray:
        """Copy of (psi, psi', w, w')."""
        return np.array(self._y)

    @property
    def time(self) -> float:
        """Current time tau."""
        return self._step * self.options.step

    @property
    def sample_index(self) -> int:
        """Number of sample periods since tau = 0."""
        return self._sample

    def wind(self) -> float:
        """Wind U at the current time (0 without a schedule)."""
        return 0.0 if self._schedule is None else float(self._schedule.at(self.time))

    def kick(self, dpsi: float) -> None:
        """Apply a velocity impulse now: psi' += dpsi."""
        if not math.isfinite(dpsi):
            msg = f"kick size must be finite, got {dpsi!r}"
            raise SimulationError(msg)
        self._y[1] += dpsi

    def available(self) -> int:
        """How many samples the schedule lets the simulator advance without waiting."""
        if self._schedule is None or self.status == "diverged":
            return 0
        h = self._schedule.horizon
        if self.holding():
            h = min(h, self._hold_t)
        if math.isinf(h):
            return 2**62
        return max(0, math.floor((h - self.time) * self.options.sample_rate + 1e-9))

    def holding(self) -> bool:
        """Whether a settled plateau waits for the schedule to end it at :attr:`settled`."""
        if self.settled is None or self._schedule is None:
            return False
        t0, at = self.settled
        i = self._schedule.settle_plateau(t0)
        return i is not None and self._schedule.plateaus[i].t1 > at

    # --- integration -----------------------------------------------------------------
    def advance(self, n_samples: int) -> Chunk:
        """Advance by ``n_samples`` output samples (fewer if the run diverges).

        Raises:
            SimulationError: if no schedule is set or it does not cover the whole advance.
        """
        if self._schedule is None:
            msg = "no wind schedule set: call set_schedule() first"
            raise SimulationError(msg)
        if n_samples < 0:
            msg = f"n_samples must be >= 0, got {n_samples!r}"
            raise SimulationError(msg)
        if n_samples > self.available() and self.status != "diverged":
            msg = (f"wind schedule covers {self.available()} more samples (to tau = "
                   f"{self._schedule.horizon}), {n_samples} requested")
            raise SimulationError(msg)
        out = np.empty((n_samples, len(COLUMNS)), dtype=np.float64)
        wind = np.empty(n_samples)
        if self.status == "diverged":
            return Chunk(out[:0], self.status, wind[:0])
        rate = self.options.sample_rate
        k = self.options.steps_per_sample
        h = self.options.step
        done = 0
        while done < n_samples:
            while self._states and self._states[0].t <= self.time + 0.5 * h:
                self._y[:] = self._states.pop(0).state
            while self._kicks and self._kicks[0].t <= self.time + 0.5 * h:
                self._y[1] += self._kicks.pop(0).dpsi
            todo = n_samples - done
            for t_next in (self._states[0].t if self._states else math.inf,
                           self._kicks[0].t if self._kicks else math.inf):
                if math.isfinite(t_next):
                    todo = min(todo, max(1, math.ceil(t_next * rate - 1e-9) - self._sample))
            if self._checks:
                todo = min(todo, max(1, self._checks[0][0] - self._sample))
            gusts = self._schedule.gusts
            gu, gb, lead, kernel, counter = _SMOOTH
            if gusts:
                gu, gb, lead, kernel, counter = self._gusts.prepare(gusts, 2 * self._step,
                                                                    2 * k * todo)
            written, status = integrate(self._y, self._step, h, k, todo, self._variant,
                                        self._p, self._cn, self._tb, self._ub,
                                        self.options.psi_max, out[done:done + todo], gu, gb,
                                        kernel, self._gusts.state, lead, counter,
                                        wind[done:done + todo])
            if gusts:
                self._gusts.complete(2 * self._step, gu, gb, done=written == todo)
            self._remember(out[done:done + written])
            done += written
            self._sample += written
            self._step = self._sample * k
            if status == DIVERGED:
                self.status = "diverged"
                break
            if self._check_settled():
                break
        return Chunk(out[:done], self.status, wind[:done])

    def _remember(self, rows: np.ndarray) -> None:
        """Keep the last samples (t, psi) a settle check can look at."""
        size = self._hist.shape[0]
        if not size or not len(rows):
            return
        keep = rows[-size:, :2]
        self._hist = np.concatenate((self._hist[len(keep):], keep))
        self._hist_n = min(size, self._hist_n + len(keep))

    def _check_settled(self) -> bool:
        """Run the check due at the current sample, if any; True if the plateau settled."""
        due = None
        while self._checks and self._checks[0][0] <= self._sample:
            index, plateau = self._checks.pop(0)
            if index == self._sample:
                due = plateau
        if due is None or self._schedule is None or not self._hist_n:
            return False
        p = self._schedule.plateaus[due]
        hist = self._hist[self._hist.shape[0] - self._hist_n:]
        t, psi = hist[:, 0], hist[:, 1]
        inside = t >= self.time - p.settle.window - 1e-9  # type: ignore[union-attr]
        if not is_settled(p.settle, t[inside], psi[inside]):  # type: ignore[arg-type]
            return False
        # The level ends at the next sample: the step from here to there is integrated
        # only under the schedule that ends it, so the run equals one whose plateau had
        # that end from the start.
        at = (self._sample + 1) * self.options.steps_per_sample * self.options.step
        if at > p.t1:
            return False
        self.settled, self._hold_t = (p.t0, at), self.time
        return True

    def run(self, duration: float) -> Chunk:
        """Advance by ``duration`` tau (rounded to whole samples)."""
        return self.advance(int(round(duration * self.options.sample_rate)))
