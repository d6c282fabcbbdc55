"""Online signal analysis: cycle amplitudes, frequency, growth rate, onset state machine.

Pure numpy. :class:`OnlineAnalyzer` takes the simulator's state in blocks and gives the
same records, bit for bit, however the stream is split; :func:`analyze` runs it over a
whole recorded stream.
"""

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
