"""Data of the paper's Figures 2(a)-5, the bifurcation diagrams and the (Q, U) map.

Each function returns :class:`~seesaw_ros.report.tables.Table` records or named tuples
of them and never touches matplotlib; :mod:`seesaw_ros.report.figure_plots` draws them.
"""


from __future__ import annotations

import dataclasses
import math
from functools import partial
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from seesaw_ros.analysis.oscillation import steady_oscillation
from seesaw_ros.errors import ParameterError
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.report.tables import (
    BETA2,
    DIRECTION,
    OMEGA,
    OMEGA_SQ,
    SIGMA,
    Q,
    Table,
    U,
    _json_number,
    _table,
)
from seesaw_ros.theory.asymptotic import (
    amplitude,
    amplitude_no_absorber,
    amplitude_ratio,
    critical_u,
)
from seesaw_ros.theory.bifurcation_map import StabilityMap, stability_map
from seesaw_ros.theory.harmonic_balance import harmonic_balance_boundaries
from seesaw_ros.theory.linear import (
    DESTABILIZING,
    Boundary,
    Intervals,
    growth_rates,
    stability_boundaries,
    stability_intervals,
)
from seesaw_ros.theory.optimum import (
    Optimum,
    first_instability,
    grid_then_bounded_max,
    optimal_tuning,
)
from seesaw_ros.wind.schedule import WindSchedule

#: The paper's own numbers (section 3), drawn as references and listed in figures.json.
PAPER_OPTIMUM = {"u": 8.375, "q": 1.021, "beta2": 0.028, "omega": 1.029}
PAPER_BOUNDARIES_Q1022 = (4.048, 5.953, 8.507)
PAPER_OMEGA_SQ_Q1022 = (1.005, 1.018, 1.06)
PAPER_ASYMPTOTIC_U_Q1 = 10.17
#: Tuning range and wind range of the (Q, U) stability map.
MAP_Q_RANGE = (0.98, 1.05)
MAP_U_RANGE = (0.0, 12.0)

#: Simulated amplitudes below this (psi units) count as decayed to the trivial state.
DECAYED = 1e-4
#: A cycle is settled when its amplitude changed by less than this fraction between the
#: last two windows. Near onset the approach to the cycle is slow (rate about 2 sigma);
#: a run still decaying at |sigma| > 2.5e-6 per tau changes by more over 2000 tau.
SETTLED_RTOL = 5e-3


class TuningBranches(NamedTuple):
    """Figure 2(a): every harmonic-balance boundary U(Q) and the first instability."""

    branches: Table
    first: Table
    beta2s: tuple[float, ...]


class OptimumProjection(NamedTuple):
    """Figure 2(b): the best first instability over Q for each beta2, and the optimum."""

    curve: Table
    optimum: Optimum
    paper_point: Boundary


class StabilityDiagram(NamedTuple):
    """Figure 3(b): growth rate of the trivial state against U with its intervals."""

    curve: Table
    intervals: Intervals
    boundaries: tuple[Boundary, ...]
    harmonic_balance: tuple[Boundary, ...]
    q: float
    beta2: float


class Onset(NamedTuple):
    """Where the simulations start to gallop, bracketed by the simulated winds.

    Attributes:
        variant: model variant simulated.
        u_quiet: highest simulated wind below ``u_galloping`` whose run decayed.
        u_galloping: lowest simulated wind with a settled galloping cycle.
        linear_u: first instability of the linearization.
        asymptotic_u: critical wind of the slow flow (3.42).
    """

    variant: str
    u_quiet: float | None
    u_galloping: float | None
    linear_u: float
    asymptotic_u: float


class AmplitudeComparison(NamedTuple):
    """Figure 5: asymptotic amplitudes, simulated steady amplitudes, onset evidence."""

    theory: Table
    simulation: Table
    onsets: tuple[Onset, ...]
    duration: float
    window: float
    initial: tuple[float, float, float, float]


