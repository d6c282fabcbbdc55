"""Exact sampled response of the linearized model to white-noise forcing on psi''.

The reference for the identification: the linearization (see :mod:`seesaw_ros.theory.linear`)
with a force f(t) on the psi equation, f white with two-sided spectral density ``s0``
(E[f(t) f(t')] = s0 * delta(t - t')). The state is sampled every ``dt`` with the exact
discretization (matrix exponential for the transition, Van Loan's integral for the
sampled noise covariance), so the record's modes are exactly the eigenvalues of the
state matrix, whatever ``dt``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm
from scipy.signal import lfilter

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.linear import check_variant, state_matrix


def ambient_response(p: ModelParameters, u: float, *, duration: float, dt: float = 0.5,
                     s0: float = 1e-6, seed: int = 0, variant: str = "full") -> np.ndarray:
    """Stationary samples (psi, w) (or (psi,) without absorber), shape (n, channels).

    The record starts in the stationary distribution (the first 20 decay times are
    simulated and dropped, or 2e5 tau at most).

    Raises:
        TheoryError: if the trivial state is not stable at ``u`` (no stationary response)
            or ``duration``/``dt`` are not positive.
    """
    if not (duration > 0 and dt > 0 and math.isfinite(duration) and math.isfinite(dt)):
        msg = f"duration = {duration!r} and dt = {dt!r} must be finite and > 0"
        raise TheoryError(msg)
    a = state_matrix(p, u, variant=variant)
    k = a.shape[0] // 2
    lam = np.linalg.eigvals(a)
    if lam.real.max() >= 0:
        msg = f"trivial state unstable at U = {u!r} (sigma = {lam.real.max():.3g}): no " \
              f"stationary response"
        raise TheoryError(msg)
    b = np.zeros(a.shape[0])
    # The force enters the psi equation; M^-1 maps it onto both accelerations.
    if check_variant(variant):
        m12 = p.eps * p.eta3
        b[2:] = np.array([1.0, -1.0]) / (1.0 - m12)
    else:
        b[1] = 1.0
    n = a.shape[0]
    big = np.zeros((2 * n, 2 * n))
    big[:n, :n] = -a
    big[:n, n:] = s0 * np.outer(b, b)
    big[n:, n:] = a.T
    e = expm(big * dt)
    ad = e[n:, n:].T
    qd = ad @ e[:n, n:]
    qd = 0.5 * (qd + qd.T)
    burn = min(int(20.0 / (-lam.real.max()) / dt), int(2e5 / dt))
    total = burn + round(duration / dt)
    rng = np.random.default_rng(seed)
    chol = np.linalg.cholesky(qd + 1e-30 * np.eye(n))
    w = rng.standard_normal((total, n)) @ chol.T
    mu, vec = np.linalg.eig(ad)
    g = np.linalg.solve(vec, w.T)
    z = np.vstack([lfilter([1.0], [1.0, -m], g[i]) for i, m in enumerate(mu)])
    x = (vec @ z).real.T[burn:]
    out: np.ndarray = x[:, :k].copy()
    return out
