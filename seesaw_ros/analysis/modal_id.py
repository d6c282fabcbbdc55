"""Modal identification from a plateau's response: frequency, growth rate and damping per mode.

Three identifications share one subspace kernel (:func:`realize`): a block Hankel matrix
of a sequence of output blocks, its SVD, and the shift-invariance of the observability
matrix (the eigensystem realization algorithm, ERA). They differ in the sequence fed:

- ``ssi_cov``: covariance-driven stochastic subspace identification (Peeters and De Roeck,
  1999): the sequence is the output covariances R_k = E[y_{t+k} y_t^T] of the ambient
  response, which for a linear system driven by white noise is a sum of the modes' free
  decays. It separates close modes. It needs a stationary response: on a free decay the
  finite record biases every growth rate towards zero.
- ``random_decrement``: the random decrement signature (Cole, 1973): the average of the
  record's segments that start where psi crosses a trigger level. Each segment is a free
  response from its start plus a response to later input, which averages out, so the
  signature is a free decay for ambient and transient records alike. A single trigger
  channel sees a mode only through psi, and the average smears modes whose decay over
  the signature differs: see the identification notes in the docs.
- ``free_decay``: ERA on the record itself (block rows over ``span``, columns over the
  whole record), exact for the response to a kick in smooth wind (no input after it).

Every realization runs over model orders 2, 4, ... ``max_order``; a pole is *stable* when
the next lower order has one within ``FREQ_TOL`` in frequency and ``SIGMA_TOL`` in growth
rate, and a mode is a cluster of stable poles present in at least half the orders. The
mode's values are the cluster's medians; its uncertainty is the standard error over
``segments`` equal parts of the record, each identified alone, or the cluster's spread
if that is larger.
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np

from seesaw_ros.errors import AnalysisError

METHODS = ("ssi_cov", "random_decrement", "free_decay")

#: Relative frequency difference under which poles of two orders are the same pole.
FREQ_TOL = 0.005
#: Growth-rate difference under which they are the same: SIGMA_TOL * omega (absolute,
#: for rates near zero) plus SIGMA_REL * |sigma|.
SIGMA_TOL = 2e-5
SIGMA_REL = 0.1
#: Most samples a free-decay identification uses (from the record's start).
FREE_DECAY_MAX = 2048
#: Physical modes of the rig lie in this band of frequency (rad/tau).
FREQ_BAND = (0.3, 3.0)


class Mode(NamedTuple):
    """One identified mode: lambda = sigma + i*omega (per tau).

    Attributes:
        omega: damped frequency, rad/tau.
        sigma: growth rate Re(lambda), 1/tau (negative: decaying).
        zeta: damping ratio -sigma/|lambda|.
        omega_std: standard error of ``omega``.
        sigma_std: standard error of ``sigma``.
        zeta_std: standard error of ``zeta``.
        shape: |w|/|psi| of the mode shape (NaN for a single channel).
        n_poles: stable poles in the mode's cluster.
    """

    omega: float
    sigma: float
    zeta: float
    omega_std: float
    sigma_std: float
    zeta_std: float
    shape: float
    n_poles: int


class ModalFit(NamedTuple):
    """The modes one method found in one record, least damped first.

    Attributes:
        method: one of :data:`METHODS`.
        modes: the physical modes, sorted by ``sigma`` descending.
        dt: sample spacing used, tau.
        n_samples: samples used.
    """

    method: str
    modes: tuple[Mode, ...]
    dt: float
    n_samples: int

    @property
    def least_damped(self) -> Mode | None:
        """The mode with the largest growth rate, or None."""
        return self.modes[0] if self.modes else None


def _as_channels(y: np.ndarray) -> np.ndarray:
    a = np.asarray(y, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or not a.shape[0]:
        msg = f"record must be (samples, channels) with samples > 0, got shape {a.shape}"
        raise AnalysisError(msg)
    if not np.all(np.isfinite(a)):
        msg = "record holds non-finite samples; identify only the finite part of a plateau"
        raise AnalysisError(msg)
    return a


def covariances(y: np.ndarray, n_lags: int) -> np.ndarray:
    """Unbiased output covariances R_k, k = 0..n_lags-1, shape (n_lags, l, l), via FFT."""
    a = _as_channels(y)
    a = a - a.mean(axis=0)
    n, l = a.shape
    if n_lags < 1 or n_lags >= n:
        msg = f"n_lags = {n_lags!r} must be in [1, {n - 1}] for a record of {n} samples"
        raise AnalysisError(msg)
    size = 1 << math.ceil(math.log2(n + n_lags))
    f = np.fft.rfft(a, size, axis=0)
    out = np.empty((n_lags, l, l))
    for i in range(l):
        for j in range(l):
            r = np.fft.irfft(f[:, i] * np.conj(f[:, j]), size)[:n_lags]
            out[:, i, j] = r / (n - np.arange(n_lags))
    return out


def random_decrement(y: np.ndarray, length: int, *, level: float = 1.0,
                     channel: int = 0) -> tuple[np.ndarray, int]:
    """Random decrement signature, shape (length, l, 1), and the number of triggers.

    Triggers are the samples where ``y[:, channel]`` crosses ``level`` times its standard
    deviation, upwards or downwards (level crossing); each segment starts at a trigger and
    the signature is their mean.

    Raises:
        AnalysisError: on a record shorter than two signature lengths or without triggers.
    """
    a = _as_channels(y)
    a = a - a.mean(axis=0)
    n = a.shape[0]
    if length < 2 or 2 * length > n:
        msg = f"signature length {length!r} must be in [2, {n // 2}] for {n} samples"
        raise AnalysisError(msg)
    x = a[:, channel]
    lvl = level * float(np.std(x))
    s = x[: n - length] - lvl
    idx = np.flatnonzero((s[:-1] < 0.0) != (s[1:] < 0.0))
    if not idx.size:
        msg = f"no trigger: channel {channel} never crosses {level} standard deviations"
        raise AnalysisError(msg)
    # Segments start at the sample after each crossing; summed by cumulative offsets.
    starts = idx + 1
    sig = np.zeros((length, a.shape[1]))
    for k in range(length):
        sig[k] = a[starts + k].sum(axis=0)
    return (sig / starts.size)[:, :, None], int(starts.size)


def realize(seq: np.ndarray, dt: float, order: int, *, rows: int | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
    """Continuous poles and mode shapes from a block sequence Y_k (shape (K, l, m)).

    Returns ``(lambdas, shapes)``: poles ln(mu)/dt of the realized state matrix and the
    observed mode shapes (l, order). ``rows`` block rows (K // 2 when omitted).
    """
    k_blocks, l, m = seq.shape
    r = rows or k_blocks // 2
    c = k_blocks - r
    if r < 2 or c < 1 or order > min(r * l, c * m):
        msg = (f"model order {order} needs more data: {k_blocks} blocks of {l}x{m} give "
               f"at most order {min(r * l, c * m)}")
        raise AnalysisError(msg)
    u, s = _left_svd(_hankel(seq, r, c))
    return _poles(u, s, l, order, dt)


def _hankel(seq: np.ndarray, r: int, c: int) -> np.ndarray:
    """Block Hankel matrix H[i, j] = seq[i + j] of r x c blocks."""
    _, l, m = seq.shape
    idx = np.arange(r)[:, None] + np.arange(c)[None, :]
    out: np.ndarray = seq[idx].transpose(0, 2, 1, 3).reshape(r * l, c * m)
    return out


def _left_svd(h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Left singular vectors and values of h, from the eigensystem of h h^T when h is wide
    (a 240 x 900 Hankel: 4x faster than the SVD; the squared condition number costs
    nothing at the model orders used, whose singular values are within 1e-6 of the
    largest)."""
    if h.shape[1] <= h.shape[0]:
        u, s, _ = np.linalg.svd(h, full_matrices=False)
        return u, s
    w, v = np.linalg.eigh(h @ h.T)
    order = np.argsort(w)[::-1]
    return v[:, order], np.sqrt(np.maximum(w[order], 0.0))


def _poles(u: np.ndarray, s: np.ndarray, l: int, order: int, dt: float
           ) -> tuple[np.ndarray, np.ndarray]:
    obs = u[:, :order] * np.sqrt(s[:order])
    a = np.linalg.lstsq(obs[:-l], obs[l:], rcond=None)[0]
    mu, vec = np.linalg.eig(a)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.log(mu.astype(complex)) / dt
    return lam, obs[:l] @ vec


def _order_poles(seq: np.ndarray, dt: float, max_order: int, rows: int | None = None
                 ) -> list[tuple[int, np.ndarray, np.ndarray]]:
    k_blocks, l, m = seq.shape
    r = min(rows, k_blocks // 2) if rows else k_blocks // 2
    c = k_blocks - r
    u, s = _left_svd(_hankel(seq, r, c))
    top = min(max_order, r * l - l, c * m)
    out = []
    for n in range(2, top + 1, 2):
        lam, shapes = _poles(u, s, l, n, dt)
        keep = ((lam.imag > FREQ_BAND[0]) & (lam.imag < FREQ_BAND[1])
                & np.isfinite(lam.real) & (np.abs(lam.real) < 0.2 * np.abs(lam.imag)))
        out.append((n, lam[keep], shapes[:, keep]))
    return out


def _stable_clusters(orders: list[tuple[int, np.ndarray, np.ndarray]]
                     ) -> list[list[tuple[complex, float]]]:
    stable: list[tuple[complex, float]] = []
    for (_, prev, _), (_, lam, shapes) in itertools.pairwise(orders):
        for j, p in enumerate(lam):
            if not prev.size:
                continue
            d = np.abs(prev.imag - p.imag) / p.imag
            i = int(np.argmin(d))
            if d[i] < FREQ_TOL and abs(prev[i].real - p.real) < SIGMA_TOL * p.imag + \
                    SIGMA_REL * abs(p.real):
                sh = shapes[:, j]
                ratio = float(abs(sh[1]) / abs(sh[0])) if sh.size > 1 and abs(sh[0]) else \
                    math.nan
                stable.append((complex(p), ratio))
    stable.sort(key=lambda x: x[0].imag)
    clusters: list[list[tuple[complex, float]]] = []
    for p in stable:
        if clusters and (p[0].imag - clusters[-1][-1][0].imag) / p[0].imag < FREQ_TOL:
            clusters[-1].append(p)
        else:
            clusters.append([p])
    need = max(2, (len(orders) - 1) // 2)
    return [c for c in clusters if len(c) >= need]


def _robust_std(x: np.ndarray) -> float:
    """Standard deviation from the median absolute deviation (one stray pole moves it little)."""
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def modes_of_sequence(seq: np.ndarray, dt: float, *, max_order: int = 12,
                      max_modes: int = 2, rows: int | None = None,
                      decaying: bool = False) -> list[Mode]:
    """The physical modes a block sequence holds (without uncertainties), least damped first.

    At most ``max_modes`` modes: the clusters with the most stable poles (with
    ``decaying``, only those with sigma < 0: a stationary response has no growing mode,
    and noise poles with sigma > 0 were picked otherwise, 2 of 6 seeds without absorber).
    The Hankel matrix has ``rows`` block rows (half the sequence when omitted).
    """
    clusters = _stable_clusters(_order_poles(seq, dt, max_order, rows))
    if decaying:
        clusters = [c for c in clusters if np.median([p.real for p, _ in c]) < 0.0]
    clusters.sort(key=len, reverse=True)
    modes = []
    for c in clusters[:max_modes]:
        lam = np.array([p for p, _ in c])
        om, sg = float(np.median(lam.imag)), float(np.median(lam.real))
        ratio = float(np.nanmedian([r for _, r in c])) if any(
            math.isfinite(r) for _, r in c) else math.nan
        sg_sd = _robust_std(lam.real)
        modes.append(Mode(om, sg, -sg / math.hypot(om, sg), _robust_std(lam.imag), sg_sd,
                          sg_sd / math.hypot(om, sg), ratio, len(c)))
    modes.sort(key=lambda md: -md.sigma)
    return modes


def _sequence(method: str, y: np.ndarray, dt: float, span: float) -> np.ndarray:
    n_lags = max(8, round(span / dt))
    if method == "ssi_cov":
        # R_0 carries the measurement noise; the Hankel starts at lag 1.
        return covariances(y, n_lags + 1)[1:]
    if method == "random_decrement":
        return random_decrement(y, n_lags)[0]
    if method == "free_decay":
        # The whole record (at most FREE_DECAY_MAX samples): a longer decay pins sigma
        # down against small perturbations such as gusts.
        return _as_channels(y)[:FREE_DECAY_MAX, :, None]
    msg = f"unknown identification method {method!r} (known: {', '.join(METHODS)})"
    raise AnalysisError(msg)


def identify(y: np.ndarray, dt: float, *, method: str = "ssi_cov", span: float = 60.0,
             max_order: int = 12, max_modes: int = 2, segments: int = 4) -> ModalFit:
    """Identify the modes of a record ``y`` (samples, channels) spaced ``dt`` tau apart.

    ``span`` is the time the sequence covers (lags for ``ssi_cov``, signature length for
    ``random_decrement``, the leading part of the record for ``free_decay``). The
    uncertainty of each mode is the standard error over ``segments`` equal parts of the
    record identified alone (matched by frequency), or its stabilization spread if larger
    (the spread alone for a mode seen in fewer than two parts, such as a fast mode that
    has died out after a kick).

    Raises:
        AnalysisError: on an unknown method or a record too short for ``span``.
    """
    if not (math.isfinite(dt) and dt > 0):
        msg = f"sample spacing dt = {dt!r} must be finite and > 0"
        raise AnalysisError(msg)
    a = _as_channels(y)
    rows = max(8, round(span / dt)) if method == "free_decay" else None
    ambient = method != "free_decay"
    modes = modes_of_sequence(_sequence(method, a, dt, span), dt, max_order=max_order,
                              max_modes=max_modes, rows=rows, decaying=ambient)
    if segments >= 2 and modes:
        # A free decay's segments are free decays too (from their own start states).
        rec = a[:FREE_DECAY_MAX] if method == "free_decay" else a
        parts = np.array_split(rec, segments)
        found: list[list[Mode]] = []
        for part in parts:
            try:
                found.append(modes_of_sequence(_sequence(method, part, dt, span), dt,
                                               max_order=max_order, max_modes=max_modes,
                                               rows=rows, decaying=ambient))
            except AnalysisError:
                found.append([])
        modes = [with_segment_errors(md, found) for md in modes]
    return ModalFit(method, tuple(modes), float(dt), int(a.shape[0]))


def with_segment_errors(md: Mode, found: list[list[Mode]]) -> Mode:
    """``md`` with the standard errors of its match (by frequency) in each segment's modes."""
    om, sg = [], []
    for seg in found:
        near = [m for m in seg if abs(m.omega - md.omega) < 4 * FREQ_TOL * md.omega]
        if near:
            best = min(near, key=lambda m: abs(m.omega - md.omega))
            om.append(best.omega)
            sg.append(best.sigma)
    if len(om) >= 2:
        k = len(om)
        om_se = float(np.std(om, ddof=1) / math.sqrt(k))
        sg_se = float(np.std(sg, ddof=1) / math.sqrt(k))
    else:
        # Seen in one segment at most (a free decay's fast mode): its spread only.
        om_se = sg_se = 0.0
    om_se, sg_se = max(om_se, md.omega_std), max(sg_se, md.sigma_std)
    mag = math.hypot(md.omega, md.sigma)
    return md._replace(omega_std=om_se, sigma_std=sg_se, zeta_std=sg_se / mag)
