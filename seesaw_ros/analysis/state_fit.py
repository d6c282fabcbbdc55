"""The linearized state matrix fitted to the measured state and wind, and its onset.

The rig measures the whole state (psi, psi', w, w') and the wind U(t) the simulator applied
(``simulator/wind``: the mean wind times the gust factor, what an anemometer at the
section reads). About the trivial state, quasi-steady aerodynamics act on the seesaw only,
through the aerodynamic stiffness (U^2 psi) and damping (U psi') of the linearized load:

    [psi'', w'']^T = K0 [psi, w]^T + C0 [psi', w']^T + U^2 k psi + U c psi'

K0, C0 (2 x 2) and k, c (2-vectors) hold the structure, the absorber and the mass matrix;
nothing else in the linearized model depends on U. The accelerations are the five-point
derivative of the sampled velocities (error (omega dt)^4 / 30 = 8e-6 at 8 samples per tau).

- Per plateau, the least-squares fit of the accelerations to (psi, w, psi', w',
  (U^2 - Um^2) psi, (U - Um) psi') gives the state matrix at the plateau's mean wind Um with
  the measured gusts' effect taken out, and its modes (``state_regression``).
- Pooled over plateaus, the fit to (psi, w, psi', w', U^2 psi, U psi') gives K0, C0, k and
  c, hence A(U) at every wind, and the prediction ``state_matrix``: the first U above the
  last plateau where max Re eig A(U) = 0.

The fit is exact, up to the derivative's error, for any response of the linear model to
the measured inputs: a kick in smooth wind or in gusts. An input it does not see (the
buffeting load, any unmeasured force) stays in the residual and biases the fit, so a
plateau whose relative psi'' residual exceeds ``EXPLAINED`` is reported but not used for
the prediction. Sums are kept in chunks of ``CHUNK`` samples counted from the plateau
start, so the result does not depend on how the stream is cut into blocks, and a plateau
of any length costs a few 8 x 8 matrices of memory.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from seesaw_ros.analysis.modal_id import FREQ_BAND, ModalFit, Mode, with_segment_errors
from seesaw_ros.errors import AnalysisError

#: Samples per summed chunk (128 tau at 8 samples per tau).
CHUNK = 1024
#: Samples skipped at a plateau's start (a kick and the wind step land there).
SKIP = 4
#: Segments of a plateau fitted alone for the uncertainties.
SEGMENTS = 4
#: Student's t 97.5 % quantile at SEGMENTS - 1 = 3 degrees of freedom (scipy.stats.t.ppf,
#: checked by a test): a constant, because importing scipy.stats took 0.7 s, and it came
#: mid-run, at the analysis node's first state-matrix prediction.
T975 = 3.1824463052837078
#: Largest relative psi'' residual of a plateau the prediction uses (measured inputs only:
#: 1e-8 after a kick in smooth wind, 8e-5 in 5 % measured gusts, 0.1 with buffeting).
EXPLAINED = 1e-3
#: Fewest fitted samples (per plateau) for a fit.
MIN_SAMPLES = 64
#: Regressor columns: psi, w, psi', w', then U^2 psi and U psi'; then the targets.
N_REG = 6
PSI, W, DPSI, DW, U2PSI, UDPSI = range(N_REG)
#: Grid intervals over which the crossing is bracketed, and regula-falsi steps in it.
GRID = 300
REFINE = 12


class StateFit(NamedTuple):
    """The state matrix identified on one plateau.

    Attributes:
        u: the plateau's mean wind.
        a: the state matrix at ``u`` (rows psi, [w,] psi', [w']: 2 x 2 or 4 x 4).
        residual: relative rms residual of the psi'' fit.
        fit: its modes, as method 'state_regression'.
        grams: per segment, the sums of outer products of (regressors, targets), 8 x 8.
        gusty: whether the measured wind varied on the plateau (its response then is not
            a free one, whatever its rank).
    """

    u: float
    a: np.ndarray
    residual: float
    fit: ModalFit
    grams: tuple[np.ndarray, ...]
    gusty: bool = False

    @property
    def explained(self) -> bool:
        """Whether the measured state and wind explain the plateau (no unseen input)."""
        return self.residual <= EXPLAINED


class StateAccumulator:
    """The regression's sums over one plateau of full-rate samples.

    Args:
        u: the plateau's mean wind.
        dt: sample spacing, tau.
    """

    def __init__(self, u: float, dt: float) -> None:
        self.u = float(u)
        self.dt = float(dt)
        self._buf = np.empty((0, 5))
        self._first = SKIP - 2  # plateau index of the buffer's first sample
        self._seen = 0
        self._chunks: list[np.ndarray] = []
        self._wind_varies = False

    def feed(self, x: np.ndarray, wind: np.ndarray) -> None:
        """Take samples: ``x`` rows (psi, psi', w, w'), ``wind`` the applied U at each."""
        n = x.shape[0]
        start = self._seen
        self._seen += n
        lo = max(0, self._first - start)
        if lo >= n:
            return
        new = np.column_stack((x[lo:], wind[lo:]))
        self._wind_varies = self._wind_varies or bool(np.any(wind[lo:] != self.u))
        self._buf = np.concatenate((self._buf, new)) if self._buf.size else new
        # A chunk's centres need two samples either side.
        while self._buf.shape[0] >= CHUNK + 4:
            self._chunks.append(self._gram(self._buf[:CHUNK + 4]))
            self._buf = self._buf[CHUNK:]

    def _gram(self, s: np.ndarray) -> np.ndarray:
        """Sums over the centres 2 .. len - 3 of ``s`` (rows psi, psi', w, w', U)."""
        v = s[:, [1, 3]]
        acc = (v[:-4] - 8.0 * v[1:-3] + 8.0 * v[3:-1] - v[4:]) / (12.0 * self.dt)
        c = s[2:-2]
        u = c[:, 4]
        z = np.column_stack((c[:, 0], c[:, 2], c[:, 1], c[:, 3], u * u * c[:, 0],
                             u * c[:, 1], acc))
        z = np.ascontiguousarray(z)
        out: np.ndarray = z.T @ z
        return out

    def close(self) -> StateFit | None:
        """The plateau's fit, or None with too few samples or an unexcited record."""
        chunks = list(self._chunks)
        if self._buf.shape[0] >= 5:
            chunks.append(self._gram(self._buf))
        n_fit = max(0, self._seen - SKIP - 2)
        if n_fit < MIN_SAMPLES or not chunks:
            return None
        parts = [np.sum(g, axis=0) for g in np.array_split(np.array(chunks), SEGMENTS)
                 if len(g)]
        total = np.sum(parts, axis=0)
        try:
            a, residual = plateau_matrix(total, self.u, centred_wind=self._wind_varies)
        except AnalysisError:
            return None
        found = []
        for g in parts:
            try:
                found.append(_modes(plateau_matrix(g, self.u,
                                                   centred_wind=self._wind_varies)[0]))
            except AnalysisError:
                found.append([])
        modes = [with_segment_errors(m, found) for m in _modes(a)]
        fit = ModalFit("state_regression", tuple(modes), self.dt, n_fit)
        return StateFit(self.u, a, residual, fit, tuple(parts), self._wind_varies)


