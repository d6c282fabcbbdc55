"""Reports: the paper's figures regenerated from the theory and the rig, and comparisons.

- :mod:`~seesaw_ros.report.figures`: the paper's Figures 2-5 written at once
  (:func:`~seesaw_ros.report.figures.write_figures`), from the data of
  :mod:`~seesaw_ros.report.figure_data` and the plots of
  :mod:`~seesaw_ros.report.figure_plots`, in the tables of :mod:`~seesaw_ros.report.tables`;
- :mod:`~seesaw_ros.report.plotting`: the shared headless (Agg) plot style.
"""

#: Figure formats the reports write (``--format png,pdf,svg``); PDF and SVG are vector.
FIGURE_FORMATS = ("png", "pdf", "svg")
