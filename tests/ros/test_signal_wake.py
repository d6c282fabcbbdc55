"""SignalWake: a signal wakes the executor from another thread, even while the main thread waits.

Every node's ``run_node`` relies on it to stop promptly: the main thread's timed waits in
the executor use CLOCK_REALTIME deadlines, so a clock stepped back stalls them (setting the
clock back 20 s delayed an analysis node's exit after SIGINT by 20.2 s; with the wake, 0.7 s).
"""

from __future__ import annotations

import os
import signal
import threading

import pytest

pytestmark = pytest.mark.ros


class _Executor:
    """Records wake() calls, from whichever thread makes them."""

    def __init__(self) -> None:
        self.woken = threading.Event()
        self.thread: str | None = None

    def wake(self) -> None:
        self.thread = threading.current_thread().name
        self.woken.set()


@pytest.fixture
def sigint_flag():
    """A SIGINT handler that only sets a flag, as run_node installs; restored afterwards."""
    stop = {"now": False}
    previous = signal.signal(signal.SIGINT, lambda *_: stop.__setitem__("now", True))
    yield stop
    signal.signal(signal.SIGINT, previous)


def test_a_signal_wakes_the_executor_from_the_watch_thread(sigint_flag):
    from seesaw_ros.nodes.common import SignalWake

    ex = _Executor()
    wake = SignalWake(ex, sigint_flag)
    try:
        # The Python-level handler only sets the flag; wake() comes from the watch thread,
        # which does not need the main thread to get back to Python first.
        threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT)).start()
        assert ex.woken.wait(30.0)
        assert ex.thread == "seesaw-signal-wake"
        assert sigint_flag["now"]
    finally:
        wake.close()


def test_close_restores_the_wakeup_fd_and_ends_the_thread(sigint_flag):
    from seesaw_ros.nodes.common import SignalWake

    before = signal.set_wakeup_fd(-1)
    signal.set_wakeup_fd(before)
    ex = _Executor()
    wake = SignalWake(ex, sigint_flag)
    wake.close()
    assert not wake._thread.is_alive()
    assert signal.set_wakeup_fd(before) == before
    # A signal after close() reaches the Python handler only; nothing wakes the executor.
    os.kill(os.getpid(), signal.SIGINT)
    assert sigint_flag["now"]
    assert not ex.woken.is_set()
