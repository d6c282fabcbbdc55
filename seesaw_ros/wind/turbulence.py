"""Turbulent wind: the gust and buffeting spec a profile may carry, and the target spectra.

The applied wind is U(t) = Ubar(t) * (1 + I_u * xi(t)), with Ubar the profile's schedule
and xi a unit-variance process with the von Karman longitudinal spectrum of integral time
scale T_L (``model: von_karman``) or white noise on the gust grid (``model: white``, for
tests). A buffeting load, an independent unit-variance band-limited process b(t) times its
own intensity I_b, adds eps * mu^2 * I_b * b(t) to the aerodynamic moment (a fluctuating
normal-force coefficient). The series themselves are generated inside the simulator from
``seed`` (:mod:`seesaw_ros.model.gust`); docs/turbulence.md says how and why. No ROS here.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from seesaw_ros.errors import WindSpecError

MODELS = ("von_karman", "white")
#: Largest gust intensity I_u (wind-tunnel flows have a few percent, the field 10-20 %).
INTENSITY_MAX = 0.5
#: Largest buffeting intensity I_b (rms of the fluctuating normal-force coefficient).
BUFFETING_MAX = 1.0
#: Longest integral time scale, tau; a longer one (or length_scale / Ubar at low wind) is
#: clamped to it. 1e4 tau is longer than any plateau of the shipped experiments.
TIME_SCALE_MAX = 1e4
#: Shortest integral time scale, tau (far below a structural period of 2*pi).
TIME_SCALE_MIN = 1e-2
#: Largest buffeting bandwidth, rad/tau (the gust grid's Nyquist is 32*pi at the default step).
BANDWIDTH_MAX = 100.0
SEED_MAX = 2**63 - 1
#: Corner of the von Karman shape (1 + 70.8 (f T_L)^2)^(-5/6) in omega*T_L.
VK_CORNER = 2.0 * math.pi / math.sqrt(70.8)
#: Poles and zeros (in omega*T_L) of the rational fit H(s) = prod(1 + s/z) / prod(1 + s/p)
#: to sqrt of the von Karman shape: |H|^2 is within 0.15 % of it for omega*T_L in
#: [1e-3, 1e4] (a least-squares fit of log|H|^2; tests/core/wind/test_turbulence.py checks).
VK_POLES = (7.81007e-01, 1.76669e+00, 5.64179e+00, 1.88896e+01, 6.35578e+01, 2.13984e+02,
            7.21538e+02, 2.47087e+03, 1.00926e+04)
VK_ZEROS = (1.48116e+00, 4.62152e+00, 1.54342e+01, 5.19179e+01, 1.74782e+02, 5.89037e+02,
            2.00601e+03, 7.66245e+03)

_KEYS = ("intensity", "time_scale", "length_scale", "seed", "model", "buffeting")
_BUFFETING_KEYS = ("intensity", "bandwidth")


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:57]}..."


def _fail(where: str, key: str, problem: str) -> WindSpecError:
    return WindSpecError(f"{where}.{key} {problem}")


def _number(where: str, key: str, value: Any, low: float, high: float, *,
            zero_ok: bool = True) -> float:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    x = float(value) if ok else math.nan
    if not math.isfinite(x):
        raise _fail(where, key, f"must be a finite number, got {_show(value)}")
    if x < low or x > high or (x == low and not zero_ok):
        rel = ">=" if zero_ok else ">"
        raise _fail(where, key, f"must be {rel} {low:g} and <= {high:g}, got {x!r}")
    return x


@dataclass(frozen=True)
class Buffeting:
    """Band-limited buffeting: unit-variance b(t), one-pole spectrum of corner ``bandwidth``.

    Attributes:
        intensity: I_b, rms of the fluctuating normal-force coefficient.
        bandwidth: corner of the low-pass, rad/tau (flat below it, -20 dB/decade above).
    """

    intensity: float
    bandwidth: float = 10.0

    def __post_init__(self) -> None:
        where = "turbulence.buffeting"
        object.__setattr__(self, "intensity", _number(where, "intensity", self.intensity,
                                                      0.0, BUFFETING_MAX))
        object.__setattr__(self, "bandwidth", _number(where, "bandwidth", self.bandwidth,
                                                      0.0, BANDWIDTH_MAX, zero_ok=False))

    def to_dict(self) -> dict[str, float]:
        """JSON-ready form."""
        return {"intensity": self.intensity, "bandwidth": self.bandwidth}


@dataclass(frozen=True)
class Turbulence:
    """The turbulence of a profile (see the module docstring).

    Attributes:
        intensity: I_u, the gust's rms relative to the mean wind.
        seed: the random seed; the same seed gives bit-identical gusts.
        model: 'von_karman' or 'white'.
        time_scale: T_L, tau (von_karman: this or ``length_scale``).
        length_scale: L in U*tau (the distance the wind travels); T_L = L / Ubar of each
            plateau (Taylor's frozen turbulence), clamped to TIME_SCALE_MAX.
        buffeting: the independent buffeting load, or None.
    """

    intensity: float
    seed: int
    model: str = "von_karman"
    time_scale: float | None = None
    length_scale: float | None = None
    buffeting: Buffeting | None = None

    def __post_init__(self) -> None:
        where = "turbulence"
        object.__setattr__(self, "intensity", _number(where, "intensity", self.intensity,
                                                      0.0, INTENSITY_MAX))
        seed = self.seed
        if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not (
                0 <= seed <= SEED_MAX):
            raise _fail(where, "seed", f"must be an integer 0 .. 2**63 - 1, got {_show(seed)}")
        object.__setattr__(self, "seed", int(seed))
        if self.model not in MODELS:
            msg = f"must be one of {', '.join(MODELS)}, got {_show(self.model)}"
            raise _fail(where, "model", msg)
        scales = [k for k in ("time_scale", "length_scale") if getattr(self, k) is not None]
        if self.model == "white" and scales:
            msg = "does not apply to model 'white' (white noise has no time scale)"
            raise _fail(where, scales[0], msg)
        if self.model == "von_karman" and len(scales) != 1:
            msg = ("needs exactly one of time_scale (T_L, tau) or length_scale "
                   f"(L, U*tau) for model 'von_karman', got {len(scales)}")
            raise WindSpecError(f"{where} {msg}")
        if self.time_scale is not None:
            object.__setattr__(self, "time_scale", _number(
                where, "time_scale", self.time_scale, TIME_SCALE_MIN, TIME_SCALE_MAX))
        if self.length_scale is not None:
            object.__setattr__(self, "length_scale", _number(
                where, "length_scale", self.length_scale, 0.0, TIME_SCALE_MAX * 50.0,
                zero_ok=False))
        if self.buffeting is not None and not isinstance(self.buffeting, Buffeting):
            raise _fail(where, "buffeting", f"must be a Buffeting, got {_show(self.buffeting)}")

    def scale_at(self, u: float) -> float:
        """T_L at mean wind ``u`` (0 for white noise), tau."""
        if self.model == "white":
            return 0.0
        if self.time_scale is not None:
            return self.time_scale
        assert self.length_scale is not None
        return TIME_SCALE_MAX if u <= 0.0 else min(TIME_SCALE_MAX, max(
            TIME_SCALE_MIN, self.length_scale / u))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form; :func:`turbulence_from_dict` inverts it."""
        d: dict[str, Any] = {"intensity": self.intensity, "seed": self.seed,
                             "model": self.model}
        for key in ("time_scale", "length_scale"):
            if getattr(self, key) is not None:
                d[key] = getattr(self, key)
        if self.buffeting is not None:
            d["buffeting"] = self.buffeting.to_dict()
        return d

    def summary(self) -> str:
        """Short human description."""
        if self.model == "white":
            scale = "white"
        elif self.time_scale is not None:
            scale = f"von Karman T_L={self.time_scale:.6g} tau"
        else:
            scale = f"von Karman L={self.length_scale:.6g} U*tau"
        buff = ("" if self.buffeting is None else
                f", buffeting {self.buffeting.intensity:.3g} to {self.buffeting.bandwidth:.3g}"
                " rad/tau")
        return f"turbulence I_u={self.intensity:.3g} {scale} seed {self.seed}{buff}"


def turbulence_from_dict(d: Any, *, where: str = "turbulence") -> Turbulence:
    """Validated turbulence from its mapping form.

    Raises:
        WindSpecError: an unknown or missing key or a bad value, named with ``where``.
    """
    if isinstance(d, Turbulence):
        return d
    if not isinstance(d, Mapping):
        msg = (f"{where} must be a mapping with intensity, seed and time_scale or "
               f"length_scale, got {_show(d)}")
        raise WindSpecError(msg)
    for key in d:
        if key not in _KEYS:
            msg = f"{where}.{key} is not a key of turbulence (allowed: {', '.join(_KEYS)})"
            raise WindSpecError(msg)
    for key, why in (("intensity", "the gust rms relative to the mean wind, e.g. 0.05"),
                     ("seed", "an integer; the same seed gives the same gusts")):
        if key not in d:
            raise WindSpecError(f"{where}.{key} is required ({why})")
    args = {k: v for k, v in d.items() if k != "buffeting"}
    try:
        if "buffeting" in d:
            args["buffeting"] = _buffeting(d["buffeting"])
        return Turbulence(**args)
    except WindSpecError as exc:
        text = str(exc)
        raise WindSpecError(text.replace("turbulence", where, 1)) from None


def _buffeting(d: Any) -> Buffeting:
    where = "turbulence.buffeting"
    if not isinstance(d, Mapping):
        raise WindSpecError(f"{where} must be a mapping with intensity, got {_show(d)}")
    for key in d:
        if key not in _BUFFETING_KEYS:
            msg = (f"{where}.{key} is not a key of buffeting "
                   f"(allowed: {', '.join(_BUFFETING_KEYS)})")
            raise WindSpecError(msg)
    if "intensity" not in d:
        raise WindSpecError(f"{where}.intensity is required (rms load coefficient)")
    return Buffeting(**d)


def von_karman_psd(f: np.ndarray | float, time_scale: float) -> np.ndarray:
    """One-sided PSD of unit variance, per cycle/tau: 4 T_L / (1 + 70.8 (f T_L)^2)^(5/6)."""
    f = np.asarray(f, dtype=np.float64)
    return 4.0 * time_scale / (1.0 + 70.8 * (f * time_scale) ** 2) ** (5.0 / 6.0)


def fit_psd(omega_tl: np.ndarray) -> np.ndarray:
    """|H|^2 of the rational fit at omega*T_L (relative to its value at 0)."""
    s2 = np.asarray(omega_tl, dtype=np.float64) ** 2
    out = np.ones_like(s2)
    for p in VK_POLES:
        out /= 1.0 + s2 / p**2
    for z in VK_ZEROS:
        out *= 1.0 + s2 / z**2
    return out
