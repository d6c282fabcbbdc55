"""The paper's Figures 2(a), 2(b), 3(a), 3(b), 4 and 5, regenerated from the theory and the rig.

Each figure has a data function, which returns :class:`Table` records (numpy columns
with headers that name quantity and unit) and never touches matplotlib, and a plot
function, which takes those records and returns a figure. :func:`write_figures` runs
them all and writes one CSV per table, one PNG per figure and ``figures.json`` with the
key numbers next to the paper's.

All quantities are the paper's dimensionless ones: U is the wind speed in units of the
no-absorber galloping onset, Omega an angular frequency per unit of the nondimensional
time tau, amplitudes are of the scaled rotation psi (= (R/d) times the angle). The
paper's "Omega" labels of Figure 3 are Omega^2 values (docs/model.md, erratum 2); the
tables carry both.

Figure 5 overlays steady amplitudes simulated with the rig's core (full model and the
``no_absorber`` variant) on the asymptotic curves (3.43)-(3.44). At Q = 1 the
simulations gallop from just above the linear first instability (5.463), far below the
asymptotic critical wind 10.17: (3.43) assumes an adiabatic absorber, which is doubtful
when beta2^2 is of the order of eps (docs/model.md, erratum 4). Figure 5 also carries the
continued limit cycles with the absorber, and three bifurcation diagrams
(``bifurcation_q1.png``, ``bifurcation_q1022.png``, ``bifurcation_q1022_eta7_0.png``)
show the cycles of Figure 5's case and of Q = 1.022 with the preset's eta7 and with
eta7 = 0. The (Q, U) stability map (``stability_map.png``, ``map_curves.csv``,
``map_safe_wind.csv``) shows the Hopf and fold-of-cycles curves over Q in [0.98, 1.05] at
beta2 = 0.028 for the preset's eta7 and for eta7 = 0.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from seesaw_ros.analysis.oscillation import steady_oscillation
from seesaw_ros.errors import ParameterError
from seesaw_ros.model.parameters import ModelParameters, preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.report import plotting
from seesaw_ros.report.bifurcation_plots import draw_branches, save_bifurcation_diagram
from seesaw_ros.report.stability_map_plot import draw_stability_map
from seesaw_ros.theory.asymptotic import (
    amplitude,
    amplitude_no_absorber,
    amplitude_ratio,
    critical_u,
)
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
    Optimum, first_instability, grid_then_golden_max, optimal_tuning,
)
from seesaw_ros.theory.bifurcation_map import StabilityMap, stability_map
from seesaw_ros.theory.continuation import BranchSet, limit_cycle_branches
from seesaw_ros.wind.schedule import WindSchedule

#: The paper's own numbers (section 3), drawn as references and listed in figures.json.
PAPER_OPTIMUM = {"u": 8.375, "q": 1.021, "beta2": 0.028, "omega": 1.029}
PAPER_BOUNDARIES_Q1022 = (4.048, 5.953, 8.507)
PAPER_OMEGA_SQ_Q1022 = (1.005, 1.018, 1.06)
PAPER_ASYMPTOTIC_U_Q1 = 10.17
#: Tuning range and wind range of the (Q, U) stability map.
MAP_Q_RANGE = (0.98, 1.05)
MAP_U_RANGE = (0.0, 12.0)

U = "U (dimensionless wind)"
Q = "Q (absorber tuning)"
BETA2 = "beta2 (absorber damping)"
OMEGA = "Omega (rad per tau)"
OMEGA_SQ = "Omega^2 (rad^2 per tau^2)"
DIRECTION = "direction (+1 destabilizing, -1 restabilizing)"
SIGMA = "max Re lambda (per tau)"

#: Simulated amplitudes below this (psi units) count as decayed to the trivial state.
DECAYED = 1e-4
#: A cycle is settled when its amplitude changed by less than this fraction between the
#: last two windows. Near onset the approach to the cycle is slow (rate about 2 sigma);
#: a run still decaying at |sigma| > 2.5e-6 per tau changes by more over 2000 tau.
SETTLED_RTOL = 5e-3


class Table(NamedTuple):
    """Equal-length columns, each under a header naming the quantity and its unit."""

    headers: tuple[str, ...]
    columns: tuple[np.ndarray, ...]

    def column(self, header: str) -> np.ndarray:
        """The column under ``header``.

        Raises:
            KeyError: if no column has that header.
        """
        try:
            return self.columns[self.headers.index(header)]
        except ValueError:
            msg = f"no column {header!r} (columns: {', '.join(self.headers)})"
            raise KeyError(msg) from None

    def write_csv(self, path: str | Path) -> Path:
        """Write a header row and one row per entry; floats with 12 significant digits."""
        out = Path(path)
        with out.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(self.headers)
            for row in zip(*self.columns):
                w.writerow([_cell(v) for v in row])
        return out


def _cell(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return "nan" if math.isnan(v) else f"{float(v):.12g}"
    return str(v)


def _table(pairs: Sequence[tuple[str, Sequence[Any] | np.ndarray]]) -> Table:
    return Table(tuple(h for h, _ in pairs), tuple(np.asarray(c) for _, c in pairs))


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
        u_best, q_best = grid_then_golden_max(lambda q, b=b: _first_u(_tuned(p, q, b)), *q_range,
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
                               tuple(initial))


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


# --- plots -----------------------------------------------------------------------------

def _beta2_label(b: float) -> str:
    return f"$\\beta_2$ = {b:g}"


def _break_at_jumps(x: np.ndarray, y: np.ndarray, *, jump: float = 0.5
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Insert NaN where y jumps by more than ``jump``, so a drop is not drawn as a line."""
    cut = np.nonzero(np.abs(np.diff(y)) > jump)[0] + 1
    return np.insert(x.astype(float), cut, np.nan), np.insert(y.astype(float), cut, np.nan)


