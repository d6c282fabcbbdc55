"""State blocks as the rig publishes them, fed to the analyzer run by run.

The simulator marks the end of a wind schedule with an empty block. An empty block
closes the analyzer's last plateau (its run is over); a later block, or one whose time
goes back (a new run, a looped replay), starts a fresh analyzer. The ROS node and the
offline bag tools both go through this class, so they agree bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from seesaw_ros.analysis.online import OnlineAnalyzer
from seesaw_ros.analysis.records import Output
from seesaw_ros.analysis.settings import AnalysisSettings


class StateStream:
    """Runs an :class:`OnlineAnalyzer` over a sequence of state blocks.

    Args:
        settings: analysis settings; the defaults when omitted.
    """

    def __init__(self, settings: AnalysisSettings | None = None) -> None:
        self.settings = settings if settings is not None else AnalysisSettings()
        self.analyzer = OnlineAnalyzer(self.settings)
        self.runs = 1
        self._t_last = -math.inf
        self._open = False

    def feed(self, rows: np.ndarray) -> list[Output]:
        """Analyze one block of rows (t, psi, psi', w, w', U); an empty block ends the run."""
        if rows.shape[0] == 0:
            return self.finish()
        out: list[Output] = []
        if (not self._open and self._t_last > -math.inf) or rows[0, 0] <= self._t_last:
            if self._open:
                out += self.analyzer.finish()
            self.analyzer = OnlineAnalyzer(self.settings)
            self.runs += 1
        self._open = True
        self._t_last = float(rows[-1, 0])
        out += self.analyzer.feed(rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], rows[:, 4],
                                  rows[:, 5])
        return out

    def finish(self) -> list[Output]:
        """Close the current run (idempotent)."""
        if not self._open:
            return []
        self._open = False
        return self.analyzer.finish()
