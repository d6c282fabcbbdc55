"""Two-parameter picture in the absorber tuning: Hopf curves, the cliff, robust tuning.

Hopf curves. Every stability boundary of the trivial state on 1 < U < U_bound (see
:func:`~seesaw_ros.theory.linear.instability_bound`) is a real root of the Hurwitz
determinant Delta3(U; Q, beta2), a quintic in U, and every such root is a Hopf point (a
pair +-i omega; checked on the eigenvalues). Over Q the roots form smooth curves in the
(Q, U) plane. Two of them are born together, or merge and vanish, where Delta3 has a double
root in U (a *turn* of a Hopf curve in Q): that is where an unstable window opens below the
first instability (the *cliff* of the linear optimum) or a stable window closes.
:func:`hopf_curves` samples the roots on a Q grid, locates each turn as the double root
(dDelta3/dU = 0 and Delta3 = 0, Brent's method in Q) and joins the pieces into curves that
pass through the turns.

The cliff. :func:`cliff_distance` is the smallest mistuning (dQ, dbeta2) from a tuning at
which an unstable window opens below its current first instability, along each axis and in
any direction in units of a tolerance band.

Robust tuning. :func:`worst_case` is the lowest value of a criterion (first instability,
or safe wind) over the tolerance band Q +- dQ, beta2 +- dbeta2; :func:`robust_tuning`
maximizes it.

Pure numpy/scipy; no ROS.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.linear import (
    check_variant,
    growth_rate,
    hurwitz_coefficients,
    instability_bound,
    state_matrix,
)
from seesaw_ros.theory.optimum import first_instability, grid_then_golden_max

#: Default tolerance band of a real absorber: Q +- 0.5 %, beta2 +- 10 %.
Q_TOL = 0.005
BETA2_TOL = 0.10

#: Turns of the Hopf curves are located to this tolerance in Q.
Q_XTOL = 1e-12

BIRTH, MERGE = "birth", "merge"


@dataclass(frozen=True)
class HopfCurve:
    """One connected curve of Hopf points of the trivial state in the (Q, U) plane.

    Points are ordered along the curve; a curve that turns in Q holds the turn point once.
    ``omega`` is the frequency of the critical pair at each point.
    """

    q: tuple[float, ...]
    u: tuple[float, ...]
    omega: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping."""
        return {"q": list(self.q), "u": list(self.u), "omega": list(self.omega)}


