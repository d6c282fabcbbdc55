"""Typed errors of seesaw_ros. Each message names the offending item and value."""

from __future__ import annotations

from collections.abc import Iterable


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


def close_matches(name: str, known: Iterable[str]) -> str:
    """``" (did you mean 'beta2'?)"`` for the known names closest to ``name``, else ``""``."""
    import difflib

    pool = list(known)
    # Case-insensitive first: 'BETA2' and 'Beta2' are one edit from nothing difflib sees.
    folded = [k for k in pool if k.lower() == name.lower()]
    near = folded or difflib.get_close_matches(name, pool, n=3, cutoff=0.6)
    return f" (did you mean {' or '.join(map(repr, near))}?)" if near else ""