def _channels(gram: np.ndarray) -> list[int]:
    """Regressor columns of the channels that moved (w, w' dropped without an absorber)."""
    moved = np.diag(gram)[:N_REG] > 0.0
    if not moved[PSI] or not moved[DPSI]:
        msg = "the record holds no psi motion: nothing to fit the state matrix to"
        raise AnalysisError(msg)
    return [c for c in range(N_REG) if moved[c] or c in (U2PSI, UDPSI)]


def _solve(gram: np.ndarray, cols: list[int], transform: np.ndarray | None = None
           ) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients (targets x cols) and relative residuals of the targets on ``cols``.

    ``transform`` maps the stored regressors to the fitted ones first (z -> T z).
    """
    g = gram if transform is None else transform @ gram @ transform.T
    gxx = g[np.ix_(cols, cols)]
    gxy = g[np.ix_(cols, [N_REG, N_REG + 1])]
    gyy = np.diag(g)[N_REG:]
    scale = np.sqrt(np.diag(gxx))
    if not np.all(scale > 0) or not np.all(np.isfinite(gxx)):
        msg = "the regressors do not vary on this record: the state matrix is not identifiable"
        raise AnalysisError(msg)
    s = gxx / np.outer(scale, scale)
    if np.linalg.cond(s) > 1e12:
        msg = "the regressors are collinear on this record: the state matrix is not identifiable"
        raise AnalysisError(msg)
    beta = np.linalg.solve(s, gxy / scale[:, None]) / scale[:, None]
    rss = gyy - np.einsum("ij,ij->j", beta, gxy)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.sqrt(np.maximum(rss, 0.0) / gyy)
    return beta.T, rel


def plateau_matrix(gram: np.ndarray, u: float, *, centred_wind: bool = True
                   ) -> tuple[np.ndarray, float]:
    """State matrix at the mean wind ``u`` from one plateau's sums, and the psi'' residual.

    With ``centred_wind`` the gust terms (U^2 - u^2) psi and (U - u) psi' are fitted too
    (left out in smooth wind, where they vanish).
    """
    t = np.eye(N_REG + 2)
    t[U2PSI, PSI] = -u * u
    t[UDPSI, DPSI] = -u
    cols = _channels(gram)
    if not centred_wind:
        cols = [c for c in cols if c not in (U2PSI, UDPSI)]
    beta, rel = _solve(gram, cols, t)
    return _matrix({c: beta[:, i] for i, c in enumerate(cols)}, 0.0, 0.0), float(rel[0])


def _matrix(coef: dict[int, np.ndarray], u2: float, u1: float) -> np.ndarray:
    """The state matrix from regression coefficients, U^2 psi and U psi' terms at u2, u1."""
    pos = [c for c in (PSI, W) if c in coef]
    vel = [c for c in (DPSI, DW) if c in coef]
    n = len(pos)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    for j, c in enumerate(pos + vel):
        a[n:, j] = coef[c][:n]
    if U2PSI in coef:
        a[n:, 0] += u2 * coef[U2PSI][:n]
    if UDPSI in coef:
        a[n:, n] += u1 * coef[UDPSI][:n]
    return a


