"""analyze(): the offline entry point equals the online analyzer."""

from __future__ import annotations

import pytest

from seesaw_ros.analysis import (
    AnalysisSettings,
    BoundaryEstimate,
    CycleEstimate,
    OnlineAnalyzer,
    OnsetEvent,
    PlateauReport,
    analyze,
)
from seesaw_ros.errors import AnalysisError
from tests.core.analysis.helpers import assert_identical
from tests.core.analysis.synthetic import staircase


@pytest.fixture(scope="module")
def stream():
    return staircase([(0.9, 1500.0), (1.1, 1500.0), (1.2, 800.0)], ramp_tau=10.0)


def test_mapping_and_sequence_give_the_online_result(stream) -> None:
    """A dict (with extra keys), a 6-sequence and the online analyzer agree exactly."""
    settings = AnalysisSettings(settle_tau=300.0)
    online = OnlineAnalyzer(settings)
    ref = online.feed(*stream.columns()) + online.finish()
    extra = {**stream.as_dict(), "w_ref": stream.w}
    for samples in (extra, stream.columns()):
        r = analyze(samples, settings)
        assert_identical(list(r.outputs), ref)
        assert r.final_state is online.state
    r = analyze(extra, settings)
    assert r.cycles == tuple(o for o in ref if isinstance(o, CycleEstimate))
    assert r.events == tuple(o for o in ref if isinstance(o, OnsetEvent))
    assert r.plateaus == tuple(o for o in ref if isinstance(o, PlateauReport))
    assert r.boundaries == tuple(o for o in ref if isinstance(o, BoundaryEstimate))
    assert len(r.plateaus) == 3 and len(r.boundaries) == 1


def test_missing_column_is_named(stream) -> None:
    """A mapping without 'dw' fails naming it; a sequence must have six arrays."""
    d = stream.as_dict()
    del d["dw"]
    with pytest.raises(AnalysisError, match="'dw'"):
        analyze(d)
    with pytest.raises(AnalysisError, match="got 5"):
        analyze(stream.columns()[:5])
