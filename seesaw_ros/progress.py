"""Progress of a long command on stderr, one line rewritten in place.

Shown only when stderr is a terminal and the command was not given ``--quiet``, so
stdout (results, JSON) and piped or logged stderr stay clean. Core functions take a
plain ``progress(what)`` callable (:data:`Report`) and never know how it is shown.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from types import TracebackType
from typing import TYPE_CHECKING, TextIO

if TYPE_CHECKING:
    from typing_extensions import Self

#: What a core function calls as it starts each stage: ``progress("fig2a")``.
Report = Callable[[str], None]
#: Redraws closer together than this (seconds) are skipped, except the last.
MIN_INTERVAL = 0.1


def silent(_what: str) -> None:
    """A :data:`Report` that shows nothing."""


def _is_tty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


class Progress:
    """``label [i/n] what (12 s)`` on ``stream`` (stderr), rewritten as stages start.

    Call the object with the name of each stage as it starts; with ``total`` the stage
    number is shown against it. Used as a context manager, it ends the line on exit.

    Args:
        label: the command, e.g. ``figures``.
        total: how many stages there are (None: not known).
        quiet: show nothing.
        stream: where to draw (default: ``sys.stderr``); nothing unless it is a TTY.
    """

    def __init__(self, label: str, total: int | None = None, *, quiet: bool = False,
                 stream: TextIO | None = None) -> None:
        self.label = label
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = not quiet and _is_tty(self.stream)
        self.count = 0
        self.start = time.monotonic()
        self._drawn = 0.0
        self._width = 0
        self._last = ""

    def __call__(self, what: str) -> None:
        """Stage ``what`` starts."""
        self.count += 1
        self._last = what
        now = time.monotonic()
        done = self.total is not None and self.count >= self.total
        if done or now - self._drawn >= MIN_INTERVAL:
            self._draw(what, now)

    def _draw(self, what: str, now: float) -> None:
        if not self.enabled:
            return
        step = f"[{self.count}/{self.total}] " if self.total else ""
        text = f"{self.label}: {step}{what} ({now - self.start:.0f} s)"
        pad = max(self._width - len(text), 0)
        try:
            self.stream.write("\r" + text + " " * pad)
            self.stream.flush()
        except (OSError, ValueError):
            self.enabled = False
            return
        self._width, self._drawn = len(text), now

    def close(self, what: str = "done") -> None:
        """Draw the last stage with ``what`` and end the line (nothing if nothing was
        drawn)."""
        if not self.enabled or not self._width:
            return
        self._draw(f"{self._last}, {what}" if self._last else what, time.monotonic())
        try:
            self.stream.write("\n")
            self.stream.flush()
        except (OSError, ValueError):
            pass
        self._width = 0

    def __enter__(self) -> Self:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close("done" if kind is None else "stopped")
