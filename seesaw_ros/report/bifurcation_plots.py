"""Bifurcation diagram of the continued branches: amplitude of psi against U.

The trivial state is drawn on the axis (solid where stable, dashed where unstable), each
branch of cycles solid where stable and dashed where unstable, and the special points
marked: Hopf points (circles), folds of cycles (squares), period doublings (triangles)
and torus points (diamonds). :func:`draw_branches` draws onto given axes, so that other
figures (measured amplitudes, Figure 5) can overlay the same curves.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.report.plotting import COLORS, figure, save, style
from seesaw_ros.theory.continuation import Branch, BranchSet, branch_nodes
from seesaw_ros.theory.linear import stability_intervals

MARKERS = {"hopf": ("o", "Hopf point"), "fold": ("s", "fold of cycles"),
           "period_doubling": ("^", "period doubling"), "torus": ("D", "torus (Neimark-Sacker)")}


def stability_runs(branch: Branch) -> list[tuple[bool, list[float], list[float]]]:
    """(stable, U values, amplitudes) of each run of equal stability along the branch; a
    special point ends one run and starts the next, so the curve is unbroken."""
    runs: list[tuple[bool, list[float], list[float]]] = []
    joint: tuple[float, float] | None = None
    for u, a, stable in branch_nodes(branch):
        if stable is None:
            if runs:
                runs[-1][1].append(u)
                runs[-1][2].append(a)
            joint = (u, a)
            continue
        if not runs or runs[-1][0] != stable:
            start = joint or ((runs[-1][1][-1], runs[-1][2][-1]) if runs else None)
            runs.append((stable, [] if start is None else [start[0]],
                         [] if start is None else [start[1]]))
        joint = None  # a special point without a change of stability continues its run
        runs[-1][1].append(u)
        runs[-1][2].append(a)
    return runs


def draw_branches(ax: Axes, branches: BranchSet, *, params: ModelParameters | None = None,
                  color: str = COLORS[0], label: str | None = "cycles",
                  markers: bool = True) -> None:
    """Draw the branches (and, given ``params``, the trivial state) onto ``ax``."""
    with style():
        if params is not None:
            lo, hi = branches.u_range
            inter = stability_intervals(params, u_max=hi, u_lo=max(lo, 1e-3),
                                        variant=branches.variant)
            for stable, spans in ((True, inter.stable), (False, inter.unstable)):
                for i, (a, b) in enumerate(spans):
                    ax.plot([max(a, lo), min(b, hi)], [0.0, 0.0], color="0.25",
                            linestyle="-" if stable else "--", lw=1.2,
                            label=None if i else f"trivial, {'stable' if stable else 'unstable'}")
        seen: set[str] = set()
        for branch in branches.branches:
            for stable, us, amps in stability_runs(branch):
                name = None
                if label is not None:
                    name = f"{label}, {'stable' if stable else 'unstable'}"
                    name = None if name in seen else name
                    seen.add(name or "")
                ax.plot(us, amps, color=color, linestyle="-" if stable else "--", label=name)
        if markers:
            done: set[str] = set()
            for branch in branches.branches:
                for s in branch.special:
                    m, text = MARKERS[s.type]
                    ax.plot([s.u], [s.amplitude], linestyle="none", marker=m, ms=6,
                            mfc="white", mec="black", zorder=5,
                            label=None if s.type in done else text)
                    done.add(s.type)
        ax.set_xlabel("wind speed U")
        ax.set_ylabel("amplitude of psi, (max - min)/2")


def bifurcation_figure(branches: BranchSet, params: ModelParameters, *,
                       title: str | None = None) -> Figure:
    """The bifurcation diagram of ``branches`` with the trivial state of ``params``."""
    fig, (ax,) = figure()
    draw_branches(ax, branches, params=params)
    with style():
        lo, hi = branches.u_range
        ax.set_xlim(lo, hi)
        ax.set_ylim(bottom=-0.02)
        if branches.safe_wind is not None:
            ax.axvline(branches.safe_wind, color=COLORS[1], lw=0.8, linestyle=":",
                       label=f"safe wind {branches.safe_wind:.4f}")
        ax.set_title(title or (f"limit cycles ({branches.variant}): Q = {params.q:g}, "
                               f"beta2 = {params.beta2:g}, eta7 = {params.eta7:.4g}"))
        ax.legend(loc="upper left")
    return fig


def save_bifurcation_diagram(branches: BranchSet, params: ModelParameters, path: str | Path,
                             *, title: str | None = None) -> Path:
    """Write the bifurcation diagram as a PNG to ``path``; return the path."""
    return save(bifurcation_figure(branches, params, title=title), path)