def plot_critical_wind_vs_tuning(data: TuningBranches, *, u_top: float = 16.0):
    """Figure 2(a): U(Q) branches as dots, the first instability as a line per beta2."""
    with plotting.style():
        fig, (ax,) = plotting.figure(height=5.2)
        bcol = data.branches.column(BETA2)
        fcol = data.first.column(BETA2)
        for i, b in enumerate(data.beta2s):
            c = plotting.COLORS[i % len(plotting.COLORS)]
            m = bcol == b
            ax.plot(data.branches.column(Q)[m], data.branches.column(U)[m], ".", ms=2.2,
                    color=c, alpha=0.5)
            f = fcol == b
            ax.plot(*_break_at_jumps(data.first.column(Q)[f],
                                     data.first.column("U_first (dimensionless wind)")[f]),
                    "-", color=c, label=_beta2_label(b))
        ax.plot([], [], ".", color="0.4", ms=5,
                label="every boundary branch, (3.27) at the roots of (3.28)")
        ax.plot([PAPER_OPTIMUM["q"]], [PAPER_OPTIMUM["u"]], "k*", ms=11,
                label="paper's optimum U = 8.375 (Q = 1.021, $\\beta_2$ = 0.028)")
        ax.set_xlabel("absorber tuning Q = $\\Omega_2/\\Omega_1$")
        ax.set_ylabel("critical wind U (1 = onset without absorber)")
        ax.set_ylim(0.0, u_top)
        ax.set_xlim(float(data.first.column(Q).min()), float(data.first.column(Q).max()))
        ax.set_title("Fig. 2(a): critical wind U vs absorber tuning Q (linear analysis)\n"
                     "lines: first instability; dots: every boundary branch\n"
                     "($\\eta_3$ = 0.33, $\\beta_1$ = 1.285, $\\epsilon$ = 1.33e-3, "
                     "$c_1$ = -3)", fontsize=10)
        ax.legend(loc="upper left", ncols=2)
    return fig