@dataclass(frozen=True, kw_only=True)
class FigureSettings:
    """Grids and simulation lengths of :func:`write_figures`.

    Attributes:
        beta2s: damping values of the Figure 2(a) curves.
        q_range: tuning range of Figures 2 and 3(a).
        q_step: tuning step of Figures 2(a) and 3(a).
        beta2_range: damping range of Figure 2(b).
        beta2_step: damping step of Figure 2(b).
        n_q_coarse: coarse tuning grid of the Figure 2(b) maximization.
        ratio_qs: tunings of the Figure 4 curves.
        sim_winds: winds of the Figure 5 simulations.
        duration: length of each simulation, in tau.
        window: final window (tau) for the steady amplitude; the window before it tells
            whether the cycle has settled.
        initial: initial state (psi, psi', w, w') of every simulation.
        map_n_q: values of Q at which the (Q, U) map continues the branches.
        map_n_u: winds of the map's shading grid.
        map_refine_ends: bisection steps in Q that locate each end of a fold curve.
    """

    beta2s: tuple[float, ...] = (0.01, 0.02, 0.028, 0.04, 0.06)
    q_range: tuple[float, float] = (0.95, 1.08)
    q_step: float = 2.5e-4
    beta2_range: tuple[float, float] = (0.006, 0.08)
    beta2_step: float = 0.002
    n_q_coarse: int = 66
    ratio_qs: tuple[float, ...] = (0.98, 0.99, 1.0, 1.01, 1.02)
    sim_winds: tuple[float, ...] = tuple(float(u) for u in np.arange(1.5, 12.01, 0.25))
    duration: float = 30000.0
    window: float = 2000.0
    initial: tuple[float, float, float, float] = (0.1, 0.0, 0.0, 0.0)
    map_n_q: int = 36
    map_n_u: int = 241
    map_refine_ends: int = 2

    def __post_init__(self) -> None:
        for name in ("q_step", "beta2_step", "duration", "window"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                msg = f"figure setting {name!r} = {v!r} must be finite and > 0"
                raise ParameterError(msg)
        if 2.0 * self.window > self.duration:
            msg = (f"figure setting 'window' = {self.window!r} must be at most half of "
                   f"'duration' = {self.duration!r}")
            raise ParameterError(msg)
        if not self.sim_winds or min(self.sim_winds) <= 0.0:
            msg = f"figure setting 'sim_winds' = {self.sim_winds!r} must be winds > 0"
            raise ParameterError(msg)
        for name, least in (("map_n_q", 2), ("map_n_u", 2), ("map_refine_ends", 0)):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= least):
                msg = f"figure setting {name!r} = {v!r} must be an integer >= {least}"
                raise ParameterError(msg)


#: Fewer simulated winds, coarser Figure 2(b) grid and (Q, U) map, for tests and previews.
#: The map's 12 values of Q with 6 end bisections keep its fold curves within 3e-4 in Q
#: of the default map's ends and within 0.15 in U of its points (measured: 2.4e-4 and
#: 0.09, eta7 = 0) for 5.0 s of CPU against 8.8 s (both maps, bench/figures_map.py).
QUICK = FigureSettings(beta2_range=(0.008, 0.08), beta2_step=0.004, n_q_coarse=27,
                       sim_winds=(2.0, 4.0, 5.0, 5.5, 6.0, 8.0, 10.0, 11.0, 12.0),
                       duration=20000.0, map_n_q=12, map_n_u=121, map_refine_ends=6)


def _grid(lo: float, hi: float, step: float) -> np.ndarray:
    """lo, lo + step, ... <= hi, rounded so that grid values print as typed (1.021)."""
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    return np.round(lo + step * np.arange(n), 10)


def _with_onsets(grid: np.ndarray, onsets: Sequence[float]) -> np.ndarray:
    """``grid`` plus points crowding each onset from above, where sqrt(U - U_c) is steep."""
    near = [c * (1.0 + np.logspace(-10, -1, 40)) for c in onsets]
    return np.unique(np.concatenate([grid, *near]))


def _tuned(p: ModelParameters, q: float, beta2: float) -> ModelParameters:
    return dataclasses.replace(p, q=float(q), beta2=float(beta2))


def _first_u(p: ModelParameters) -> float:
    first = first_instability(p)
    assert first is not None  # u_max is infinite and a first root always exists
    return first.u


def _first_u_tuned(p: ModelParameters, beta2: float, q: float) -> float:
    return _first_u(_tuned(p, q, beta2))


