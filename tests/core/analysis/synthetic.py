"""Synthetic state streams with a known envelope law, for testing the analysis.

The main mode follows the Landau (Hopf normal form) amplitude equation on every sample,
    dA/dt = sigma(u) * A - ell(u) * A**3,
solved exactly over each sample step (u is constant over a step), with phase advancing at
``omega``. It is the slow-flow form of the paper's eq. (3.42): for the no-absorber model
sigma = eps*beta1*(U-1)/2 and the stable amplitude sqrt(sigma/ell) is A0 of eq. (3.44).
An optional second, damped mode (the absorber-like one) makes the envelope beat.
A kick adds ``kick`` to psi' at the first sample of every plateau.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

EPS, BETA1, C1, C3 = 1.33e-3, 1.285, -3.0, 5.867


def paper_sigma(u: float, eps: float = EPS) -> float:
    """Linear growth rate of the no-absorber oscillator, eps*beta1*(U-1)/2."""
    return eps * BETA1 * (u - 1.0) / 2.0


def paper_ell(u: float, eps: float = EPS) -> float:
    """Cubic saturation coefficient of eq. (3.42) without absorber (positive)."""
    return -eps * 3.0 * C3 * (C1 ** 2 + BETA1 ** 2 * u ** 2) / (8.0 * BETA1 * C1 * u)


def paper_a0(u: float) -> float:
    """Galloping amplitude A0 of eq. (3.44) (for U > 1)."""
    return math.sqrt(4 * BETA1 ** 2 * C1 * u * (1 - u) / (3 * C3 * (C1 ** 2 + BETA1 ** 2 * u ** 2)))


class Stream(NamedTuple):
    """A synthetic stream: the six state columns, where the plateaus start, and the exact
    amplitude of the main mode at every sample."""

    t: np.ndarray
    psi: np.ndarray
    dpsi: np.ndarray
    w: np.ndarray
    dw: np.ndarray
    u: np.ndarray
    plateau_starts: tuple[int, ...]
    envelope: np.ndarray | None = None

    def columns(self) -> tuple[np.ndarray, ...]:
        return self.t, self.psi, self.dpsi, self.w, self.dw, self.u

    def as_dict(self) -> dict[str, np.ndarray]:
        return dict(zip(("t", "psi", "dpsi", "w", "dw", "u"), self.columns()))


def _landau_step(a: float, sigma: float, ell: float, h: float) -> float:
    if a == 0.0:
        return 0.0
    inv2 = 1.0 / (a * a)
    if sigma == 0.0:
        inv2 = inv2 + 2.0 * ell * h
    else:
        inv2 = ell / sigma + (inv2 - ell / sigma) * math.exp(-2.0 * sigma * h)
    return 1.0 / math.sqrt(inv2) if inv2 > 0.0 else math.inf


def staircase(plateaus: Sequence[tuple[float, float]], *, dt: float = 0.125,
              omega: float = 1.0, a_start: float = 0.0, kick: float = 1e-3,
              ramp_tau: float = 0.0, sigma: Callable[[float], float] = paper_sigma,
              ell: Callable[[float], float] = paper_ell, second_omega: float = 1.0296,
              second_decay: float = 0.014, second_ratio: float = 0.0,
              phase: float = 0.3) -> Stream:
    """Plateaus ``(u, dwell)`` joined by linear ramps of ``ramp_tau``, sampled every dt."""
    us: list[float] = []
    starts: list[int] = []
    for k, (u, dwell) in enumerate(plateaus):
        if k and ramp_tau > 0.0:
            u_prev = plateaus[k - 1][0]
            n_ramp = round(ramp_tau / dt)
            us.extend(u_prev + (u - u_prev) * (i + 1) / (n_ramp + 1) for i in range(n_ramp))
        starts.append(len(us))
        us.extend([u] * round(dwell / dt))
    n = len(us)
    t = np.arange(n) * dt
    psi = np.empty(n)
    dpsi = np.empty(n)
    w = np.empty(n)
    env = np.empty(n)
    a, ph = a_start, phase
    b, ph2 = 0.0, 0.0
    start_set = set(starts)
    for i, u in enumerate(us):
        if i:
            a = _landau_step(a, sigma(u), ell(u), dt)
            ph += omega * dt
            b *= math.exp(-second_decay * dt)
            ph2 += second_omega * dt
        if i in start_set and kick:
            x, v = a * math.cos(ph), -a * omega * math.sin(ph) + kick
            a, ph = math.hypot(x, v / omega), math.atan2(-v / omega, x)
            b += second_ratio * kick
        psi[i] = a * math.cos(ph) + b * math.cos(ph2)
        dpsi[i] = -a * omega * math.sin(ph) - b * second_omega * math.sin(ph2)
        w[i] = 0.0
        env[i] = a
    return Stream(t, psi, dpsi, w, np.zeros(n), np.array(us), tuple(starts), env)
