"""Pseudo-arclength continuation in U of the periodic orbits born at Hopf points.

The unknowns are X = (x0 without psi', T, U) (:mod:`seesaw_ros.theory.orbits`); the
equations are phi(x0, T, U) - x0 = 0 and, at each step, the arclength condition
t . (X - X_k) = ds along the tangent t, so folds of cycles are passed. Every branch starts
at a Hopf point of the linear theory (:func:`hopf_points`: every crossing of a complex
pair, not only the stability boundaries), from the critical eigenvector (psi0 > 0, the cycle
seen at its maximum of psi; the opposite tangent gives the same cycles seen at their
minimum). Steps adapt to Newton's convergence and to the turn of the tangent. A branch
that comes back to the trivial state (psi0 crosses 0) ends at the Hopf point where it
lands, and that Hopf point starts no second branch.

Special points are located on the arc between two accepted points by Brent's method on a
test function: dU/ds for folds of cycles (LPC), prod(mu + 1) over the real multipliers for
period doubling, |mu| - 1 of the complex pair for torus (Neimark-Sacker) points. The
location is solved to 1e-7 in arclength, so to about 1e-7 in U or better.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import brentq

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.linear import hurwitz_coefficients, stability_boundaries, state_matrix
from seesaw_ros.theory.orbits import N_STEPS, Model, Orbit, Shot, make_orbit, periodic_orbit

SPECIAL_TYPES = ("fold", "period_doubling", "torus", "hopf")
#: Default largest step in the arclength of (psi0, w0, w0', T, U).
MAX_STEP = 0.05
_COS_MAX_TURN = math.cos(math.radians(10.0))
#: Slack (in U) beyond the last step within which a branch must land at a Hopf point.
_LANDING_DU = 1e-3


@dataclass(frozen=True)
class CyclePoint:
    """One periodic orbit on a branch (see :class:`seesaw_ros.theory.orbits.Orbit`).

    ``state0`` is (psi, psi', w, w') at the maximum of psi: an initial state on the cycle.
    """

    u: float
    period: float
    amplitude: float
    amplitude_w: float
    stable: bool
    max_multiplier: float
    multipliers: tuple[complex, ...]
    state0: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready ``{u, period, amplitude, amplitude_w, stable, max_multiplier}``."""
        return {"u": self.u, "period": self.period, "amplitude": self.amplitude,
                "amplitude_w": self.amplitude_w, "stable": self.stable,
                "max_multiplier": self.max_multiplier}


@dataclass(frozen=True)
class SpecialPoint:
    """A bifurcation on a branch: ``type`` is one of :data:`SPECIAL_TYPES`.

    ``after`` is the index of the branch point it follows (-1: before the first point);
    ``multipliers`` are the nontrivial Floquet multipliers there.
    """

    type: str
    u: float
    amplitude: float
    period: float
    multipliers: tuple[complex, ...] = ()
    after: int = -1

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready ``{type, u, amplitude, period, multipliers: [[re, im], ...]}``."""
        return {"type": self.type, "u": self.u, "amplitude": self.amplitude,
                "period": self.period,
                "multipliers": [[m.real, m.imag] for m in self.multipliers]}


def branch_nodes(branch: Branch) -> list[tuple[float, float, bool | None]]:
    """(U, amplitude, stable) along the branch, special points in place (stable None)."""
    nodes: list[tuple[float, float, bool | None]] = []
    special = sorted(branch.special, key=lambda s: s.after)
    k = 0
    for i in range(-1, len(branch.points)):
        if i >= 0:
            p = branch.points[i]
            nodes.append((p.u, p.amplitude, p.stable))
        while k < len(special) and special[k].after == i:
            nodes.append((special[k].u, special[k].amplitude, None))
            k += 1
    return nodes


def _segments(branch: Branch) -> list[tuple[float, float, float, float]]:
    """Stable pieces (u_a, amp_a, u_b, amp_b) of a branch, special points included."""
    nodes = branch_nodes(branch)
    out = []
    for (ua, aa, sa), (ub, ab, sb) in itertools.pairwise(nodes):
        if sa is False or sb is False or (sa is None and sb is None):
            continue
        out.append((ua, aa, ub, ab))
    return out


@dataclass(frozen=True)
class Branch:
    """A branch of cycles continued from the Hopf point at ``from_hopf_u``.

    ``end`` says why it ends: ``"hopf"`` (back at the trivial state), ``"range"`` (left the
    U range), ``"max_points"`` or ``"no convergence at U = ..."`` (also when psi passes 5).
    """

    from_hopf_u: float
    points: tuple[CyclePoint, ...]
    special: tuple[SpecialPoint, ...]
    end: str = "range"

    def stable_amplitudes_at(self, u: float) -> list[float]:
        """Amplitudes of every stable cycle at wind ``u``, linear between points; [] if none."""
        out = []
        for ua, aa, ub, ab in _segments(self):
            lo, hi = min(ua, ub), max(ua, ub)
            if lo <= u <= hi:
                out.append(aa if ub == ua else aa + (u - ua) / (ub - ua) * (ab - aa))
        return sorted(set(out))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready ``{from_hopf_u, points: [...], special: [...], end}``."""
        return {"from_hopf_u": self.from_hopf_u, "points": [p.to_dict() for p in self.points],
                "special": [s.to_dict() for s in self.special], "end": self.end}


