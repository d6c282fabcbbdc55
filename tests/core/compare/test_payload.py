"""record_payload: the JSON form of analysis records."""

from __future__ import annotations

import json
import math

import pytest

from seesaw_ros.analysis.payload import record_payload
from seesaw_ros.analysis.records import (
    BoundaryEstimate, CycleEstimate, OnsetEvent, OnsetState, PlateauReport,
)


def test_payload_types_nan_and_enums() -> None:
    """NaN becomes None, OnsetState its value, and each kind gets its 'type'."""
    ev = OnsetEvent(OnsetState.GROWING, OnsetState.QUIET, 1.0, 4.25, 0.002)
    pl = PlateauReport(4.0, 0.0, 10.0, "up", math.nan, math.nan, -1e-5, 1e-7, 1.0, 12,
                       "linear", OnsetState.QUIET)
    b = BoundaryEstimate(4.05, "up", "onset", 4.0, 4.25, -1e-5, 5e-5, "amplitude_collapse",
                         math.nan, 12.0)
    assert record_payload(ev) == {"kind": "growing", "previous": "quiet", "t": 1.0, "u": 4.25,
                                  "amplitude": 0.002, "type": "transition"}
    d = record_payload(pl)
    assert d["type"] == "plateau" and d["amplitude"] is None and d["final_state"] == "quiet"
    assert record_payload(b)["u_stderr"] is None and record_payload(b)["type"] == "boundary"
    json.dumps([record_payload(r) for r in (ev, pl, b)], allow_nan=False)


def test_payload_refuses_cycle_estimates() -> None:
    """Cycle estimates are not published, so they have no payload."""
    with pytest.raises(TypeError, match="CycleEstimate"):
        record_payload(CycleEstimate(1.0, 0.5, 0.1, 0.0, 6.28, 1.0, 1.0))
