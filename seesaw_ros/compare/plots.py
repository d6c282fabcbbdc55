"""Figures of a comparison (PNG, and PDF or SVG): amplitude, growth rate and boundaries
against U.

Matplotlib with the Agg backend, figures created and closed here (no pyplot state
leaks). Several runs share one figure, one colour per run. Units: U is the
dimensionless wind of (2.19) (U = 1 is the critical wind without absorber), rates are
per unit tau, amplitudes are of the scaled psi of (2.19) (psi_bar = (R/d) psi).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from functools import partial
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from seesaw_ros.compare.compare import (
    RunComparison, asymptotic_amplitude, has_absorber, linear_sigma, slow_flow_sigma,
)
from seesaw_ros.report.bifurcation_plots import draw_branches
from seesaw_ros.report.plotting import save_all
from seesaw_ros.theory import asymptotic
from seesaw_ros.theory.linear import stability_intervals

DPI = 110
SIZE = (8.0, 5.0)
_LEG_MARKER = {"up": "^", "down": "v", "flat": "o"}
_U_LABEL = "wind speed U (dimensionless, (2.19); U = 1: critical wind without absorber)"


def _colors(n: int) -> list[str]:
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return [cycle[i % len(cycle)] for i in range(n)]


def _span(c: RunComparison) -> tuple[float, float] | None:
    """Lowest and highest plateau wind of a run (None: it has no plateau)."""
    us = [p.u for p in c.run.plateaus]
    return (min(us), max(us)) if us else None


def _with_plateaus(comparisons: Sequence[RunComparison]) -> list[RunComparison]:
    return [c for c in comparisons if c.run.plateaus]


def _grid(comparisons: Sequence[RunComparison]) -> np.ndarray:
    """Winds covering the plateaus of every run that has some, padded by 5 % of the span."""
    spans = [sp for sp in map(_span, comparisons) if sp is not None]
    lo, hi = min(a for a, _ in spans), max(b for _, b in spans)
    pad = 0.05 * max(hi - lo, 0.5)
    return np.linspace(max(lo - pad, 0.05), hi + pad, 600)


def _run_grid(c: RunComparison) -> np.ndarray:
    """Winds covering one run's plateaus (theory curves are drawn where it was tested)."""
    return _grid([c])


def _save(fig: Figure, path: Path, formats: Sequence[str] = ("png",)) -> Path:
    """Write ``fig`` once per format (``path`` with that suffix); the first one's path."""
    fig.tight_layout()
    try:
        return save_all(fig, path, formats, dpi=DPI)[0]
    finally:
        plt.close(fig)


def _no_plateaus_note(ax: Any, comparisons: Sequence[RunComparison]) -> None:
    """Say which runs have no plateau (nothing of theirs is drawn)."""
    empty = [c.run.name for c in comparisons if not c.run.plateaus]
    if empty:
        ax.text(0.01, 0.99, f"no plateaus in {', '.join(empty)}: nothing drawn for it",
                transform=ax.transAxes, ha="left", va="top", fontsize=8, color="0.3")


def _empty(comparisons: Sequence[RunComparison], title: str, path: Path,
           formats: Sequence[str]) -> Path:
    """The figure of runs without a single plateau: it says so instead of axes."""
    fig, ax = plt.subplots(figsize=SIZE)
    ax.set_axis_off()
    names = ", ".join(c.run.name for c in comparisons)
    ax.text(0.5, 0.5, f"{title}\n\nno plateaus in {names}:\nthe run never held one wind "
            "long enough to analyze, so there is nothing to compare", ha="center",
            va="center", fontsize=11, transform=ax.transAxes)
    return _save(fig, path, formats)


def _groups(items: Iterable[tuple[str, bool, float, float]],
            ) -> dict[tuple[str, bool], tuple[list[float], list[float]]]:
    """(leg, flag, x, y) items gathered into one x list and one y list per (leg, flag)."""
    out: dict[tuple[str, bool], tuple[list[float], list[float]]] = {}
    for leg, flag, x, y in items:
        xs, ys = out.setdefault((leg, flag), ([], []))
        xs.append(x)
        ys.append(y)
    return out


def _from_root(u: np.ndarray, root: float, f: Callable[[np.ndarray], Any],
               ) -> tuple[np.ndarray, np.ndarray]:
    """f on ``u`` with the point (root, 0) added: a square-root branch starts at 0 there."""
    if not u[0] < root < u[-1]:
        return u, np.asarray(f(u), dtype=float)
    uu = np.sort(np.r_[u, root])
    a = np.asarray(f(uu), dtype=float)
    a[uu == root] = 0.0
    return uu, a


def _leg_handles(legs: set[str]) -> list[Line2D]:
    """One grey marker per leg that was drawn."""
    return [Line2D([], [], ls="", marker=m, color="0.3", label=f"{leg} leg")
            for leg, m in _LEG_MARKER.items() if leg in legs]