def plot_optimum_projection(data: OptimumProjection):
    """Figure 2(b): best first instability against beta2, and the tuning that gives it."""
    with plotting.style():
        fig, (ax, axq) = plotting.figure(2, 1, height=6.0, sharex=True, height_ratios=(2.2, 1))
        b = data.curve.column(BETA2)
        ax.plot(b, data.curve.column("U_first_max (dimensionless wind)"), "-o", ms=3,
                color=plotting.COLORS[0], label="max over Q of the first instability")
        o = data.optimum
        ax.plot([o.beta2], [o.u], "D", color=plotting.COLORS[1], ms=8,
                label=f"optimum here: U = {o.u:.3f} at $\\beta_2$ = {o.beta2:.4f}, "
                      f"Q = {o.q:.4f}, $\\Omega$ = {o.omega:.3f}")
        ax.plot([PAPER_OPTIMUM["beta2"]], [PAPER_OPTIMUM["u"]], "k*", ms=12,
                label="paper: U = 8.375 at $\\beta_2$ = 0.028, Q = 1.021, $\\Omega$ = 1.029 "
                      f"(here: {data.paper_point.u:.3f})")
        ax.set_ylabel("highest first instability U")
        ax.set_title("Fig. 2(b): projection of Fig. 2(a) on the ($\\beta_2$, U) plane")
        ax.legend(loc="lower center")
        axq.plot(b, data.curve.column("Q_best (absorber tuning)"), "-o", ms=3,
                 color=plotting.COLORS[2])
        axq.set_ylabel("best tuning Q")
        axq.set_xlabel("absorber damping $\\beta_2$")
    return fig


def plot_periodic_frequencies(data: Table, *, beta2: float, marks: Sequence[Boundary],
                              q_mark: float):
    """Figure 3(a): Omega^2 of the periodic solutions against Q, the Q = ``q_mark`` roots marked."""
    with plotting.style():
        fig, (ax,) = plotting.figure(height=5.0)
        d = data.column(DIRECTION)
        q, s = data.column(Q), data.column(OMEGA_SQ)
        ax.plot(q[d > 0], s[d > 0], ".", ms=2.0, color=plotting.COLORS[1],
                label="destabilizing crossing (U rising)")
        ax.plot(q[d < 0], s[d < 0], ".", ms=2.0, color=plotting.COLORS[0],
                label="restabilizing crossing (U rising)")
        ax.axvline(q_mark, color="0.3", ls="--", lw=1.0)
        for i, m in enumerate(marks):
            ax.plot([q_mark], [m.omega_sq], "ko", ms=5, mfc="none")
            paper = PAPER_OMEGA_SQ_Q1022[i] if i < len(PAPER_OMEGA_SQ_Q1022) else None
            label = f"$\\Omega_{i + 1}^2$ = {m.omega_sq:.4f}" + (
                f" (paper {paper:g})" if paper is not None else "") + f", U = {m.u:.3f}"
            ax.annotate(label, (q_mark, m.omega_sq),
                        xytext=(8, -10 if i == 0 else -3), textcoords="offset points", fontsize=8)
        ax.set_xlabel("absorber tuning Q")
        ax.set_ylabel("$\\Omega^2$ of the periodic solution (3.28)")
        qs, counts = np.unique(q, return_counts=True)
        three = qs[counts >= 3]
        where = (f"three roots (three boundaries) for {three.min():.4f} <= Q <= "
                 f"{three.max():.4f}" if three.size else "no Q with three roots")
        ax.set_title(f"Fig. 3(a): squared frequency $\\Omega^2$ of the periodic solutions "
                     f"of (3.21)-(3.22), $\\beta_2$ = {beta2:g}\n{where}; "
                     f"circles: Q = {q_mark:g}")
        ax.legend(loc="upper left")
    return fig


