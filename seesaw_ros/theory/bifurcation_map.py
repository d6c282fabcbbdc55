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
and :func:`robust_safe_tuning` maximize it.

The nonlinear picture, on top of the continued branches
(:mod:`~seesaw_ros.theory.continuation`): :func:`stability_map` (fold-of-cycles curves over a
Q grid and the rest / both / galloping shading), :func:`safe_wind` (the lowest wind at which
the seesaw can gallop) and :func:`safe_wind_optimum`, and :func:`eta_sensitivity` (the branches for
each value of a coupling the paper does not give).

Pure numpy/scipy; no ROS.
"""

from __future__ import annotations

import copy
import dataclasses
import itertools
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
    growth_rates,
    hurwitz_coefficients,
    instability_bound,
    state_matrix,
)
from seesaw_ros.theory.continuation import BranchSet, check_u_range, limit_cycle_branches
from seesaw_ros.theory.optimum import (
    Optimum,
    first_instability,
    grid_then_bounded_max,
    optimal_tuning,
)

#: Default tolerance band of a real absorber: Q +- 0.5 %, beta2 +- 10 %.
Q_TOL = 0.005
BETA2_TOL = 0.10

#: Turns of the Hopf curves are located to this tolerance in Q.
Q_XTOL = 1e-12

BIRTH, MERGE = "birth", "merge"


class _Plain:
    """``to_dict`` of a flat dataclass record."""

    def to_dict(self) -> dict[str, Any]:
        """Plain, strict-JSON-ready mapping (a non-finite number is written as ``None``)."""
        d = dataclasses.asdict(self)  # type: ignore[call-overload]
        return {k: None if isinstance(v, float) and not math.isfinite(v) else v
                for k, v in d.items()}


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
class Turn(_Plain):
    """Where two Hopf boundaries are born together (``birth``) or merge (``merge``) as Q rises.

    ``window`` is ``"unstable"`` when the trivial state is unstable between the two
    boundaries (an unstable window opens or closes), ``"stable"`` otherwise.
    """

    q: float
    u: float
    omega: float
    kind: str
    window: str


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
    """``p`` with Q and beta2 replaced. A copy with the two fields set (the searches here
    build tens of thousands of tunings; the full validation of ``dataclasses.replace``
    costs more than the roots); only these two can be invalid, so they are checked."""
    b = p.beta2 if beta2 is None else float(beta2)
    if not (math.isfinite(q) and q > 0.0 and math.isfinite(b) and b >= 0.0):
        msg = f"tuning Q = {q!r}, beta2 = {b!r} is out of range (Q > 0, beta2 >= 0)"
        raise TheoryError(msg)
    out = copy.copy(p)
    object.__setattr__(out, "q", float(q))
    object.__setattr__(out, "beta2", b)
    return out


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
    for (qa, ra), (qb, rb) in itertools.pairwise(samples):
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
class CliffDistance(_Plain):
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


def _ray_cliff(make: Callable[[float], ModelParameters], s_max: float
               ) -> tuple[float, float] | None:
    """First s in (0, s_max] at which a window opens below the tracked first root of
    ``make(s)``, and its U; ``None`` if none. s is sampled geometrically from 1e-10 up
    to 1e-2 of ``s_max``, then evenly; a window that opens and closes between two
    samples is missed."""
    s_grid = np.r_[np.geomspace(1e-10 * s_max, 1e-2 * s_max, 40),
                   np.linspace(1e-2 * s_max, s_max, 240)[1:]]
    p0 = make(0.0)
    ub = instability_bound(p0)
    track = first_root(p0)
    s_prev = 0.0
    for s, r in zip(s_grid, _roots_batch([make(float(s)) for s in s_grid])):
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
                   s_max: float = 4.0, n_dir: int = 24) -> CliffDistance:
    """How far (Q, beta2) of ``p`` is from the cliff: the nearest tuning, in units of the
    tolerance band Q +- q_tol*Q, beta2 +- beta2_tol*beta2, where an unstable window opens
    below the current first instability (a double root of Delta3 below it).

    ``n_dir`` directions in the band-scaled plane are searched out to ``s_max`` bands and
    the nearest refined by a bounded scalar search; the four axis directions are reported too.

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
        _, theta = grid_then_bounded_max(lambda t: -min(dist(t), 1e300), theta - step,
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
class WorstCase(_Plain):
    """Lowest value of a criterion over a tolerance band, and the tuning that gives it."""

    value: float
    q: float
    beta2: float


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


def _roots_batch(params: list[ModelParameters]) -> list[np.ndarray]:
    """Real roots of Delta3 on 1 < U < U_bound (ascending, unpolished) for each parameter
    set: the eigenvalues of all companion matrices in one batch."""
    coeffs = np.array([_coeffs(q) for q in params])
    lead = coeffs[:, 0]
    if np.any(lead == 0.0):
        return [hopf_roots(q) for q in params]
    n = coeffs.shape[1] - 1
    comp = np.zeros((len(params), n, n))
    comp[:, 0, :] = -coeffs[:, 1:] / lead[:, None]
    comp[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    r = np.linalg.eigvals(comp)
    ub = np.array([instability_bound(q) for q in params])
    ok = (r.imag == 0.0) & (r.real > 1.0) & (r.real < ub[:, None])
    return [np.sort(ri.real[oi]) for ri, oi in zip(r, ok)]


def first_roots(p: ModelParameters, tunings: list[tuple[float, float]]) -> np.ndarray:
    """First instability (smallest Hurwitz root in (1, U_bound), else U_bound) of each
    (Q, beta2) in ``tunings``, computed in one batch."""
    params = [_tuned(p, q, b) for q, b in tunings]
    return np.array([r[0] if r.size else instability_bound(q)
                     for r, q in zip(_roots_batch(params), params)])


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

    The search is the nested grid-then-bounded search of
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
        return grid_then_bounded_max(lambda q: wc(q, b), *q_range, int(n_q), q_xtol)

    _, beta2 = grid_then_bounded_max(lambda b: best_q(b)[0], *beta2_range, int(n_beta2),
                                    beta2_xtol)
    _, q = best_q(beta2)
    tuned = _tuned(p, q, beta2)
    first = first_instability(tuned)
    u = first.u if first is not None else instability_bound(tuned)
    worst = worst_case(tuned, q_tol=q_tol, beta2_tol=beta2_tol, n=n_band)
    return RobustTuning(q=q, beta2=beta2, u=u, worst=worst, q_tol=q_tol,
                        beta2_tol=beta2_tol, criterion="first_instability")


# --- the nonlinear picture: folds of cycles, safe wind, the shaded map -------------------

#: Continuation options for the map and the safe-wind searches: coarser than the defaults
#: of :func:`~seesaw_ros.theory.continuation.limit_cycle_branches` (folds are still
#: located by Brent's method on the arc, so their U does not depend on the step).
MAP_OPTIONS: dict[str, Any] = {"max_step": 0.2, "n_steps": 128}

#: Steepest dU/dQ allowed when a fold curve is followed from one Q to the next; fold
#: curves near the window birth rise at about 1300 per unit Q (eta7 = 0, beta2 = 0.028).
FOLD_SLOPE = 3000.0
#: Largest jump in U of a fold between neighbouring Q, on top of the slope allowance.
FOLD_DU = 0.5

#: Region codes of :attr:`StabilityMap.region`.
REGIONS = ("rest", "both", "galloping", "unknown")
REST, BOTH, GALLOPING, UNKNOWN = range(4)


def branch_set(p: ModelParameters, *, u_range: tuple[float, float] = (0.0, 12.0),
               variant: str = "full", options: dict[str, Any] | None = None) -> BranchSet:
    """Limit-cycle branches of ``p`` with :data:`MAP_OPTIONS` unless ``options`` are given."""
    return limit_cycle_branches(p, variant=variant, u_range=u_range,
                                **(MAP_OPTIONS if options is None else options))


def galloping_wind(p: ModelParameters, branches: BranchSet, *, variant: str = "full",
                   u_c: float | None = None) -> float:
    """Safe wind as a design number: the lowest U at which the seesaw can gallop.

    That is the lowest U with a stable cycle (``branches.safe_wind``) or, if lower, the
    first instability of the trivial state (above it the seesaw gallops whether or not a
    stable cycle was found). It is at most the first instability, and below it where a
    fold carries a stable branch below the first Hopf point. ``u_c``: that first
    instability if already computed (``math.inf`` for none).
    """
    if u_c is None:
        first = first_instability(p, variant=variant)
        u_c = first.u if first is not None else math.inf
    return min(u_c, math.inf if branches.safe_wind is None else branches.safe_wind)


def safe_wind(p: ModelParameters, *, u_range: tuple[float, float] = (0.0, 12.0),
              variant: str = "full", options: dict[str, Any] | None = None) -> float:
    """:func:`galloping_wind` of ``p`` from its branches over ``u_range``.

    Branches born at Hopf points above ``u_range`` are not followed, so a fold of one of
    them that reaches below the range's top is missed.
    """
    return galloping_wind(p, branch_set(p, u_range=u_range, variant=variant, options=options),
                          variant=variant)


@dataclass(frozen=True)
class FoldCurve:
    """Folds of cycles (LPC) followed over Q: one point per Q of the map grid."""

    q: tuple[float, ...]
    u: tuple[float, ...]
    amplitude: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping."""
        return {"q": list(self.q), "u": list(self.u), "amplitude": list(self.amplitude)}


def _fold_curves(qs: list[float], folds: list[list[tuple[float, float]]], du_max: float
                 ) -> list[FoldCurve]:
    """Join the folds (u, amplitude) of neighbouring Q into curves.

    Each open curve predicts its next U by linear extrapolation from its last two points;
    folds are matched to the nearest prediction within ``du_max`` plus
    :data:`FOLD_SLOPE` times the step in Q (plus the last step's change in U), and an
    unmatched fold starts a curve.
    """
    open_: list[list[tuple[float, float, float]]] = []
    done: list[list[tuple[float, float, float]]] = []

    def predict(c: list[tuple[float, float, float]], q: float) -> tuple[float, float]:
        tol = du_max + FOLD_SLOPE * abs(q - c[-1][0])
        if len(c) < 2:
            return c[-1][1], tol
        (q0, u0, _), (q1, u1, _) = c[-2], c[-1]
        slope = (u1 - u0) / (q1 - q0)
        return u1 + slope * (q - q1), tol + abs(u1 - u0)

    for q, here in zip(qs, folds):
        pairs = []
        for i, c in enumerate(open_):
            guess, tol = predict(c, q)
            pairs += [(abs(guess - u), tol, i, j) for j, (u, _) in enumerate(here)]
        used_c: set[int] = set()
        used_f: set[int] = set()
        for d, tol, i, j in sorted(pairs):
            if d <= tol and i not in used_c and j not in used_f:
                open_[i].append((q, *here[j]))
                used_c.add(i)
                used_f.add(j)
        done += [c for i, c in enumerate(open_) if i not in used_c]
        open_ = [c for i, c in enumerate(open_) if i in used_c]
        open_ += [[(q, *f)] for j, f in enumerate(here) if j not in used_f]
    done += open_
    return [FoldCurve(q=tuple(c[0] for c in pts), u=tuple(c[1] for c in pts),
                      amplitude=tuple(c[2] for c in pts))
            for pts in sorted(done, key=lambda c: (c[0][0], c[0][1]))]


def _refine_curve_ends(c: FoldCurve, qs: list[float],
                       folds_at: Callable[[float], list[tuple[float, float]]], steps: int
                       ) -> FoldCurve:
    """``c`` with up to ``steps`` bisection points added in Q beyond each of its ends that
    has a grid neighbour without a matching fold."""
    pts = list(zip(c.q, c.u, c.amplitude))
    for end in (pts[0], pts[-1]):
        q_in, u_in = end[0], end[1]
        k = qs.index(q_in) + (-1 if end is pts[0] else 1)
        if steps <= 0 or not 0 <= k < len(qs):
            continue
        q_out = qs[k]
        for _ in range(steps):
            qm = 0.5 * (q_in + q_out)
            tol = FOLD_DU + FOLD_SLOPE * abs(qm - q_in)
            near = [f for f in folds_at(qm) if abs(f[0] - u_in) <= tol]
            if near:
                u_in, amp = min(near, key=lambda f: abs(f[0] - u_in))
                pts.append((qm, u_in, amp))
                q_in = qm
            else:
                q_out = qm
    pts.sort()
    return FoldCurve(q=tuple(x[0] for x in pts), u=tuple(x[1] for x in pts),
                     amplitude=tuple(x[2] for x in pts))


def map_q_grid(hopf: HopfCurves, n_q: int) -> list[float]:
    """``n_q`` values of Q: half evenly over the range, half evenly inside the span of the
    turns of the Hopf curves (where three boundaries exist and folds live), merged. The
    turns themselves (double Hopf roots, where no branch can start) are left out."""
    lo, hi = hopf.q_range
    tq = [t.q for t in hopf.turns]
    if not tq or n_q < 6:
        return [float(q) for q in np.linspace(lo, hi, n_q)]
    a, b = max(lo, min(tq)), min(hi, max(tq))
    if not b > a:
        a, b = max(lo, a - 0.05 * (hi - lo)), min(hi, b + 0.05 * (hi - lo))
    n_w = n_q // 2
    qs = np.unique(np.r_[np.linspace(lo, hi, n_q - n_w), np.linspace(a, b, n_w + 2)[1:-1]])
    far = np.min(np.abs(qs[:, None] - np.asarray(tq)[None, :]), axis=1) > 1e-6 * (hi - lo)
    qs = qs[far]
    return [float(q) for q in qs]


@dataclass(frozen=True)
class StabilityMap:
    """The (Q, U) stability map at one beta2.

    ``region[i][j]`` is the code (index into :data:`REGIONS`) at Q = ``q[i]``,
    U = ``u[j]``: ``rest`` (trivial state stable, no stable cycle), ``both`` (trivial state
    stable and a stable cycle: hysteresis), ``galloping`` (trivial state unstable),
    ``unknown`` (trivial state stable but the branches could not be computed at that Q,
    see ``failures``). ``safe_wind[i]`` is :func:`galloping_wind` at ``q[i]`` (``None``
    where the branches failed), ``first_instability[i]`` the linear U_c.
    """

    hopf: HopfCurves
    folds: tuple[FoldCurve, ...]
    q: tuple[float, ...]
    u: tuple[float, ...]
    region: tuple[tuple[int, ...], ...]
    safe_wind: tuple[float | None, ...]
    first_instability: tuple[float, ...]
    u_range: tuple[float, float]
    variant: str
    failures: tuple[tuple[float, str], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Plain, JSON-ready mapping (region as codes with their legend)."""
        return {"hopf": self.hopf.to_dict(), "folds": [f.to_dict() for f in self.folds],
                "q": list(self.q), "u": list(self.u), "regions": list(REGIONS),
                "region": [list(r) for r in self.region], "safe_wind": list(self.safe_wind),
                "first_instability": list(self.first_instability),
                "u_range": list(self.u_range), "variant": self.variant,
                "failures": [{"q": q, "error": e} for q, e in self.failures]}


def trivial_unstable(p: ModelParameters, qs: np.ndarray, us: np.ndarray, *,
                     variant: str = "full") -> np.ndarray:
    """Boolean array [i, j]: the trivial state is unstable at Q = qs[i], U = us[j]."""
    return np.array([growth_rates(_tuned(p, float(q)), us, variant=variant).sigma >= 0.0
                     for q in qs])


def stability_map(p: ModelParameters, *, q_range: tuple[float, float] = (0.98, 1.05),
                  n_q: int = 36, u_range: tuple[float, float] = (0.0, 12.0), n_u: int = 241,
                  variant: str = "full", options: dict[str, Any] | None = None,
                  refine_ends: int = 2) -> StabilityMap:
    """Hopf curves, fold-of-cycles curves and rest/both/galloping shading in (Q, U).

    The limit-cycle branches are continued at the ``n_q`` values of :func:`map_q_grid`
    (with :data:`MAP_OPTIONS` unless ``options`` are given); their folds, joined over Q, are the
    fold curves, and between the Hopf and fold curves lies the region where rest and
    galloping coexist. A Q at which the continuation fails is listed in ``failures``.
    Where a fold curve begins or ends between two Q of the grid, ``refine_ends`` bisection
    steps in Q (one continuation each) locate that end to 2**-refine_ends of the step.

    Raises:
        TheoryError: as :func:`hopf_curves`; on bad ``n_q``, ``n_u`` or ``u_range``; when
            no Hopf point lies in ``u_range`` or the branches fail at every Q.
    """
    hopf = hopf_curves(p, q_range=q_range, variant=variant)
    lo, hi = hopf.q_range
    for name, n in (("n_q", n_q), ("n_u", n_u)):
        if int(n) != n or n < 2:
            msg = f"{name} = {n!r} must be an integer >= 2"
            raise TheoryError(msg)
    u_lo, u_hi = check_u_range(u_range)
    if not any(u_lo <= u <= u_hi for c in hopf.curves for u in c.u):
        msg = (f"no Hopf point of the trivial state in U range [{u_lo:g}, {u_hi:g}] for Q in "
               f"[{lo:g}, {hi:g}]: no cycle is born there; widen the range (e.g. 0:12)")
        raise TheoryError(msg)
    qs = map_q_grid(hopf, int(n_q))
    us = np.linspace(u_lo, u_hi, int(n_u))
    folds: list[list[tuple[float, float]]] = []
    regions, firsts, failures = [], [], []
    safe: list[float | None] = []
    for q in qs:
        pq = _tuned(p, q)
        trivial_stable = ~trivial_unstable(p, np.array([q]), us, variant=variant)[0]
        first = first_instability(pq, variant=variant)
        firsts.append(first.u if first is not None else math.inf)
        try:
            bs = branch_set(pq, u_range=(u_lo, u_hi), variant=variant, options=options)
        except TheoryError as exc:
            failures.append((q, str(exc)))
            folds.append([])
            safe.append(None)
            regions.append(tuple((UNKNOWN if s else GALLOPING)
                                 for s in trivial_stable))
            continue
        folds.append([(f.u, f.amplitude) for f in bs.folds()])
        safe.append(galloping_wind(pq, bs, variant=variant, u_c=firsts[-1]))
        cyc = [bool(bs.stable_amplitudes_at(float(u))) for u in us]
        regions.append(tuple((BOTH if c else REST) if s else GALLOPING
                             for s, c in zip(trivial_stable, cyc)))
    if len(failures) == len(qs):
        msg = f"the branches failed at every Q of the map; at Q = {qs[0]:g}: {failures[0][1]}"
        raise TheoryError(msg)
    curves = _fold_curves(qs, folds, FOLD_DU)

    def folds_at(q: float) -> list[tuple[float, float]]:
        try:
            bs = branch_set(_tuned(p, q), u_range=(u_lo, u_hi), variant=variant,
                            options=options)
        except TheoryError:
            return []
        return [(f.u, f.amplitude) for f in bs.folds()]

    curves = [_refine_curve_ends(c, qs, folds_at, int(refine_ends)) for c in curves]
    return StabilityMap(hopf=hopf, folds=tuple(curves), q=tuple(qs),
                        u=tuple(float(u) for u in us), region=tuple(regions),
                        safe_wind=tuple(safe), first_instability=tuple(firsts),
                        u_range=(u_lo, u_hi), variant=variant, failures=tuple(failures))


# --- tuning for the safe wind --------------------------------------------------------------


@dataclass(frozen=True)
class SafeOptimum(_Plain):
    """Tuning with the highest safe wind found, next to the linear optimum.

    ``u_c`` is its first instability. ``proven`` is True when the linear optimum's safe
    wind equals its first instability: no tuning can then do better, because the safe
    wind never exceeds the first instability and none is higher. ``same_as_linear`` says
    whether the best tuning found is the linear optimum's. ``evaluated`` counts the
    branch continuations the search used.
    """

    q: float
    beta2: float
    safe_wind: float
    u_c: float
    linear_q: float
    linear_beta2: float
    linear_u: float
    linear_safe_wind: float
    same_as_linear: bool
    proven: bool
    evaluated: int


def safe_wind_optimum(p: ModelParameters, *, q_range: tuple[float, float] = (0.95, 1.08),
                      beta2_range: tuple[float, float] = (0.005, 0.08), n_q: int = 27,
                      n_beta2: int = 16, u_range: tuple[float, float] = (0.0, 12.0),
                      variant: str = "full", max_evaluations: int = 60,
                      options: dict[str, Any] | None = None,
                      linear: Optimum | None = None) -> SafeOptimum:
    """Tuning (Q, beta2) that maximizes the safe wind (:func:`safe_wind`).

    Since the safe wind never exceeds the first instability U_c, the linear optimum is
    tried first: if its safe wind equals its U_c it is the answer. Otherwise the box grid
    is visited in descending U_c (a bound on the safe wind) and the search stops when the
    next U_c cannot beat the best safe wind found, or after ``max_evaluations``
    continuations; the best point is then refined by a bounded scalar search in Q. ``linear`` is the
    linear optimum over the same box if already computed.

    Raises:
        TheoryError: on an invalid box.
    """
    o = linear or optimal_tuning(p, q_range=q_range, beta2_range=beta2_range)
    count = 0

    def sw(q: float, b: float) -> float:
        nonlocal count
        count += 1
        try:
            return safe_wind(_tuned(p, q, b), u_range=u_range, variant=variant,
                             options=options)
        except TheoryError:
            return -math.inf

    lin_safe = sw(o.q, o.beta2)
    if lin_safe >= o.u - 1e-9:
        return SafeOptimum(q=o.q, beta2=o.beta2, safe_wind=lin_safe, u_c=o.u, linear_q=o.q,
                           linear_beta2=o.beta2, linear_u=o.u, linear_safe_wind=lin_safe,
                           same_as_linear=True, proven=True, evaluated=count)
    grid = [(float(q), float(b)) for q in np.linspace(*q_range, int(n_q))
            for b in np.linspace(*beta2_range, int(n_beta2))]
    bounds = first_roots(p, grid)
    best = (lin_safe, o.q, o.beta2)
    for i in np.argsort(-bounds):
        if bounds[i] <= best[0] or count >= max_evaluations:
            break
        q, b = grid[i]
        best = max(best, (sw(q, b), q, b))
    _, q0, b0 = best
    step = (q_range[1] - q_range[0]) / (n_q - 1)
    val, q = grid_then_bounded_max(lambda q: sw(q, b0), max(q_range[0], q0 - step),
                                  min(q_range[1], q0 + step), 5, 1e-6)
    if val < best[0]:
        val, q = best[0], q0
    first = first_instability(_tuned(p, q, b0), variant=variant)
    return SafeOptimum(q=q, beta2=b0, safe_wind=val, u_c=first.u if first else math.inf,
                       linear_q=o.q, linear_beta2=o.beta2, linear_u=o.u,
                       linear_safe_wind=lin_safe, same_as_linear=(q, b0) == (o.q, o.beta2),
                       proven=False, evaluated=count)


def robust_safe_wind(p: ModelParameters, *, q_tol: float = Q_TOL,
                     beta2_tol: float = BETA2_TOL, n: int = 3,
                     u_range: tuple[float, float] = (0.0, 12.0), variant: str = "full",
                     options: dict[str, Any] | None = None) -> WorstCase:
    """Worst-case safe wind of the tuning of ``p`` over its band (``n`` x ``n`` grid)."""
    return worst_case(p, lambda t: safe_wind(t, u_range=u_range, variant=variant,
                                             options=options),
                      q_tol=q_tol, beta2_tol=beta2_tol, n=n)


def robust_safe_tuning(p: ModelParameters, *, q_tol: float = Q_TOL,
                       beta2_tol: float = BETA2_TOL, n_band: int = 3,
                       q_range: tuple[float, float] = (0.95, 1.08),
                       beta2_range: tuple[float, float] = (0.005, 0.08), n_q: int = 27,
                       n_beta2: int = 16, u_range: tuple[float, float] = (0.0, 12.0),
                       variant: str = "full", max_candidates: int = 8,
                       options: dict[str, Any] | None = None,
                       start: RobustTuning | None = None) -> RobustTuning:
    """Tuning that maximizes the worst-case safe wind over its band (``n_band`` grid).

    The worst-case safe wind never exceeds the worst-case first instability, so the
    robust first-instability tuning (:func:`robust_tuning`) is tried first and is the
    answer if both worst cases agree. Otherwise the box grid is visited in descending
    worst-case first instability until that bound cannot beat the best worst-case safe
    wind, or after ``max_candidates`` tunings (``n_band``**2 continuations each).
    ``start`` is the robust first-instability tuning for the same band and box if already
    computed.
    """
    def wsafe(q: float, b: float) -> WorstCase:
        return robust_safe_wind(_tuned(p, q, b), q_tol=q_tol, beta2_tol=beta2_tol, n=n_band,
                                u_range=u_range, variant=variant, options=options)

    r = start or robust_tuning(p, q_tol=q_tol, beta2_tol=beta2_tol, q_range=q_range,
                               beta2_range=beta2_range)
    best_w, best_q, best_b = wsafe(r.q, r.beta2), r.q, r.beta2
    lin_worst = worst_case(_tuned(p, r.q, r.beta2), q_tol=q_tol, beta2_tol=beta2_tol,
                           n=n_band).value
    if best_w.value < lin_worst - 1e-9:
        grid = [(float(q), float(b)) for q in np.linspace(*q_range, int(n_q))
                for b in np.linspace(*beta2_range, int(n_beta2))]
        bounds = np.array([worst_case(_tuned(p, q, b), q_tol=q_tol, beta2_tol=beta2_tol,
                                      n=n_band).value for q, b in grid])
        for k, i in enumerate(np.argsort(-bounds)):
            if bounds[i] <= best_w.value or k >= max_candidates:
                break
            w = wsafe(*grid[i])
            if w.value > best_w.value:
                best_w, (best_q, best_b) = w, grid[i]
    tuned = _tuned(p, best_q, best_b)
    return RobustTuning(q=best_q, beta2=best_b,
                        u=safe_wind(tuned, u_range=u_range, variant=variant, options=options),
                        worst=best_w, q_tol=q_tol, beta2_tol=beta2_tol, criterion="safe_wind")


# --- sensitivity to the couplings the paper does not give ----------------------------------

#: Couplings the paper gives no value for (eta7 = eta1/eta3 is only implied).
UNKNOWN_ETAS = ("eta2", "eta4", "eta5", "eta6", "eta7")


def default_eta_values(p: ModelParameters, name: str) -> list[float]:
    """A plausible range of one unknown coupling: eta7 from 0 to eta1/eta3 in 5 values.

    Raises:
        TheoryError: for another name; the paper bounds none of them, so give values.
    """
    if name == "eta7":
        return [float(x) for x in np.linspace(0.0, p.eta1 / p.eta3, 5)]
    msg = (f"--eta-scan {name}: the paper gives no value or range for {name}; give the "
           f"values, e.g. {name}=0,0.01,0.02")
    raise TheoryError(msg)


def probe_winds(p: ModelParameters, u_range: tuple[float, float], *,
                variant: str = "full") -> list[float]:
    """Quarter, half and three-quarter points of each unstable interval inside ``u_range``."""
    from seesaw_ros.theory.linear import stability_intervals

    lo, hi = u_range
    out: list[float] = []
    for a, b in stability_intervals(p, u_max=hi, variant=variant).unstable:
        a, b = max(a, lo), min(b, hi)
        if b > a:
            out += [a + f * (b - a) for f in (0.25, 0.5, 0.75)]
    return out


def eta_sensitivity(p: ModelParameters, scans: dict[str, list[float]], *,
                    u_range: tuple[float, float] = (0.0, 12.0), variant: str = "full",
                    options: dict[str, Any] | None = None) -> dict[str, Any]:
    """How far the galloping branches move when one unknown coupling takes each value.

    For each name in ``scans`` (one of :data:`UNKNOWN_ETAS`) and each value, the others
    as in ``p``: the branches, their folds, the safe wind (:func:`galloping_wind`) and the
    largest stable amplitude at the :func:`probe_winds` of ``p``. ``spread`` sums it up:
    per probe wind the lowest and highest of those amplitudes and their relative spread
    (high - low)/high; the lowest and highest fold wind and safe wind. No value is
    singled out as the right one.

    Raises:
        TheoryError: on an unknown name or an empty list of values.
    """
    probes = probe_winds(p, u_range, variant=variant)
    out: dict[str, Any] = {"u_range": list(u_range), "variant": variant, "probe_u": probes,
                           "scans": {}}
    for name, values in scans.items():
        if name not in UNKNOWN_ETAS:
            msg = (f"--eta-scan {name!r}: only the couplings the paper leaves open can be "
                   f"scanned ({', '.join(UNKNOWN_ETAS)})")
            raise TheoryError(msg)
        if not values:
            msg = f"--eta-scan {name}: no values given"
            raise TheoryError(msg)
        rows = []
        for v in values:
            pv = p.replace(**{name: float(v)})
            bs = branch_set(pv, u_range=u_range, variant=variant, options=options)
            amps = [max(bs.stable_amplitudes_at(u), default=None) for u in probes]
            rows.append({"value": float(v), "safe_wind": galloping_wind(pv, bs, variant=variant),
                         "folds": [{"u": f.u, "amplitude": f.amplitude} for f in bs.folds()],
                         "amplitude_at_probe": amps, "branches": bs.to_dict()["branches"]})
        spread = []
        for k, u in enumerate(probes):
            a = [r["amplitude_at_probe"][k] for r in rows if r["amplitude_at_probe"][k]]
            spread.append({"u": u, "low": min(a, default=None), "high": max(a, default=None),
                           "relative": (max(a) - min(a)) / max(a) if a else None,
                           "n_with_cycle": len(a)})
        fold_u = [f["u"] for r in rows for f in r["folds"]]
        safe = [r["safe_wind"] for r in rows]
        out["scans"][name] = {
            "values": rows,
            "spread": {"amplitude": spread,
                       "fold_u": [min(fold_u), max(fold_u)] if fold_u else None,
                       "n_values_with_fold": sum(bool(r["folds"]) for r in rows),
                       "safe_wind": [min(safe), max(safe)]},
        }
    return out
