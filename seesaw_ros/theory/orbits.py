"""Periodic orbits of the model by single shooting, and their Floquet multipliers.

A periodic orbit is a boundary-value problem with the period T unknown: find x0 and T with
phi(x0, T) = x0, where phi is the flow of the same compiled equations the simulator uses
(:func:`seesaw_ros.model.equations.accelerations`). The phase condition is the section
psi'(0) = 0, so x0 is a turning point of psi. The flow and its variational equations
(monodromy matrix M = d phi / d x0 and d phi / d U) are integrated together by a compiled
fixed-step RK4 over exactly one period, with ``n_steps`` steps of T / n_steps.

Why shooting and not collocation: every multiplier lies within about eps of the unit
circle or inside it (the absorber's pair near exp(-beta2 T / 2)), so one period of the
flow is well conditioned and single shooting needs no intermediate nodes. Measured at
Q = 1.022, U = 4.5 from a guess on the cycle: ``scipy.integrate.solve_bvp``
(:func:`collocation_orbit`, 64 nodes, tol 1e-8) takes 20-50 times as long as Newton by
shooting (1-3 ms) and still needs the monodromy integrated separately; from a crude guess
solve_bvp falls onto the trivial solution. The two agree to 3e-7 in amplitude (the RK4 error of 256
steps; 2e-10 against 1024 steps), bench/branches.py prints the figures.

The Jacobian of the accelerations is
:func:`seesaw_ros.model.equations.accelerations_jacobian`, the same terms differentiated by
hand and checked against central differences of the kernel; the monodromy agrees with a
finite difference of the whole flow to about 1e-8 (tests/core/theory/test_orbits.py).

Floquet multipliers: the trivial multiplier 1 (along the flow) is removed exactly by
taking the eigenvalues of the Poincare map of the section psi' = 0, whose Jacobian is
(I - f e^T / (e^T f)) M restricted to the section (e picks psi', f = f(x0)). For the
``no_absorber`` variant only (psi, psi') is used: w = w' = 0 for ever there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from scipy.integrate import solve_bvp

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.equations import accelerations, accelerations_jacobian, pack, variant_code
from seesaw_ros.model.parameters import ModelParameters

#: Variants with periodic orbits (``linear`` has none of finite amplitude).
ORBIT_VARIANTS = ("full", "reduced", "no_absorber")
#: Index of psi' in the state (psi, psi', w, w'): the phase condition is x0[SECTION] = 0.
SECTION = 1
#: RK4 steps per period (measured in the module's tests: multipliers converge to 1e-10).
N_STEPS = 256


def dimension(variant: str) -> int:
    """Number of state components the orbit has: 2 without the absorber, else 4."""
    check_orbit_variant(variant)
    return 2 if variant == "no_absorber" else 4


def free_components(variant: str) -> tuple[int, ...]:
    """State components that are unknowns of the BVP (all but psi', fixed to 0)."""
    return tuple(i for i in range(dimension(variant)) if i != SECTION)


def check_orbit_variant(variant: str) -> None:
    """Raise TheoryError unless ``variant`` has periodic orbits to compute."""
    if variant not in ORBIT_VARIANTS:
        msg = (f"variant {variant!r} has no periodic orbits to continue "
               f"(use one of: {', '.join(ORBIT_VARIANTS)})")
        raise TheoryError(msg)


@njit(cache=True)
def _deriv(code, z, u, p, cn, out):  # pragma: no cover - compiled
    """d/dtau of z = (y[4], V[4x4] row-major, V_U[4]) at wind u."""
    (a, b, a0, a1, a2, a3, au,
     b0, b1, b2, b3, bu) = accelerations_jacobian(code, z[0], z[1], z[2], z[3], u, p, cn)
    out[0] = z[1]
    out[1] = a
    out[2] = z[3]
    out[3] = b
    # V' = J V (column k of V is d y / d x0_k), V_U' = J V_U + f_U.
    for k in range(5):
        if k < 4:
            v0, v1, v2, v3 = z[4 + k], z[8 + k], z[12 + k], z[16 + k]
        else:
            v0, v1, v2, v3 = z[20], z[21], z[22], z[23]
        da = a0 * v0 + a1 * v1 + a2 * v2 + a3 * v3
        db = b0 * v0 + b1 * v1 + b2 * v2 + b3 * v3
        if k < 4:
            out[4 + k] = v1
            out[8 + k] = da
            out[12 + k] = v3
            out[16 + k] = db
        else:
            out[20] = v1
            out[21] = da + au
            out[22] = v3
            out[23] = db + bu


@njit(cache=True)
def _shoot(code, x0, period, u, p, cn, n_steps, psi_out, w_out):  # pragma: no cover
    """Flow and variational equations over [0, period]; returns z(period).

    ``psi_out``/``w_out`` (length n_steps + 1) receive psi and w at every step.
    """
    z = np.zeros(24)
    z[0:4] = x0
    for k in range(4):
        z[4 + 5 * k] = 1.0
    h = period / n_steps
    k1 = np.empty(24)
    k2 = np.empty(24)
    k3 = np.empty(24)
    k4 = np.empty(24)
    tmp = np.empty(24)
    psi_out[0] = z[0]
    w_out[0] = z[2]
    for i in range(n_steps):
        _deriv(code, z, u, p, cn, k1)
        for j in range(24):
            tmp[j] = z[j] + 0.5 * h * k1[j]
        _deriv(code, tmp, u, p, cn, k2)
        for j in range(24):
            tmp[j] = z[j] + 0.5 * h * k2[j]
        _deriv(code, tmp, u, p, cn, k3)
        for j in range(24):
            tmp[j] = z[j] + h * k3[j]
        _deriv(code, tmp, u, p, cn, k4)
        for j in range(24):
            z[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        psi_out[i + 1] = z[0]
        w_out[i + 1] = z[2]
    return z


@dataclass(frozen=True)
class Shot:
    """One period of the flow from x0: end state, monodromy, d/dU, f at the end, samples."""

    end: np.ndarray
    monodromy: np.ndarray
    d_du: np.ndarray
    f_end: np.ndarray
    psi: np.ndarray
    w: np.ndarray


class Model:
    """The compiled equations of one parameter set and variant, ready to shoot."""

    def __init__(self, params: ModelParameters, variant: str = "full", *,
                 n_steps: int = N_STEPS) -> None:
        check_orbit_variant(variant)
        if int(n_steps) != n_steps or n_steps < 16:
            msg = f"n_steps = {n_steps!r} must be an integer >= 16"
            raise TheoryError(msg)
        self.params = params
        self.variant = variant
        self.code = variant_code(variant)
        self.vec, self.cn = pack(params)
        self.n = dimension(variant)
        self.free = free_components(variant)
        self.n_steps = int(n_steps)

    def f(self, x: np.ndarray, u: float) -> np.ndarray:
        """Right-hand side at state x (length 4) and wind u."""
        a, b = accelerations(self.code, x[0], x[1], x[2], x[3], float(u), self.vec, self.cn)
        return np.array([x[1], a, x[3], b])

    def shoot(self, x0: np.ndarray, period: float, u: float) -> Shot:
        """Integrate one period with the variational equations."""
        psi = np.empty(self.n_steps + 1)
        w = np.empty(self.n_steps + 1)
        z = _shoot(self.code, np.asarray(x0, dtype=float), float(period), float(u), self.vec,
                   self.cn, self.n_steps, psi, w)
        end = z[0:4].copy()
        return Shot(end=end, monodromy=z[4:20].reshape(4, 4).copy(), d_du=z[20:24].copy(),
                    f_end=self.f(end, u), psi=psi, w=w)

    def multipliers(self, shot: Shot, x0: np.ndarray, u: float) -> np.ndarray:
        """Nontrivial Floquet multipliers: eigenvalues of the Poincare map at psi' = 0."""
        n = self.n
        m = shot.monodromy[:n, :n]
        f0 = self.f(x0, u)[:n]
        if f0[SECTION] == 0.0:
            msg = f"orbit at U = {u:.6g} touches the section psi' = 0 tangentially (psi'' = 0)"
            raise TheoryError(msg)
        proj = np.eye(n) - np.outer(f0, np.eye(n)[SECTION]) / f0[SECTION]
        pm = (proj @ m)[np.ix_(self.free, self.free)]
        mu = np.linalg.eigvals(pm)
        return mu[np.argsort(-np.abs(mu))]


def _extremum(values: np.ndarray, i: int) -> float:
    """Value at the vertex of the parabola through samples i-1, i, i+1 (periodic)."""
    n = values.size - 1  # the last sample repeats the first
    a, b, c = values[(i - 1) % n], values[i % n], values[(i + 1) % n]
    den = a - 2.0 * b + c
    if den == 0.0:
        return float(b)
    return float(b - 0.125 * (a - c) ** 2 / den)


def half_range(values: np.ndarray) -> float:
    """(max - min)/2 over one period of samples, each extremum refined by a parabola."""
    hi = _extremum(values, int(np.argmax(values[:-1])))
    lo = _extremum(values, int(np.argmin(values[:-1])))
    return 0.5 * (hi - lo)


@dataclass(frozen=True)
class Orbit:
    """A converged periodic orbit.

    Attributes:
        u: wind speed.
        period: period T in tau.
        state0: (psi, psi', w, w') at the section psi' = 0 (a turning point of psi).
        amplitude: (max psi - min psi)/2 over the orbit.
        amplitude_w: (max w - min w)/2 over the orbit.
        multipliers: nontrivial Floquet multipliers, largest modulus first.
    """

    u: float
    period: float
    state0: tuple[float, ...]
    amplitude: float
    amplitude_w: float
    multipliers: tuple[complex, ...]

    @property
    def max_multiplier(self) -> float:
        """Largest modulus among the nontrivial multipliers."""
        return float(max(abs(m) for m in self.multipliers))

    @property
    def stable(self) -> bool:
        """Whether every nontrivial multiplier lies inside the unit circle."""
        return self.max_multiplier < 1.0


def make_orbit(model: Model, x0: np.ndarray, period: float, u: float, shot: Shot) -> Orbit:
    """The :class:`Orbit` record of a converged shot."""
    mu = model.multipliers(shot, x0, u)
    amp_w = 0.0 if model.n == 2 else half_range(shot.w)
    return Orbit(u=float(u), period=float(period), state0=tuple(float(v) for v in x0),
                 amplitude=half_range(shot.psi), amplitude_w=amp_w,
                 multipliers=tuple(complex(m) for m in mu))


def periodic_orbit(params: ModelParameters, u: float, *, variant: str = "full",
                   state0: np.ndarray | Sequence[float], period: float = 2.0 * math.pi,
                   tol: float = 1e-11, max_iter: int = 30, n_steps: int = N_STEPS) -> Orbit:
    """The periodic orbit at fixed wind ``u`` by Newton's method from a guess.

    ``state0`` is a guess of (psi, psi', w, w') (psi' is set to 0, the phase condition);
    ``period`` a guess of T.

    Raises:
        TheoryError: if Newton's method does not converge (or converges to the trivial
            state) within ``max_iter`` iterations.
    """
    model = Model(params, variant, n_steps=n_steps)
    x = np.zeros(4)
    x[: model.n] = np.asarray(state0, dtype=float)[: model.n]
    x[SECTION] = 0.0
    t = float(period)
    free = list(model.free)
    n = model.n
    for _ in range(max_iter):
        shot = model.shoot(x, t, u)
        res = shot.end[:n] - x[:n]
        jac = np.empty((n, n))
        jac[:, : n - 1] = (shot.monodromy[:n, :n] - np.eye(n))[:, free]
        jac[:, n - 1] = shot.f_end[:n]
        step = np.linalg.solve(jac, -res)
        if not np.all(np.isfinite(step)):
            break
        x[free] += step[: n - 1]
        t += step[n - 1]
        if np.max(np.abs(step)) < tol * (1.0 + abs(t)) and np.max(np.abs(res)) < 1e3 * tol:
            shot = model.shoot(x, t, u)
            if abs(x[0]) < 1e-8:
                break
            return make_orbit(model, x.copy(), t, u, shot)
    msg = (f"the periodic orbit at U = {u:.6g} ({variant}) did not converge from "
           f"psi0 = {float(np.asarray(state0)[0]):.4g}, T = {period:.4g}; "
           "start closer to the branch (e.g. from a simulated cycle)")
    raise TheoryError(msg)


@njit(cache=True)
def _rhs_columns(code, y, u, p, cn):  # pragma: no cover - compiled
    """f at every column of y (4, m)."""
    out = np.empty_like(y)
    for j in range(y.shape[1]):
        a, b = accelerations(code, y[0, j], y[1, j], y[2, j], y[3, j], u, p, cn)
        out[0, j] = y[1, j]
        out[1, j] = a
        out[2, j] = y[3, j]
        out[3, j] = b
    return out


def collocation_orbit(params: ModelParameters, u: float, *, variant: str = "full",
                      state0: np.ndarray | Sequence[float], period: float = 2.0 * math.pi,
                      tol: float = 1e-8, nodes: int = 64) -> Orbit:
    """The same orbit by collocation (``scipy.integrate.solve_bvp``), the independent route.

    Time is scaled to s = tau / T on [0, 1] with T an unknown parameter; the boundary
    conditions are y(1) = y(0) and psi'(0) = 0. The initial mesh is the linear flow of the
    guess; the multipliers come from one variational shot from the collocation state.

    Raises:
        TheoryError: if solve_bvp does not converge.
    """
    model = Model(params, variant)
    n = model.n
    x0 = np.zeros(4)
    x0[:n] = np.asarray(state0, dtype=float)[:n]
    x0[SECTION] = 0.0
    s = np.linspace(0.0, 1.0, nodes)
    guess = model.shoot(x0, period, u)
    idx = np.rint(s * model.n_steps).astype(int)
    # The guess mesh: psi and w from a shot (psi' and w' by differences of them).
    y = np.zeros((n, nodes))
    y[0] = guess.psi[idx]
    y[1] = np.gradient(guess.psi, period / model.n_steps)[idx]
    if n == 4:
        y[2] = guess.w[idx]
        y[3] = np.gradient(guess.w, period / model.n_steps)[idx]

    def fun(_s, yy, p):
        full = np.zeros((4, yy.shape[1]))
        full[:n] = yy
        return p[0] * _rhs_columns(model.code, full, float(u), model.vec, model.cn)[:n]

    def bc(ya, yb, _p):
        return np.append(yb - ya, ya[SECTION])

    sol = solve_bvp(fun, bc, s, y, p=[period], tol=tol, max_nodes=20000)
    if not sol.success:
        msg = f"collocation at U = {u:.6g} ({variant}) did not converge: {sol.message}"
        raise TheoryError(msg)
    x = np.zeros(4)
    x[:n] = sol.y[:, 0]
    if np.max(np.abs(sol.y[0])) < 1e-8:
        msg = (f"collocation at U = {u:.6g} ({variant}) converged to the trivial state; "
               "start closer to the cycle")
        raise TheoryError(msg)
    t = float(sol.p[0])
    return make_orbit(model, x, t, u, model.shoot(x, t, u))
