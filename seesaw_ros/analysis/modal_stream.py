"""Per-plateau modal identification and the running onset prediction, from state blocks.

:class:`ModalTracker` keeps every ``decimate``-th sample (by sample index since the run
started, so the result does not depend on how the stream is cut into blocks) of psi and w
on the current plateau, a maximal run of bit-identical wind as in the online analyzer.
When the wind leaves a plateau of at least ``min_plateau_tau`` it identifies the modes
there and updates the prediction from every stable plateau so far.

Which identification: a record whose leading block Hankel matrix has numerical rank at
most the model's state dimension (singular value ``FREE_DECAY_RANK`` below the largest) is
a free response (a kick in smooth wind) and is identified by ERA on the record itself from
the plateau start ('free_decay'). Every plateau also gets the state matrix fitted to the
full-rate state and the measured wind (:mod:`seesaw_ros.analysis.state_fit`,
'state_regression'); a record that fit explains in varying wind, or that is not a free
decay, is a kick's response in measured gusts, identified by it alone. Any other record
is ambient and is identified by 'ssi_cov' (primary) and 'random_decrement' from
``settle_tau`` on.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, NamedTuple

import numpy as np

from seesaw_ros.analysis.modal_id import ModalFit, identify
from seesaw_ros.analysis.prediction import (
    MIN_PLATEAUS,
    REACH,
    PlateauModes,
    Prediction,
    predict,
)
from seesaw_ros.analysis.state_fit import StateAccumulator, StateFit
from seesaw_ros.errors import AnalysisError

#: Relative singular value under which the raw-record Hankel counts as rank-deficient.
FREE_DECAY_RANK = 1e-4
#: A plateau whose |psi| exceeds this is not a linear response (the analysis's
#: ``linear_amplitude_max``): its modes are not identified (method ``NOT_LINEAR``), and the
#: prediction, a linear extrapolation, is withheld.
LINEAR_PEAK = 0.02
NOT_LINEAR = "nonlinear"
#: Block rows of a free decay's Hankel matrix, in tau: ERA is exact for a free response at
#: any number of rows above the order. 10 tau (20 rows) took 4.4 ms per plateau, 30 tau
#: 12.5 ms, for the same sigma to 1e-10 (kicked plateaus at Q = 1.022, U = 3 and 3.8).
FREE_DECAY_SPAN = 10.0


class PlateauIdentification(NamedTuple):
    """The modes identified on one plateau.

    Attributes:
        u: the plateau's wind.
        t0: time of its first sample.
        t1: time of its last sample.
        method: the primary method ('free_decay' or 'ssi_cov').
        fits: every method's fit, the primary first.
        variance: variance of psi over the identified record.
        peak: largest |psi| in it.
        autocorrelation: autocorrelation of psi at one period of the least-damped mode.
        state: the state matrix fitted to the full-rate state and measured wind (its modes
            are also in ``fits`` as 'state_regression'), or None.
    """

    u: float
    t0: float
    t1: float
    method: str
    fits: tuple[ModalFit, ...]
    variance: float
    peak: float
    autocorrelation: float
    state: StateFit | None = None


def _autocorrelation(x: np.ndarray, lag: int) -> float:
    if lag < 1 or lag >= x.size - 1:
        return math.nan
    a = x - x.mean()
    den = float(np.dot(a, a))
    return float(np.dot(a[:-lag], a[lag:]) / den) if den > 0 else math.nan


def is_free_decay(y: np.ndarray, *, order: int, rows: int = 20) -> bool:
    """Whether the leading part of ``y`` is a free response of at most ``order`` states."""
    n = y.shape[0]
    if n < 2 * rows + 1:
        return False
    h = np.concatenate([y[i:i + rows] for i in range(rows)], axis=1)
    s = np.linalg.svd(h, compute_uv=False)
    return bool(s[0] > 0 and order < s.size and s[order] < FREE_DECAY_RANK * s[0])


def identify_plateau(y: np.ndarray, dt: float, *, u: float, t0: float, t1: float,
                     settle: int, span: float = 60.0, state: StateFit | None = None
                     ) -> PlateauIdentification | None:
    """Identify one plateau's record ``y`` (samples, channels); None if it is too short.

    ``state``, the plateau's state-matrix fit, joins the fits (last) where the measured
    state and wind explain the record (an unmeasured input such as buffeting biases it, to
    no damping at all). Such a record in varying wind, or one that is not a free decay, is
    the transient response to a kick in measured gusts: neither ERA nor the ambient
    methods (biased on a transient) are run, and the state fit is the primary one.
    """
    keep = [c for c in range(y.shape[1]) if np.any(y[:, c] != 0.0)]
    if not keep or y.shape[0] < 4 * int(span / dt) + 8:
        return None
    y = y[:, keep]
    peak = float(np.max(np.abs(y[:, 0])))
    if peak > LINEAR_PEAK:
        # A limit cycle or an oscillation grown past the linear range: the trivial state's
        # modes are not in it, and identifying them would cost the most of any plateau.
        return PlateauIdentification(u=u, t0=t0, t1=t1, method=NOT_LINEAR,
                                     fits=(ModalFit(NOT_LINEAR, (), dt, y.shape[0]),),
                                     variance=float(np.var(y[:, 0])), peak=peak,
                                     autocorrelation=math.nan, state=state)
    order = 2 * y.shape[1]
    fits: list[ModalFit] = []
    rec = y
    explained = state is not None and state.explained and bool(state.fit.modes)
    # In measured gusts a kick's response is forced, however close to rank-deficient its
    # Hankel matrix (the gust enters as U^2 psi, small with psi): ERA on it (10 tau of rows)
    # picked the wrong mode on 3 of 20 such plateaus of the gusty sweep. The state fit
    # takes the wind in.
    gust_explained = explained and state is not None and state.gusty
    try:
        if not gust_explained and is_free_decay(y[1:], order=order):
            rec = y[1:]
            fits.append(identify(rec, dt, method="free_decay", span=FREE_DECAY_SPAN))
        elif not explained:
            rec = y[settle:] if y.shape[0] - settle > 8 * int(span / dt) else y
            for method in ("ssi_cov", "random_decrement"):
                fits.append(identify(rec, dt, method=method, span=span))
    except AnalysisError:
        fits = []
    if fits and not fits[0].modes:
        fits = []
    if explained and state is not None:
        fits.append(state.fit)
    if not fits:
        return None
    psi = rec[:, 0]
    period = 2 * math.pi / fits[0].modes[0].omega
    peak = float(np.max(np.abs(psi)))
    return PlateauIdentification(u=u, t0=t0, t1=t1, method=fits[0].method,
                                 fits=tuple(fits), variance=float(np.var(psi)), peak=peak,
                                 autocorrelation=_autocorrelation(psi, round(period / dt)),
                                 state=state)


class ModalTracker:
    """Identification per plateau and the prediction after each, from state blocks.

    Args:
        decimate: keep every ``decimate``-th sample (4 at 8 samples per tau: dt = 0.5).
        min_plateau_tau: shorter runs of constant wind are not identified.
        settle_tau: ambient records skip this much of the plateau start.
        max_tau: at most the newest ``max_tau`` of a plateau is kept (and identified): memory
            stays bounded under an endless constant wind (2e5 tau: 6.4 MB at dt 0.5).
    """

    def __init__(self, *, decimate: int = 4, min_plateau_tau: float = 400.0,
                 settle_tau: float = 400.0, max_tau: float = 2e5) -> None:
        if int(decimate) != decimate or decimate < 1:
            msg = f"decimate = {decimate!r} must be an integer >= 1"
            raise AnalysisError(msg)
        self.decimate = int(decimate)
        self.min_plateau_tau = float(min_plateau_tau)
        self.settle_tau = float(settle_tau)
        self.max_tau = float(max_tau)
        self._restart()

    def _restart(self) -> None:
        self._ended = False
        self._n = 0
        self._u = math.nan
        self._t0 = math.nan
        self._t_last = math.nan
        self._chunks: list[np.ndarray] = []
        self._kept = 0
        self._dt = math.nan
        self._state: StateAccumulator | None = None
        self.plateaus: list[PlateauIdentification] = []
        self.predictions: list[Prediction] = []

    def feed(self, rows: np.ndarray, wind: np.ndarray | None = None
             ) -> list[PlateauIdentification | Prediction]:
        """Take a block of rows (t, psi, psi', w, w', U); return what it completes.

        ``wind``: the wind the simulator applied at each row (``simulator/wind``), where the
        source publishes it; without it, the rows' mean wind U (exact in smooth wind).

        Runs as in :class:`~seesaw_ros.analysis.stream.StateStream`: an empty block (the
        end-of-schedule marker) closes the run's last plateau; the next block, or one whose
        time goes back, starts a new run with no plateaus.
        """
        out: list[PlateauIdentification | Prediction] = []
        n = rows.shape[0]
        if wind is not None and wind.shape != (n,):
            msg = f"wind holds {wind.shape} values for {n} state rows: it must hold one per row"
            raise AnalysisError(msg)
        if not n:
            out = self._close()
            self._ended = True
            return out
        if self._ended or rows[0, 0] <= self._t_last:
            out += self._close()
            self._restart()
        g = self._n + np.arange(n)
        self._n += n
        u = rows[:, 5]
        prev = np.concatenate(([self._u], u[:-1]))
        cuts = np.flatnonzero(u != prev)
        edges = [0, *cuts.tolist(), n]
        for a, b in itertools.pairwise(edges):
            if a == b:
                continue
            if a in cuts:
                out += self._close()
                self._u, self._t0 = float(u[a]), float(rows[a, 0])
            sel = rows[a:b][g[a:b] % self.decimate == 0]
            if math.isnan(self._dt) and n > 1 and b - a > 1:
                self._dt = float(rows[a + 1, 0] - rows[a, 0]) * self.decimate
            if self._state is None and not math.isnan(self._dt):
                self._state = StateAccumulator(self._u, self._dt / self.decimate)
            if self._state is not None:
                self._state.feed(rows[a:b, 1:5], rows[a:b, 5] if wind is None else wind[a:b])
            if sel.shape[0]:
                self._chunks.append(sel[:, [1, 3]].copy())
                self._kept += sel.shape[0]
                self._trim()
            self._t_last = float(rows[b - 1, 0])
        return out

    def _trim(self) -> None:
        """Drop the oldest chunks while the rest still hold the newest ``max_tau``."""
        if math.isnan(self._dt):
            return
        keep = int(self.max_tau / self._dt)
        while len(self._chunks) > 1 and self._kept - self._chunks[0].shape[0] >= keep:
            self._kept -= self._chunks.pop(0).shape[0]

    def finish(self) -> list[PlateauIdentification | Prediction]:
        """Close the last plateau."""
        return self._close()

    def _close(self) -> list[PlateauIdentification | Prediction]:
        chunks, self._chunks, self._kept = self._chunks, [], 0
        acc, self._state = self._state, None
        if not chunks or math.isnan(self._dt) or \
                self._t_last - self._t0 < self.min_plateau_tau:
            return []
        y = np.concatenate(chunks)
        y = y[-max(1, int(self.max_tau / self._dt)):]
        ident = identify_plateau(y, self._dt, u=self._u, t0=self._t0, t1=self._t_last,
                                 settle=int(self.settle_tau / self._dt),
                                 state=acc.close() if acc is not None else None)
        if ident is None:
            return []
        self.plateaus.append(ident)
        rows = [PlateauModes(p.u, p.t1, p.fits[0], p.variance, p.autocorrelation, p.state)
                for p in self.plateaus]
        # Once a plateau has left the linear range, extrapolating its modes would be a
        # confident wrong number: nothing is extrapolated (and no time spent on it).
        pred = predict(rows, extrapolate=all(p.peak <= LINEAR_PEAK for p in self.plateaus))
        self.predictions.append(pred)
        return [ident, pred]


def _modes_payload(fit: ModalFit) -> list[dict[str, Any]]:
    return [{k: _finite(getattr(m, k)) for k in
             ("omega", "sigma", "zeta", "omega_std", "sigma_std", "zeta_std")}
            for m in fit.modes]


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def modal_payload(rec: PlateauIdentification | Prediction) -> dict[str, Any]:
    """JSON-ready form of an identification or a prediction (NaN and inf as None)."""
    if isinstance(rec, PlateauIdentification):
        return {"type": "identification", "t": rec.t1, "u": rec.u, "t0": rec.t0,
                "method": rec.method, "modes": _modes_payload(rec.fits[0]),
                "other": {f.method: _modes_payload(f) for f in rec.fits[1:]},
                "variance": _finite(rec.variance), "peak": _finite(rec.peak),
                "autocorrelation": _finite(rec.autocorrelation),
                "state_residual": _finite(rec.state.residual) if rec.state else None}
    return {"type": "prediction", "t": _finite(rec.t), "after_u": _finite(rec.after_u),
            "predicted_u": _finite(rec.predicted_u), "low": _finite(rec.low),
            "high": _finite(rec.high), "method": rec.method, "status": rec.status,
            "plateaus": list(rec.plateaus), "margin": _finite(rec.margin),
            "methods": [{"method": m.method, "u": _finite(m.u), "low": _finite(m.low),
                         "high": _finite(m.high)} for m in rec.methods],
            "early_warning": {"variance_trend": _finite(rec.variance_trend),
                              "autocorrelation_trend": _finite(rec.autocorrelation_trend)},
            "note": STATUS_NOTES[rec.status]}


#: What each prediction status means, carried in the payload's ``note``.
STATUS_NOTES = {
    "ok": "linear extrapolation of the identified modes; it assumes a soft (supercritical) "
          "onset: a subcritical Hopf point or a fold of cycles below it is invisible to it",
    "insufficient": f"fewer than {MIN_PLATEAUS} stable plateaus with identified modes",
    "no_crossing": "the trend of the identified modes reaches no instability within "
                   f"{REACH:g} times the last plateau's wind",
    "unstable": "the last plateau already grows: the onset lies below its wind",
    "nonlinear": f"a plateau's |psi| exceeded {LINEAR_PEAK}: the response is not linear, "
                 "so a linear extrapolation would be a confident wrong number",
}


def prediction_text(p: dict[str, Any] | None) -> str:
    """One line for a prediction payload (live status, /diagnostics)."""
    if not p:
        return "none yet"
    if p.get("predicted_u") is None:
        return f"{p['status']} after U = {p['after_u']:g}"
    high = "inf" if p.get("high") is None else f"{p['high']:.4f}"
    return (f"critical U = {p['predicted_u']:.4f} [{p['low']:.4f}, {high}] "
            f"({p['method']}, after U = {p['after_u']:g}, margin {100 * p['margin']:.1f} %)")
