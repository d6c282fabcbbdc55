"""Settling plateaus: a level lasts until its amplitude has settled, decided in sim time.

A staircase or sweep level with a :class:`SettleRule` lasts at most its ``dwell``. From
``min_dwell`` after its start, at the fixed check points ``t0 + min_dwell + k*every``
(k = 0, 1, ...), the simulator asks :func:`is_settled` about the psi samples of the last
``window`` tau it integrated; the first check that says yes ends the level one sample
later. The decision is a pure function of the simulated trajectory at those sim times,
so the same experiment ends every level at the same sample however the machine is
loaded.

Settled means either of:

- the envelope is flat: the least-squares slope sigma of ln(cycle amplitude) over the
  window satisfies ``|sigma| <= tol`` (a limit cycle, within about tol/|lambda| in
  relative amplitude for an approach at rate lambda);
- the level is at rest: every cycle in the window is below ``rest`` (the trivial state,
  whose linear rate the analysis then measures; 0 turns this off).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np

from seesaw_ros.analysis.extrema import ExtremumDetector
from seesaw_ros.analysis.growth import fit_growth_rate
from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.fields import Key

#: Fewest cycles in a window (a slope over fewer is noise).
MIN_WINDOW_CYCLES = 10
#: The keys of a rule, declared (the schema document is generated from them).
SETTLE_KEYS = (
    Key("tol", {"type": "number", "exclusiveMinimum": 0}, "largest |sigma| of ln(cycle "
        "amplitude) over the window of a settled level, 1/tau", required=True),
    Key("window", {"type": "number", "minimum": MIN_WINDOW_CYCLES * 2.0 * math.pi},
        "trailing time the slope is fitted over, tau (at least 10 periods)", default=600.0),
    Key("every", {"type": "number", "exclusiveMinimum": 0}, "spacing of the check points, tau",
        default=200.0),
    Key("min_dwell", {"type": "number", "exclusiveMinimum": 0}, "time from the level start to "
        "the first check point, tau; at least window", default=1000.0),
    Key("rest", {"type": "number", "minimum": 0}, "a window whose cycles are all below this "
        "amplitude is settled too (at rest); 0 = off", default=0.0),
)
_KEYS = tuple(k.name for k in SETTLE_KEYS)


@dataclass(frozen=True)
class SettleRule:
    """When a level counts as settled (all times in tau, rates in 1/tau).

    Attributes:
        tol: largest |sigma| of a settled envelope.
        window: trailing time the slope is fitted over.
        every: spacing of the check points.
        min_dwell: time from the level start to the first check point; at least
            ``window``, so a check never reaches back before the level (its kick).
        rest: cycles all below this amplitude also count as settled (at rest); 0 = off.
    """

    tol: float
    window: float = 600.0
    every: float = 200.0
    min_dwell: float = 1000.0
    rest: float = 0.0

    def __post_init__(self) -> None:
        for key in _KEYS:
            value = getattr(self, key)
            x = float(value) if (isinstance(value, numbers.Real)
                                 and not isinstance(value, bool)) else math.nan
            if not math.isfinite(x) or x < 0.0 or (x == 0.0 and key != "rest"):
                low = ">= 0" if key == "rest" else "> 0"
                msg = f"settle.{key} must be a finite number {low}, got {value!r}"
                raise WindSpecError(msg)
            object.__setattr__(self, key, x)
        if self.window < MIN_WINDOW_CYCLES * 2.0 * math.pi:
            msg = (f"settle.window = {self.window!r} tau holds fewer than "
                   f"{MIN_WINDOW_CYCLES} cycles; give at least "
                   f"{MIN_WINDOW_CYCLES * 2.0 * math.pi:.0f} tau")
            raise WindSpecError(msg)
        if self.min_dwell < self.window:
            msg = (f"settle.min_dwell = {self.min_dwell!r} is shorter than settle.window = "
                   f"{self.window!r}; the first check would reach back before the level")
            raise WindSpecError(msg)

    def check_times(self, t0: float, t1: float) -> list[float]:
        """The check points of a level [t0, t1) (the level may end at none of them)."""
        n = math.floor((t1 - t0 - self.min_dwell) / self.every + 1e-9)
        return [t0 + self.min_dwell + k * self.every for k in range(max(0, n + 1))
                if t0 + self.min_dwell + k * self.every < t1]

    def to_dict(self) -> dict[str, float]:
        """JSON-ready form; :func:`settle_from_dict` inverts it."""
        return {k: getattr(self, k) for k in _KEYS}


def settle_from_dict(d: Any, *, where: str = "settle") -> SettleRule:
    """Validated rule from its mapping form.

    Raises:
        WindSpecError: an unknown or missing key or a bad value, named with ``where``.
    """
    if not isinstance(d, dict):
        msg = f"{where} must be a mapping with {', '.join(_KEYS)}, got {d!r}"
        raise WindSpecError(msg)
    for key in d:
        if key not in _KEYS:
            msg = f"{where}.{key} is not a key of a settle rule (allowed: {', '.join(_KEYS)})"
            raise WindSpecError(msg)
    if "tol" not in d:
        msg = f"{where}.tol is required (largest |growth rate| of a settled level, 1/tau)"
        raise WindSpecError(msg)
    try:
        return SettleRule(**d)
    except WindSpecError as exc:
        text = str(exc)
        raise WindSpecError(text.replace("settle.", f"{where}.", 1)) from None


def envelope_slope(t: np.ndarray, psi: np.ndarray) -> tuple[float, float, int]:
    """(sigma, largest cycle amplitude, cycles) of the samples; sigma NaN below 3 cycles.

    A cycle is a maximum after a minimum after a maximum, as the analysis assembles them
    (:class:`~seesaw_ros.analysis.extrema.CycleAssembler`), here over whole arrays.
    """
    ext = ExtremumDetector().push(np.asarray(t, float), np.asarray(psi, float))
    k = ext.kind
    close = np.flatnonzero((k[2:] > 0) & (k[1:-1] < 0) & (k[:-2] > 0)) + 2
    amp = 0.5 * (ext.value[close] - ext.value[close - 1])
    tm = 0.5 * (ext.t[close - 1] + ext.t[close])
    keep = amp > 0.0
    amp, tm = amp[keep], tm[keep]
    if amp.size < 3:
        return math.nan, float(amp.max(initial=0.0)), int(amp.size)
    return fit_growth_rate(tm, amp).slope, float(amp.max()), int(amp.size)


def is_settled(rule: SettleRule, t: np.ndarray, psi: np.ndarray) -> bool:
    """Whether the samples (the last ``rule.window`` of a level) are settled."""
    sigma, largest, n = envelope_slope(t, psi)
    if rule.rest > 0.0 and largest < rule.rest:
        return True
    return n >= MIN_WINDOW_CYCLES and abs(sigma) <= rule.tol
