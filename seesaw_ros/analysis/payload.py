"""JSON-ready form of analysis records, as the analysis node publishes them.

The live node and the offline comparison both use :func:`record_payload`, so a payload
recomputed from a bag can be compared field by field with the recorded one.
"""

from __future__ import annotations

import math
from enum import Enum
from typing import Any

from seesaw_ros.analysis.records import BoundaryEstimate, OnsetEvent, PlateauReport

#: ``type`` field of each record kind.
RECORD_TYPES: dict[type, str] = {OnsetEvent: "transition", PlateauReport: "plateau",
                                 BoundaryEstimate: "boundary"}


def _clean(x: object) -> object:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Enum):
        return x.value
    return x


def record_payload(rec: OnsetEvent | PlateauReport | BoundaryEstimate) -> dict[str, Any]:
    """The record's fields with NaN/inf as None and enums as their values, plus ``type``.

    Raises:
        TypeError: ``rec`` is not one of the three published record kinds.
    """
    kind = RECORD_TYPES.get(type(rec))
    if kind is None:
        msg = f"record of type {type(rec).__name__} has no published payload"
        raise TypeError(msg)
    d = {k: _clean(v) for k, v in rec._asdict().items()}
    d["type"] = kind
    return d
