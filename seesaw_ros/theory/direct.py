"""Brute-force steady amplitudes: the compiled simulator held at one wind until settled.

The independent check of :mod:`seesaw_ros.theory.continuation`: no shooting, no Newton,
only the fixed-step RK4 core the rig uses, run at a constant wind from a given state.
The amplitude is (mean of the maxima - mean of the minima)/2 of psi over the final
``window``, each extremum refined by a parabola through three samples.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.options import SimulatorOptions
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.schedule import WindSchedule


class SettledAmplitude(NamedTuple):
    """Amplitude of psi over the final window and over the window before it (its drift),
    the run's status and its final state (psi, psi', w, w')."""

    amplitude: float
    previous: float
    status: str
    state: tuple[float, ...] = (math.nan,) * 4

    @property
    def drift(self) -> float:
        """Relative change between the two final windows."""
        return abs(self.amplitude - self.previous) / max(self.amplitude, 1e-300)


def _refined(psi: np.ndarray, idx: np.ndarray) -> np.ndarray:
    a, b, c = psi[idx - 1], psi[idx], psi[idx + 1]
    den = a - 2.0 * b + c
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = np.where(den != 0.0, 0.125 * (a - c) ** 2 / den, 0.0)
    return np.asarray(b - corr)


def window_amplitude(psi: np.ndarray) -> float:
    """(mean max - mean min)/2 of the interior extrema of ``psi``; 0 if it has none."""
    d = np.diff(psi)
    mx = np.nonzero((d[:-1] > 0.0) & (d[1:] <= 0.0))[0] + 1
    mn = np.nonzero((d[:-1] < 0.0) & (d[1:] >= 0.0))[0] + 1
    if mx.size == 0 or mn.size == 0:
        return 0.0
    return 0.5 * float(np.mean(_refined(psi, mx)) - np.mean(_refined(psi, mn)))


def settled_amplitude(params: ModelParameters, u: float, *, state0: np.ndarray | list[float],
                      duration: float, variant: str = "full", window: float = 100.0,
                      sample_rate: float = 16.0) -> SettledAmplitude:
    """Simulate ``duration`` tau at constant wind ``u`` from ``state0``; the final amplitude.

    Raises:
        TheoryError: if ``duration`` is shorter than two windows.
    """
    if not (math.isfinite(duration) and duration >= 2.0 * window > 0.0):
        msg = f"duration = {duration!r} must be finite and >= 2 * window = {2.0 * window!r}"
        raise TheoryError(msg)
    opts = SimulatorOptions(sample_rate=sample_rate)
    sim = Simulator(params, variant=variant, options=opts, schedule=WindSchedule.constant(u),
                    initial=np.asarray(state0, dtype=float))
    sim.run(duration - 2.0 * window)
    tail = sim.run(2.0 * window)
    psi = tail.column("psi")
    half = psi.size // 2
    end = tuple(float(v) for v in sim.state)
    if tail.status != "ok" or psi.size < 8:
        return SettledAmplitude(math.nan, math.nan, tail.status, end)
    return SettledAmplitude(window_amplitude(psi[half:]), window_amplitude(psi[:half]),
                            tail.status, end)
