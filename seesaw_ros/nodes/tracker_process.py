"""The modal tracker in a process of its own, fed in order, its outputs delivered in order.

The analysis node's identification used to run on a thread of the node. Both threads
are Python, so they shared one core through the GIL: on the gusty sweep of
``bench/pipeline.py`` the threaded tracker finished no sooner than calling it inline.
Here a child process (``python -m seesaw_ros.nodes.tracker_process``, which imports the
tracker and numpy only: no rclpy, no numba) runs the same
:class:`~seesaw_ros.analysis.modal_stream.ModalTracker` calls, in the order submitted, on
the other core. The results are the same records, in the same order.

The protocol is pickled tuples over the child's stdin and a private copy of its stdout
(the child points its fd 1 at stderr, so a stray print cannot break the stream): requests
``("feed", rows, wind)``, ``("finish",)``, ``("restart",)``, each answered by
``("out", records)``, or ``("error", traceback)`` after which the child exits. The child
ignores the stop signals (a Ctrl-C reaches the whole process group; the node stops it by
closing its stdin once everything queued is sent) and dies with its parent.
"""

from __future__ import annotations

import os
import pickle
import queue
import signal
import subprocess
import sys
import threading
import traceback
from collections.abc import Callable
from typing import IO, Any

from seesaw_ros.launcher import STOP_SIGNALS, die_with_parent

#: Longest wait (s) in :meth:`TrackerProcess.close` for the child to answer what is queued.
CLOSE_SECONDS = 8.0


class TrackerProcess:
    """Runs a ModalTracker's ``feed``/``finish`` in a child process, in submission order,
    and passes each call's output list to ``deliver`` (on a reader thread).

    A failed call, or a child that dies, stops it: what is still queued is dropped, and
    :meth:`check`, called from the owner's thread, raises the error there.
    """

    def __init__(self, deliver: Callable[[list[Any]], None], *,
                 name: str = "identification") -> None:
        self.name = name
        self._deliver = deliver
        self._lock = threading.Lock()
        self._pending = 0
        self._error: str | None = None
        self._closing = False
        # The stop signals stay blocked in the child (the mask survives exec) until it
        # ignores them: one that came during its start-up used to kill it.
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        try:
            self._proc = subprocess.Popen([sys.executable, "-m", __name__],
                                          stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        self._requests: queue.SimpleQueue[tuple[Any, ...] | None] = queue.SimpleQueue()
        self._sender = threading.Thread(target=self._send, name=f"{name}-send", daemon=True)
        self._reader = threading.Thread(target=self._read, name=f"{name}-read", daemon=True)
        self._sender.start()
        self._reader.start()

    @property
    def pending(self) -> int:
        """Calls submitted and not yet answered (the child's backlog)."""
        with self._lock:
            return self._pending

    def feed(self, rows: Any, wind: Any = None) -> None:
        """Queue ``ModalTracker.feed(rows, wind)``."""
        self._submit(("feed", rows, wind))

    def finish(self) -> None:
        """Queue ``ModalTracker.finish()``."""
        self._submit(("finish",))

    def restart(self) -> None:
        """Queue a fresh tracker (the analysis restarted); its answer is an empty list."""
        self._submit(("restart",))

    def check(self) -> None:
        """Raise, in the caller's thread, the error that stopped the child, if any."""
        if self._error is not None:
            msg = f"{self.name} process failed: {self._error}"
            raise RuntimeError(msg)

    def close(self, timeout: float = CLOSE_SECONDS) -> None:
        """Answer everything queued, then end the child (idempotent). A child that has not
        answered within ``timeout`` seconds is killed, and :meth:`check` says so."""
        with self._lock:
            if self._closing:
                return
            self._closing = True
        self._requests.put(None)
        self._reader.join(timeout)
        if self._reader.is_alive() or self._proc.poll() is None:
            try:
                self._proc.wait(max(0.0, timeout / 4))
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
                self._fail(f"no answer within {timeout:g} s: killed")
        self._sender.join(1.0)
        self._reader.join(1.0)

    def _submit(self, request: tuple[Any, ...]) -> None:
        with self._lock:
            if self._error is not None or self._closing:
                return
            self._pending += 1
        self._requests.put(request)

    def _fail(self, why: str) -> None:
        with self._lock:
            if self._error is None:
                self._error = why
            self._pending = 0

    def _send(self) -> None:
        pipe = self._proc.stdin
        assert pipe is not None
        try:
            while (request := self._requests.get()) is not None:
                if self._error is not None:
                    continue
                pickle.dump(request, pipe, protocol=pickle.HIGHEST_PROTOCOL)
                pipe.flush()
        except (BrokenPipeError, OSError):
            pass  # the child is gone: the reader reports how
        finally:
            try:
                pipe.close()
            except OSError:
                pass

    def _read(self) -> None:
        pipe = self._proc.stdout
        assert pipe is not None
        while True:
            try:
                kind, value = pickle.load(pipe)
            except (EOFError, OSError, pickle.UnpicklingError):
                code = self._proc.wait()
                with self._lock:
                    unanswered = self._pending
                if unanswered or not self._closing or code:
                    self._fail(f"exited with code {code}, {unanswered} call(s) unanswered")
                return
            if kind == "error":
                self._fail(str(value).strip().splitlines()[-1] if value else "unknown error")
                sys.stderr.write(f"{self.name} process failed:\n{value}")
                continue
            try:
                self._deliver(value)
            except BaseException as exc:  # noqa: BLE001 - handed to the owner by check()
                self._fail(f"delivering its output: {exc!r}")
                self._proc.kill()
                continue
            with self._lock:
                self._pending = max(0, self._pending - 1)


def _serve(requests: IO[bytes], answers: IO[bytes]) -> int:
    from seesaw_ros.analysis.modal_stream import ModalTracker

    tracker = ModalTracker()
    while True:
        try:
            request = pickle.load(requests)
        except EOFError:
            return 0
        try:
            op = request[0]
            if op == "feed":
                out = tracker.feed(request[1], request[2])
            elif op == "finish":
                out = tracker.finish()
            elif op == "restart":
                tracker, out = ModalTracker(), []
            else:
                msg = f"unknown request {op!r}"
                raise ValueError(msg)
        except Exception:  # noqa: BLE001 - reported to the parent, which raises it
            pickle.dump(("error", traceback.format_exc()), answers)
            answers.flush()
            return 1
        pickle.dump(("out", out), answers, protocol=pickle.HIGHEST_PROTOCOL)
        answers.flush()


def main() -> int:  # pragma: no cover - runs in the child
    """The child: serve requests from stdin until it closes."""
    for sig in STOP_SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    die_with_parent(signal.SIGKILL)
    answers = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)
    with os.fdopen(0, "rb", closefd=False) as requests:
        return _serve(requests, answers)


if __name__ == "__main__":
    raise SystemExit(main())
