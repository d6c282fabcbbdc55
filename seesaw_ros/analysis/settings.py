"""Thresholds and windows of the online analysis, with the reasons for their defaults."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from seesaw_ros.errors import AnalysisError

#: Settings that must be > 0, >= 0, and the integer ones with their least value.
POSITIVE = ("steady_window_tau", "min_plateau_tau", "linear_amplitude_max", "amplitude_on",
            "amplitude_off", "amplitude_quiet", "envelope_window_tau", "slope_window_tau",
            "jump_log", "max_period_tau", "psi_bound")
NON_NEGATIVE = ("settle_tau", "saturation_rate_max", "rate_on")
LEAST_INTEGER = {"min_fit_cycles": 3, "persist_cycles": 1}


@dataclass(frozen=True)
class AnalysisSettings:
    """Every number the analysis decides with. All times are in tau, rates in 1/tau.

    The defaults fit the paper's oscillator: frequency near 1 rad/tau, linear rates
    |sigma| ~ 1e-4..1e-2, galloping amplitudes 0.1..0.8, kicks of 1e-3..1e-2 and the
    Q ~ 1 absorber whose second mode decays at about beta2/2 = 0.014 /tau.

    Attributes:
        settle_tau: time skipped after a plateau start (and after a jump in the envelope)
            before amplitudes are fitted: 400 tau is 5.6 e-folds of the absorber-like mode
            at 0.014 /tau, which leaves its beating below 0.4 % of the envelope.
        steady_window_tau: final part of a plateau over which the steady amplitude,
            its spread and the frequency are averaged.
        min_plateau_tau: a run of constant wind shorter than this (first to last sample)
            is part of a ramp, not a plateau, and gets no report.
        min_fit_cycles: fewest cycles a growth-rate fit accepts (slope and error).
        linear_amplitude_max: a cycle at or below this amplitude counts as linear. The
            cubic aerodynamic term shifts the rate by about eps*6*A^2, so 0.02 keeps that
            shift near 3e-6 /tau, about 4 % of the smallest rates of interest (8.5e-5
            /tau at U = 0.9 and 1.1 without absorber).
        saturation_rate_max: a plateau that ends at or above ``amplitude_on`` with an
            envelope slope over the steady window no larger than this in magnitude is at
            a limit cycle ('saturated').
        amplitude_on: cycle amplitude that, held for ``persist_cycles``, means galloping.
        amplitude_off: galloping ends when the running envelope stays below this (the
            gap to ``amplitude_on`` is the hysteresis).
        amplitude_quiet: after a decay, a running envelope below this is quiet again.
            It sits at the top of the kick range so that a kick alone never counts as
            motion.
        envelope_window_tau: the running envelope is the largest cycle amplitude over
            this trailing window. It must exceed the longest beat period: with the
            paper's Q = 1.022 absorber, 2*pi/(1.0296 - 1.0023) = 230 tau.
        slope_window_tau: trailing window of the least-squares envelope slope that
            drives 'growing' and 'decaying'.
        rate_on: envelope slopes above +rate_on count as growth, below -rate_on as
            decay; between is neutral (hysteresis band).
        persist_cycles: consecutive cycles a condition must hold before the state moves.
        jump_log: a change of ln(amplitude) between consecutive cycles larger than this
            is an outside push (a kick), not growth: the envelope restarts there. The
            fastest physical change, the absorber mode at 0.014 /tau, is 0.09 per cycle.
        max_period_tau: consecutive maxima further apart than this do not make a cycle
            (the signal was at rest); the envelope restarts.
        psi_bound: |psi| above this (or any non-finite state) means the run diverged.
            Galloping amplitudes stay below 0.83 for every U (limit of eq. 3.44).
    """

    settle_tau: float = 400.0
    steady_window_tau: float = 500.0
    min_plateau_tau: float = 100.0
    min_fit_cycles: int = 10
    linear_amplitude_max: float = 0.02
    saturation_rate_max: float = 5e-5
    amplitude_on: float = 0.05
    amplitude_off: float = 0.035
    amplitude_quiet: float = 0.01
    envelope_window_tau: float = 250.0
    slope_window_tau: float = 300.0
    rate_on: float = 2e-5
    persist_cycles: int = 5
    jump_log: float = 0.3
    max_period_tau: float = 50.0
    psi_bound: float = 10.0

    def __post_init__(self) -> None:
        for name in POSITIVE + NON_NEGATIVE:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                msg = f"analysis setting {name!r} = {v!r} must be a finite number"
                raise AnalysisError(msg)
            if v < 0 or (v == 0 and name in POSITIVE):
                bound = "> 0" if name in POSITIVE else ">= 0"
                msg = f"analysis setting {name!r} = {v!r} is out of range (allowed: {bound})"
                raise AnalysisError(msg)
        for name, least in LEAST_INTEGER.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < least:
                msg = f"analysis setting {name!r} = {v!r} must be an integer >= {least}"
                raise AnalysisError(msg)
        if not self.amplitude_quiet < self.amplitude_off < self.amplitude_on:
            msg = (f"analysis settings need amplitude_quiet < amplitude_off < amplitude_on, "
                   f"got {self.amplitude_quiet!r}, {self.amplitude_off!r}, "
                   f"{self.amplitude_on!r}")
            raise AnalysisError(msg)

    def replace(self, **changes: Any) -> AnalysisSettings:
        """A copy with ``changes`` applied (validated again)."""
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            msg = f"unknown analysis setting(s) {unknown}"
            raise AnalysisError(msg)
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, float | int]:
        """Plain mapping of every setting; :meth:`from_dict` inverts it."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> AnalysisSettings:
        """Settings from a mapping; missing keys keep their defaults, unknown keys fail."""
        return cls().replace(**d)
