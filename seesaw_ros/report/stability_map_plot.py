"""The (Q, U) stability map and the eta-scan branch overlay as figures (headless)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from seesaw_ros.report.plotting import COLORS, figure, save, sequential, style

#: Shading of rest / both / galloping / unknown (light, so the curves stay readable).
_SHADES = ("#FFFFFF", "#F5C26B", "#BFD7EA", "#DDDDDD")


def draw_stability_map(ax: Any, m: Any) -> None:
    """Draw a :class:`~seesaw_ros.theory.bifurcation_map.StabilityMap` on ``ax``."""
    from seesaw_ros.theory.bifurcation_map import BOTH, GALLOPING, REGIONS, trivial_unstable

    q, u = np.asarray(m.q), np.asarray(m.u)
    cmap = ListedColormap(_SHADES)
    # Rest / galloping from the linear theory on a fine Q grid; "both" (and "unknown")
    # from the branches, at the Q where they were continued.
    q_fine = np.linspace(q[0], q[-1], 400)
    fine = GALLOPING * trivial_unstable(m.hopf.params, q_fine, u, variant=m.variant)
    ax.pcolormesh(q_fine, u, fine.T, cmap=cmap, vmin=-0.5, vmax=len(REGIONS) - 0.5,
                  shading="nearest", rasterized=True)
    region = np.asarray(m.region).T
    overlay = np.ma.masked_where(region < BOTH, region)
    overlay = np.ma.masked_where(region == GALLOPING, overlay)
    q_edges, cells, gaps = _centred_cells(q)
    drawn = np.ma.masked_where(np.broadcast_to(gaps, (u.size, gaps.size)), overlay[:, cells])
    ax.pcolormesh(q_edges, _edges(u), drawn, cmap=cmap, vmin=-0.5,
                  vmax=len(REGIONS) - 0.5, shading="flat", rasterized=True)
    for i, c in enumerate(m.hopf.curves):
        ax.plot(c.q, c.u, color=COLORS[0], lw=1.6, label="Hopf curve" if i == 0 else None)
    for t in m.hopf.turns:
        ax.plot(t.q, t.u, "o", color=COLORS[0], ms=5, mfc="white")
    for i, f in enumerate(m.folds):
        ax.plot(f.q, f.u, color=COLORS[1], lw=1.6, ls="--", marker=".",
                label="fold of cycles" if i == 0 else None)
    safe = [(a, s) for a, s in zip(m.q, m.safe_wind) if s is not None]
    if safe:
        ax.plot(*zip(*safe), "x", color=COLORS[6], ms=4, label="safe wind")
    ax.set_xlim(q[0], q[-1])
    ax.set_ylim(*m.u_range)
    ax.set_xlabel("tuning Q")
    ax.set_ylabel("wind U")
    handles, _ = ax.get_legend_handles_labels()
    handles += [Patch(facecolor=_SHADES[k], edgecolor="0.6", label=REGIONS[k])
                for k in range(3)]
    ax.legend(handles=handles, loc="upper left", ncols=2)
    ax.set_title(f"(Q, U) stability map, beta2 = {m.hopf.beta2:g} ({m.variant})")


def _edges(x: np.ndarray) -> np.ndarray:
    """Cell edges of the points ``x``: midpoints, the ends half a step out."""
    if x.size < 2:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.r_[2 * x[0] - mid[0], mid, 2 * x[-1] - mid[-1]]


def _centred_cells(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edges of cells centred on each ``q``, half as wide as its nearer neighbour gap, with
    masked gaps between them: a value sampled at one Q is not drawn far from it (a coarse,
    uneven grid would otherwise stretch it halfway to a distant neighbour). Returns the
    edges, the index of each cell's Q and whether the cell is a gap."""
    e = _edges(q)
    half = np.minimum(q - e[:-1], e[1:] - q)
    edges = np.ravel(np.column_stack([q - half, q + half]))
    idx = np.repeat(np.arange(q.size), 2)[:-1]
    return edges, idx, np.arange(idx.size) % 2 == 1


def plot_stability_map(m: Any, path: str | Path) -> Path:
    """Write the map as a PNG to ``path``; return the path."""
    fig, (ax,) = figure(width=7.5, height=5.6)
    with style():
        draw_stability_map(ax, m)
    return save(fig, path)


def plot_eta_scan(sens: dict[str, Any], path: str | Path) -> Path:
    """Branch amplitude over U for each scanned value (stable solid, unstable dashed,
    folds marked), one panel per scanned coupling; write a PNG to ``path``."""
    scans = sens["scans"]
    fig, axes = figure(len(scans), 1, width=7.5, height=4.2 * len(scans))
    with style():
        for ax, (name, scan) in zip(axes, scans.items()):
            _draw_scan(ax, name, scan)
    return save(fig, path)


def _draw_scan(ax: Any, name: str, scan: dict[str, Any]) -> None:
    n = len(scan["values"])
    for k, row in enumerate(scan["values"]):
        color = sequential(k, n)
        label: str | None = f"{name} = {row['value']:.4g}"
        for b in row["branches"]:
            pts = b["points"]
            us = np.array([p["u"] for p in pts])
            amps = np.array([p["amplitude"] for p in pts])
            stable = np.array([p["stable"] for p in pts])
            for on, ls in ((True, "-"), (False, "--")):
                y = np.where(stable == on, amps, np.nan)
                ax.plot(us, y, color=color, ls=ls, label=label if on else None)
                label = None
        for f in row["folds"]:
            ax.plot(f["u"], f["amplitude"], "s", color=color, ms=5)
    ax.set_xlabel("wind U")
    ax.set_ylabel("amplitude of psi")
    ax.set_title(f"galloping branches for each {name} (solid stable, dashed unstable, "
                 "squares: folds)")
    ax.legend(loc="upper left")


__all__ = ["Figure", "draw_stability_map", "plot_eta_scan", "plot_stability_map"]
