"""Onset prediction from the modes identified on plateaus below it.

Four extrapolations of what the plateaus so far show to the wind where the trivial state
loses stability, each with an interval:

- ``state_matrix``: the linearized state matrix fitted to the measured state and wind,
  pooled over the plateaus with U at its quasi-steady places (U^2 psi, U psi'), and the
  first wind where it has an eigenvalue with Re >= 0 (:mod:`seesaw_ros.analysis.state_fit`;
  interval: Student's t over the plateaus' segments). It uses only plateaus the measured
  inputs explain (no unseen input such as buffeting).

The other three extrapolate the identified modes; their intervals come from the modes'
uncertainties (Monte Carlo over ``DRAWS`` draws with a fixed seed, so the same plateaus
always give the same numbers):

- ``damping_trend``: the least-damped mode's growth rate sigma(U), fitted by a line (one
  mode) or a quadratic (two modes), extrapolated to sigma = 0.
- ``flutter_margin``: the Zimmerman-Weissenburger margin of two modes (1964),
  F = (a1 a2 a3 - a1^2 - a0 a3^2) / a3^2 from the characteristic polynomial
  (l - l1)(l - l1*)(l - l2)(l - l2*) = l^4 + a3 l^3 + a2 l^2 + a1 l + a0 of the two
  identified modes, fitted as a quadratic in U and extrapolated to F = 0. F > 0 exactly
  while both modes are stable.
- ``margin_polynomial``: the same margin with each coefficient fitted in U at the degree
  quasi-steady aerodynamics gives it (damping linear in U, stiffness quadratic: a3 linear,
  a2, a1 and a0 quadratic; a1 linear and a0 quadratic for one mode), and the first root
  of the fitted margin above the last plateau. Exact for the rig's linearized model given
  exact modes; the other two are exact only for one mode (damping_trend).

Early warning (critical slowing down) is a third, model-free signal: the response's
variance and its autocorrelation at one period (exp(sigma*T) for a lightly damped mode)
per plateau, each with Kendall's tau over the plateaus; a rising trend of both warns.

The primary prediction is ``state_matrix`` where it has enough plateaus (crossing or
not: it is exact for the linear model), else ``margin_polynomial`` where its fit has
enough plateaus and crosses, else ``damping_trend``. A prediction whose extrapolation
never reaches instability below ``REACH`` times the last plateau's wind is reported with
status 'no_crossing' and no number.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from seesaw_ros.analysis.modal_id import ModalFit
from seesaw_ros.analysis.state_fit import StateFit, state_crossing

PREDICTION_METHODS = ("state_matrix", "margin_polynomial", "flutter_margin", "damping_trend")
#: Monte Carlo draws for the interval.
DRAWS = 64
#: An extrapolation is searched up to this multiple of the last plateau's wind.
REACH = 3.0
#: Grid intervals over which a crossing is bracketed, and regula-falsi steps in it.
GRID = 300
REFINE = 4
#: Fewest plateaus a fit uses: a quadratic in U then keeps one residual degree of freedom
#: (with three, gust noise in the modes went straight into the extrapolation).
MIN_PLATEAUS = 4


class PlateauModes(NamedTuple):
    """What the identification saw on one plateau.

    Attributes:
        u: the plateau's wind.
        t: time of its last sample.
        fit: the identified modes.
        variance: variance of psi over the identified record.
        autocorrelation: autocorrelation of psi at one period of the least-damped mode.
        state: the plateau's state-matrix fit, or None.
    """

    u: float
    t: float
    fit: ModalFit
    variance: float
    autocorrelation: float
    state: StateFit | None = None


class MethodPrediction(NamedTuple):
    """One method's predicted critical wind (NaN without a crossing) and its interval."""

    method: str
    u: float
    low: float
    high: float
    plateaus: tuple[float, ...]


