"""The compiled trailing-window slope of the envelope against a direct fit."""

import math

import numpy as np
import pytest

from seesaw_ros.analysis.envelope import _SlopeWindow


@pytest.mark.parametrize("width", [20.0, 300.0, 2000.0])
def test_slope_window_equals_a_direct_fit_over_the_trailing_window(width):
    # Cycle-like times (period ~6.1, jittered) and a growing, beating amplitude; 1500
    # points cross the buffer's compaction (narrow window) and growth (wide window).
    rng = np.random.default_rng(7)
    t = np.cumsum(6.1 + 0.05 * rng.standard_normal(1500)) + 1e5
    a = 0.02 * np.exp(3e-4 * (t - t[0])) * (1 + 0.01 * np.sin(0.027 * t))
    w = _SlopeWindow(width, 10)
    for i in range(t.size):
        got = w.add(float(t[i]), float(a[i]))
        inside = (t[: i + 1] >= t[i] - width)
        if inside.sum() < 10:
            assert math.isnan(got)
            continue
        x = t[: i + 1][inside]
        want = np.polyfit(x - x.mean(), np.log(a[: i + 1][inside]), 1)[0]
        assert got == pytest.approx(want, rel=1e-9, abs=1e-15)


def test_clear_forgets_the_window():
    w = _SlopeWindow(100.0, 3)
    for k in range(5):
        w.add(float(k), math.exp(0.5 * k))
    w.clear()
    assert math.isnan(w.add(10.0, 1.0))
    assert math.isnan(w.add(11.0, 2.0))
    assert w.add(12.0, 4.0) == pytest.approx(math.log(2.0), rel=1e-12)