@dataclass(frozen=True)
class BranchSet:
    """Every branch found in ``u_range``, and the safe wind.

    ``safe_wind`` is the lowest U at which any stable galloping cycle exists in the range
    (None if no stable cycle exists there). It equals ``u_range[0]`` when a stable branch
    leaves the range at its low end: the true safe wind is then lower (widen the range).
    """

    branches: tuple[Branch, ...]
    safe_wind: float | None
    u_range: tuple[float, float]
    variant: str
    hopf_u: tuple[float, ...] = field(default=())

    def stable_amplitudes_at(self, u: float) -> list[float]:
        """Amplitudes of every stable cycle of every branch at wind ``u``."""
        return sorted(a for b in self.branches for a in b.stable_amplitudes_at(u))

    def folds(self) -> list[SpecialPoint]:
        """Every fold of cycles, ascending in U."""
        return sorted((s for b in self.branches for s in b.special if s.type == "fold"),
                      key=lambda s: s.u)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready ``{branches, safe_wind, u_range, variant, hopf_u}``."""
        return {"branches": [b.to_dict() for b in self.branches], "safe_wind": self.safe_wind,
                "u_range": list(self.u_range), "variant": self.variant,
                "hopf_u": list(self.hopf_u)}


def safe_wind(branches: tuple[Branch, ...] | list[Branch]) -> float | None:
    """Lowest U of any stable piece of any branch, or None."""
    lows = [min(ua, ub) for b in branches for ua, _, ub, _ in _segments(b)]
    return min(lows) if lows else None


# --- the continuation itself -------------------------------------------------------------


@dataclass
class _Point:
    x: np.ndarray          # X = (x0[free], T, U)
    tangent: np.ndarray
    shot: Shot
    orbit: Orbit


class _Tracer:
    """Newton corrector and tangents of the shooting equations of one model."""

    def __init__(self, model: Model, tol: float) -> None:
        self.model = model
        self.n = model.n
        self.free = list(model.free)
        self.tol = tol

    def state(self, x: np.ndarray) -> tuple[np.ndarray, float, float]:
        s = np.zeros(4)
        s[self.free] = x[: self.n - 1]
        return s, float(x[self.n - 1]), float(x[self.n])

    def system(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, Shot]:
        s, t, u = self.state(x)
        shot = self.model.shoot(s, t, u)
        n = self.n
        res = shot.end[:n] - s[:n]
        jac = np.empty((n, n + 1))
        jac[:, : n - 1] = (shot.monodromy[:n, :n] - np.eye(n))[:, self.free]
        jac[:, n - 1] = shot.f_end[:n]
        jac[:, n] = shot.d_du[:n]
        return res, jac, shot

    def tangent(self, jac: np.ndarray, previous: np.ndarray) -> np.ndarray:
        a = np.vstack([jac, previous])
        rhs = np.zeros(self.n + 1)
        rhs[-1] = 1.0
        t = np.linalg.solve(a, rhs)
        return np.asarray(t / np.linalg.norm(t))

    def correct(self, base: np.ndarray, direction: np.ndarray, ds: float,
                max_iter: int = 10) -> tuple[_Point, int] | None:
        """Solve F = 0 with direction . (X - base) = ds from the predictor base + ds t."""
        x = base + ds * direction
        for it in range(1, max_iter + 1):
            res, jac, shot = self.system(x)
            if not np.all(np.isfinite(res)) or np.max(np.abs(shot.psi)) > 5.0:
                return None
            a = np.vstack([jac, direction])
            rhs = -np.append(res, direction @ (x - base) - ds)
            try:
                dx = np.linalg.solve(a, rhs)
            except np.linalg.LinAlgError:
                return None
            if np.max(np.abs(dx)) < self.tol and np.max(np.abs(res)) < 1e3 * self.tol:
                # Converged at x: the last update is below tol, so the shot, tangent and
                # multipliers of x stand for those of x + dx.
                t = self.tangent(jac, direction)
                s, period, u = self.state(x)
                orbit = make_orbit(self.model, s, period, u, shot)
                return _Point(x=x, tangent=t, shot=shot, orbit=orbit), it
            x = x + dx
        return None


def _hopf_start(p: ModelParameters, variant: str, u: float, free: list[int]
                ) -> tuple[float, np.ndarray, tuple[complex, ...]]:
    """Period, tangent direction in x0[free] and nontrivial multipliers at a Hopf point."""
    a = state_matrix(p, u, variant=variant)
    lam, vec = np.linalg.eig(a)
    k = int(np.argmin(np.abs(lam.real) + (lam.imag <= 0.0) * 1e9))
    omega = float(lam[k].imag)
    period = 2.0 * math.pi / omega
    # state_matrix orders (psi, w, psi', w') with the absorber, (psi, psi') without.
    order = [0, 2, 1, 3] if a.shape[0] == 4 else [0, 1]
    v = vec[order, k] / vec[0, k]
    others = [lam[j] for j in range(lam.size) if j != k]
    mult = tuple(complex(np.exp(m * period)) for m in others)
    return period, np.real(v)[free], tuple(sorted(mult, key=lambda m: -abs(m)))


def _point_record(o: Orbit) -> CyclePoint:
    return CyclePoint(u=o.u, period=o.period, amplitude=o.amplitude, amplitude_w=o.amplitude_w,
                      stable=o.stable, max_multiplier=o.max_multiplier, multipliers=o.multipliers,
                      state0=o.state0)


def _n_unstable(o: Orbit) -> int:
    return sum(abs(m) > 1.0 for m in o.multipliers)


def _pd_test(o: Orbit) -> float:
    return float(np.prod([m.real + 1.0 for m in o.multipliers if abs(m.imag) < 1e-12]))


def _torus_test(o: Orbit) -> float:
    cx = [abs(m) - 1.0 for m in o.multipliers if m.imag > 1e-12]
    return min(cx, key=abs) if cx else math.nan


class _Continuation:
    def __init__(self, params: ModelParameters, variant: str, u_range: tuple[float, float],
                 hopf: list[float], *, max_step: float, min_step: float,
                 first_step: float, n_steps: int, max_points: int, tol: float) -> None:
        self.params = params
        self.variant = variant
        self.u_range = u_range
        self.hopf = hopf
        self.model = Model(params, variant, n_steps=n_steps)
        self.tracer = _Tracer(self.model, tol)
        self.max_step = max_step
        self.min_step = min_step
        self.first_step = first_step
        self.max_points = max_points

    def _locate(self, prev: _Point, ds: float, g: Callable[[_Point], float],
                ) -> tuple[_Point, float] | None:
        """The point on the arc from ``prev`` (0 < s <= ds) where g(point) = 0, and its s."""
        cache: dict[float, _Point] = {}

        def f(s: float) -> float:
            if s == 0.0:
                return g(prev)
            r = self.tracer.correct(prev.x, prev.tangent, s)
            if r is None:
                raise TheoryError("no convergence while locating a special point")
            cache[s] = r[0]
            return g(r[0])

        try:
            s = brentq(f, 0.0, ds, xtol=1e-7, maxiter=60)
        except (TheoryError, ValueError):
            return None
        if s not in cache:
            r = self.tracer.correct(prev.x, prev.tangent, s) if s > 0.0 else None
            if r is None:
                return None
            cache[s] = r[0]
        return cache[s], s

    def _special_between(self, prev: _Point, new: _Point, ds: float, after: int
                         ) -> list[SpecialPoint]:
        n = self.tracer.n
        found: list[tuple[str, tuple[_Point, float] | None]] = []
        if prev.tangent[n] * new.tangent[n] < 0.0:
            found.append(("fold", self._locate(prev, ds, lambda q: q.tangent[n])))
        if _n_unstable(prev.orbit) != _n_unstable(new.orbit) and not found:
            a, b = _pd_test(prev.orbit), _pd_test(new.orbit)
            c, d = _torus_test(prev.orbit), _torus_test(new.orbit)
            if a * b < 0.0:
                found.append(("period_doubling", self._locate(prev, ds,
                                                             lambda q: _pd_test(q.orbit))))
            elif c * d < 0.0:
                found.append(("torus", self._locate(prev, ds, lambda q: _torus_test(q.orbit))))
        out = []
        for kind, located in found:
            # Not located on the arc (no convergence there): report the bracketing point.
            o = (new if located is None else located[0]).orbit
            out.append(SpecialPoint(type=kind, u=o.u, amplitude=o.amplitude, period=o.period,
                                    multipliers=o.multipliers, after=after))
        return out

    def branch(self, k: int, used: set[int]) -> Branch:
        u_h = self.hopf[k]
        tr = self.tracer
        n = tr.n
        period, v, mult = _hopf_start(self.params, self.variant, u_h, tr.free)
        x_h = np.concatenate([np.zeros(n - 1), [period, u_h]])
        t0 = np.concatenate([v, [0.0, 0.0]])
        t0 /= np.linalg.norm(t0)
        special = [SpecialPoint(type="hopf", u=u_h, amplitude=0.0, period=period,
                                multipliers=mult, after=-1)]
        points: list[CyclePoint] = []
        ds = self.first_step
        r = None
        while ds >= self.min_step:
            r = tr.correct(x_h, t0, ds)
            if r is not None:
                break
            ds *= 0.5
        if r is None:
            msg = (f"the periodic orbit next to the Hopf point U = {u_h:.6g} ({self.variant}) "
                   "does not converge; try a larger n_steps or another variant")
            raise TheoryError(msg)
        cur = r[0]
        end = "range"
        lo, hi = self.u_range
        points.append(_point_record(cur.orbit))
        while True:
            o = cur.orbit
            if len(points) >= self.max_points:
                end = "max_points"
                break
            while True:
                r = tr.correct(cur.x, cur.tangent, ds)
                ok = r is not None and r[0].tangent @ cur.tangent > _COS_MAX_TURN
                if ok:
                    break
                ds *= 0.5
                if ds < self.min_step:
                    end = f"no convergence at U = {o.u:.6g}"
                    break
            if not ok:
                break
            assert r is not None  # ok says so
            new, iters = r
            if new.x[0] <= 0.0:
                landing = self._landing(cur)
                u_l = self.hopf[landing]
                # Zero amplitude lies on the arc of length ds, so within ds of U here.
                if abs(u_l - o.u) > ds + _LANDING_DU:
                    end = f"psi0 changed sign at U = {o.u:.6g} away from any Hopf point"
                    break
                used.add(landing)
                per, _, mult = _hopf_start(self.params, self.variant, u_l, tr.free)
                special.append(SpecialPoint(type="hopf", u=u_l, amplitude=0.0, period=per,
                                            multipliers=mult, after=len(points) - 1))
                end = "hopf"
                break
            if not lo <= new.orbit.u <= hi:
                edge = hi if new.orbit.u > hi else lo

                def past_edge(q: _Point, e: float = edge) -> float:
                    return q.orbit.u - e

                located = self._locate(cur, ds, past_edge)
                if located is not None:
                    special += self._special_between(cur, located[0], located[1],
                                                     len(points) - 1)
                    points.append(_point_record(self._at_wind(located[0].orbit, edge)))
                break
            special += self._special_between(cur, new, ds, len(points) - 1)
            points.append(_point_record(new.orbit))
            cur = new
            if iters <= 3:
                ds = min(ds * 1.5, self.max_step)
            elif iters >= 6:
                ds *= 0.7
        return Branch(from_hopf_u=u_h, points=tuple(points), special=tuple(special), end=end)

    def _at_wind(self, near: Orbit, u: float) -> Orbit:
        """The cycle at exactly wind ``u`` from a cycle ``near`` it (itself if Newton fails)."""
        try:
            return periodic_orbit(self.params, u, variant=self.variant, state0=near.state0,
                                  period=near.period, n_steps=self.model.n_steps)
        except TheoryError:
            return near

    def _landing(self, cur: _Point) -> int:
        """Index of the Hopf point nearest to where the branch meets the trivial state."""
        return int(np.argmin([abs(u - cur.orbit.u) for u in self.hopf]))


def _axis_real_part(p: ModelParameters, variant: str, u: float) -> float:
    """Re of the eigenvalue (Im > 0) nearest the imaginary axis at wind ``u``."""
    lam = np.linalg.eigvals(state_matrix(p, u, variant=variant))
    up = lam[lam.imag > 0.0]
    return float(up.real[np.argmin(np.abs(up.real))]) if up.size else math.inf


def hopf_points(p: ModelParameters, *, variant: str, u_range: tuple[float, float]
                ) -> list[float]:
    """Every U in ``u_range`` where a complex pair of the linearization crosses the axis.

    These are the real roots of the Hurwitz determinant (a quintic in U), so they include
    crossings of a second pair while the trivial state is already unstable, which
    :func:`~seesaw_ros.theory.linear.stability_boundaries` (sign changes of max Re) does
    not list. Stability boundaries are taken from that function (to 1e-12); the others
    are polished by the secant method on Re(lambda) and kept if |Re| < 1e-9 there.
    """
    lo, hi = u_range
    bounds = [b.u for b in stability_boundaries(p, u_max=hi, u_lo=max(lo, 1e-3),
                                                variant=variant)]
    out = list(bounds)
    for r in np.roots(hurwitz_coefficients(p, variant=variant)[::-1]):
        if abs(r.imag) > 1e-7 * max(1.0, abs(r)) or not lo <= r.real <= hi:
            continue
        u0 = float(r.real)
        if any(abs(u0 - b) < 1e-6 for b in bounds):
            continue
        u1 = u0 + 1e-7
        g0, g1 = _axis_real_part(p, variant, u0), _axis_real_part(p, variant, u1)
        for _ in range(20):
            if g1 == g0 or abs(g1) < 1e-15:
                break
            u0, u1, g0 = u1, u1 - g1 * (u1 - u0) / (g1 - g0), g1
            g1 = _axis_real_part(p, variant, u1)
        if abs(g1) < 1e-9 and lo <= u1 <= hi:
            out.append(u1)
    return sorted(out)


def check_u_range(u_range: tuple[float, float]) -> tuple[float, float]:
    """``(LO, HI)`` of a wind range as floats.

    Raises:
        TheoryError: unless both are finite and 0 <= LO < HI.
    """
    lo, hi = (float(u_range[0]), float(u_range[1]))
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        msg = f"u_range = {u_range!r} must be two finite winds 0 <= LO < HI"
        raise TheoryError(msg)
    return lo, hi


def limit_cycle_branches(params: ModelParameters, *, variant: str = "full",
                         u_range: tuple[float, float] = (0.0, 12.0), max_step: float = MAX_STEP,
                         min_step: float = 1e-6, first_step: float = 2e-3,
                         n_steps: int = N_STEPS, max_points: int = 5000, tol: float = 1e-10
                         ) -> BranchSet:
    """Continue the cycles born at every Hopf point of the trivial state in ``u_range``.

    Options: ``max_step``/``min_step``/``first_step`` bound the arclength step;
    ``n_steps`` RK4 steps per period; ``max_points`` per branch; ``tol`` of Newton's
    method on the unknowns.

    Raises:
        TheoryError: on a bad range or variant, when the range holds no Hopf point, or
            when the orbit next to a Hopf point does not converge.
    """
    lo, hi = check_u_range(u_range)
    for name, v in (("max_step", max_step), ("min_step", min_step), ("first_step", first_step),
                    ("tol", tol)):
        if not (math.isfinite(v) and v > 0.0):
            msg = f"{name} = {v!r} must be finite and > 0"
            raise TheoryError(msg)
    Model(params, variant, n_steps=n_steps)  # validates variant and n_steps
    hopf = hopf_points(params, variant=variant, u_range=(lo, hi))
    if not hopf:
        msg = (f"no Hopf point of the trivial state in U range [{lo:g}, {hi:g}] ({variant}): "
               "no cycle is born there; widen the range (e.g. --u-range 0:12)")
        raise TheoryError(msg)
    cont = _Continuation(params, variant, (lo, hi), hopf, max_step=max_step,
                         min_step=min_step, first_step=first_step, n_steps=n_steps,
                         max_points=max_points, tol=tol)
    used: set[int] = set()
    branches = []
    for k in range(len(hopf)):
        if k in used:
            continue
        used.add(k)
        branches.append(cont.branch(k, used))
    return BranchSet(branches=tuple(branches), safe_wind=safe_wind(branches), u_range=(lo, hi),
                     variant=variant, hopf_u=tuple(hopf))


def format_branches(bs: BranchSet) -> str:
    """Compact text: one line per branch, then its special points."""
    lo, hi = bs.u_range
    lines = [f"  limit cycles ({bs.variant}, U in [{lo:g}, {hi:g}]), from the Hopf points "
             + ", ".join(f"{u:.4f}" for u in bs.hopf_u) + ":"]
    for b in bs.branches:
        amps = [p.amplitude for p in b.points]
        n_st = sum(p.stable for p in b.points)
        lines.append(f"    from Hopf U = {b.from_hopf_u:.4f}: {len(b.points)} cycles "
                     f"({n_st} stable), max amplitude {max(amps, default=0.0):.4f}, "
                     f"ends: {b.end}")
        lines += [f"      {s.type} at U = {s.u:.4f}, amplitude {s.amplitude:.4f}, "
                  f"period {s.period:.4f}" for s in b.special]
    sw = "none in range" if bs.safe_wind is None else f"{bs.safe_wind:.4f}"
    if bs.safe_wind is not None and bs.safe_wind <= lo:
        sw += " (a stable branch leaves the range here: widen --u-range)"
    lines.append(f"  safe wind (lowest U with a stable galloping cycle): {sw}")
    return "\n".join(lines)


__all__ = ["Branch", "BranchSet", "CyclePoint", "SpecialPoint", "branch_nodes",
           "format_branches", "hopf_points", "limit_cycle_branches", "safe_wind"]