class Prediction(NamedTuple):
    """The onset prediction after a plateau.

    Attributes:
        after_u: wind of the plateau that completed the prediction.
        t: its last sample's time.
        predicted_u: primary predicted critical wind (NaN when none).
        low: lower end of its 95 % interval.
        high: upper end (inf when some draws never cross).
        method: the primary method ('none' when nothing is extrapolated).
        status: 'ok', 'insufficient' (fewer than ``MIN_PLATEAUS`` plateaus with modes),
            'no_crossing' (no instability within reach of the trend), 'unstable' (the
            last plateau already shows a non-negative growth rate), or 'nonlinear' (a
            plateau's response was not linear: nothing is extrapolated).
        plateaus: winds of the plateaus used.
        methods: every method's prediction.
        variance_trend: Kendall's tau of the variance over the plateaus (NaN below 3).
        autocorrelation_trend: Kendall's tau of the one-period autocorrelation.
        margin: 1 - after_u / predicted_u (NaN without a prediction).
    """

    after_u: float
    t: float
    predicted_u: float
    low: float
    high: float
    method: str
    status: str
    plateaus: tuple[float, ...]
    methods: tuple[MethodPrediction, ...]
    variance_trend: float
    autocorrelation_trend: float
    margin: float


def _coefficients(sig: np.ndarray, om: np.ndarray) -> np.ndarray:
    """Monic characteristic coefficients (a_{2M-1} .. a0) of M modes, over leading axes."""
    r = sig**2 + om**2
    if sig.shape[-1] == 1:
        return np.stack((-2 * sig[..., 0], r[..., 0]), axis=-1)
    s1, s2, r1, r2 = sig[..., 0], sig[..., 1], r[..., 0], r[..., 1]
    return np.stack((-2 * (s1 + s2), r1 + r2 + 4 * s1 * s2, -2 * (s1 * r2 + s2 * r1),
                     r1 * r2), axis=-1)


def _margin(coeffs: np.ndarray) -> np.ndarray:
    """Margin of monic coefficients (last axis): a1 for one mode, the ZW F for two."""
    if coeffs.shape[-1] == 2:
        return coeffs[..., 0]
    a3, a2, a1, a0 = np.moveaxis(coeffs, -1, 0)
    out: np.ndarray = (a1 * a2 * a3 - a1**2 - a0 * a3**2) / a3**2
    return out