def critical_wind_vs_tuning(p: ModelParameters, *, beta2s: Sequence[float],
                            q_grid: np.ndarray, u_max: float = 60.0) -> TuningBranches:
    """Figure 2(a): for each beta2 and Q, all boundaries of (3.27)-(3.28) and the first one.

    Branch rows are every root Omega of (3.28) with its wind U from (3.27), up to
    ``u_max``; ``first`` is the first instability (the lowest of them).
    """
    rows: list[tuple[float, float, float, float, float, int]] = []
    first: list[tuple[float, float, float, float]] = []
    for b in beta2s:
        for q in q_grid:
            pq = _tuned(p, q, b)
            for bd in harmonic_balance_boundaries(pq, u_max=u_max):
                rows.append((b, q, bd.omega, bd.omega_sq, bd.u,
                             1 if bd.direction == DESTABILIZING else -1))
            f = first_instability(pq)
            assert f is not None
            first.append((b, q, f.u, f.omega))
    br = np.array(rows, dtype=float).reshape(-1, 6)
    fi = np.array(first, dtype=float).reshape(-1, 4)
    branches = _table([(BETA2, br[:, 0]), (Q, br[:, 1]), (OMEGA, br[:, 2]),
                       (OMEGA_SQ, br[:, 3]), (U, br[:, 4]), (DIRECTION, br[:, 5].astype(int))])
    firsts = _table([(BETA2, fi[:, 0]), (Q, fi[:, 1]), ("U_first (dimensionless wind)",
                                                         fi[:, 2]), (OMEGA, fi[:, 3])])
    return TuningBranches(branches, firsts, tuple(float(b) for b in beta2s))


def optimum_projection(p: ModelParameters, *, beta2_grid: np.ndarray,
                       q_range: tuple[float, float], n_q: int = 66, q_xtol: float = 1e-9
                       ) -> OptimumProjection:
    """Figure 2(b): max over Q of the first instability for each beta2, and the optimum.

    The optimum over (Q, beta2) is :func:`seesaw_ros.theory.optimum.optimal_tuning` in the
    same box; ``paper_point`` is the first instability at the paper's (1.021, 0.028).
    For beta2 below about 0.005 the first instability has spikes narrower than 1e-6 in Q
    (at beta2 = 0.004: 5.31 at one Q, 3.34 within 2.5e-5 of it), which a search may or may
    not land on; the default range of :class:`FigureSettings` starts above them.
    """
    rows = []
    for b in beta2_grid:
        u_best, q_best = grid_then_bounded_max(partial(_first_u_tuned, p, b), *q_range,
                                               int(n_q), q_xtol)
        f = first_instability(_tuned(p, q_best, b))
        assert f is not None
        rows.append((float(b), q_best, u_best, f.omega))
    arr = np.array(rows, dtype=float).reshape(-1, 4)
    curve = _table([(BETA2, arr[:, 0]), ("Q_best (absorber tuning)", arr[:, 1]),
                    ("U_first_max (dimensionless wind)", arr[:, 2]), (OMEGA, arr[:, 3])])
    opt = optimal_tuning(p, q_range=q_range,
                         beta2_range=(float(beta2_grid[0]), float(beta2_grid[-1])))
    paper = first_instability(_tuned(p, PAPER_OPTIMUM["q"], PAPER_OPTIMUM["beta2"]))
    assert paper is not None
    return OptimumProjection(curve, opt, paper)


def periodic_frequencies(p: ModelParameters, *, q_grid: np.ndarray, u_max: float = 60.0
                         ) -> Table:
    """Figure 3(a): every root Omega^2 of (3.28) against Q at the beta2 of ``p``."""
    rows = []
    for q in q_grid:
        for bd in harmonic_balance_boundaries(_tuned(p, q, p.beta2), u_max=u_max):
            rows.append((q, bd.omega, bd.omega_sq, bd.u,
                         1 if bd.direction == DESTABILIZING else -1))
    arr = np.array(rows, dtype=float).reshape(-1, 5)
    return _table([(Q, arr[:, 0]), (OMEGA, arr[:, 1]), (OMEGA_SQ, arr[:, 2]), (U, arr[:, 3]),
                   (DIRECTION, arr[:, 4].astype(int))])


def stability_diagram(p: ModelParameters, *, u_max: float = 12.0, n: int = 2401
                      ) -> StabilityDiagram:
    """Figure 3(b): max Re(lambda) of the trivial state on 0 <= U <= ``u_max``, at ``p``.

    The boundaries come from the eigenvalues and, independently, from harmonic balance.
    """
    u = np.linspace(0.0, u_max, int(n))
    mode = growth_rates(p, u)
    curve = _table([(U, u), (SIGMA, mode.sigma), (OMEGA, mode.omega)])
    return StabilityDiagram(curve, stability_intervals(p, u_max=u_max),
                            stability_boundaries(p, u_max=u_max),
                            harmonic_balance_boundaries(p, u_max=u_max), p.q, p.beta2)


