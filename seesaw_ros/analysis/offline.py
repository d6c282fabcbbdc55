"""Offline analysis of a whole recorded stream (for example read from a bag).

It runs the same :class:`~seesaw_ros.analysis.online.OnlineAnalyzer` in one block, so its
results equal those of the live node that saw the stream in pieces.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from seesaw_ros.analysis.online import COLUMNS, OnlineAnalyzer
from seesaw_ros.analysis.records import (
    BoundaryEstimate,
    CycleEstimate,
    OnsetEvent,
    OnsetState,
    Output,
    PlateauReport,
)
from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.errors import AnalysisError


@dataclass(frozen=True)
class AnalysisResult:
    """Everything one analysis produced.

    Attributes:
        outputs: all records in stream order.
        cycles: the cycle estimates.
        events: the onset events.
        plateaus: the plateau reports.
        boundaries: the boundary estimates.
        final_state: the onset state at the end.
    """

    outputs: tuple[Output, ...]
    cycles: tuple[CycleEstimate, ...]
    events: tuple[OnsetEvent, ...]
    plateaus: tuple[PlateauReport, ...]
    boundaries: tuple[BoundaryEstimate, ...]
    final_state: OnsetState

    @classmethod
    def from_outputs(cls, outputs: Sequence[Output], final_state: OnsetState) -> AnalysisResult:
        """Sort ``outputs`` by record type, keeping their order."""
        outputs = tuple(outputs)
        return cls(
            outputs=outputs,
            cycles=tuple(o for o in outputs if isinstance(o, CycleEstimate)),
            events=tuple(o for o in outputs if isinstance(o, OnsetEvent)),
            plateaus=tuple(o for o in outputs if isinstance(o, PlateauReport)),
            boundaries=tuple(o for o in outputs if isinstance(o, BoundaryEstimate)),
            final_state=final_state,
        )


def analyze(samples: Mapping[str, Any] | Sequence[Any],
            settings: AnalysisSettings | None = None) -> AnalysisResult:
    """Analyze a complete stream and close its last plateau.

    Args:
        samples: a mapping with the columns 't', 'psi', 'dpsi', 'w', 'dw', 'u' (other keys
            are ignored), or a sequence of those six arrays in that order.
        settings: thresholds and windows; the defaults when omitted.

    Raises:
        AnalysisError: a column is missing or the samples are inconsistent.
    """
    if isinstance(samples, Mapping):
        missing = [c for c in COLUMNS if c not in samples]
        if missing:
            msg = f"samples lack column(s) {missing}; need {list(COLUMNS)}"
            raise AnalysisError(msg)
        cols = [samples[c] for c in COLUMNS]
    else:
        cols = list(samples)
        if len(cols) != len(COLUMNS):
            msg = f"samples must be {len(COLUMNS)} arrays {list(COLUMNS)}, got {len(cols)}"
            raise AnalysisError(msg)
    analyzer = OnlineAnalyzer(settings)
    outputs = analyzer.feed(*cols)
    outputs += analyzer.finish()
    return AnalysisResult.from_outputs(outputs, analyzer.state)