def plot_stability_diagram(data: StabilityDiagram):
    """Figure 3(b): max Re(lambda) against U, unstable intervals shaded, U1..U3 marked."""
    u, sig = data.curve.column(U), data.curve.column(SIGMA)
    with plotting.style():
        fig, (ax, axz) = plotting.figure(2, 1, height=6.4, height_ratios=(1, 1.2))
        lo = min((b.u for b in data.boundaries), default=float(u[0])) - 0.6
        hi = max((b.u for b in data.boundaries), default=float(u[-1])) + 0.6
        for a, panel in ((ax, "full"), (axz, "zoom")):
            a.plot(u, sig, color="k", lw=1.4, label="max Re $\\lambda$ of the linearization")
            a.axhline(0.0, color="0.3", lw=0.8)
            for i, (x0, x1) in enumerate(data.intervals.unstable):
                a.axvspan(x0, min(x1, float(u[-1])), color=plotting.COLORS[1], alpha=0.15,
                          label="unstable" if i == 0 else None)
            for i, (x0, x1) in enumerate(data.intervals.stable):
                a.axvspan(x0, x1, color=plotting.COLORS[2], alpha=0.12,
                          label="stable" if i == 0 else None)
            for i, b in enumerate(data.boundaries):
                a.axvline(b.u, color="0.2", ls=":", lw=1.0)
                if panel == "zoom":
                    a.annotate(f"U$_{i + 1}$ = {b.u:.3f}", (b.u, 0.0), xytext=(3, 6),
                               textcoords="offset points", fontsize=8.5)
            a.set_ylabel("max Re $\\lambda$ (per $\\tau$)")
        axz.set_xlim(lo, hi)
        m = (u >= lo) & (u <= hi)
        top = float(np.max(np.abs(sig[m])))
        axz.set_ylim(-0.25 * top, 0.25 * top)
        axz.set_xlabel("wind U")
        ax.set_xlim(float(u[0]), float(u[-1]))
        ax.set_xlabel("wind U")
        ax.legend(loc="upper left")
        paper = ", ".join(f"{x:g}" for x in PAPER_BOUNDARIES_Q1022)
        ax.set_title(f"Fig. 3(b): stability of the trivial solution, "
                     f"($\\beta_2$, Q) = ({data.beta2:g}, {data.q:g})")
        axz.set_title(f"zoom on the boundaries (paper: U$_1$, U$_2$, U$_3$ = {paper})",
                      fontsize=9.5)
    return fig


def plot_amplitude_ratios(data: Table, *, qs: Sequence[float], beta2: float):
    """Figure 4: A/A0 against U, one line per Q."""
    u = data.column(U)
    with plotting.style():
        fig, (ax,) = plotting.figure(height=4.8)
        for i, q in enumerate(qs):
            ax.plot(u, data.column(ratio_header(q)), color=plotting.sequential(i, len(qs)),
                    label=f"Q = {q:g}")
        ax.set_xlabel("wind U")
        ax.set_ylabel("amplitude ratio A/A$_0$, (3.45)")
        ax.set_ylim(0.0, 1.02)
        ax.set_xlim(float(u[0]), float(u[-1]))
        ax.set_title(f"Fig. 4: asymptotic amplitude suppression A/A$_0$, $\\beta_2$ = {beta2:g}"
                     "\n(each curve starts at its asymptotic critical wind)")
        ax.legend(loc="lower right")
    return fig


def amplitude_at(theory: Table, u: float) -> float:
    """(3.43) of a Figure 5 theory table at wind ``u``, interpolated linearly."""
    return float(np.interp(u, theory.column(U),
                           theory.column("A with absorber (3.43) (psi amplitude)")))


