"""An ordered worker thread: queued calls run one at a time, in the order they came."""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from typing import Any


class OrderedWorker:
    """Runs queued calls on its own thread, in submission order, and passes each result to
    ``deliver`` (on that thread too), so the thread that submits never waits for them.

    A call (or ``deliver``) that raises stops the worker: what is still queued is dropped,
    and :meth:`check`, called from the owner's thread, raises the error there, so a failure
    is not lost in the thread. Not a pool: one thread, because the calls share state.
    """

    def __init__(self, deliver: Callable[[Any], None], *, name: str) -> None:
        self._deliver = deliver
        self._queue: queue.SimpleQueue[tuple[Callable[..., Any], tuple[Any, ...]] | None] = \
            queue.SimpleQueue()
        self._lock = threading.Lock()
        self._pending = 0
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    @property
    def pending(self) -> int:
        """Calls submitted and not yet finished (the worker's backlog)."""
        with self._lock:
            return self._pending

    def submit(self, call: Callable[..., Any], *args: Any) -> None:
        """Queue ``call(*args)``; its result goes to ``deliver`` after every earlier one."""
        with self._lock:
            if self._error is not None or not self._thread.is_alive():
                return
            self._pending += 1
        self._queue.put((call, args))

    def check(self) -> None:
        """Raise, in the caller's thread, the error that stopped the worker, if any."""
        if self._error is not None:
            msg = f"worker thread {self._thread.name!r} failed: {self._error!r}"
            raise RuntimeError(msg) from self._error

    def close(self) -> None:
        """Run everything queued, then end the thread (waits for it; idempotent)."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def _run(self) -> None:
        while (item := self._queue.get()) is not None:
            call, args = item
            try:
                self._deliver(call(*args))
            except BaseException as exc:  # noqa: BLE001 - handed to the owner by check()
                with self._lock:
                    self._error = exc
                    self._pending = 0
                return
            with self._lock:
                self._pending -= 1
