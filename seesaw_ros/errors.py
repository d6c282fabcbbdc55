"""Typed errors of seesaw_ros. Each message names the offending item and value."""

from __future__ import annotations


class SeesawError(Exception):
    """Base of every error the rig raises on purpose."""


class ParameterError(SeesawError, ValueError):
    """A model parameter is missing, unknown, non-finite or out of its allowed range."""


class ParameterFileError(ParameterError):
    """A parameter file cannot be read or holds unknown keys."""


class WindSpecError(SeesawError, ValueError):
    """A wind schedule or wind command is malformed or out of range."""


class SimulationError(SeesawError):
    """The simulator was used wrongly (for example advanced past the wind schedule)."""


class AnalysisError(SeesawError, ValueError):
    """The signal analysis was given inconsistent input."""


class BagError(SeesawError):
    """A bag is missing, empty, truncated, corrupt or cannot be written."""


class ExperimentError(SeesawError, ValueError):
    """An experiment file is malformed."""


class TheoryError(SeesawError, ValueError):
    """A theory computation was given invalid options or is outside its range of validity."""


class MessageError(SeesawError, ValueError):
    """A received message is malformed: not the JSON, layout or values its topic carries."""


class StudyError(ExperimentError):
    """A study file is malformed, or a study directory holds a different study."""