@dataclass(frozen=True)
class Turn:
    """Where two Hopf boundaries are born together (``birth``) or merge (``merge``) as Q rises.

    ``window`` is ``"unstable"`` when the trivial state is unstable between the two
    boundaries (an unstable window opens or closes), ``"stable"`` otherwise.
    """

    q: float
    u: float
    omega: float
    kind: str
    window: str

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class HopfCurves:
    """All Hopf curves of the trivial state over ``q_range`` (1 < U < ``u_bound``)."""

    curves: tuple[HopfCurve, ...]
    turns: tuple[Turn, ...]
    q_range: tuple[float, float]
    beta2: float
    u_bound: float
    params: ModelParameters = dataclasses.field(repr=False, compare=False)

    def boundaries_at(self, q: float) -> list[float]:
        """Hopf points (ascending U) at tuning ``q``: the curves' roots, solved there.

        Raises:
            TheoryError: if ``q`` is outside ``q_range``.
        """
        check_in_range("q", q, self.q_range)
        return [float(u) for u in hopf_roots(_tuned(self.params, q))]

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping."""
        return {"curves": [c.to_dict() for c in self.curves],
                "turns": [t.to_dict() for t in self.turns],
                "q_range": list(self.q_range), "beta2": self.beta2, "u_bound": self.u_bound}


def check_in_range(name: str, x: float, rng: tuple[float, float]) -> None:
    """Raise a one-line :class:`TheoryError` unless lo <= x <= hi."""
    lo, hi = rng
    if not (math.isfinite(x) and lo <= x <= hi):
        msg = f"{name} = {x!r} is outside the map's range [{lo:g}, {hi:g}]; widen --q-range"
        raise TheoryError(msg)


def check_q_range(q_range: tuple[float, float]) -> tuple[float, float]:
    """Validated (lo, hi) with 0 < lo < hi, both finite."""
    try:
        lo, hi = (float(x) for x in q_range)
    except (TypeError, ValueError):
        msg = f"q_range = {q_range!r} must be two numbers LO:HI"
        raise TheoryError(msg) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
        msg = f"q_range = {q_range!r} must be finite with 0 < LO < HI, e.g. 0.98:1.05"
        raise TheoryError(msg)
    return lo, hi


def _tuned(p: ModelParameters, q: float, beta2: float | None = None) -> ModelParameters:
    return dataclasses.replace(p, q=float(q), beta2=p.beta2 if beta2 is None else float(beta2))


def _coeffs(p: ModelParameters) -> np.ndarray:
    """Delta3 as a numpy polynomial (highest power first)."""
    return hurwitz_coefficients(p)[::-1]


def hopf_roots(p: ModelParameters) -> np.ndarray:
    """Real roots of the Hurwitz determinant on 1 < U < U_bound, ascending, Newton-polished."""
    c = _coeffs(p)
    r = np.roots(c)
    ub = instability_bound(p)
    real = np.sort(r[(r.imag == 0.0) & (r.real > 1.0) & (r.real < ub)].real)
    dc = np.polyder(c)
    for _ in range(2):
        real = real - np.polyval(c, real) / np.polyval(dc, real)
    return real


def hopf_omega(p: ModelParameters, u: float) -> float:
    """Frequency of the pair of eigenvalues on the imaginary axis at a Hopf point ``u``.

    Raises:
        TheoryError: if no eigenvalue pair lies on the imaginary axis there.
    """
    lam = np.linalg.eigvals(state_matrix(p, u))
    k = int(np.argmin(np.abs(lam.real)))
    if abs(lam[k].real) > 1e-6 or abs(lam[k].imag) < 1e-6:
        msg = (f"U = {u!r} at Q = {p.q!r}, beta2 = {p.beta2!r} is a root of the Hurwitz "
               f"determinant but not a Hopf point (eigenvalue {lam[k]:.3g})")
        raise TheoryError(msg)
    return float(abs(lam[k].imag))


def _locate_turn(make: Callable[[float], ModelParameters], a: float, b: float,
                 u_guess: float, xtol: float = Q_XTOL) -> tuple[float, float]:
    """(s, U) of the double root of Delta3 for the tuning ``make(s)``, s in [a, b], near
    ``u_guess``: Brent's method on Delta3 at its critical point nearest ``u_guess``."""

    def crit(s: float) -> float:
        r = np.roots(np.polyder(_coeffs(make(s))))
        r = r[np.abs(r.imag) < 1e-9 * max(1.0, abs(u_guess))].real
        return float(r[np.argmin(np.abs(r - u_guess))]) if r.size else u_guess

    def h(s: float) -> float:
        return float(np.polyval(_coeffs(make(s)), crit(s)))

    s = brentq(h, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=200)
    return float(s), crit(s)


def _match(short: np.ndarray, long: np.ndarray) -> int:
    """Index i such that ``long`` without entries i, i+1 best matches ``short``."""
    costs = [float(np.abs(np.delete(long, [i, i + 1]) - short).sum())
             for i in range(long.size - 1)]
    return int(np.argmin(costs))