def _modes(a: np.ndarray) -> list[Mode]:
    """The oscillatory modes of ``a`` in the rig's band, least damped first."""
    lam, vec = np.linalg.eig(a)
    n = a.shape[0] // 2
    out = []
    for i in np.flatnonzero((lam.imag > FREQ_BAND[0]) & (lam.imag < FREQ_BAND[1])):
        om, sg = float(lam[i].imag), float(lam[i].real)
        ratio = float(abs(vec[1, i]) / abs(vec[0, i])) if n == 2 and abs(vec[0, i]) else \
            math.nan
        out.append(Mode(om, sg, -sg / math.hypot(om, sg), 0.0, 0.0, 0.0, ratio, 1))
    out.sort(key=lambda m: -m.sigma)
    return out


class StateCrossing(NamedTuple):
    """The pooled fit's predicted critical wind (NaN without a crossing) and its interval."""

    u: float
    low: float
    high: float
    segments: tuple[float, ...]


def pooled_matrix(gram: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A(U) = a0 + U^2 a2 + U a1 from sums pooled over plateaus: (a0, a2, a1)."""
    cols = _channels(gram)
    beta, _ = _solve(gram, cols)
    coef = {c: beta[:, i] for i, c in enumerate(cols)}
    a0 = _matrix(coef, 0.0, 0.0)
    return a0, _matrix(coef, 1.0, 0.0) - a0, _matrix(coef, 0.0, 1.0) - a0


def hurwitz_margin(mats: np.ndarray) -> np.ndarray:
    """Per matrix (last two axes, 2 x 2 or 4 x 4): > 0 exactly while every eigenvalue has
    Re < 0, and 0 where the first one crosses.

    The smallest of the Routh-Hurwitz conditions of the characteristic polynomial
    l^n + c_{n-1} l^(n-1) + ... + c0, its coefficients from the power sums tr(A^k) (Newton's
    identities): for n = 2, min(c1, c0); for n = 4, min(c3, c1, c0, c1 (c3 c2 - c1) - c3^2 c0)
    (the last vanishes at a Hopf point, c0 at a real crossing). Each is a polynomial in the
    entries, so a crossing is found without an eigenvalue solver (100x cheaper per wind).
    """
    p1 = np.trace(mats, axis1=-2, axis2=-1)
    sq = mats @ mats
    p2 = np.trace(sq, axis1=-2, axis2=-1)
    if mats.shape[-1] == 2:
        out2: np.ndarray = np.minimum(-p1, 0.5 * (p1 * p1 - p2))
        return out2
    p3 = np.trace(sq @ mats, axis1=-2, axis2=-1)
    p4 = np.trace(sq @ sq, axis1=-2, axis2=-1)
    c3 = -p1
    c2 = 0.5 * (p1 * p1 - p2)
    c1 = -(p1**3 - 3.0 * p1 * p2 + 2.0 * p3) / 6.0
    c0 = (p1**4 - 6.0 * p1 * p1 * p2 + 3.0 * p2 * p2 + 8.0 * p1 * p3 - 6.0 * p4) / 24.0
    out: np.ndarray = np.minimum.reduce([c3, c1, c0, c1 * (c3 * c2 - c1) - c3 * c3 * c0])
    return out


def _crossing(gram: np.ndarray, lo: float, hi: float) -> float:
    """First wind in (lo, hi] where the pooled A(U) has an eigenvalue with Re >= 0."""
    try:
        a0, a2, a1 = pooled_matrix(gram)
    except AnalysisError:
        return math.nan

    def growth(u: np.ndarray) -> np.ndarray:
        """Minus the Hurwitz margin: >= 0 where A(u) is not stable."""
        return -hurwitz_margin(a0 + u[:, None, None] ** 2 * a2 + u[:, None, None] * a1)

    grid = np.linspace(lo, hi, GRID + 1)
    g = growth(grid)
    up = np.flatnonzero(g >= 0.0)
    if not up.size:
        return math.nan
    if up[0] == 0:
        return float(lo)
    # Illinois regula falsi inside the bracket: the margin is smooth there.
    a, b = float(grid[up[0] - 1]), float(grid[up[0]])
    fa, fb = float(g[up[0] - 1]), float(g[up[0]])
    side = 0
    for _ in range(REFINE):
        c = b - fb * (b - a) / (fb - fa)
        fc = float(growth(np.array([c]))[0])
        if fc >= 0.0:
            b, fb = c, fc
            fa, side = (fa / 2, 1) if side == 1 else (fa, 1)
        else:
            a, fa = c, fc
            fb, side = (fb / 2, -1) if side == -1 else (fb, -1)
        if b - a < 1e-12 * b:
            break
    return b


def state_crossing(fits: Sequence[StateFit], lo: float, hi: float) -> StateCrossing:
    """The prediction from plateaus' fits: pooled over all of them, and per segment.

    The interval is Student's t at 95 % over the ``SEGMENTS`` segment predictions (each
    pools the same segment of every plateau); inf above when a segment does not cross.
    """
    total = np.sum([np.sum(f.grams, axis=0) for f in fits], axis=0)
    u = _crossing(total, lo, hi)
    if not math.isfinite(u):
        return StateCrossing(math.nan, math.nan, math.nan, ())
    seg = tuple(_crossing(np.sum([f.grams[k] for f in fits if k < len(f.grams)], axis=0),
                          lo, hi) for k in range(SEGMENTS))
    s = np.array(seg)
    if np.all(np.isfinite(s)):
        half = float(T975 * np.std(s, ddof=1) / math.sqrt(s.size))
        return StateCrossing(u, u - half, u + half, seg)
    finite = s[np.isfinite(s)]
    return StateCrossing(u, float(min(u, finite.min())) if finite.size else math.nan,
                         math.inf, seg)