def _run_handle(color: str, label: str) -> Rectangle:
    """A run's colour in the legend (a swatch: no marker that the plot may not draw)."""
    return Rectangle((0, 0), 1, 1, color=color, label=label)


def _finish_with_legs(fig: Any, ax: Any, path: Path, legs: set[str], extra: Sequence[Any] = (),
                      formats: Sequence[str] = ("png",)) -> Path:
    """Grid, the legend (plus the drawn legs' markers and ``extra`` handles) outside on
    the right, saved."""
    ax.grid(alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=handles + list(extra) + _leg_handles(legs), fontsize=8,
              loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(fig, path, formats)


def amplitude_plot(comparisons: Sequence[RunComparison], path: Path,
                   formats: Sequence[str] = ("png",)) -> Path:
    """Measured plateau amplitudes (filled: saturated) with the continued branches (stable
    solid, unstable dashed, folds marked), A(U) (3.43) and A0(U) (3.44)."""
    title = ("Plateau amplitudes vs continued cycles (solid: stable, dashed: unstable) "
             "and slow flow")
    if not _with_plateaus(comparisons):
        return _empty(comparisons, title, path, formats)
    fig, ax = plt.subplots(figsize=(SIZE[0] + 3.0, SIZE[1]))
    u = _grid(comparisons)
    drawn_a0: set[tuple[float, ...]] = set()
    legs: set[str] = set()
    fills: set[bool] = set()
    runs: list[Rectangle] = []
    for c, col in zip(comparisons, _colors(len(comparisons))):
        run = c.run
        if not run.plateaus:
            continue
        for (leg, sat), (us, amps) in _groups(
                (pl.leg, pl.regime == "saturated", pl.u, pl.amplitude)
                for pl in run.plateaus if math.isfinite(pl.amplitude)).items():
            ax.plot(us, amps, ls="", marker=_LEG_MARKER.get(leg, "o"), ms=6, color=col,
                    mfc=col if sat else "none", alpha=0.85)
            legs.add(leg)
            fills.add(sat)
        if has_absorber(run.variant):
            ua, a = _from_root(u, c.theory.critical_u,
                               partial(asymptotic_amplitude, run.params, run.variant))
            ax.plot(ua, a, color=col, lw=1.6, label=f"{run.name}: A(U), slow flow (3.43)")
        # A0 depends on beta1, c1 and c~3 only: one curve per distinct set.
        key = (run.params.beta1, *run.params.cn)
        if key not in drawn_a0:
            who = "" if len(comparisons) == 1 else f" ({run.name} parameters)"
            ua, a0 = _from_root(u, 1.0,
                                partial(asymptotic.amplitude_no_absorber, run.params))
            ax.plot(ua, a0, color="k", lw=1.2,
                    ls=("--", ":", "-.")[len(drawn_a0) % 3],
                    label=f"A0(U) without absorber (3.44){who}")
            drawn_a0.add(key)
        if c.cycles.branches is not None:
            draw_branches(ax, c.cycles.branches, color=col,
                          label=f"{run.name}: continued cycles")
        runs.append(_run_handle(col, f"{run.name} ({run.variant}): measured plateaus"))
    marker = _LEG_MARKER[min(legs)] if legs else "o"
    meaning = [Line2D([], [], ls="", marker=marker, color="0.3",
                      mfc="0.3" if sat else "none",
                      label="filled: saturated (ends on a limit cycle)" if sat
                      else "hollow: not saturated (linear or still changing)")
               for sat in sorted(fills, reverse=True)]
    _no_plateaus_note(ax, comparisons)
    ax.set_xlabel(_U_LABEL)
    ax.set_ylabel("steady amplitude of psi (scaled, (2.19))")
    ax.set_title(title)
    ax.set_ylim(bottom=0.0)
    return _finish_with_legs(fig, ax, path, legs, [*runs, *meaning], formats)


def growth_plot(comparisons: Sequence[RunComparison], path: Path,
                formats: Sequence[str] = ("png",)) -> Path:
    """Measured linear growth rates with max Re(lambda) and the slow-flow rate (3.42)."""
    title = "Growth rate of the trivial state: measured vs theory"
    if not _with_plateaus(comparisons):
        return _empty(comparisons, title, path, formats)
    fig, ax = plt.subplots(figsize=(SIZE[0] + 3.0, SIZE[1]))
    legs: set[str] = set()
    runs: list[Rectangle] = []
    for c, col in zip(comparisons, _colors(len(comparisons))):
        run = c.run
        if not run.plateaus:
            continue
        u = _run_grid(c)
        ax.plot(u, linear_sigma(run.params, run.variant, u), color=col, lw=1.6,
                label=f"{run.name}: linear theory max Re(lambda)")
        ax.plot(u, slow_flow_sigma(run.params, run.variant, u), color=col, lw=1.2, ls="--",
                label=f"{run.name}: slow flow -(eps/2) a(U) (3.42)")
        for (leg, _), (us, sig) in _groups((r.leg, True, r.u, r.sigma)
                                           for r in c.growth).items():
            ax.plot(us, sig, ls="", marker=_LEG_MARKER.get(leg, "o"), ms=6, color=col)
            legs.add(leg)
        runs.append(_run_handle(col, f"{run.name}: measured (plateaus with a linear rate)"))
    _no_plateaus_note(ax, comparisons)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel(_U_LABEL)
    ax.set_ylabel("growth rate sigma (1/tau)")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    ax.set_title(title)
    return _finish_with_legs(fig, ax, path, legs, runs, formats)


def boundary_plot(comparisons: Sequence[RunComparison], path: Path,
                  formats: Sequence[str] = ("png",)) -> Path:
    """One row per run: linear unstable intervals, linear and asymptotic boundaries and
    the located ones (a bracket bar for 'amplitude_collapse')."""
    if not _with_plateaus(comparisons):
        return _empty(comparisons, "Stability boundaries: located vs theory", path, formats)
    n = len(comparisons)
    fig, ax = plt.subplots(figsize=(SIZE[0] + 3.0, 2.6 + 1.1 * n))
    u = _grid(comparisons)
    for i, (c, col) in enumerate(zip(comparisons, _colors(n))):
        y = n - 1 - i
        run = c.run
        inter = stability_intervals(run.params, u_max=c.theory.u_max, variant=run.variant)
        for a, b in inter.unstable:
            ax.axvspan(max(a, u[0]), min(b, u[-1]), ymin=(y + 0.1) / n, ymax=(y + 0.9) / n,
                       color="tab:red", alpha=0.12, lw=0)
        for t in c.theory.boundaries:
            if u[0] <= t.u <= u[-1]:
                ax.plot([t.u, t.u], [y - 0.4, y + 0.4], color="k", lw=1.5)
        span = _span(c)
        if span is None:
            ax.text(u[0], y, "  no plateaus: nothing located", va="center", fontsize=8,
                    color="0.3")
        else:
            ax.plot(list(span), [y, y], color="0.55", lw=1.0, ls=":")
        if u[0] <= c.theory.critical_u <= u[-1]:
            ax.plot(c.theory.critical_u, y, ls="", marker="X", ms=9, color="tab:purple")
        for r in c.boundaries:
            if r.kind == "jump":  # at its onset's U: drawn there already
                continue
            dy = 0.22 if r.direction == "up" else -0.22
            face = col if r.kind == "onset" else "white"
            if r.method == "amplitude_collapse":
                ax.plot([r.u_lo, r.u_hi], [y + dy, y + dy], color=col, lw=2.5)
            ax.plot(r.u, y + dy, ls="", marker=_LEG_MARKER[r.direction], ms=9, color=col,
                    mfc=face, mew=1.5)
    ax.set_yticks(range(n))
    ax.set_yticklabels([f"{c.run.name}\n({c.run.variant})" for c in reversed(comparisons)])
    ax.set_ylim(-0.7, n - 0.3)
    ax.set_xlim(u[0], u[-1])
    ax.set_xlabel(_U_LABEL)
    ax.set_title("Stability boundaries: located vs theory")
    ax.grid(axis="x", alpha=0.3)
    handles = [
        Rectangle((0, 0), 1, 1, color="tab:red", alpha=0.12,
                      label="linear theory: trivial state unstable"),
        Line2D([], [], color="k", lw=1.5, label="linear theory boundary"),
        Line2D([], [], ls="", marker="X", ms=9, color="tab:purple",
               label="asymptotic critical U"),
        Line2D([], [], color="0.55", lw=1.0, ls=":", label="winds the run tested"),
        Line2D([], [], ls="", marker="^", color="0.3", label="located, up leg"),
        Line2D([], [], ls="", marker="v", color="0.3", label="located, down leg"),
        Line2D([], [], ls="", marker="^", color="0.3", label="filled: onset"),
        Line2D([], [], ls="", marker="^", color="0.3", mfc="white",
               label="hollow: re-stabilization or collapse"),
        Line2D([], [], color="0.3", lw=2.5, label="bracket of an amplitude collapse"),
    ]
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(fig, path, formats)


def write_plots(comparisons: Sequence[RunComparison], out_dir: Path,
                formats: Sequence[str] = ("png",)) -> dict[str, Path]:
    """All three figures in ``out_dir``, once per format; returns the first format's
    paths by name (the others sit beside them)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    first = formats[0] if formats else "png"
    return {
        "amplitude": amplitude_plot(comparisons, out_dir / f"amplitude_vs_u.{first}", formats),
        "growth_rate": growth_plot(comparisons, out_dir / f"growth_rate_vs_u.{first}", formats),
        "boundaries": boundary_plot(comparisons, out_dir / f"boundaries.{first}", formats),
    }


__all__ = ["amplitude_plot", "boundary_plot", "growth_plot", "write_plots"]