def hopf_curves(p: ModelParameters, *, q_range: tuple[float, float] = (0.98, 1.05),
                n_q: int = 701, variant: str = "full") -> HopfCurves:
    """Hopf curves of the trivial state in the (Q, U) plane at the beta2 of ``p``.

    The roots are sampled on ``n_q`` evenly spaced Q; a cell in which the number of
    roots changes is bisected until it holds one turn, which is then located to
    ``Q_XTOL``. All nonlinear variants share these curves (the linearization is the same).

    Raises:
        TheoryError: for ``no_absorber`` (U = 1 for every Q), an invalid range, or no Hopf
            point anywhere in the range.
    """
    if not check_variant(variant):
        msg = "the (Q, U) map needs the absorber; variant 'no_absorber' has U = 1 for every Q"
        raise TheoryError(msg)
    lo, hi = check_q_range(q_range)
    if int(n_q) != n_q or n_q < 3:
        msg = f"n_q = {n_q!r} must be an integer >= 3"
        raise TheoryError(msg)
    samples: list[tuple[float, np.ndarray]] = [(float(q), hopf_roots(_tuned(p, q)))
                                               for q in np.linspace(lo, hi, int(n_q))]
    # Split cells whose root count changes by more than 2 until each change is one turn.
    i = 0
    while i < len(samples) - 1:
        (qa, ra), (qb, rb) = samples[i], samples[i + 1]
        if (abs(ra.size - rb.size) > 2 or (ra.size - rb.size) % 2) and qb - qa > 1e-9:
            qm = 0.5 * (qa + qb)
            samples.insert(i + 1, (qm, hopf_roots(_tuned(p, qm))))
            continue
        i += 1
    if all(r.size == 0 for _, r in samples):
        msg = (f"no Hopf point of the trivial state for Q in [{lo:g}, {hi:g}] at "
               f"beta2 = {p.beta2!r}")
        raise TheoryError(msg)

    chains: list[list[tuple[float, float]]] = []
    joins: list[tuple[tuple[int, int], tuple[int, int]]] = []  # ((chain, end), ...), end 0|1
    turns: list[Turn] = []
    active = []
    for u in samples[0][1]:
        chains.append([(samples[0][0], float(u))])
        active.append(len(chains) - 1)
    for (qa, ra), (qb, rb) in zip(samples[:-1], samples[1:]):
        if rb.size == ra.size + 2 and ra.size >= 0:
            k = _match(ra, rb) if ra.size else 0
            u_guess = 0.5 * (rb[k] + rb[k + 1])
            qt, ut = _locate_turn(lambda q: _tuned(p, q), qa, qb, u_guess)
            a, b = len(chains), len(chains) + 1
            chains += [[(qt, ut)], [(qt, ut)]]
            joins.append(((a, 0), (b, 0)))
            active = [*active[:k], a, b, *active[k:]]
            turns.append(_turn(p, qt, ut, BIRTH, qa))
        elif ra.size == rb.size + 2:
            k = _match(rb, ra)
            u_guess = 0.5 * (ra[k] + ra[k + 1])
            qt, ut = _locate_turn(lambda q: _tuned(p, q), qa, qb, u_guess)
            a, b = active[k], active[k + 1]
            chains[a].append((qt, ut))
            chains[b].append((qt, ut))
            joins.append(((a, 1), (b, 1)))
            active = [*active[:k], *active[k + 2:]]
            turns.append(_turn(p, qt, ut, MERGE, qb))
        elif ra.size != rb.size:
            msg = f"Hopf roots could not be followed across Q in [{qa!r}, {qb!r}]"
            raise TheoryError(msg)
        for j, u in zip(active, rb):
            chains[j].append((qb, float(u)))
    curves = [_curve(p, pts) for pts in _assemble(chains, joins)]
    return HopfCurves(curves=tuple(curves), turns=tuple(turns), q_range=(lo, hi),
                      beta2=float(p.beta2), u_bound=instability_bound(p), params=p)


def _turn(p: ModelParameters, q: float, u: float, kind: str, q_out: float) -> Turn:
    """A turn; the window is unstable if the trivial state is stable just outside it."""
    stable_outside = growth_rate(_tuned(p, q_out), u).sigma < 0.0
    omega = hopf_omega(_tuned(p, q), u)
    return Turn(q=q, u=u, omega=omega, kind=kind,
                window="unstable" if stable_outside else "stable")