def ratio_header(q: float) -> str:
    """Column header of the Figure 4 ratio at tuning ``q``."""
    return f"A/A0 at Q={q:g}"


def amplitude_ratios(p: ModelParameters, *, qs: Sequence[float], u_grid: np.ndarray
                     ) -> Table:
    """Figure 4: A/A0 of (3.45) against U at the beta2 of ``p`` for each Q (NaN: no cycle)."""
    cols: list[tuple[str, np.ndarray]] = [(U, u_grid)]
    for q in qs:
        cols.append((ratio_header(q), np.asarray(amplitude_ratio(_tuned(p, q, p.beta2),
                                                                 u_grid))))
    return _table(cols)


def _steady(p: ModelParameters, u: float, variant: str, *, duration: float, window: float,
            initial: Sequence[float]) -> tuple[float, float, float, str]:
    sim = Simulator(p, variant=variant, schedule=WindSchedule.constant(u),
                    initial=np.array(initial, dtype=float))
    chunk = sim.run(duration)
    if chunk.status != "ok":
        return math.nan, math.nan, math.nan, chunk.status
    t, psi = chunk.column("t"), chunk.column("psi")
    end = t[-1]
    last = t > end - window
    before = (t > end - 2.0 * window) & ~last
    amp, omega = steady_oscillation(t[last], psi[last])
    prev, _ = steady_oscillation(t[before], psi[before])
    if amp < DECAYED:
        state = "decayed"
    elif abs(amp - prev) <= SETTLED_RTOL * amp:
        state = "galloping"
    else:
        state = "unsettled"
    return amp, prev, omega, state


def simulated_amplitudes(p: ModelParameters, *, winds: Sequence[float], duration: float,
                         window: float, initial: Sequence[float]) -> Table:
    """Steady psi amplitudes of the full model and the ``no_absorber`` variant at each wind.

    Each run starts from ``initial`` under a constant wind for ``duration`` tau. The
    amplitude is half the mean peak-to-peak over the final ``window``; ``state`` is
    ``decayed`` (below :data:`DECAYED`), ``galloping`` (changed by at most
    :data:`SETTLED_RTOL` since the window before), ``unsettled`` or the simulator's
    failure status.
    """
    cols: list[tuple[str, list]] = [(U, [float(u) for u in winds])]
    for variant, tag in (("full", "full"), ("no_absorber", "no absorber")):
        res = [_steady(p, float(u), variant, duration=duration, window=window,
                       initial=initial) for u in winds]
        cols += [(f"A {tag} (psi amplitude, last window)", [r[0] for r in res]),
                 (f"A {tag} (psi amplitude, window before)", [r[1] for r in res]),
                 (f"Omega {tag} (rad per tau)", [r[2] for r in res]),
                 (f"state {tag}", [r[3] for r in res])]
    return _table(cols)


def onset_evidence(p: ModelParameters, simulation: Table) -> tuple[Onset, ...]:
    """Brackets of the simulated galloping onset, with the linear and asymptotic values."""
    u = simulation.column(U)
    out = []
    no_abs = dataclasses.replace(p, eta1=0.0, eta2=0.0, eta3=0.0, eta4=0.0)
    for variant, tag in (("full", "full"), ("no_absorber", "no absorber")):
        state = simulation.column(f"state {tag}")
        gallop = u[state == "galloping"]
        u_gal = float(gallop.min()) if gallop.size else None
        quiet = u[(state == "decayed") & (u < (u_gal if u_gal is not None else math.inf))]
        lin = first_instability(p, variant=variant)
        assert lin is not None
        asym = critical_u(p if variant == "full" else no_abs)
        out.append(Onset(variant, float(quiet.max()) if quiet.size else None, u_gal,
                         lin.u, asym))
    return tuple(out)


def amplitude_comparison(p: ModelParameters, *, u_grid: np.ndarray, winds: Sequence[float],
                         duration: float, window: float,
                         initial: tuple[float, float, float, float]) -> AmplitudeComparison:
    """Figure 5: (3.43) and (3.44) on ``u_grid`` and the simulated amplitudes at ``winds``."""
    theory = _table([(U, u_grid), ("A with absorber (3.43) (psi amplitude)",
                                   np.asarray(amplitude(p, u_grid))),
                     ("A0 without absorber (3.44) (psi amplitude)",
                      np.asarray(amplitude_no_absorber(p, u_grid)))])
    sim = simulated_amplitudes(p, winds=winds, duration=duration, window=window,
                               initial=initial)
    return AmplitudeComparison(theory, sim, onset_evidence(p, sim), duration, window,
                               (initial[0], initial[1], initial[2], initial[3]))


