"""``seesaw-rig watch``: the running rig as live plots in the terminal (plotext).

Three plots over the last ``--window`` τ: ψ and w (decimated as for Foxglove, see
``seesaw_ros.live``), the wind U, and the amplitude envelope; then a status line (τ, U,
amplitude, growth rate, onset state) and the last analysis events. On a terminal each frame
replaces the previous one; when stdout is not a terminal (a pipe, a file, CI) every frame
is printed after the other as plain text, headed ``--- frame N``.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shutil
import sys
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from seesaw_ros import live
from seesaw_ros.cli.options import number, positive_float, ros_namespace, timeout_seconds

#: Colour and marker of each line (no plotext legends: off a terminal they broke plotext 5).
STYLE = {"psi": ("blue", "hd"), "w": ("red", "dot"), "U": ("green", "hd"),
         "amplitude": ("magenta", "hd")}


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``watch`` sub-command."""
    w = sub.add_parser("watch", help="live terminal plots of a running rig: state, wind, "
                                     "amplitude envelope")
    w.add_argument("--namespace", default="/", type=ros_namespace)
    w.add_argument("--window", type=positive_float, default=600.0,
                   help="tau of history shown (default: %(default)s)")
    w.add_argument("--interval", type=positive_float, default=0.5,
                   help="seconds between frames (default: %(default)s)")
    w.add_argument("--frames", type=number(low=1, high=1e9, integer=True), default=None,
                   help="stop after this many frames (default: until Ctrl-C)")
    w.add_argument("--until-finished", action="store_true",
                   help="stop when the running experiment has ended and the analysis has "
                        "caught up, after its last frame")
    w.add_argument("--timeout", type=timeout_seconds, default=None,
                   help="stop after this many seconds (default: no limit)")
    w.add_argument("--size", metavar="COLSxROWS", type=_size, default=None,
                   help="plot size (default: the terminal's, or 100x36 when not a terminal)")
    w.set_defaults(func=cmd_watch)


def _size(text: str) -> tuple[int, int]:
    try:
        cols, rows = (int(v) for v in text.lower().split("x"))
    except ValueError:
        msg = f"--size {text!r}: give COLSxROWS, e.g. 100x36"
        raise argparse.ArgumentTypeError(msg) from None
    if cols < 40 or rows < 18:
        msg = f"--size {text!r}: at least 40x18"
        raise argparse.ArgumentTypeError(msg)
    return cols, rows


@dataclass
class History:
    """What a frame shows: recent state rows, winds, estimates and events."""

    window: float
    state: deque = field(default_factory=deque)
    wind: deque = field(default_factory=deque)
    estimates: deque = field(default_factory=deque)
    events: deque = field(default_factory=lambda: deque(maxlen=3))

    def add_state(self, rows: np.ndarray) -> None:
        """Shown state rows (t, psi, dpsi, w, dw, u) of one block."""
        if len(rows):
            self.state.extend(live.state_rows(rows))
            self.wind.append((float(rows[-1, 0]), float(rows[-1, 5])))
            self._trim()

    def add_estimate(self, estimate: dict[str, float]) -> None:
        """An ``analysis/estimate`` row."""
        self.estimates.append(live.estimate_row(estimate))
        self._trim()

    def add_event(self, event: dict[str, Any]) -> None:
        """An ``analysis/events`` payload."""
        self.events.append(live.event_row(event))

    def now(self) -> float:
        """The latest τ seen."""
        times = [q[-1]["t"] for q in (self.state, self.estimates) if q]
        return max(times, default=0.0)

    def _trim(self) -> None:
        start = self.now() - self.window
        while self.state and self.state[0]["t"] < start:
            self.state.popleft()
        while self.wind and self.wind[0][0] < start:
            self.wind.popleft()
        while self.estimates and self.estimates[0]["t"] < start:
            self.estimates.popleft()


def status_line(history: History) -> str:
    """``tau = 3000, U = 5.8, amplitude 0.0213, growth rate 0.00057 1/tau, state growing``."""
    if not history.estimates:
        u = f"{history.wind[-1][1]:.6g}" if history.wind else "?"
        return f"tau = {history.now():.6g}, U = {u}, no analysis estimate yet"
    e = history.estimates[-1]

    def num(x: float | None, fmt: str) -> str:
        return "-" if x is None else format(x, fmt)

    return (f"tau = {e['t']:.6g}, U = {e['u']:.6g}, amplitude {num(e['amplitude'], '.4g')}, "
            f"growth rate {num(e['growth_rate'], '.3g')} 1/tau, state {e['state']}")