def _horner(polys: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Each row's polynomial (highest power first) at x (one x per row, or a shared grid)."""
    val = np.zeros(np.broadcast_shapes(polys[:, :1].shape, x.shape))
    for k in range(polys.shape[1]):
        val = val * x + polys[:, k:k + 1]
    return val


def _first_roots(polys: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """First sign change in (lo, hi] of each row's polynomial (highest power first).

    Bracketed on a grid of ``GRID`` winds, then refined by ``REFINE`` steps of regula
    falsi inside the bracket; NaN where a row does not change sign.
    """
    x = np.linspace(lo, hi, GRID + 1)
    val = _horner(polys, x[None, :])
    sign = val > 0
    change = sign[:, 1:] != sign[:, :1]
    has = change.any(axis=1) & np.all(np.isfinite(val), axis=1)
    i = np.argmax(change, axis=1)
    rows = np.arange(polys.shape[0])
    a, b = x[i], x[i + 1]
    fa, fb = val[rows, i], val[rows, i + 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(REFINE):
            c = a + (b - a) * fa / (fa - fb)
            fc = _horner(polys, c[:, None])[:, 0]
            left = (fc > 0) == (fa > 0)
            a, fa = np.where(left, c, a), np.where(left, fc, fa)
            b, fb = np.where(left, b, c), np.where(left, fb, fc)
        root = a + (b - a) * fa / (fa - fb)
    return np.where(has, root, np.nan)


def _crossings(method: str, us: np.ndarray, sig: np.ndarray, om: np.ndarray, hi: float,
               w: np.ndarray) -> np.ndarray:
    """Predicted crossing per draw; ``sig``, ``om`` are (draws, plateaus, modes).

    ``w`` weighs each plateau in the fits (the inverse uncertainty of its least-damped
    rate).
    """
    lo = float(us[-1])
    deg2 = min(2, us.size - 1)
    if method == "damping_trend":
        deg = 1 if sig.shape[-1] == 1 else deg2
        return _first_roots(np.polyfit(us, sig[:, :, 0].T, deg, w=w).T, lo, hi)
    coeffs = _coefficients(sig, om)
    if method == "flutter_margin":
        return _first_roots(np.polyfit(us, _margin(coeffs).T, deg2, w=w).T, lo, hi)
    # margin_polynomial: coefficients at their quasi-steady degrees, then the margin.
    a3 = np.polyfit(us, coeffs[:, :, 0].T, 1, w=w).T
    if coeffs.shape[-1] == 2:
        return _first_roots(a3, lo, hi)
    a2, a1, a0 = (np.polyfit(us, coeffs[:, :, k].T, deg2, w=w).T for k in (1, 2, 3))
    conv = _conv_rows
    num = conv(conv(a1, a2), a3)
    tail = conv(a1, a1) + conv(a0, conv(a3, a3))
    num[:, num.shape[1] - tail.shape[1]:] -= tail
    return _first_roots(num, lo, hi)


def _conv_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise polynomial product (highest power first)."""
    out = np.zeros((a.shape[0], a.shape[1] + b.shape[1] - 1))
    for j in range(b.shape[1]):
        out[:, j:j + a.shape[1]] += a * b[:, j:j + 1]
    return out


def _weights(sd: np.ndarray) -> np.ndarray:
    """Fit weights 1/sd, with sd floored at a tenth of the median (no plateau dominates)."""
    floor = max(0.1 * float(np.median(sd)), 1e-15)
    out: np.ndarray = 1.0 / np.maximum(sd, floor)
    return out


def _state_method(rows: list[PlateauModes]) -> MethodPrediction:
    use = [r for r in rows if r.state is not None and r.state.explained]
    us = tuple(float(r.u) for r in use)
    if len(use) < MIN_PLATEAUS:
        return MethodPrediction("state_matrix", math.nan, math.nan, math.nan, us)
    c = state_crossing([r.state for r in use if r.state is not None], us[-1], REACH * us[-1])
    return MethodPrediction("state_matrix", c.u, c.low, c.high, us)


def _method(method: str, rows: list[PlateauModes], n_modes: int, rng: np.random.Generator
            ) -> MethodPrediction:
    if method == "state_matrix":
        return _state_method(rows)
    use = [r for r in rows if len(r.fit.modes) >= n_modes]
    us = np.array([r.u for r in use])
    if len(use) < MIN_PLATEAUS:
        return MethodPrediction(method, math.nan, math.nan, math.nan, tuple(float(u) for u in us))
    modes = [r.fit.modes[:n_modes] for r in use]
    sig = np.array([[m.sigma for m in ms] for ms in modes])
    om = np.array([[m.omega for m in ms] for ms in modes])
    sig_sd = np.nan_to_num(np.array([[m.sigma_std for m in ms] for ms in modes]),
                           nan=0.0, posinf=0.0)
    om_sd = np.nan_to_num(np.array([[m.omega_std for m in ms] for ms in modes]),
                          nan=0.0, posinf=0.0)
    hi = REACH * float(us[-1])
    w = _weights(sig_sd[:, 0])
    u = float(_crossings(method, us, sig[None], om[None], hi, w)[0])
    shape = (DRAWS, *sig.shape)
    d = _crossings(method, us, sig + sig_sd * rng.standard_normal(shape),
                   om + om_sd * rng.standard_normal(shape), hi, w)
    ok = np.isfinite(d)
    low = float(np.percentile(d[ok], 2.5)) if ok.any() else math.nan
    high = float(np.percentile(d[ok], 97.5)) if ok.mean() >= 0.975 else math.inf
    return MethodPrediction(method, u, low, high, tuple(float(x) for x in us))


def _trend(values: list[float]) -> float:
    """Kendall's tau-b of the finite values against their order (NaN below 3 of them)."""
    v = np.array(values, dtype=float)
    v = v[np.isfinite(v)]
    n = v.size
    if n < 3:
        return math.nan
    # Pairs i < j: concordant when v rises. The order has no ties; tau-b divides by the
    # pairs untied in v too.
    d = np.sign(v[None, :] - v[:, None])[np.triu_indices(n, 1)]
    pairs = n * (n - 1) / 2
    untied = float(np.count_nonzero(d))
    return float(d.sum() / math.sqrt(pairs * untied)) if untied else math.nan


def _primary(methods: tuple[MethodPrediction, ...]) -> MethodPrediction:
    """state_matrix where it has its plateaus; else margin_polynomial where it has its
    plateaus and crosses; else damping_trend.

    Not the narrowest interval: the intervals hold the modes' statistical errors only,
    and the simpler fits' model error (exact modes, yet 1-4 % off at two modes) is not
    in them.
    """
    state = next(m for m in methods if m.method == "state_matrix")
    if len(state.plateaus) >= MIN_PLATEAUS:
        return state
    poly = next(m for m in methods if m.method == "margin_polynomial")
    if len(poly.plateaus) >= MIN_PLATEAUS and math.isfinite(poly.u):
        return poly
    return next(m for m in methods if m.method == "damping_trend")


def predict(rows: Sequence[PlateauModes], *, n_modes: int | None = None,
            extrapolate: bool = True) -> Prediction:
    """The prediction from the plateaus ``rows`` (rising wind), after the last of them.

    ``n_modes``: modes each fit needs (2 with the absorber, 1 without); by default the
    most common mode count over the plateaus. ``extrapolate=False`` (a plateau's response
    was not linear): no method is run, the status is 'nonlinear', or 'unstable' when the
    last plateau grows; only the early-warning trends are computed.
    """
    found = [r for r in rows if r.fit.modes]
    # The prediction is made after the latest plateau, with or without modes (one past the
    # linear range has none).
    last = max(rows, key=lambda r: r.t) if rows else None
    rows = sorted((r for r in found if r.fit.modes[0].sigma < 0.0), key=lambda r: r.u)
    if not extrapolate:
        grows = last is not None and bool(last.fit.modes) and last.fit.modes[0].sigma >= 0.0
        return Prediction(
            after_u=last.u if last else math.nan, t=last.t if last else math.nan,
            predicted_u=math.nan, low=math.nan, high=math.nan, method="none",
            status="unstable" if grows else "nonlinear", plateaus=(), methods=(),
            variance_trend=_trend([r.variance for r in rows]),
            autocorrelation_trend=_trend([r.autocorrelation for r in rows]), margin=math.nan)
    counts = [min(len(r.fit.modes), 2) for r in rows]
    n = n_modes or (max(set(counts), key=counts.count) if counts else 1)
    rng = np.random.default_rng(20031)
    methods = tuple(_method(m, rows, n, rng) for m in PREDICTION_METHODS
                    if not (m == "flutter_margin" and n < 2))
    primary = _primary(methods)
    used = primary.plateaus
    after_u = last.u if last else math.nan
    if len(used) < MIN_PLATEAUS:
        status = "insufficient"
    elif last is not None and last.fit.modes and last.fit.modes[0].sigma >= 0.0:
        status = "unstable"
    elif math.isnan(primary.u):
        status = "no_crossing"
    else:
        status = "ok"
    pu = primary.u if status == "ok" else math.nan
    return Prediction(
        after_u=after_u, t=last.t if last else math.nan, predicted_u=pu,
        low=primary.low if status == "ok" else math.nan,
        high=primary.high if status == "ok" else math.nan, method=primary.method,
        status=status, plateaus=used, methods=methods,
        variance_trend=_trend([r.variance for r in rows]),
        autocorrelation_trend=_trend([r.autocorrelation for r in rows]),
        margin=1.0 - after_u / pu if status == "ok" else math.nan)
