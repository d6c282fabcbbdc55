"""The paper's Figures 2(a), 2(b), 3(a), 3(b), 4 and 5, regenerated from the theory and the rig.

Each figure has a data function (:mod:`seesaw_ros.report.figure_data`), which returns
:class:`~seesaw_ros.report.tables.Table` records (numpy columns with headers that name
quantity and unit) and never touches matplotlib, and a plot function
(:mod:`seesaw_ros.report.figure_plots`), which takes those records and returns a figure.
:func:`write_figures`, here, runs them all and writes one CSV per table, one PNG (or PDF,
SVG) per figure and ``figures.json`` with the key numbers next to the paper's. Every name
of those modules can still be imported from this one.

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

import dataclasses
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from seesaw_ros.errors import ParameterError
from seesaw_ros.model.parameters import ModelParameters, preset
from seesaw_ros.progress import Report, silent
from seesaw_ros.report import plotting
from seesaw_ros.report.bifurcation_plots import bifurcation_figure
from seesaw_ros.report.figure_data import (
    DECAYED,
    FOLD_AMPLITUDE,
    MAP_Q_RANGE,
    MAP_U_RANGE,
    PAPER_ASYMPTOTIC_U_Q1,
    PAPER_BOUNDARIES_Q1022,
    PAPER_OMEGA_SQ_Q1022,
    PAPER_OPTIMUM,
    QUICK,
    SAFE_WIND,
    SETTLED_RTOL,
    AmplitudeComparison,
    FigureSettings,
    MapCase,
    Onset,
    OptimumProjection,
    StabilityDiagram,
    StabilityMaps,
    TuningBranches,
    _grid,
    _tuned,
    _with_onsets,
    amplitude_comparison,
    amplitude_ratios,
    critical_wind_vs_tuning,
    map_summary,
    onset_evidence,
    optimum_projection,
    periodic_frequencies,
    ratio_header,
    simulated_amplitudes,
    stability_diagram,
    stability_maps,
)
from seesaw_ros.report.figure_plots import (
    amplitude_at,
    plot_amplitude_comparison,
    plot_amplitude_ratios,
    plot_critical_wind_vs_tuning,
    plot_optimum_projection,
    plot_periodic_frequencies,
    plot_stability_diagram,
    plot_stability_maps,
)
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
    critical_u,
)
from seesaw_ros.theory.continuation import limit_cycle_branches
from seesaw_ros.theory.linear import (
    Boundary,
)


class FiguresReport(NamedTuple):
    """What :func:`write_figures` wrote, and the key numbers of ``figures.json``."""

    files: tuple[Path, ...]
    summary: dict[str, Any]
    wall_seconds: float


def _boundary(b: Boundary) -> dict[str, Any]:
    return {"u": b.u, "omega": b.omega, "omega_sq": b.omega_sq, "direction": b.direction}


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


#: Stages :func:`write_figures` reports to its ``progress`` callable.
FIGURE_STAGES = 10


def write_figures(out: str | Path, *, params: ModelParameters | None = None,
                  settings: FigureSettings | None = None,
                  progress: Report = silent,
                  formats: Sequence[str] = ("png",)) -> FiguresReport:
    """Compute, write and plot Figures 2(a)-5 into the directory ``out`` (created if needed).

    ``params`` defaults to the ``paper`` preset; Q and beta2 are set per figure as in the
    paper (Figures 3-5 use beta2 = 0.028; Figure 3 Q = 1.022; Figure 5 Q = 1).
    ``progress`` is called with the name of each of the :data:`FIGURE_STAGES` stages;
    each figure is written once per format of ``formats`` (png, pdf, svg).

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

    def draw(fig: Any, name: str) -> list[Path]:
        with plotting.style():
            return plotting.save_all(fig, root / name, formats)

    q_grid = _grid(*s.q_range, s.q_step)
    paper_b2 = PAPER_OPTIMUM["beta2"]

    progress("Fig. 2(a): critical wind vs tuning")
    fig2a = critical_wind_vs_tuning(base, beta2s=s.beta2s, q_grid=q_grid)
    files += [fig2a.branches.write_csv(root / "fig2a_branches.csv"),
              fig2a.first.write_csv(root / "fig2a_first_instability.csv"),
              *draw(plot_critical_wind_vs_tuning(fig2a), "fig2a")]

    progress("Fig. 2(b): optimum projection")
    fig2b = optimum_projection(base, beta2_grid=_grid(*s.beta2_range, s.beta2_step),
                               q_range=s.q_range, n_q=s.n_q_coarse)
    files += [fig2b.curve.write_csv(root / "fig2b.csv"),
              *draw(plot_optimum_projection(fig2b), "fig2b")]

    progress("Fig. 3: frequencies and stability diagram")
    q3 = 1.022
    p3 = _tuned(base, q3, paper_b2)
    fig3a = periodic_frequencies(_tuned(base, 1.0, paper_b2), q_grid=q_grid)
    fig3b = stability_diagram(p3)
    files += [fig3a.write_csv(root / "fig3a.csv"),
              *draw(plot_periodic_frequencies(
                  fig3a, beta2=paper_b2, marks=fig3b.harmonic_balance, q_mark=q3), "fig3a")]
    bounds = _table([
        ("route", ["eigenvalues"] * len(fig3b.boundaries)
         + ["harmonic balance"] * len(fig3b.harmonic_balance)),
        (U, [b.u for b in (*fig3b.boundaries, *fig3b.harmonic_balance)]),
        (OMEGA, [b.omega for b in (*fig3b.boundaries, *fig3b.harmonic_balance)]),
        (OMEGA_SQ, [b.omega_sq for b in (*fig3b.boundaries, *fig3b.harmonic_balance)]),
        ("direction", [b.direction for b in (*fig3b.boundaries, *fig3b.harmonic_balance)])])
    files += [fig3b.curve.write_csv(root / "fig3b.csv"),
              bounds.write_csv(root / "fig3b_boundaries.csv"),
              *draw(plot_stability_diagram(fig3b), "fig3b")]

    progress("Fig. 4: amplitude ratios")
    p45 = _tuned(base, 1.0, paper_b2)
    u4 = _with_onsets(np.round(np.linspace(1.0, 40.0, 1561), 10)[1:],
                      [critical_u(_tuned(base, q, paper_b2)) for q in s.ratio_qs])
    fig4 = amplitude_ratios(p45, qs=s.ratio_qs, u_grid=u4)
    files += [fig4.write_csv(root / "fig4.csv"),
              *draw(plot_amplitude_ratios(fig4, qs=s.ratio_qs, beta2=paper_b2), "fig4")]

    u5 = _with_onsets(np.round(np.linspace(0.0, 12.0, 1201), 10)[1:],
                      [1.0, critical_u(p45)])
    # The continued limit cycles: Figure 5's case, and Q = 1.022 with the preset's eta7
    # and with eta7 = 0 (the paper gives none): no hysteresis against a fold near 6.72.
    cycle_cases = {"q1": (p45, (0.5, 12.0)), "q1022": (p3, (3.0, 10.0)),
                   "q1022_eta7_0": (dataclasses.replace(p3, eta7=0.0), (3.0, 10.0))}
    cycles = {}
    for key, (pk, rng) in cycle_cases.items():
        progress(f"limit cycles {key}")
        cycles[key] = limit_cycle_branches(pk, u_range=rng)
    for key, bs in cycles.items():
        files += draw(bifurcation_figure(bs, cycle_cases[key][0]), f"bifurcation_{key}")
    progress("(Q, U) stability maps")
    maps = stability_maps((("preset", p3), ("eta7_0", cycle_cases["q1022_eta7_0"][0])),
                          n_q=s.map_n_q, n_u=s.map_n_u, refine_ends=s.map_refine_ends)
    files += [maps.curves.write_csv(root / "map_curves.csv"),
              maps.safe_wind.write_csv(root / "map_safe_wind.csv"),
              *draw(plot_stability_maps(maps), "stability_map")]
    progress(f"Fig. 5: {2 * len(s.sim_winds)} simulations")
    fig5 = amplitude_comparison(p45, u_grid=u5, winds=s.sim_winds, duration=s.duration,
                                window=s.window, initial=s.initial)
    files += [fig5.theory.write_csv(root / "fig5_asymptotic.csv"),
              fig5.simulation.write_csv(root / "fig5_simulation.csv"),
              *draw(plot_amplitude_comparison(fig5, q=1.0, beta2=paper_b2,
                                                      branches=cycles["q1"]), "fig5")]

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
    progress("figures.json")
    wall = time.perf_counter() - start
    summary["wall_seconds"] = wall
    path = root / "figures.json"
    path.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    files.append(path)
    return FiguresReport(tuple(files), summary, wall)


