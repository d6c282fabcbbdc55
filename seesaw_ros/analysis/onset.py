"""Onset state machine: quiet, growing, galloping, decaying, restabilized, diverged.

It is fed once per cycle with the cycle amplitude A, the running peak P (largest A over
the trailing ``envelope_window_tau``) and the running envelope slope s (NaN while settling);
see :mod:`seesaw_ros.analysis.envelope`. A transition fires only after its condition has
held for ``persist_cycles`` consecutive cycles:

============  ===========================================  =================
from          condition                                    to
============  ===========================================  =================
any but G     A >= amplitude_on                            galloping (G)
galloping     P < amplitude_off                            decaying
quiet,        s > +rate_on                                 growing
restabilized
growing       s < -rate_on                                 decaying
decaying      P < amplitude_quiet                          restabilized if it
                                                           galloped since it
                                                           was last quiet,
                                                           else quiet
decaying      s > +rate_on                                 growing
any           non-finite state or abs(psi) > psi_bound     diverged (final)
============  ===========================================  =================

Why it does not chatter: entering and leaving galloping use different thresholds
(``amplitude_on`` > ``amplitude_off``), and leaving uses the running peak, which stays up
through every trough of a beat shorter than the envelope window. The slope has a neutral
band of +-``rate_on`` and is itself computed from the running peak after a settling time,
so a decaying beat after a kick reads as decay, not as alternating growth and decay.
"""

from __future__ import annotations

import math

from seesaw_ros.analysis.records import OnsetEvent, OnsetState
from seesaw_ros.analysis.settings import AnalysisSettings

QUIET, GROWING, GALLOPING = OnsetState.QUIET, OnsetState.GROWING, OnsetState.GALLOPING
DECAYING, RESTABILIZED, DIVERGED = (OnsetState.DECAYING, OnsetState.RESTABILIZED,
                                    OnsetState.DIVERGED)


class OnsetMachine:
    """The onset state machine; starts 'quiet'."""

    def __init__(self, settings: AnalysisSettings) -> None:
        self._s = settings
        self.state = QUIET
        self._galloped = False
        self._candidate: OnsetState | None = None
        self._count = 0

    def _target(self, amplitude: float, peak: float, slope: float) -> OnsetState | None:
        s, st = self._s, self.state
        if st is not GALLOPING and amplitude >= s.amplitude_on:
            return GALLOPING
        if st is GALLOPING:
            return DECAYING if peak < s.amplitude_off else None
        grows = slope > s.rate_on
        if st is QUIET or st is RESTABILIZED:
            return GROWING if grows else None
        if st is GROWING:
            return DECAYING if slope < -s.rate_on else None
        if peak < s.amplitude_quiet:
            return RESTABILIZED if self._galloped else QUIET
        return GROWING if grows else None

    def update(self, *, t: float, u: float, amplitude: float, peak: float,
               slope: float) -> OnsetEvent | None:
        """Take one cycle; return the transition it confirms, if any."""
        if self.state is DIVERGED:
            return None
        target = self._target(amplitude, peak, slope)
        if target is None:
            self._candidate, self._count = None, 0
            return None
        if target is self._candidate:
            self._count += 1
        else:
            self._candidate, self._count = target, 1
        if self._count < self._s.persist_cycles:
            return None
        return self._move(target, t, u, amplitude)

    def diverge(self, *, t: float, u: float, amplitude: float = math.nan) -> OnsetEvent | None:
        """Enter 'diverged' (once); later updates are ignored."""
        if self.state is DIVERGED:
            return None
        return self._move(DIVERGED, t, u, amplitude)

    def _move(self, target: OnsetState, t: float, u: float, amplitude: float) -> OnsetEvent:
        previous = self.state
        self.state = target
        self._candidate, self._count = None, 0
        if target is GALLOPING:
            self._galloped = True
        elif target is QUIET or target is RESTABILIZED:
            self._galloped = False
        return OnsetEvent(target, previous, t, u, amplitude)
