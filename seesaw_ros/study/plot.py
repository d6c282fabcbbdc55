"""The study's stability map: measured boundaries over the first study axis and U, one
panel per value of the second axis, drawn over the theory.

Each run's located boundaries (onset, re-stabilization, collapse, jump) are drawn at
(its value of the first axis, U); its linear-theory boundaries are short dashes there.
When the first axis is Q, the panel's background is the theory's (Q, U) stability map
(:func:`~seesaw_ros.theory.bifurcation_map.stability_map`: Hopf curves, folds of
cycles, rest / both / galloping shading) at that panel's other parameters. No ROS here.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from seesaw_ros.errors import ParameterError, TheoryError
from seesaw_ros.model.parameters import canonical_name, from_mapping

PLOT_FILE = "stability_map.png"
#: Wind range of the theory map (its branches are continued over all of it).
MAP_U_RANGE = (0.0, 12.0)
#: Panels drawn at most (one per value of the second axis).
MAX_PANELS = 9
#: Marker and colour index of each boundary kind.
MARKERS = {"onset": ("^", 1), "restabilization": ("v", 2), "collapse": ("X", 3),
           "jump": ("D", 4)}


def _model_key(path: str) -> str | None:
    if not path.startswith("model.overrides."):
        return None
    try:
        return canonical_name(path.rsplit(".", 1)[1])
    except ParameterError:
        return None


def panels(axes: Sequence[str], rows: Sequence[Mapping[str, Any]]
           ) -> list[tuple[Any, list[Mapping[str, Any]]]]:
    """Rows grouped by the second axis's value (one group when there is no second axis)."""
    if len(axes) < 2:
        return [(None, list(rows))]
    groups: dict[str, tuple[Any, list[Mapping[str, Any]]]] = {}
    for r in rows:
        key = json.dumps(r.get(axes[1]))
        groups.setdefault(key, (r.get(axes[1]), []))[1].append(r)
    return list(groups.values())[:MAX_PANELS]


def theory_map(params: Mapping[str, Any], q_values: Sequence[float],
               u_range: tuple[float, float], *, variant: str = "full", n_q: int = 10) -> Any:
    """The theory's (Q, U) stability map over the study's Q span, or None outside it."""
    from seesaw_ros.theory.bifurcation_map import stability_map

    lo, hi = min(q_values), max(q_values)
    if not hi > lo:
        return None
    pad = 0.05 * (hi - lo)
    lo, hi = lo - pad, hi + pad
    try:
        return stability_map(from_mapping(params), q_range=(lo, hi), n_q=n_q,
                             u_range=u_range, n_u=121, variant=variant, refine_ends=0)
    except TheoryError:
        return None


def plot_study(out_dir: str | Path, *, with_theory_map: bool = True) -> Path:
    """Draw ``out_dir/stability_map.png`` from ``table.json``; return its path."""
    from seesaw_ros.report.plotting import COLORS, figure, save, style
    from seesaw_ros.report.stability_map_plot import draw_stability_map

    out = Path(out_dir)
    doc = json.loads((out / "table.json").read_text(encoding="utf-8"))
    study, rows = doc["study"], doc["rows"]
    axes = study["axes"]
    paths = study["paths"]
    records = {r["run"]: _record(out, r["run"]) for r in rows}
    groups = panels(axes, rows)
    n = len(groups)
    ncols = min(3, n)
    nrows = math.ceil(n / ncols)
    fig, axs = figure(nrows, ncols, width=5.0 * ncols, height=4.2 * nrows)
    x_key = _model_key(paths[axes[0]])
    with style():
        for ax, (value, group) in zip(axs, groups):
            xs = [r[axes[0]] for r in group if isinstance(r[axes[0]], (int, float))]
            us = [b["u"] for r in group for k in MARKERS for b in r.get(_plural(k)) or []
                  if b.get("u") is not None]
            lin = [u for r in group for u in r.get("linear_boundaries") or []]
            exp = next((records[r["run"]] for r in group if records.get(r["run"])), None)
            if exp is not None and x_key == "q" and with_theory_map and xs:
                m = theory_map(exp["experiment"]["params"], xs, MAP_U_RANGE,
                               variant=exp["experiment"]["variant"])
                if m is not None:
                    draw_stability_map(ax, m)
            span = _u_span(us + lin)
            for r in group:
                x = r[axes[0]]
                for u in r.get("linear_boundaries") or []:
                    ax.plot([x], [u], "_", color="0.25", ms=14, mew=1.5)
                for kind, (marker, color) in MARKERS.items():
                    for b in r.get(_plural(kind)) or []:
                        if b.get("u") is None:
                            continue
                        hollow = b.get("direction") == "down"
                        ax.plot([x], [b["u"]], marker, ms=7, color=COLORS[color],
                                mfc="white" if hollow else COLORS[color])
                if r.get("status") not in ("completed", "diverged"):
                    ax.plot([x], [span[0]], "s", color="red", ms=6)
            ax.set_ylim(*span)
            if xs and max(xs) > min(xs):
                pad = 0.05 * (max(xs) - min(xs))
                ax.set_xlim(min(xs) - pad, max(xs) + pad)
            _legend(ax, COLORS)
            title = f"{axes[1]} = {value}" if len(axes) > 1 else study["name"]
            ax.set_title(f"{study['name']}: {title}")
            ax.set_xlabel(axes[0])
            ax.set_ylabel("wind U")
        for ax in axs[n:]:
            ax.set_visible(False)
    return save(fig, out / PLOT_FILE)


def _plural(kind: str) -> str:
    return {"onset": "onsets", "restabilization": "restabilizations",
            "collapse": "collapses", "jump": "jumps"}[kind]


def _u_span(us: Sequence[float]) -> tuple[float, float]:
    if not us:
        return (0.0, 12.0)
    lo, hi = min(us), max(us)
    pad = max(0.5, 0.15 * (hi - lo))
    return (max(0.0, lo - pad), hi + pad)


def _record(out: Path, run_id: str) -> dict[str, Any] | None:
    try:
        return json.loads((out / "runs" / run_id / "run.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _legend(ax: Any, colors: Sequence[str]) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], ls="", marker=m, color=colors[c], label=k)
               for k, (m, c) in MARKERS.items()]
    handles.append(Line2D([], [], ls="", marker="_", color="0.25", ms=12, mew=1.5,
                          label="linear theory"))
    handles.append(Line2D([], [], ls="", marker="^", color=colors[1], mfc="white",
                          label="hollow: down leg"))
    drawn = ax.get_legend()  # the theory map's legend stays beside this one
    if drawn is not None:
        ax.add_artist(drawn)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
