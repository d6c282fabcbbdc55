"""What the simulator is told besides the model: its variant, numerical options and start.

Kept apart from the compiled kernels (:mod:`seesaw_ros.model.equations`, numba), so that
the nodes which only declare or check these (the wind node, the recorder, the CLI) do
not import numba: 0.35 s of CPU at each node's start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from seesaw_ros.errors import ParameterError

#: The model variants, by their codes in the compiled kernels (0, 1, 2, 3).
VARIANTS = ("full", "reduced", "linear", "no_absorber")
#: Components of a state, in the simulator's order (initial states, commands, the CLI).
STATE_KEYS = ("psi", "dpsi", "w", "dw")


@dataclass(frozen=True)
class SimulatorOptions:
    """Numerical options of the simulator.

    Attributes:
        sample_rate: output samples per unit tau (> 0).
        max_step: largest RK4 step; the step is ``1/(sample_rate*k)`` with the smallest
            integer ``k`` that keeps it at or below ``max_step``.
        psi_max: divergence bound: a run whose |psi| exceeds it ends with status
            ``diverged``. The paper's galloping amplitudes are below 1; 20 is far beyond
            anything quasi-steady theory describes.
    """

    sample_rate: float = 8.0
    max_step: float = 1.0 / 16.0
    psi_max: float = 20.0

    def __post_init__(self) -> None:
        for name in ("sample_rate", "max_step", "psi_max"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                msg = f"simulator option {name!r} = {v!r} is out of range (allowed: finite > 0)"
                raise ParameterError(msg)

    @property
    def steps_per_sample(self) -> int:
        """RK4 steps per output sample."""
        return max(1, math.ceil((1.0 / self.sample_rate) / self.max_step - 1e-9))

    @property
    def step(self) -> float:
        """The RK4 step in tau."""
        return 1.0 / (self.sample_rate * self.steps_per_sample)


def parse_state(text: str | dict[str, Any] | None) -> np.ndarray:
    """Initial state from ``'psi=0.5,dpsi=0,w=0,dw=0'`` or a mapping; omitted parts are 0."""
    y = np.zeros(4)
    if not text:
        return y
    items = text.items() if isinstance(text, dict) else (
        part.split("=", 1) if "=" in part else (part, None)
        for part in str(text).split(",") if part.strip())
    seen: set[str] = set()
    for key, value in items:
        key = str(key).strip()
        if key not in STATE_KEYS:
            msg = f"unknown state component {key!r} (known: {', '.join(STATE_KEYS)})"
            raise ParameterError(msg)
        if key in seen:
            msg = f"state component {key!r} is given twice in {text!r}; give it once"
            raise ParameterError(msg)
        seen.add(key)
        try:
            v = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            msg = f"state component {key!r} needs a number, got {value!r}"
            raise ParameterError(msg) from None
        if not math.isfinite(v):
            msg = f"state component {key!r} must be finite, got {v!r}"
            raise ParameterError(msg)
        y[STATE_KEYS.index(key)] = v
    return y
