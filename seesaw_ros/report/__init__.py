"""Reports: the paper's figures regenerated from the theory and the rig, and comparisons.

- :mod:`~seesaw_ros.report.figures`: data and plots of the paper's Figures 2-5;
- :mod:`~seesaw_ros.report.plotting`: the shared headless (Agg) plot style.
"""

#: Figure formats the reports write (``--format png,pdf,svg``); PDF and SVG are vector.
FIGURE_FORMATS = ("png", "pdf", "svg")
