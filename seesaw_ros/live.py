"""What the live views show: state thinned to a display rate, and typed JSON rows.

Pure core (no rclpy, no foxglove): the Foxglove node (``seesaw_ros.nodes.live_view``) and
the terminal view (``seesaw-rig watch``) both take their rows and schemas from here.

The simulator publishes every sample (8 per τ by default, in blocks of up to 1024 τ);
``joint_states`` is one sample per block, far too few to show a waveform. `Decimator`
keeps one sample per ``1/display_rate`` τ of sim time (2 per τ by default: about 12.6 per
oscillation period of 2π τ), and at most ``max_rate`` of them per wall-clock second, so a
run far faster than real time does not flood the viewer.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from seesaw_ros.errors import ParameterError

#: Default samples per τ of the decimated state (about 12.6 per period of 2π τ).
DEFAULT_DISPLAY_RATE = 2.0
#: Default most state rows per wall-clock second.
DEFAULT_MAX_RATE = 500.0
#: Onset state names in the order of their codes in ``analysis/estimate``.
ONSET_STATES = ("quiet", "growing", "galloping", "decaying", "restabilized", "diverged")

_NUMBER = {"type": "number"}
_NULLABLE = {"type": ["number", "null"]}


def _schema(title: str, description: str, properties: Mapping[str, tuple[dict, str]],
            *, extra: bool = False) -> dict[str, Any]:
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": {k: {**kind, "description": text} for k, (kind, text) in properties.items()},
        "required": list(properties),
        "additionalProperties": extra,
    }


STATE_SCHEMA = _schema("seesaw_ros.live.State", "one state sample, decimated to the display rate", {
    "t": (_NUMBER, "sample time, tau"),
    "psi": (_NUMBER, "seesaw rotation psi (scaled)"),
    "w": (_NUMBER, "absorber deflection w (units of d)"),
    "u": (_NUMBER, "wind U applied at t"),
})
WIND_SCHEMA = _schema("seesaw_ros.live.Wind", "the wind applied at the end of a state block", {
    "t": (_NUMBER, "time of the block's last sample, tau"),
    "u": (_NUMBER, "wind U"),
})
ESTIMATE_SCHEMA = _schema("seesaw_ros.live.Estimate", "the running analysis, one per state block", {
    "t": (_NUMBER, "time of the block's last sample, tau"),
    "u": (_NUMBER, "wind U at t"),
    "amplitude": (_NULLABLE, "amplitude envelope: amplitude of the last cycle of psi"),
    "frequency": (_NULLABLE, "frequency of the last cycle, rad/tau"),
    "growth_rate": (_NULLABLE, "envelope slope d ln(amplitude)/d tau, 1/tau"),
    "state": ({"type": "string", "enum": list(ONSET_STATES)}, "onset state"),
    "state_code": ({"type": "integer"}, "onset state as its code in analysis/estimate"),
})
EVENT_SCHEMA = _schema("seesaw_ros.live.Event", "an analysis event, as on analysis/events", {
    "type": ({"type": "string"}, "transition or boundary"),
    "kind": ({"type": "string"}, "new onset state, or the boundary's kind"),
    "t": (_NUMBER, "tau"),
    "u": (_NUMBER, "wind U"),
    "text": ({"type": "string"}, "one line for a log panel"),
}, extra=True)

#: Live channels (relative to the rig's namespace) and their schemas.
CHANNELS: dict[str, dict[str, Any]] = {
    "live/state": STATE_SCHEMA,
    "live/wind": WIND_SCHEMA,
    "live/estimate": ESTIMATE_SCHEMA,
    "live/events": EVENT_SCHEMA,
}


def channel_topic(namespace: str, name: str) -> str:
    """``/rig1/live/state`` for namespace ``/rig1`` and channel ``live/state``."""
    return f"{namespace.rstrip('/')}/{name}"


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def time_ns(t: float) -> int:
    """Sim time τ as a message stamp in ns (one τ is one second of ROS time)."""
    return max(0, round(t * 1e9))


class Decimator:
    """Picks the state rows to show: one per ``1/display_rate`` τ, at most ``max_rate`` per s.

    A row is kept when it is the first one in a new bin ``floor(t * display_rate)``, so the
    kept rows lie on a fixed grid whatever the block boundaries. When more rows are due than
    the wall-clock budget allows (a token bucket of ``max_rate`` per second, one second
    deep), an evenly spaced subset is kept and the rest counted in `dropped`.
    """

    def __init__(self, display_rate: float = DEFAULT_DISPLAY_RATE,
                 max_rate: float = DEFAULT_MAX_RATE) -> None:
        """Check the rates.

        Raises:
            ParameterError: a rate that is not a finite number > 0.
        """
        for name, value in (("display_rate", display_rate), ("max_rate", max_rate)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value <= 0:
                msg = f"{name} must be a finite number > 0 (rows per tau / per s), got {value!r}"
                raise ParameterError(msg)
        self.display_rate = float(display_rate)
        self.max_rate = float(max_rate)
        self.dropped = 0
        self._last_bin = -math.inf
        self._tokens = self.max_rate
        self._wall: float | None = None

    def reset(self) -> None:
        """Start afresh (a new run whose time may start anywhere)."""
        self._last_bin = -math.inf

    def select(self, samples: np.ndarray, wall_s: float) -> np.ndarray:
        """The rows of ``samples`` (n × 6 state rows) to show, given the wall clock in s."""
        if not len(samples):
            return samples[:0]
        bins = np.floor(samples[:, 0] * self.display_rate)
        first = np.flatnonzero(np.r_[True, bins[1:] != bins[:-1]])
        first = first[bins[first] > self._last_bin]
        if not len(first):
            return samples[:0]
        self._last_bin = float(bins[first[-1]])
        if self._wall is not None:
            self._tokens = min(self.max_rate,
                               self._tokens + max(0.0, wall_s - self._wall) * self.max_rate)
        self._wall = wall_s
        room = int(self._tokens)
        if len(first) > room:
            self.dropped += len(first) - room
            first = first[np.linspace(0, len(first) - 1, room).round().astype(int)] \
                if room else first[:0]
        self._tokens -= len(first)
        return samples[first]


def state_rows(samples: np.ndarray) -> list[dict[str, float]]:
    """Rows of the ``live/state`` channel from state rows (t, psi, dpsi, w, dw, u)."""
    return [{"t": float(r[0]), "psi": float(r[1]), "w": float(r[3]), "u": float(r[5])}
            for r in samples]


def estimate_row(estimate: Mapping[str, float]) -> dict[str, Any]:
    """A ``live/estimate`` row from an estimate mapping (``validate.estimate_row``)."""
    code = int(estimate["state"])
    return {"t": float(estimate["t"]), "u": float(estimate["u"]),
            "amplitude": _finite(estimate["amplitude"]),
            "frequency": _finite(estimate["frequency"]),
            "growth_rate": _finite(estimate["growth_rate"]),
            "state": ONSET_STATES[code] if 0 <= code < len(ONSET_STATES) else "unknown",
            "state_code": code}


def event_text(event: Mapping[str, Any]) -> str:
    """One line for an ``analysis/events`` payload."""
    u = event.get("u")
    at = f"U = {u:.4g}" if isinstance(u, (int, float)) else "U = ?"
    if event.get("type") == "transition":
        return f"{event.get('previous')} -> {event.get('kind')} at {at}"
    if event.get("type") == "boundary":
        return f"{event.get('kind')} boundary {at} ({event.get('direction')} leg)"
    return f"{event.get('type')} {event.get('kind')} at {at}"


def event_row(event: Mapping[str, Any]) -> dict[str, Any]:
    """A ``live/events`` row: the ``analysis/events`` payload plus a ``text`` line."""
    return {**event, "type": str(event.get("type", "")), "kind": str(event.get("kind", "")),
            "text": event_text(event)}
