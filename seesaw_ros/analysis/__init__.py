"""Online signal analysis: cycle amplitudes, frequency, growth rate, onset state machine.

Pure numpy. :class:`OnlineAnalyzer` takes the simulator's state in blocks and gives the
same records, bit for bit, however the stream is split; :func:`analyze` runs it over a
whole recorded stream.

The names below load their module on first use: the modal identification
(``seesaw_ros.analysis.modal_stream``, run in a process of its own by the analysis node)
does not load the online analyzer and numba with it: it imports in 0.13 s, not 0.49 s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from seesaw_ros.lazy_exports import lazy_getattr

if TYPE_CHECKING:
    from seesaw_ros.analysis.offline import AnalysisResult, analyze
    from seesaw_ros.analysis.online import OnlineAnalyzer
    from seesaw_ros.analysis.records import (
        BoundaryEstimate,
        CycleEstimate,
        Latest,
        OnsetEvent,
        OnsetState,
        Output,
        PlateauReport,
    )
    from seesaw_ros.analysis.settings import AnalysisSettings

#: Exported name -> the module of this package that defines it.
_MODULES = {
    **dict.fromkeys(("AnalysisResult", "analyze"), "offline"),
    "OnlineAnalyzer": "online",
    **dict.fromkeys(("BoundaryEstimate", "CycleEstimate", "Latest", "OnsetEvent", "OnsetState",
                     "Output", "PlateauReport"), "records"),
    "AnalysisSettings": "settings",
}

__getattr__ = lazy_getattr(__name__, _MODULES)

__all__ = [
    "AnalysisResult",
    "AnalysisSettings",
    "BoundaryEstimate",
    "CycleEstimate",
    "Latest",
    "OnlineAnalyzer",
    "OnsetEvent",
    "OnsetState",
    "Output",
    "PlateauReport",
    "analyze",
]
