"""Analysis settings: validation, replace and dict round trip."""

from __future__ import annotations

import math

import pytest

from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.errors import AnalysisError


def test_defaults_are_ordered_and_round_trip() -> None:
    """The default thresholds are consistent and survive to_dict/from_dict."""
    s = AnalysisSettings()
    assert s.amplitude_quiet < s.linear_amplitude_max < s.amplitude_off < s.amplitude_on
    assert s.envelope_window_tau > 2 * math.pi / (1.0296 - 1.0023)
    assert AnalysisSettings.from_dict(s.to_dict()) == s


@pytest.mark.parametrize(("name", "value"), [
    ("settle_tau", -1.0), ("steady_window_tau", 0.0), ("amplitude_on", math.nan),
    ("psi_bound", math.inf), ("rate_on", -1e-6), ("jump_log", "0.3"),
])
def test_bad_numbers_name_the_setting(name: str, value: object) -> None:
    """A non-finite, negative or non-numeric setting fails, naming itself and the value."""
    with pytest.raises(AnalysisError, match=name):
        AnalysisSettings().replace(**{name: value})


@pytest.mark.parametrize(("name", "value"), [
    ("min_fit_cycles", 2), ("persist_cycles", 0), ("persist_cycles", 2.0),
    ("min_fit_cycles", True),
])
def test_counts_must_be_integers(name: str, value: object) -> None:
    """Cycle counts must be integers above their minimum."""
    with pytest.raises(AnalysisError, match=name):
        AnalysisSettings().replace(**{name: value})


def test_amplitude_thresholds_must_be_ordered() -> None:
    """quiet < off < on is enforced, so the hysteresis cannot be inverted."""
    with pytest.raises(AnalysisError, match="amplitude_off < amplitude_on"):
        AnalysisSettings(amplitude_off=0.06)


def test_unknown_key_is_rejected() -> None:
    """from_dict and replace refuse keys that are not settings."""
    with pytest.raises(AnalysisError, match="settle_time"):
        AnalysisSettings.from_dict({"settle_time": 1.0})
