"""Onset state machine and running envelope: transitions, persistence, no chatter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.analysis import OnsetState, analyze
from seesaw_ros.analysis.envelope import Envelope
from seesaw_ros.analysis.onset import OnsetMachine
from seesaw_ros.analysis.settings import AnalysisSettings

S = AnalysisSettings()
N = S.persist_cycles
NAN = math.nan


def feed(m: OnsetMachine, rows: list[tuple[float, float, float]]) -> list:
    """Feed (amplitude, peak, slope) rows at t = 0, 1, ...; return the events."""
    events = []
    for i, (a, p, s) in enumerate(rows):
        e = m.update(t=float(i), u=2.0, amplitude=a, peak=p, slope=s)
        if e is not None:
            events.append(e)
    return events


def test_galloping_needs_persistence() -> None:
    """amplitude_on must hold for persist_cycles in a row; the event is at the last one."""
    m = OnsetMachine(S)
    assert feed(m, [(0.06, 0.06, NAN)] * (N - 1) + [(0.04, 0.06, NAN)]) == []
    events = feed(m, [(0.06, 0.06, NAN)] * N)
    assert [(e.kind, e.previous, e.t) for e in events] == [
        (OnsetState.GALLOPING, OnsetState.QUIET, float(N - 1))]
    assert events[0].u == 2.0 and events[0].amplitude == 0.06


def test_galloping_is_left_on_the_running_peak_only() -> None:
    """Amplitude below amplitude_off with the peak still above it keeps 'galloping'."""
    m = OnsetMachine(S)
    feed(m, [(0.06, 0.06, NAN)] * N)
    assert feed(m, [(0.02, 0.06, -1e-3)] * 50) == []
    events = feed(m, [(0.02, 0.034, -1e-3)] * N)
    assert [e.kind for e in events] == [OnsetState.DECAYING]


@pytest.mark.parametrize(("galloped", "end"), [(True, OnsetState.RESTABILIZED),
                                               (False, OnsetState.QUIET)])
def test_decay_ends_restabilized_only_after_galloping(galloped: bool, end: OnsetState) -> None:
    """decaying -> restabilized if it galloped since it was quiet, else -> quiet."""
    m = OnsetMachine(S)
    if galloped:
        feed(m, [(0.06, 0.06, NAN)] * N + [(0.02, 0.03, NAN)] * N)
    else:
        feed(m, [(0.005, 0.005, 1e-4)] * N + [(0.02, 0.02, -1e-4)] * N)
    assert m.state is OnsetState.DECAYING
    assert [e.kind for e in feed(m, [(0.005, 0.009, -1e-4)] * N)] == [end]


def test_slope_band_is_neutral() -> None:
    """Slopes within +-rate_on never move the state; beyond it they do after persistence."""
    m = OnsetMachine(S)
    assert feed(m, [(1e-3, 1e-3, 0.9 * S.rate_on)] * 100) == []
    assert feed(m, [(1e-3, 1e-3, 2 * S.rate_on)] * (N - 1) + [(1e-3, 1e-3, NAN)]) == []
    assert [e.kind for e in feed(m, [(1e-3, 1e-3, 2 * S.rate_on)] * N)] == [OnsetState.GROWING]
    assert feed(m, [(1e-3, 1e-3, -0.9 * S.rate_on)] * 100) == []
    assert [e.kind for e in feed(m, [(1e-3, 1e-3, -2 * S.rate_on)] * N)] == [OnsetState.DECAYING]
    assert [e.kind for e in feed(m, [(0.015, 0.015, 2 * S.rate_on)] * N)] == [OnsetState.GROWING]


def test_diverged_is_final() -> None:
    """After 'diverged' nothing moves the machine, and it diverges only once."""
    m = OnsetMachine(S)
    e = m.diverge(t=5.0, u=3.0, amplitude=0.2)
    assert (e.kind, e.previous, e.t, e.u) == (OnsetState.DIVERGED, OnsetState.QUIET, 5.0, 3.0)
    assert m.diverge(t=6.0, u=3.0) is None
    assert feed(m, [(0.5, 0.5, 1e-3)] * 20) == []
    assert m.state is OnsetState.DIVERGED


def envelope_slopes(t: np.ndarray, a: np.ndarray) -> np.ndarray:
    env = Envelope(S)
    env.restart(0.0)
    return np.array([env.update(float(x), float(y)).slope for x, y in zip(t, a)])


@pytest.mark.parametrize("sigma", [3e-3, 1e-4, -1e-4, -3e-3])
def test_envelope_slope_of_an_exponential_is_exact(sigma: float) -> None:
    """For A = exp(sigma t) per cycle the running slope is sigma to 1e-12 once settled."""
    t = np.arange(0.0, 2000.0, 2 * math.pi)
    s = envelope_slopes(t, 0.01 * np.exp(sigma * t))
    first = S.settle_tau + S.envelope_window_tau
    assert np.all(np.isnan(s[t < first]))
    assert np.all(np.abs(s[t > first + 100] - sigma) < 1e-12)


def test_envelope_slope_ignores_a_steady_beat() -> None:
    """A steady 230 tau beat of ln A by +-0.3 gives running slopes under 1e-5 /tau, where
    a plain slope of ln A over the same window swings by more than 1e-3 /tau."""
    t = np.arange(0.0, 3000.0, 2 * math.pi)
    ln_a = -5.0 + 0.3 * np.sin(2 * math.pi * t / 230.0)
    s = envelope_slopes(t, np.exp(ln_a))
    assert np.nanmax(np.abs(s)) < 1e-5
    plain = [np.polyfit(t[(t > x - S.slope_window_tau) & (t <= x)],
                        ln_a[(t > x - S.slope_window_tau) & (t <= x)], 1)[0]
             for x in t[t > 1000.0]]
    assert max(plain) - min(plain) > 1e-3


def states(psi: np.ndarray, u: float = 3.0) -> list[str]:
    t = np.arange(psi.size) * 0.125
    z = np.zeros_like(t)
    r = analyze({"t": t, "psi": psi, "dpsi": z, "w": z, "dw": z, "u": np.full_like(t, u)})
    return [str(e.kind) for e in r.events]


@pytest.mark.parametrize(("a1", "a2", "expected"), [
    (0.05, 0.02, ["galloping"]),
    (0.04, 0.035, ["galloping"]),
    (1e-3, 5e-4, []),
    (1e-3, 9e-4, []),
])
def test_steady_beats_do_not_chatter(a1: float, a2: float, expected: list[str]) -> None:
    """Two undamped modes at 1.0023 and 1.0296 over 6000 tau: galloping is entered once
    and never left when the beat straddles the thresholds; a small beat stays quiet."""
    t = np.arange(0.0, 6000.0, 0.125)
    assert states(a1 * np.cos(1.0023 * t) + a2 * np.cos(1.0296 * t + 0.4)) == expected


@pytest.mark.parametrize(("sigma", "expected"), [(-1e-4, []), (3e-4, ["growing"])])
def test_kicked_beat_reads_as_its_main_mode(sigma: float, expected: list[str]) -> None:
    """After a kick both modes beat while the second decays at 0.014 /tau; the machine
    reports only the main mode's behaviour (stay quiet, or grow once)."""
    t = np.arange(0.0, 4000.0, 0.125)
    psi = (1e-3 * np.exp(sigma * t) * np.cos(1.0023 * t)
           + 2e-3 * np.exp(-0.014 * t) * np.cos(1.0296 * t + 1.0))
    assert states(psi) == expected