def plot_amplitude_comparison(data: AmplitudeComparison, *, q: float, beta2: float,
                              branches: BranchSet | None = None):
    """Figure 5: asymptotic A and A0 against U with the simulated steady amplitudes, and
    the continued limit cycles (stable solid, unstable dashed) when ``branches`` is given."""
    th, sim = data.theory, data.simulation
    u = th.column(U)
    a0 = th.column("A0 without absorber (3.44) (psi amplitude)")
    full = next(o for o in data.onsets if o.variant == "full")
    with plotting.style():
        fig, (ax,) = plotting.figure(height=6.2)
        ax.plot(u, a0, color=plotting.COLORS[0], label="A$_0$ without absorber, asymptotic (3.44)")
        ax.plot(u, th.column("A with absorber (3.43) (psi amplitude)"),
                color=plotting.COLORS[1], label="A with absorber, asymptotic (3.43)")
        us = sim.column(U)
        for tag, color, marker, name in (
                ("no absorber", plotting.COLORS[0], "s", "simulated, no absorber"),
                ("full", plotting.COLORS[1], "o", "simulated, with absorber (full model)")):
            a = sim.column(f"A {tag} (psi amplitude, last window)")
            st = sim.column(f"state {tag}")
            ok, dec = st == "galloping", st == "decayed"
            other = ~(ok | dec)
            if np.any(ok):
                ax.plot(us[ok], a[ok], marker, color=color, mfc="none", ms=5.5,
                        label=f"{name}: settled cycle")
            if np.any(dec):
                ax.plot(us[dec], np.zeros(int(dec.sum())), marker, color=color, ms=4.0,
                        alpha=0.6, label=f"{name}: decayed to rest (drawn at 0)")
            if np.any(other):
                ax.plot(us[other], np.nan_to_num(a[other]), "x", color=color, ms=6,
                        label=f"{name}: not settled (amplitude still changing)")
        if branches is not None:
            draw_branches(ax, branches, color=plotting.COLORS[2],
                          label="with absorber, continued cycles")
        ymax = 1.08 * float(np.nanmax(np.r_[a0, 0.5]))
        for x, color, ls, text, side in (
                (1.0, plotting.COLORS[0], ":", "U = 1: onset without absorber", -1),
                (full.linear_u, "0.25", "--", f"linear first instability U = {full.linear_u:.3f}",
                 -1),
                (full.asymptotic_u, plotting.COLORS[1], ":",
                 f"asymptotic critical U = {full.asymptotic_u:.2f}", -1)):
            ax.axvline(x, color=color, ls=ls, lw=1.1)
            ax.text(x + side * 0.07, 0.36 * ymax, text, rotation=90, fontsize=8,
                    ha="right" if side < 0 else "left", va="center", color=color)
        a_full = sim.column("A full (psi amplitude, last window)")
        top_u = float(us[-1])
        ratio = float(a_full[-1] / amplitude_at(th, top_u))
        if full.u_galloping is not None:
            quiet = "none" if full.u_quiet is None else f"{full.u_quiet:g}"
            ax.text(6.0, 0.015 * ymax,
                    f"simulated onset: at rest at U = {quiet},\n"
                    f"galloping from U = {full.u_galloping:g}: far below\n"
                    f"the asymptotic {full.asymptotic_u:.2f}, which misses\n"
                    "the first instability of the linear analysis;\n"
                    f"at U = {top_u:g} the simulated amplitude is {ratio:.1f} x (3.43)",
                    fontsize=8, va="bottom",
                    bbox={"boxstyle": "round", "fc": "white", "ec": "0.6", "alpha": 0.9})
        ax.set_ylim(-0.02, ymax)
        ax.set_xlim(0.0, float(u[-1]))
        ax.set_xlabel("wind U (1 = galloping onset without absorber)")
        ax.set_ylabel("steady amplitude of $\\psi$ (scaled)")
        ax.set_title(f"Fig. 5: amplitude with and without absorber, Q = {q:g}, "
                     f"$\\beta_2$ = {beta2:g}\nrig simulations: {data.duration:g} $\\tau$ "
                     f"at constant U from $\\psi$ = {data.initial[0]:g}, amplitude over the "
                     f"last {data.window:g} $\\tau$")
        fig.legend(loc="outside lower center", ncols=2, fontsize=7.8)
    return fig


def plot_stability_maps(data: StabilityMaps):
    """The (Q, U) maps side by side, one panel per case."""
    n = len(data.cases)
    fig, axes = plotting.figure(1, n, width=6.4 * n, height=5.8)
    with plotting.style():
        for ax, c in zip(axes, data.cases):
            draw_stability_map(ax, c.map)
            ax.set_title(f"(Q, U) stability map, $\\beta_2$ = {c.map.hopf.beta2:g}, "
                         f"$\\eta_7$ = {c.eta7:.4g}")
    return fig


# --- everything at once ----------------------------------------------------------------

class FiguresReport(NamedTuple):
    """What :func:`write_figures` wrote, and the key numbers of ``figures.json``."""

    files: tuple[Path, ...]
    summary: dict[str, Any]
    wall_seconds: float


def _boundary(b: Boundary) -> dict[str, Any]:
    return {"u": b.u, "omega": b.omega, "omega_sq": b.omega_sq, "direction": b.direction}