def _assemble(chains: list[list[tuple[float, float]]],
              joins: list[tuple[tuple[int, int], tuple[int, int]]]
              ) -> list[list[tuple[float, float]]]:
    """Join chains at their shared end points into curves (paths or loops)."""
    partner: dict[tuple[int, int], tuple[int, int]] = {}
    for a, b in joins:
        partner[a], partner[b] = b, a
    seen: set[int] = set()
    out = []
    starts = [(i, e) for i in range(len(chains)) for e in (0, 1) if (i, e) not in partner]
    starts += [(i, 0) for i in range(len(chains))]  # loops last
    for i, e in starts:
        if i in seen:
            continue
        pts: list[tuple[float, float]] = []
        cur = (i, e)
        while cur[0] not in seen:
            seen.add(cur[0])
            seg = chains[cur[0]] if cur[1] == 0 else chains[cur[0]][::-1]
            pts += seg[1:] if pts and seg and pts[-1] == seg[0] else seg
            nxt = partner.get((cur[0], 1 - cur[1]))
            if nxt is None:
                break
            cur = nxt
        out.append(pts)
    return out


def _curve(p: ModelParameters, pts: list[tuple[float, float]]) -> HopfCurve:
    qs = tuple(q for q, _ in pts)
    us = tuple(u for _, u in pts)
    om = tuple(hopf_omega(_tuned(p, q), u) for q, u in pts)
    return HopfCurve(q=qs, u=us, omega=om)


def first_root(p: ModelParameters) -> float:
    """First instability U_c from the Hurwitz roots (no eigenvalue polish), or U_bound."""
    r = hopf_roots(p)
    return float(r[0]) if r.size else instability_bound(p)


