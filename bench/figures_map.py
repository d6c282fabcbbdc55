"""Benchmark: the (Q, U) map of ``seesaw-rig figures``, quick against default options.

Both maps of the figures (beta2 = 0.028, Q in [0.98, 1.05], U in [0, 12], the preset's
eta7 and eta7 = 0) with the ``--quick`` map options and with the default ones: wall and CPU
time, and how far the quick fold curves are from the default ones (U at the default curve's
points inside the quick curve's span, by linear interpolation of the quick curve; Q and
U of the ends). Prints figures; asserts nothing.
Run: ``.venv/bin/python bench/figures_map.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from figures_out import print_figures, timed

from seesaw_ros.model.parameters import preset
from seesaw_ros.report.figures import QUICK, FigureSettings, stability_maps
from seesaw_ros.theory.continuation import limit_cycle_branches

P = dataclasses.replace(preset("paper"), q=1.022, beta2=0.028)
CASES = (("preset", P), ("eta7_0", dataclasses.replace(P, eta7=0.0)))


def _maps(s: FigureSettings):
    return timed(stability_maps, CASES, n_q=s.map_n_q, n_u=s.map_n_u,
                 refine_ends=s.map_refine_ends)


def main() -> None:
    """Run and print the figures."""
    limit_cycle_branches(P, u_range=(3.0, 4.5))  # numba cache load
    quick, t_quick, c_quick = _maps(QUICK)
    full, t_full, c_full = _maps(FigureSettings())
    out: dict = {"quick map options (n_q, n_u, refine_ends)":
                 f"{QUICK.map_n_q}, {QUICK.map_n_u}, {QUICK.map_refine_ends}",
                 "quick maps wall_s": t_quick, "quick maps cpu_s": c_quick,
                 "default maps wall_s": t_full, "default maps cpu_s": c_full}
    for cq, cf in zip(quick.cases, full.cases):
        k = cq.key
        out[f"{k} fold curves quick / default"] = f"{len(cq.map.folds)} / {len(cf.map.folds)}"
        for i, (fq, ff) in enumerate(zip(cq.map.folds, cf.map.folds)):
            q, u = np.array(fq.q), np.array(fq.u)
            rq, ru = np.array(ff.q), np.array(ff.u)
            inside = (rq >= q[0]) & (rq <= q[-1])
            name = f"{k} fold curve {i}"
            if inside.any():
                out[f"{name} max |dU| at default points"] = float(
                    np.max(np.abs(np.interp(rq[inside], q, u) - ru[inside])))
            out[f"{name} dQ low end"] = float(q[0] - rq[0])
            out[f"{name} dQ high end"] = float(q[-1] - rq[-1])
            out[f"{name} dU low end"] = float(u[0] - ru[0])
        bq = max(s for s in cq.map.safe_wind if s is not None)
        bf = max(s for s in cf.map.safe_wind if s is not None)
        out[f"{k} best safe wind on grid quick / default"] = f"{bq:.4f} / {bf:.4f}"
    print_figures(out)


if __name__ == "__main__":
    main()