def render(history: History, *, size: tuple[int, int], color: bool) -> str:
    """One frame: the three plots, the status line and the last events."""
    import plotext as plt

    cols, rows = size
    plt.clear_figure()
    plt.theme("pro" if color else "clear")
    plt.subplots(3, 1)
    plt.plotsize(cols, max(12, rows - 2 - len(history.events)))
    plots: Sequence[tuple[str, list[tuple[list[float], list[float], str]]]] = (
        ("psi (blocks) and w (dots)",
         [([r["t"] for r in history.state], [r[k] for r in history.state], k)
          for k in ("psi", "w")]),
        ("wind U", [([t for t, _ in history.wind], [u for _, u in history.wind], "U")]),
        ("amplitude envelope", [(
            [e["t"] for e in history.estimates if e["amplitude"] is not None],
            [e["amplitude"] for e in history.estimates if e["amplitude"] is not None],
            "amplitude")]),
    )
    now = history.now()
    for i, (title, series) in enumerate(plots, start=1):
        plt.subplot(i, 1)
        plt.title(title)
        plt.xlim(max(0.0, now - history.window), max(now, 1.0))
        for x, y, label in series:
            if x:
                line_color, marker = STYLE[label]
                plt.plot(x, y, marker=marker, color=line_color if color else None)
        if i == len(plots):
            plt.xlabel("tau")
    text = plt.build()
    if not color:
        text = _ANSI.sub("", text)
    lines = [text.rstrip(), status_line(history)]
    lines += [f"event: {e['text']} (tau = {e['t']:.6g})" for e in history.events]
    return "\n".join(lines)


#: Seconds the watch waits after an experiment's end for the analysis to reach it (its
#: estimates are not latched: a watch started after the end never gets them).
CATCH_UP_S = 3.0


def _ended(progress: list[dict], history: History, ended_at: float | None) -> bool:
    """The last experiment has ended, and the analysis has reached its end or had
    `CATCH_UP_S` seconds (since ``ended_at``, when the end was first seen) to."""
    t_end = progress[-1].get("t")
    last = history.estimates[-1]["t"] if history.estimates else -math.inf
    return (not isinstance(t_end, (int, float)) or last >= t_end
            or (ended_at is not None and time.monotonic() - ended_at >= CATCH_UP_S))


def cmd_watch(args: argparse.Namespace) -> int:
    """Draw frames until Ctrl-C, ``--frames``, ``--timeout`` or ``--until-finished``."""
    from seesaw_ros.launcher import StopSignals, rig_environment

    os.environ.update(rig_environment())
    from std_msgs.msg import Float64MultiArray

    from seesaw_ros.nodes.client import END_EVENTS, RigClient
    from seesaw_ros.nodes.common import state_samples
    from seesaw_ros.validate import estimate_row

    tty = sys.stdout.isatty()
    size = args.size or ((shutil.get_terminal_size().columns, shutil.get_terminal_size().lines)
                         if tty else (100, 36))
    history = History(args.window)
    decimator = live.Decimator()
    with StopSignals() as stop, RigClient(args.namespace, name="seesaw_rig_watch") as client:
        client.inputs.subscribe(
            Float64MultiArray, "state",
            lambda s: history.add_state(decimator.select(s, time.monotonic())), state_samples)
        client.inputs.subscribe(Float64MultiArray, "analysis/estimate", history.add_estimate,
                                lambda m: estimate_row("analysis/estimate", m.data))
        seen_events = 0
        ended_at: float | None = None
        start = time.monotonic()
        frame = 0
        while not stop.requested:
            client.spin_until(lambda: stop.requested, args.interval)
            for event in client.events[seen_events:]:
                history.add_event(event)
            seen_events = len(client.events)
            frame += 1
            end = bool(client.progress) and client.progress[-1].get("event") in END_EVENTS
            ended_at = (ended_at or time.monotonic()) if end else None
            done = ((args.until_finished and end and _ended(client.progress, history, ended_at))
                    or (args.frames is not None and frame >= args.frames)
                    or (args.timeout is not None and time.monotonic() - start >= args.timeout))
            text = render(history, size=size, color=tty)
            if tty:
                sys.stdout.write("\x1b[H\x1b[2J" + text + "\n")
            else:
                sys.stdout.write(f"--- frame {frame}\n{text}\n")
            sys.stdout.flush()
            if done:
                break
    return 0
