"""Benchmark: the (Q, U) stability map over Q in [0.98, 1.05] and the tuning searches.

beta2 = 0.028 (preset), U in [0, 12], 36 values of Q (the default of ``theory --map``),
for eta7 = eta1/eta3 and eta7 = 0: wall and CPU time of the whole map (Hopf curves,
branches at every Q, folds, shading), the Hopf curves alone, and the linear, safe-wind and
robust tuning searches with the distance to the cliff. Prints figures; asserts nothing.
Run: ``.venv/bin/python bench/stability_map.py`` (or ``make bench``).
"""

from __future__ import annotations


import numpy as np
from figures_out import print_figures, timed

from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.bifurcation_map import (
    BOTH,
    cliff_distance,
    hopf_curves,
    robust_safe_tuning,
    robust_tuning,
    safe_wind_optimum,
    stability_map,
)
from seesaw_ros.theory.continuation import limit_cycle_branches
from seesaw_ros.theory.optimum import optimal_tuning

P = ModelParameters()
Q_RANGE = (0.98, 1.05)


def main() -> None:
    """Run and print the figures."""
    timed(limit_cycle_branches, P.replace(q=1.022), u_range=(3.0, 4.5))  # numba cache load
    out: dict = {"case": "beta2=0.028, Q in [0.98, 1.05], U in [0, 12], full model"}
    _, wall, _ = timed(hopf_curves, P, q_range=Q_RANGE)
    out["hopf curves wall_s (701 Q)"] = wall
    for label, p in (("eta7=eta1/eta3", P), ("eta7=0", P.replace(eta7=0.0))):
        m, wall, cpu = timed(stability_map, p, q_range=Q_RANGE)
        region = np.asarray(m.region)
        out.update({
            f"map {label} wall_s": wall, f"map {label} cpu_s": cpu,
            f"map {label} values of Q": len(m.q),
            f"map {label} fold curves": len(m.folds),
            f"map {label} fold points": sum(len(f.q) for f in m.folds),
            f"map {label} hysteresis cells": int((region == BOTH).sum()),
            f"map {label} failed Q": len(m.failures),
            f"map {label} safe wind below U_c at": sum(
                s is not None and s < u - 1e-9 for s, u in zip(m.safe_wind, m.first_instability)),
        })
    lin, wall, _ = timed(optimal_tuning, P)
    out["linear optimum wall_s"] = wall
    s, wall, _ = timed(safe_wind_optimum, P, linear=lin)
    out.update({"safe-wind optimum wall_s": wall, "safe-wind optimum": s.safe_wind,
                "safe-wind optimum proven equal to the linear one": s.proven})
    r, wall, _ = timed(robust_tuning, P)
    out.update({"robust (first instability) wall_s": wall, "robust Q": r.q,
                "robust beta2": r.beta2, "robust U_c": r.u, "robust worst U_c": r.worst.value})
    rs, wall, _ = timed(robust_safe_tuning, P, start=r)
    out.update({"robust (safe wind, 3x3 band) wall_s": wall,
                "robust worst safe wind": rs.worst.value})
    c, wall, _ = timed(cliff_distance, P.replace(q=lin.q, beta2=lin.beta2))
    out.update({"cliff distance wall_s": wall, "linear optimum cliff (bands)": c.bands})
    print_figures(out)


if __name__ == "__main__":
    main()
