"""Extremum detection and cycle assembly against closed-form sinusoids."""

from __future__ import annotations

import math

import numpy as np
import pytest

from seesaw_ros.analysis.extrema import CycleAssembler, ExtremumDetector, parabolic_vertex

DT = 0.125


def test_vertex_of_a_parabola_is_exact_on_an_uneven_grid() -> None:
    """Three points of y = 2 - 3 (t - 0.37)^2 give its vertex (0.37, 2) to rounding."""
    t = np.array([0.1, 0.3, 0.75])
    y = 2.0 - 3.0 * (t - 0.37) ** 2
    tv, yv = parabolic_vertex(*(np.array([x]) for x in (*t, *y)))
    assert tv[0] == pytest.approx(0.37, abs=1e-14)
    assert yv[0] == pytest.approx(2.0, abs=1e-14)


@pytest.mark.parametrize("omega", [0.9, 1.0, 1.0296])
def test_extrema_of_a_cosine(omega: float) -> None:
    """At 8 samples per tau, times are within 5e-5 tau and values within 1e-5 of exact.

    The parabola's error for cos is about (omega*dt)^4/48 = 6e-6 at omega = 1.03.
    """
    t = np.arange(0.0, 2000.0, DT)
    e = ExtremumDetector().push(t, np.cos(omega * t + 0.3))
    k = np.round((omega * e.t + 0.3) / np.pi)
    assert np.array_equal(k, np.arange(k[0], k[0] + k.size))
    assert np.array_equal(e.kind, np.where(k % 2 == 0, 1, -1))
    assert np.max(np.abs(e.t - (k * np.pi - 0.3) / omega)) < 5e-5
    assert np.max(np.abs(e.value - np.where(k % 2 == 0, 1.0, -1.0))) < 1e-5
    assert np.array_equal(e.index, np.round(e.t / DT).astype(np.int64))


def test_block_splits_give_identical_extrema() -> None:
    """Pushing in blocks of 1, 2, 7 and at random gives exactly the one-block result."""
    t = np.arange(0.0, 300.0, DT)
    y = np.exp(-1e-3 * t) * np.cos(1.01 * t) + 0.2 * np.cos(0.05 * t)
    whole = ExtremumDetector().push(t, y)
    rng = np.random.default_rng(1)
    for sizes in ([1], [2], [7], list(rng.integers(1, 40, 200))):
        d = ExtremumDetector()
        parts, i, k = [], 0, 0
        while i < t.size:
            n = int(sizes[k % len(sizes)])
            parts.append(d.push(t[i:i + n], y[i:i + n]))
            i, k = i + n, k + 1
        for name in ("index", "t", "value", "kind"):
            got = np.concatenate([getattr(p, name) for p in parts])
            assert np.array_equal(got, getattr(whole, name)), name


def test_ties_keep_extrema_alternating() -> None:
    """A flat top, a flat shoulder and a rest at zero give max, min, max, min in turn."""
    y = np.array([0, 1, 2, 2, 2, 1, 0, 0, 1, 1, 3, 3, 1, 0, 0, 0, -1, 0], dtype=float)
    e = ExtremumDetector().push(np.arange(y.size, dtype=float), y)
    assert list(e.kind) == [1, -1, 1, -1]
    assert list(e.index) == [4, 7, 11, 16]
    assert np.all(np.isfinite(e.t)) and np.all(np.isfinite(e.value))


def test_constant_signal_has_no_extrema() -> None:
    """A state at rest (all zeros) has no extrema, however it is pushed."""
    d = ExtremumDetector()
    for _ in range(3):
        assert d.push(np.arange(5.0) + d.count, np.zeros(5)).index.size == 0


def test_cycle_amplitude_is_half_peak_to_peak_and_ignores_offset() -> None:
    """For 0.7 + 0.2 cos(t), cycles have amplitude 0.2, offset 0.7, period 2 pi."""
    t = np.arange(0.0, 200.0, DT)
    e = ExtremumDetector().push(t, 0.7 + 0.2 * np.cos(t))
    asm = CycleAssembler()
    cycles = [c for c in (asm.add(int(k), int(i), float(tt), float(v), 1.5)
                          for k, i, tt, v in zip(e.kind, e.index, e.t, e.value)) if c]
    assert len(cycles) == 30
    for c in cycles:
        est = c.estimate
        assert est.amplitude == pytest.approx(0.2, abs=2e-6)
        assert est.offset == pytest.approx(0.7, abs=2e-6)
        assert est.period == pytest.approx(2 * math.pi, abs=1e-4)
        assert est.frequency == pytest.approx(1.0, abs=2e-5)
        assert est.t_mid == pytest.approx(est.t - math.pi / 2, abs=1e-4)
        assert est.u == 1.5
        assert c.first_index < c.last_index == round(est.t / DT) + 1
