"""Theory: linear stability (eigenvalues and harmonic balance), optimum tuning, asymptotics.

- :mod:`~seesaw_ros.theory.linear`: eigenvalues of the linearization (3.21)-(3.22),
  growth rates, stability boundaries and intervals;
- :mod:`~seesaw_ros.theory.harmonic_balance`: the paper's route (3.27)-(3.28);
- :mod:`~seesaw_ros.theory.optimum`: first instability and the optimal (Q, beta2);
- :mod:`~seesaw_ros.theory.asymptotic`: slow-flow critical wind and amplitudes
  (3.42)-(3.45);
- :mod:`~seesaw_ros.theory.orbits`: periodic orbits (shooting, collocation) and Floquet
  multipliers;
- :mod:`~seesaw_ros.theory.continuation`: branches of cycles from the Hopf points, their
  special points and the safe wind;
- :mod:`~seesaw_ros.theory.direct`: brute-force settled amplitudes from the simulator;
- :mod:`~seesaw_ros.theory.bifurcation_map`: the (Q, U) map (Hopf and fold-of-cycles
  curves), the cliff, the safe-wind optimum, robust tuning, eta sensitivity;
- :mod:`~seesaw_ros.theory.summary`: all of it as one JSON-ready record.

Pure numpy/scipy; no ROS.
"""

from seesaw_ros.theory.asymptotic import critical_u
from seesaw_ros.theory.bifurcation_map import (
    HopfCurves,
    StabilityMap,
    cliff_distance,
    hopf_curves,
    robust_tuning,
    safe_wind,
    safe_wind_optimum,
    stability_map,
)
from seesaw_ros.theory.continuation import (
    Branch,
    BranchSet,
    CyclePoint,
    SpecialPoint,
    limit_cycle_branches,
)
from seesaw_ros.theory.harmonic_balance import harmonic_balance_boundaries
from seesaw_ros.theory.linear import (
    Boundary,
    Intervals,
    LinearMode,
    growth_rate,
    growth_rates,
    stability_boundaries,
    stability_intervals,
    state_matrix,
)
from seesaw_ros.theory.optimum import Optimum, first_instability, optimal_tuning
from seesaw_ros.theory.summary import format_summary, theory_summary

__all__ = [
    "Boundary",
    "Branch",
    "BranchSet",
    "CyclePoint",
    "HopfCurves",
    "Intervals",
    "LinearMode",
    "Optimum",
    "SpecialPoint",
    "StabilityMap",
    "cliff_distance",
    "critical_u",
    "first_instability",
    "format_summary",
    "growth_rate",
    "growth_rates",
    "harmonic_balance_boundaries",
    "hopf_curves",
    "limit_cycle_branches",
    "optimal_tuning",
    "robust_tuning",
    "safe_wind",
    "safe_wind_optimum",
    "stability_boundaries",
    "stability_intervals",
    "stability_map",
    "state_matrix",
    "theory_summary",
]