@dataclass(frozen=True)
class CliffDistance:
    """Smallest mistuning that opens an unstable window below the first instability.

    Attributes:
        bands: distance in units of the tolerance band (dQ/(Q q_tol), dbeta2/(beta2
            beta2_tol)), the minimum over all directions; < 1 means the band holds the
            cliff. ``math.inf`` if no window opens within ``s_max`` bands.
        dq, dbeta2: the mistuning of that nearest opening.
        u: wind speed where the window opens there (its double root).
        q_plus, q_minus, beta2_plus, beta2_minus: the mistuning along each axis alone
            (absolute, signed), ``None`` if no window opens within ``s_max`` bands.
    """

    bands: float
    dq: float | None
    dbeta2: float | None
    u: float | None
    q_plus: float | None
    q_minus: float | None
    beta2_plus: float | None
    beta2_minus: float | None

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping (infinity as ``None``)."""
        d = dataclasses.asdict(self)
        d["bands"] = None if math.isinf(self.bands) else self.bands
        return d


def _ray_cliff(make: Callable[[float], ModelParameters], s_max: float
               ) -> tuple[float, float] | None:
    """First s in (0, s_max] at which a window opens below the tracked first root of
    ``make(s)``, and its U; ``None`` if none. s is sampled geometrically from 1e-10 up
    to 1e-2 of ``s_max``, then evenly; a window that opens and closes between two
    samples is missed."""
    s_grid = np.r_[np.geomspace(1e-10 * s_max, 1e-2 * s_max, 60),
                   np.linspace(1e-2 * s_max, s_max, 400)[1:]]
    p0 = make(0.0)
    ub = instability_bound(p0)
    r = hopf_roots(p0)
    track = float(r[0]) if r.size else ub
    s_prev = 0.0
    for s in s_grid:
        r = hopf_roots(make(float(s)))
        if r.size == 0:
            track = ub
        else:
            near = float(r[np.argmin(np.abs(r - track))])
            # A tracked root that merged with its neighbour (the first window closed)
            # is replaced by the new first root: U_c jumps up, which is no cliff.
            track = near if abs(near - track) < 0.5 else float(r[0])
        below = r[r < track - 1e-9]
        if below.size >= 2:
            u_guess = 0.5 * (below[0] + below[1])
            sb, ut = _locate_turn(make, s_prev, float(s), u_guess, xtol=1e-12 * s_max)
            return sb, ut
        s_prev = float(s)
    return None


def cliff_distance(p: ModelParameters, *, q_tol: float = Q_TOL, beta2_tol: float = BETA2_TOL,
                   s_max: float = 4.0, n_dir: int = 36) -> CliffDistance:
    """How far (Q, beta2) of ``p`` is from the cliff: the nearest tuning, in units of the
    tolerance band Q +- q_tol*Q, beta2 +- beta2_tol*beta2, where an unstable window opens
    below the current first instability (a double root of Delta3 below it).

    ``n_dir`` directions in the band-scaled plane are searched out to ``s_max`` bands and
    the nearest refined by golden section; the four axis directions are reported too.

    Raises:
        TheoryError: on invalid tolerances.
    """
    _check_tols(q_tol, beta2_tol)
    if p.beta2 <= 0.0:
        msg = f"beta2 = {p.beta2!r} must be > 0 to measure a relative distance to the cliff"
        raise TheoryError(msg)
    cq, cb = p.q * q_tol, p.beta2 * beta2_tol

    def ray(theta: float) -> tuple[float, float] | None:
        c, s = math.cos(theta), math.sin(theta)
        return _ray_cliff(lambda t: _tuned(p, p.q + t * cq * c, p.beta2 + t * cb * s), s_max)

    def dist(theta: float) -> float:
        hit = ray(theta)
        return math.inf if hit is None else hit[0]

    axes = [ray(k * math.pi / 2) for k in range(4)]
    scale = (cq, cb, -cq, -cb)
    axis = [None if h is None else h[0] * sc for h, sc in zip(axes, scale)]
    thetas = np.linspace(0.0, 2 * math.pi, int(n_dir), endpoint=False)
    ds = np.array([dist(float(t)) for t in thetas])
    best = int(np.argmin(ds))
    theta = float(thetas[best])
    if math.isfinite(ds[best]):
        step = 2 * math.pi / n_dir
        _, theta = grid_then_golden_max(lambda t: -min(dist(t), 1e300), theta - step,
                                        theta + step, 5, 1e-4)
    hit = ray(theta)
    for k, h in enumerate(axes):  # an axis direction may beat the refined one
        if h is not None and (hit is None or h[0] < hit[0]):
            hit, theta = h, k * math.pi / 2
    if hit is None:
        return CliffDistance(bands=math.inf, dq=None, dbeta2=None, u=None, q_plus=axis[0],
                             q_minus=axis[2], beta2_plus=axis[1], beta2_minus=axis[3])
    s, u = hit
    return CliffDistance(bands=s, dq=s * cq * math.cos(theta), dbeta2=s * cb * math.sin(theta),
                         u=u, q_plus=axis[0], q_minus=axis[2], beta2_plus=axis[1],
                         beta2_minus=axis[3])


def _check_tols(q_tol: float, beta2_tol: float) -> None:
    for name, v in (("q_tol", q_tol), ("beta2_tol", beta2_tol)):
        if not (math.isfinite(v) and 0.0 <= v < 1.0):
            msg = f"{name} = {v!r} must be a fraction in [0, 1), e.g. 0.005 for 0.5 %"
            raise TheoryError(msg)


@dataclass(frozen=True)
class WorstCase:
    """Lowest value of a criterion over a tolerance band, and the tuning that gives it."""

    value: float
    q: float
    beta2: float

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping."""
        return dataclasses.asdict(self)


def band_tunings(q: float, beta2: float, *, q_tol: float = Q_TOL,
                 beta2_tol: float = BETA2_TOL, n: int = 5) -> list[tuple[float, float]]:
    """The n x n grid (corners included) on Q(1 +- q_tol) x beta2(1 +- beta2_tol)."""
    _check_tols(q_tol, beta2_tol)
    if int(n) != n or n < 2:
        msg = f"n = {n!r} must be an integer >= 2 (2 gives the corners only)"
        raise TheoryError(msg)
    qs = np.linspace(q * (1 - q_tol), q * (1 + q_tol), int(n))
    bs = np.linspace(beta2 * (1 - beta2_tol), beta2 * (1 + beta2_tol), int(n))
    return [(float(a), float(b)) for a in qs for b in bs]


