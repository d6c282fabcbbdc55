"""The terminal view's frames, drawn from synthetic history (no rig)."""

from __future__ import annotations

import math

import numpy as np

from seesaw_ros import live
from seesaw_ros.cli.watch import History, render, status_line


def _history(window: float = 100.0) -> History:
    h = History(window)
    d = live.Decimator(max_rate=1e9)
    for k in range(4):  # four blocks of 64 tau at 8 samples per tau
        t = 64.0 * k + np.arange(1, 513) / 8.0
        a = 0.01 * np.exp(1e-3 * t)
        rows = np.column_stack([t, a * np.sin(t), a * np.cos(t), 0.3 * a * np.sin(t),
                                0.3 * a * np.cos(t), np.full(t.size, 5.8)])
        h.add_state(d.select(rows, 0.0))
        h.add_estimate({"t": float(t[-1]), "u": 5.8, "amplitude": math.nan if k == 0
                        else float(a[-1]), "frequency": 1.0, "growth_rate": 1e-3,
                        "state": 1.0})
    h.add_event({"kind": "growing", "previous": "quiet", "t": 150.5, "u": 5.8,
                 "amplitude": 0.0116, "type": "transition"})
    return h


def test_frame_shows_the_plots_status_and_events() -> None:
    h = _history()
    # Only the last window (100 tau) is kept: 200 rows at 2 per tau, one wind per block.
    assert h.state[0]["t"] >= 156.0 and len(h.state) == 201
    assert [t for t, _ in h.wind] == [192.0, 256.0]
    frame = render(h, size=(90, 36), color=False)
    for title in ("psi (blocks) and w (dots)", "wind U", "amplitude envelope"):
        assert title in frame
    assert "\x1b[" not in frame  # plain text off a terminal
    last = frame.splitlines()
    assert last[-2] == status_line(h) == (
        f"tau = 256, U = 5.8, amplitude {0.01 * math.exp(0.256):.4g}, "
        "growth rate 0.001 1/tau, state growing")
    assert last[-1] == "event: quiet -> growing at U = 5.8 (tau = 150.5)"
    assert "\x1b[" in render(h, size=(90, 36), color=True)


def test_status_before_any_estimate() -> None:
    h = History(50.0)
    assert status_line(h) == "tau = 0, U = ?, no analysis estimate yet"
    frame = render(h, size=(60, 24), color=False)
    assert frame.splitlines()[-1] == status_line(h)
