"""Offline comparison of recorded rig bags with the linear and asymptotic theories.

- :mod:`~seesaw_ros.compare.load`: a bag as :class:`RunData`, analysis recomputed with
  the live node's code path;
- :mod:`~seesaw_ros.compare.compare`: amplitude, growth-rate and boundary tables and a
  verdict per theory;
- :mod:`~seesaw_ros.compare.plots`: PNG figures (matplotlib, Agg);
- :mod:`~seesaw_ros.compare.report`: Markdown report and ``compare.json``;
  :func:`compare_bags` runs all of it.

No ROS.
"""

from seesaw_ros.compare.compare import (
    RunComparison, Tolerances, Verdict, compare_run, overall_verdict,
)
from seesaw_ros.compare.load import CrossCheck, RunData, load_run
from seesaw_ros.compare.report import compare_bags

__all__ = [
    "CrossCheck",
    "RunComparison",
    "RunData",
    "Tolerances",
    "Verdict",
    "compare_bags",
    "compare_run",
    "load_run",
    "overall_verdict",
]