class MapCase(NamedTuple):
    """One (Q, U) stability map of the figures: its label, eta7 and the map."""

    key: str
    eta7: float
    map: StabilityMap


class StabilityMaps(NamedTuple):
    """The (Q, U) maps: the Hopf and fold curves, and the safe wind at each Q of the grid."""

    cases: tuple[MapCase, ...]
    curves: Table
    safe_wind: Table


FOLD_AMPLITUDE = "amplitude at the fold (psi amplitude)"
SAFE_WIND = "safe wind (dimensionless wind)"


def stability_maps(cases: Sequence[tuple[str, ModelParameters]], *, n_q: int, n_u: int,
                   refine_ends: int) -> StabilityMaps:
    """The (Q, U) map of each ``(key, params)`` over :data:`MAP_Q_RANGE` at its beta2.

    ``curves`` holds every point of the Hopf curves (with Omega) and of the fold-of-cycles
    curves (with the cycle's amplitude there), one row each; ``safe_wind`` the first
    instability and the safe wind at each Q where the branches were continued.
    """
    maps = tuple(MapCase(key, float(p.eta7),
                         stability_map(p, q_range=MAP_Q_RANGE, n_q=n_q, u_range=MAP_U_RANGE,
                                       n_u=n_u, refine_ends=refine_ends))
                 for key, p in cases)
    rows: list[tuple[str, float, str, int, float, float, float, float]] = []
    safe: list[tuple[str, float, float, float, float]] = []
    for c in maps:
        for i, h in enumerate(c.map.hopf.curves):
            rows += [(c.key, c.eta7, "hopf", i, q, u, om, math.nan)
                     for q, u, om in zip(h.q, h.u, h.omega)]
        for i, f in enumerate(c.map.folds):
            rows += [(c.key, c.eta7, "fold", i, q, u, math.nan, a)
                     for q, u, a in zip(f.q, f.u, f.amplitude)]
        safe += [(c.key, c.eta7, q, uc, math.nan if s is None else s)
                 for q, uc, s in zip(c.map.q, c.map.first_instability, c.map.safe_wind)]
    cols = list(zip(*rows)) if rows else [()] * 8
    curves = _table([("case", cols[0]), ("eta7", cols[1]), ("curve", cols[2]),
                     ("curve index", cols[3]), (Q, cols[4]), (U, cols[5]), (OMEGA, cols[6]),
                     (FOLD_AMPLITUDE, cols[7])])
    sc = list(zip(*safe))
    table = _table([("case", sc[0]), ("eta7", sc[1]), (Q, sc[2]),
                    ("U_first (dimensionless wind)", sc[3]), (SAFE_WIND, sc[4])])
    return StabilityMaps(maps, curves, table)


def map_summary(c: MapCase) -> dict[str, Any]:
    """Key numbers of one map: where the unstable window is born, the fold-curve ends, the
    safe wind at each Q of the grid and the best of them (a grid value, not an optimum)."""
    m = c.map
    safe = [(q, s) for q, s in zip(m.q, m.safe_wind) if s is not None]
    best = max(safe, key=lambda x: x[1]) if safe else None
    return {
        "eta7": c.eta7,
        "window_birth": [{"q": t.q, "u": t.u, "omega": t.omega} for t in m.hopf.turns
                         if t.kind == "birth" and t.window == "unstable"],
        "turns": [t.to_dict() for t in m.hopf.turns],
        "fold_curves": [{"start": {"q": f.q[0], "u": f.u[0], "amplitude": f.amplitude[0]},
                         "end": {"q": f.q[-1], "u": f.u[-1], "amplitude": f.amplitude[-1]},
                         "points": len(f.q)} for f in m.folds],
        "safe_wind": {"at_q": [[q, _json_number(s)] for q, s in safe],
                      "best_on_grid": None if best is None
                      else {"q": best[0], "u": _json_number(best[1])}},
        "q_grid": list(m.q),
        "failures": [{"q": q, "error": e} for q, e in m.failures],
    }