def _json_number(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def _sim_vs_asymptotic(p: ModelParameters, sim: Table) -> dict[str, Any]:
    """Simulated against asymptotic amplitudes: the highest wind, and the worst A0 match."""
    u = sim.column(U)
    a_full = sim.column("A full (psi amplitude, last window)")
    a_none = sim.column("A no absorber (psi amplitude, last window)")
    ok = (sim.column("state no absorber") == "galloping") & (u > 1.0)
    dev = np.abs(a_none[ok] / np.asarray(amplitude_no_absorber(p, u[ok])) - 1.0)
    top = float(u[-1])
    return {"u": top, "simulated_full": _json_number(float(a_full[-1])),
            "asymptotic_3_43": _json_number(float(amplitude(p, top))),
            "simulated_no_absorber": _json_number(float(a_none[-1])),
            "asymptotic_3_44": _json_number(float(amplitude_no_absorber(p, top))),
            "no_absorber_max_relative_deviation_from_3_44":
                _json_number(float(dev.max())) if dev.size else None}


def write_figures(out: str | Path, *, params: ModelParameters | None = None,
                  settings: FigureSettings | None = None) -> FiguresReport:
    """Compute, write and plot Figures 2(a)-5 into the directory ``out`` (created if needed).

    ``params`` defaults to the ``paper`` preset; Q and beta2 are set per figure as in the
    paper (Figures 3-5 use beta2 = 0.028; Figure 3 Q = 1.022; Figure 5 Q = 1).

    Raises:
        ParameterError: if ``out`` exists and is not a directory.
    """
    start = time.perf_counter()
    s = settings or FigureSettings()
    base = params or preset("paper")
    root = Path(out)
    if root.exists() and not root.is_dir():
        msg = f"figures output {str(root)!r} exists and is not a directory"
        raise ParameterError(msg)
    root.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    q_grid = _grid(*s.q_range, s.q_step)
    paper_b2 = PAPER_OPTIMUM["beta2"]

    fig2a = critical_wind_vs_tuning(base, beta2s=s.beta2s, q_grid=q_grid)
    files += [fig2a.branches.write_csv(root / "fig2a_branches.csv"),
              fig2a.first.write_csv(root / "fig2a_first_instability.csv"),
              plotting.save(plot_critical_wind_vs_tuning(fig2a), root / "fig2a.png")]

    fig2b = optimum_projection(base, beta2_grid=_grid(*s.beta2_range, s.beta2_step),
                               q_range=s.q_range, n_q=s.n_q_coarse)
    files += [fig2b.curve.write_csv(root / "fig2b.csv"),
              plotting.save(plot_optimum_projection(fig2b), root / "fig2b.png")]

    q3 = 1.022
    p3 = _tuned(base, q3, paper_b2)
    fig3a = periodic_frequencies(_tuned(base, 1.0, paper_b2), q_grid=q_grid)
    fig3b = stability_diagram(p3)
    files += [fig3a.write_csv(root / "fig3a.csv"),
              plotting.save(plot_periodic_frequencies(
                  fig3a, beta2=paper_b2, marks=fig3b.harmonic_balance, q_mark=q3),
                  root / "fig3a.png")]
    bounds = _table([
        ("route", ["eigenvalues"] * len(fig3b.boundaries)
         + ["harmonic balance"] * len(fig3b.harmonic_balance)),
        (U, [b.u for b in (*fig3b.boundaries, *fig3b.harmonic_balance)]),
        (OMEGA, [b.omega for b in (*fig3b.boundaries, *fig3b.harmonic_balance)]),
        (OMEGA_SQ, [b.omega_sq for b in (*fig3b.boundaries, *fig3b.harmonic_balance)]),
        ("direction", [b.direction for b in (*fig3b.boundaries, *fig3b.harmonic_balance)])])
    files += [fig3b.curve.write_csv(root / "fig3b.csv"),
              bounds.write_csv(root / "fig3b_boundaries.csv"),
              plotting.save(plot_stability_diagram(fig3b), root / "fig3b.png")]

    p45 = _tuned(base, 1.0, paper_b2)
    u4 = _with_onsets(np.round(np.linspace(1.0, 40.0, 1561), 10)[1:],
                      [critical_u(_tuned(base, q, paper_b2)) for q in s.ratio_qs])
    fig4 = amplitude_ratios(p45, qs=s.ratio_qs, u_grid=u4)
    files += [fig4.write_csv(root / "fig4.csv"),
              plotting.save(plot_amplitude_ratios(fig4, qs=s.ratio_qs, beta2=paper_b2),
                            root / "fig4.png")]

    u5 = _with_onsets(np.round(np.linspace(0.0, 12.0, 1201), 10)[1:],
                      [1.0, critical_u(p45)])
    # The continued limit cycles: Figure 5's case, and Q = 1.022 with the preset's eta7
    # and with eta7 = 0 (the paper gives none): no hysteresis against a fold near 6.72.
    cycle_cases = {"q1": (p45, (0.5, 12.0)), "q1022": (p3, (3.0, 10.0)),
                   "q1022_eta7_0": (dataclasses.replace(p3, eta7=0.0), (3.0, 10.0))}
    cycles = {key: limit_cycle_branches(pk, u_range=rng)
              for key, (pk, rng) in cycle_cases.items()}
    for key, bs in cycles.items():
        files.append(save_bifurcation_diagram(bs, cycle_cases[key][0],
                                              root / f"bifurcation_{key}.png"))
    maps = stability_maps((("preset", p3), ("eta7_0", cycle_cases["q1022_eta7_0"][0])),
                          n_q=s.map_n_q, n_u=s.map_n_u, refine_ends=s.map_refine_ends)
    files += [maps.curves.write_csv(root / "map_curves.csv"),
              maps.safe_wind.write_csv(root / "map_safe_wind.csv"),
              plotting.save(plot_stability_maps(maps), root / "stability_map.png")]
    fig5 = amplitude_comparison(p45, u_grid=u5, winds=s.sim_winds, duration=s.duration,
                                window=s.window, initial=s.initial)
    files += [fig5.theory.write_csv(root / "fig5_asymptotic.csv"),
              fig5.simulation.write_csv(root / "fig5_simulation.csv"),
              plotting.save(plot_amplitude_comparison(fig5, q=1.0, beta2=paper_b2,
                                                      branches=cycles["q1"]),
                            root / "fig5.png")]

    o = fig2b.optimum
    summary: dict[str, Any] = {
        "params": base.to_dict(),
        "optimum": {"u": o.u, "q": o.q, "beta2": o.beta2, "omega": o.omega,
                    "omega_sq": o.omega_sq},
        "paper_optimum": PAPER_OPTIMUM,
        "paper_point": {"q": PAPER_OPTIMUM["q"], "beta2": paper_b2,
                        "u_first": fig2b.paper_point.u, "omega": fig2b.paper_point.omega,
                        "paper_u": PAPER_OPTIMUM["u"], "paper_omega": PAPER_OPTIMUM["omega"]},
        "boundaries_q1022": {
            "q": q3, "beta2": paper_b2,
            "eigenvalues": [_boundary(b) for b in fig3b.boundaries],
            "harmonic_balance": [_boundary(b) for b in fig3b.harmonic_balance],
            "paper_u": list(PAPER_BOUNDARIES_Q1022),
            "paper_omega_sq_labels": list(PAPER_OMEGA_SQ_Q1022),
            "stable": [[a, _json_number(b)] for a, b in fig3b.intervals.stable],
            "unstable": [[a, _json_number(b)] for a, b in fig3b.intervals.unstable]},
        "q1": {
            "q": 1.0, "beta2": paper_b2,
            "first_instability": next(x for x in fig5.onsets if x.variant == "full").linear_u,
            "asymptotic_critical_u": critical_u(p45),
            "paper_asymptotic_critical_u": PAPER_ASYMPTOTIC_U_Q1,
            "simulated_onset": {
                x.variant: {"u_last_at_rest": x.u_quiet, "u_first_galloping": x.u_galloping,
                            "linear_first_instability": x.linear_u,
                            "asymptotic_critical_u": x.asymptotic_u}
                for x in fig5.onsets},
            "simulation": {"duration_tau": s.duration, "window_tau": s.window,
                           "initial": list(s.initial), "winds": list(s.sim_winds)},
            "simulated_vs_asymptotic": _sim_vs_asymptotic(p45, fig5.simulation)},
        "limit_cycles": {key: {"q": cycle_cases[key][0].q, "eta7": cycle_cases[key][0].eta7,
                               "safe_wind": bs.safe_wind, "hopf_u": list(bs.hopf_u),
                               "folds": [f.u for f in bs.folds()]}
                         for key, bs in cycles.items()},
        "stability_map": {"beta2": paper_b2, "q_range": list(MAP_Q_RANGE),
                          "u_range": list(MAP_U_RANGE), "n_q": s.map_n_q, "n_u": s.map_n_u,
                          "refine_ends": s.map_refine_ends,
                          "cases": {c.key: map_summary(c) for c in maps.cases}},
    }
    wall = time.perf_counter() - start
    summary["wall_seconds"] = wall
    path = root / "figures.json"
    path.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    files.append(path)
    return FiguresReport(tuple(files), summary, wall)