def first_roots(p: ModelParameters, tunings: list[tuple[float, float]]) -> np.ndarray:
    """First instability (smallest Hurwitz root in (1, U_bound), else U_bound) of each
    (Q, beta2) in ``tunings``; the roots of all companion matrices in one batch."""
    coeffs = np.array([_coeffs(_tuned(p, q, b)) for q, b in tunings])
    lead = coeffs[:, 0]
    if np.any(lead == 0.0):
        return np.array([first_root(_tuned(p, q, b)) for q, b in tunings])
    n = coeffs.shape[1] - 1
    comp = np.zeros((len(tunings), n, n))
    comp[:, 0, :] = -coeffs[:, 1:] / lead[:, None]
    comp[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    r = np.linalg.eigvals(comp)
    ub = np.array([1.0 + b / (p.eps * p.beta1) for _, b in tunings])
    ok = (r.imag == 0.0) & (r.real > 1.0) & (r.real < ub[:, None])
    return np.where(ok, r.real, np.inf).min(axis=1).clip(max=ub)


def worst_case(p: ModelParameters, criterion: Callable[[ModelParameters], float] | None = None,
               *, q_tol: float = Q_TOL, beta2_tol: float = BETA2_TOL, n: int = 5
               ) -> WorstCase:
    """Lowest ``criterion`` over the band grid of :func:`band_tunings` around ``p``.

    The default criterion is the first instability (:func:`first_roots`).
    """
    grid = band_tunings(p.q, p.beta2, q_tol=q_tol, beta2_tol=beta2_tol, n=n)
    if criterion is None:
        vals = first_roots(p, grid)
    else:
        vals = np.array([criterion(_tuned(p, q, b)) for q, b in grid])
    i = int(np.argmin(vals))
    return WorstCase(value=float(vals[i]), q=grid[i][0], beta2=grid[i][1])


@dataclass(frozen=True)
class RobustTuning:
    """The tuning whose worst case over its tolerance band is highest.

    ``u`` is the criterion at the nominal tuning itself; ``worst`` its band's worst case.
    """

    q: float
    beta2: float
    u: float
    worst: WorstCase
    q_tol: float
    beta2_tol: float
    criterion: str

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping."""
        return {"q": self.q, "beta2": self.beta2, "u": self.u, "worst": self.worst.to_dict(),
                "q_tol": self.q_tol, "beta2_tol": self.beta2_tol, "criterion": self.criterion}


def robust_tuning(p: ModelParameters, *, q_tol: float = Q_TOL, beta2_tol: float = BETA2_TOL,
                  q_range: tuple[float, float] = (0.95, 1.08),
                  beta2_range: tuple[float, float] = (0.005, 0.08), n_q: int = 27,
                  n_beta2: int = 16, n_band: int = 5, q_xtol: float = 1e-6,
                  beta2_xtol: float = 1e-5) -> RobustTuning:
    """Tuning (Q, beta2) in the box that maximizes the worst-case first instability over
    its tolerance band (``n_band`` x ``n_band`` grid, corners included).

    The search is the nested grid-then-golden search of
    :func:`~seesaw_ros.theory.optimum.optimal_tuning` on the worst case instead of U_c.

    Raises:
        TheoryError: on invalid tolerances, box or grid sizes.
    """
    _check_tols(q_tol, beta2_tol)
    check_q_range(q_range)
    check_q_range(beta2_range)

    def wc(q: float, b: float) -> float:
        return worst_case(_tuned(p, q, b), q_tol=q_tol, beta2_tol=beta2_tol, n=n_band).value

    def best_q(b: float) -> tuple[float, float]:
        return grid_then_golden_max(lambda q: wc(q, b), *q_range, int(n_q), q_xtol)

    _, beta2 = grid_then_golden_max(lambda b: best_q(b)[0], *beta2_range, int(n_beta2),
                                    beta2_xtol)
    _, q = best_q(beta2)
    tuned = _tuned(p, q, beta2)
    first = first_instability(tuned)
    u = first.u if first is not None else instability_bound(tuned)
    worst = worst_case(tuned, q_tol=q_tol, beta2_tol=beta2_tol, n=n_band)
    return RobustTuning(q=q, beta2=beta2, u=u, worst=worst, q_tol=q_tol,
                        beta2_tol=beta2_tol, criterion="first_instability")
