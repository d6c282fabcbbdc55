"""Records the analysis emits. Times in tau, rates in 1/tau, frequencies in rad/tau.

Every float field is a plain Python float, so records compare and print exactly; a
quantity that could not be measured is NaN (compare with :func:`math.isnan`).
"""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple


class OnsetState(str, Enum):
    """State of the onset machine (see :mod:`seesaw_ros.analysis.onset`)."""

    QUIET = "quiet"
    GROWING = "growing"
    GALLOPING = "galloping"
    DECAYING = "decaying"
    RESTABILIZED = "restabilized"
    DIVERGED = "diverged"

    def __str__(self) -> str:
        return self.value


class CycleEstimate(NamedTuple):
    """One oscillation cycle, closed by a maximum of psi.

    Attributes:
        t: interpolated time of the closing maximum.
        t_mid: time the amplitude refers to: midway between the cycle's minimum and its
            closing maximum.
        amplitude: half the peak-to-peak swing, (max - preceding min) / 2.
        offset: mean level (max + preceding min) / 2.
        period: time from the previous maximum to this one.
        frequency: 2*pi / period.
        u: wind applied at the sample nearest the closing maximum.
    """

    t: float
    t_mid: float
    amplitude: float
    offset: float
    period: float
    frequency: float
    u: float


class OnsetEvent(NamedTuple):
    """A transition of the onset machine.

    Attributes:
        kind: the new state.
        previous: the state left.
        t: time the transition was confirmed (a cycle's closing maximum, or the first
            bad sample for 'diverged').
        u: wind at that time.
        amplitude: the cycle amplitude at that time (for 'diverged', the last one).
    """

    kind: OnsetState
    previous: OnsetState
    t: float
    u: float
    amplitude: float


class PlateauReport(NamedTuple):
    """What one plateau of constant wind showed; emitted when the wind leaves it.

    Attributes:
        u: the plateau's wind.
        t0: time of its first sample.
        t1: time of its last sample.
        leg: 'up' or 'down' when ``u`` is above or below the previous plateau's, else
            'flat' (first plateau, or same wind).
        amplitude: mean cycle amplitude over the final ``steady_window_tau`` (after the
            settling time), NaN without cycles there.
        amplitude_std: sample standard deviation of those amplitudes (NaN below 2).
        growth_rate: least-squares slope of ln(amplitude) over the fitted cycles.
        growth_rate_stderr: its standard error (see :mod:`seesaw_ros.analysis.growth`).
        frequency: 2*pi / mean period over the steady window.
        n_cycles: cycles in the growth-rate fit.
        regime: what ``growth_rate`` is. 'linear': the rate of the trivial state, fitted
            only over cycles no larger than ``linear_amplitude_max``. 'saturated': the
            plateau ends on a limit cycle (steady amplitude >= ``amplitude_on``, flat
            envelope); the rate is the envelope slope, about 0, not a linear rate.
            'nonlinear': neither; the envelope slope of a large, changing oscillation.
            'unresolved': fewer than ``min_fit_cycles`` cycles after settling. A plateau
            that grew from its kick through ``linear_amplitude_max`` and then settled on
            a limit cycle is 'saturated' with ``linear_growth`` set.
        final_state: the onset state when the plateau ended.
        linear_growth: the plateau is 'saturated', but ``growth_rate`` and ``n_cycles``
            are the linear rate fitted over its small cycles before it saturated.
    """

    u: float
    t0: float
    t1: float
    leg: str
    amplitude: float
    amplitude_std: float
    growth_rate: float
    growth_rate_stderr: float
    frequency: float
    n_cycles: int
    regime: str
    final_state: OnsetState
    linear_growth: bool = False

    @property
    def has_linear_rate(self) -> bool:
        """Whether ``growth_rate`` is the linear rate of the trivial state."""
        return self.regime == "linear" or self.linear_growth


class BoundaryEstimate(NamedTuple):
    """A stability boundary located between two consecutive plateaus.

    Attributes:
        u: the estimated critical wind.
        direction: leg of the later plateau, 'up' or 'down'.
        kind: what the trivial state did as the wind moved along the leg: 'onset' (lost
            stability), 'restabilization' (regained it), 'collapse' (a galloping cycle
            vanished at a finite amplitude while the trivial state is stable: a fold), or
            'jump' (after an onset, the seesaw landed on a cycle of finite amplitude; a
            second boundary with the onset's ``u``, bracket and rates).
        u_lo: the lower of the two plateau winds.
        u_hi: the higher one.
        sigma_lo: growth rate reported on the plateau at ``u_lo``.
        sigma_hi: growth rate reported on the plateau at ``u_hi``.
        method: 'plateau_sigma_interp' (linear rates change sign; ``u`` where the line
            through them crosses 0), 'amplitude_collapse' (galloping was lost;
            ``u`` is the bracket midpoint) or 'amplitude_jump' (a jump; ``u`` is the onset's).
        u_stderr: standard error of ``u`` from the two rates' standard errors; NaN for
            'amplitude_collapse', whose uncertainty is the bracket itself; the onset's for a jump.
        t: time of the last sample of the later plateau (when the estimate was made).
    """

    u: float
    direction: str
    kind: str
    u_lo: float
    u_hi: float
    sigma_lo: float
    sigma_hi: float
    method: str
    u_stderr: float
    t: float


class Latest(NamedTuple):
    """Most recent values, for status displays.

    Attributes:
        t: time of the last cycle (NaN before the first).
        u: wind at the last cycle.
        amplitude: last cycle amplitude.
        frequency: last cycle frequency.
        growth_rate: running envelope slope (NaN while settling).
        state: current onset state.
    """

    t: float
    u: float
    amplitude: float
    frequency: float
    growth_rate: float
    state: OnsetState


Output = CycleEstimate | OnsetEvent | PlateauReport | BoundaryEstimate