#: This module's own names and those of the modules it was split into (existing callers
#: import them from here).
__all__ = [
    "BETA2",
    "DECAYED",
    "DIRECTION",
    "FIGURE_STAGES",
    "FOLD_AMPLITUDE",
    "MAP_Q_RANGE",
    "MAP_U_RANGE",
    "OMEGA",
    "OMEGA_SQ",
    "PAPER_ASYMPTOTIC_U_Q1",
    "PAPER_BOUNDARIES_Q1022",
    "PAPER_OMEGA_SQ_Q1022",
    "PAPER_OPTIMUM",
    "QUICK",
    "SAFE_WIND",
    "SETTLED_RTOL",
    "SIGMA",
    "AmplitudeComparison",
    "FigureSettings",
    "FiguresReport",
    "MapCase",
    "Onset",
    "OptimumProjection",
    "Q",
    "StabilityDiagram",
    "StabilityMaps",
    "Table",
    "TuningBranches",
    "U",
    "amplitude_at",
    "amplitude_comparison",
    "amplitude_ratios",
    "critical_wind_vs_tuning",
    "map_summary",
    "onset_evidence",
    "optimum_projection",
    "periodic_frequencies",
    "plot_amplitude_comparison",
    "plot_amplitude_ratios",
    "plot_critical_wind_vs_tuning",
    "plot_optimum_projection",
    "plot_periodic_frequencies",
    "plot_stability_diagram",
    "plot_stability_maps",
    "ratio_header",
    "simulated_amplitudes",
    "stability_diagram",
    "stability_maps",
    "write_figures",
]
