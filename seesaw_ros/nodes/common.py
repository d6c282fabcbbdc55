"""Shared pieces of the node shells: QoS, message conversion, diagnostics, ``main()``."""

from __future__ import annotations

import array
import faulthandler
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

from seesaw_ros.launcher import STOP_SIGNALS, use_fastdds_profile

# Localhost-only discovery unless the user explicitly chose otherwise (README, "Network").
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
# The rig's Fast DDS profile, read when rclpy first initializes in this process.
use_fastdds_profile(os.environ)

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue  # noqa: E402
from rclpy.clock import Clock as RclpyClock  # noqa: E402
from rclpy.clock import ClockType  # noqa: E402
from rclpy.exceptions import ParameterException  # noqa: E402
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy  # noqa: E402
from rclpy.impl.logging_severity import LoggingSeverity  # noqa: E402
from rclpy.executors import (  # noqa: E402
    Executor, ExternalShutdownException, SingleThreadedExecutor,
)
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rosgraph_msgs.msg import Clock as RosClock  # noqa: E402
from rclpy.signals import SignalHandlerOptions  # noqa: E402
from rclpy.qos import (  # noqa: E402
    DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy,
)
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String  # noqa: E402

from seesaw_ros.errors import SeesawError  # noqa: E402
from seesaw_ros.nodes.parameters import check_overrides  # noqa: E402
from seesaw_ros.topics import (  # noqa: E402
    ESTIMATE_COLUMNS,
    ESTIMATE_LABEL,
    STATE_COLUMNS,
    STATE_LABELS,
    WIND_COLUMNS,
    WIND_LABELS,
    QosSpec,
    topic,
)
from seesaw_ros.validate import clock_seconds, json_object, state_rows  # noqa: E402


def log_info(node: Node, text: str) -> None:
    """``node.get_logger().info(text)`` without rclpy's caller lookup, for lines a node
    writes per plateau or event.

    rclpy finds the calling function, file and line of every log call through ``inspect``
    (source lines, ``sys.modules``, a ``realpath`` per frame). On the analysis node, where
    its identification's reader thread logs a prediction per plateau while the state
    callback runs, the pipeline benchmark's 57 prediction lines cost 0.2 CPU s of the node
    (0.77 against 0.57 s without them). The same rcutils call, the caller named from its
    frame (a Python-level fallback if this rclpy lacks it).
    """
    logger = node.get_logger()
    if not logger.is_enabled_for(LoggingSeverity.INFO):
        return
    call = getattr(_rclpy, "rclpy_logging_rcutils_log", None)
    if call is None:
        logger.info(text)
        return
    caller = sys._getframe(1)
    call(LoggingSeverity.INFO, logger.name, text, caller.f_code.co_name,
         caller.f_code.co_filename, caller.f_lineno)


def qos(spec: QosSpec) -> QoSProfile:
    """The rclpy QoS profile of a :class:`~seesaw_ros.topics.QosSpec` (depth 0: keep all)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if spec.depth == 0 else HistoryPolicy.KEEP_LAST,
        depth=spec.depth,
        reliability=ReliabilityPolicy.RELIABLE if spec.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if spec.transient_local
                    else DurabilityPolicy.VOLATILE),
    )


def topic_qos(name: str) -> QoSProfile:
    """QoS of a rig topic by relative name."""
    return qos(topic(name).qos)


def state_message(samples: np.ndarray, labels: tuple[str, str] = STATE_LABELS
                  ) -> Float64MultiArray:
    """A state block: rows of (t, psi, psi', w, w', U), row-major."""
    n, m = samples.shape
    msg = Float64MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label=labels[0], size=n, stride=n * m),
        MultiArrayDimension(label=labels[1], size=m, stride=m),
    ]
    # array.array from raw bytes: rclpy's setter would otherwise convert element by element.
    data = array.array("d")
    data.frombytes(np.ascontiguousarray(samples, dtype=np.float64).tobytes())
    msg.data = data
    return msg


def wind_message(t: np.ndarray, u: np.ndarray) -> Float64MultiArray:
    """A ``simulator/wind`` block: rows of (t, U), the wind applied at each state sample."""
    return state_message(np.column_stack((t, u)), labels=WIND_LABELS)


def wind_samples(msg: Float64MultiArray) -> np.ndarray:
    """Rows of (t, U) from a ``simulator/wind`` block (checked as a state block is)."""
    return _block_rows("simulator/wind", msg, len(WIND_COLUMNS))


def _block_rows(topic_name: str, msg: Float64MultiArray, columns: int) -> np.ndarray:
    """The checked rows of a block message (see ``validate.state_rows``)."""
    raw = msg.data
    data = (np.frombuffer(raw, dtype=np.float64) if isinstance(raw, array.array)
            else np.asarray(raw, dtype=np.float64))
    return state_rows(topic_name, data, [d.size for d in msg.layout.dim], columns=columns)


def estimate_message(values: Sequence[float]) -> Float64MultiArray:
    """An analysis estimate: one row of ESTIMATE_COLUMNS, its columns named in the layout."""
    m = len(ESTIMATE_COLUMNS)
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=ESTIMATE_LABEL, size=m, stride=m)]
    msg.data = [float(v) for v in values]
    return msg


def state_samples(msg: Float64MultiArray) -> np.ndarray:
    """Rows of (t, psi, psi', w, w', U) from a state block.

    Raises:
        MessageError: a layout that does not describe the data as rows of 6 columns,
            a non-finite value or times that do not increase (see ``validate.state_rows``).
    """
    return _block_rows("state", msg, len(STATE_COLUMNS))


def json_data(topic: str) -> Callable[[String], dict[str, Any]]:
    """Validator of a JSON String on ``topic``: the object it carries."""
    return lambda msg: json_object(topic, msg.data)


def json_message(payload: Any) -> String:
    """A std_msgs/String holding compact JSON."""
    return String(data=json.dumps(payload, separators=(",", ":"), allow_nan=False))


def diagnostic(node: Node, *, level: bytes, message: str, values: dict[str, Any],
               name: str | None = None) -> DiagnosticArray:
    """A one-status DiagnosticArray stamped with the system (wall) clock.

    Every node stamps its ``/diagnostics`` with the same clock, whatever its
    ``use_sim_time``: diagnostics are about the processes, and a monitor compares their
    stamps with its own wall time (sim time jumps thousands of tau a second at
    ``real_time_factor`` 0, or stands still while the simulator waits). The sim time is
    in the ``t`` key-value where it matters. ``level`` is ``DiagnosticStatus.OK``,
    ``WARN`` or ``ERROR``.
    """
    status = DiagnosticStatus(
        level=level,
        name=name or f"{node.get_namespace().rstrip('/')}/{node.get_name()}",
        message=message,
        hardware_id="seesaw_ros",
        values=[KeyValue(key=k, value=str(v)) for k, v in values.items()],
    )
    arr = DiagnosticArray(status=[status])
    arr.header.stamp = RclpyClock(clock_type=ClockType.SYSTEM_TIME).now().to_msg()
    return arr


_REJECTED = object()


class Inputs:
    """A node's subscriptions, each message validated before its callback sees it.

    A message its validator refuses (with any exception: validators are the pure ones of
    :mod:`seesaw_ros.validate`), or whose callback raises a
    :class:`~seesaw_ros.errors.SeesawError`, is dropped and the node carries on: it is
    counted in ``rejected[topic]`` (``rejected/<topic>`` in the node's ``/diagnostics``)
    and logged, the first at once and then at most one line per ``log_period`` wall
    seconds per topic, with the count since the last line.
    """

    def __init__(self, node: Node, *, log_period: float = 5.0) -> None:
        self.node = node
        self.log_period = log_period
        self.rejected: dict[str, int] = {}
        self._logged: dict[str, tuple[float, int]] = {}  # topic -> (monotonic s, count then)

    def subscribe(self, msg_type: type, topic: str, callback: Callable[[Any], None],
                  validate: Callable[[Any], Any] | None = None, *,
                  qos_profile: QoSProfile | None = None, raw: bool = False):
        """``node.create_subscription`` whose callback gets ``validate(msg)`` (or ``msg``)."""
        self.rejected.setdefault(topic, 0)

        def on_message(msg: Any) -> None:
            value = self.check(topic, validate, msg)
            if value is _REJECTED:
                return
            try:
                callback(value)
            except SeesawError as exc:
                self.reject(topic, exc)

        return self.node.create_subscription(
            msg_type, topic, on_message, qos_profile or topic_qos(topic), raw=raw)

    def check(self, topic: str, validate: Callable[[Any], Any] | None, msg: Any) -> Any:
        """``validate(msg)``, or the module's rejected marker after counting and logging."""
        if validate is None:
            return msg
        try:
            return validate(msg)
        except Exception as exc:  # noqa: BLE001 - any failure of a validator is a bad message
            self.reject(topic, exc)
            return _REJECTED

    @staticmethod
    def rejected_value(value: Any) -> bool:
        """True for what :meth:`check` returns for a rejected message."""
        return value is _REJECTED

    def reject(self, topic: str, exc: BaseException) -> None:
        """Count a dropped message on ``topic`` and log it (rate-limited)."""
        self.rejected[topic] = n = self.rejected.get(topic, 0) + 1
        now = time.monotonic()
        last = self._logged.get(topic)
        if last is not None and now - last[0] < self.log_period:
            return
        since = "" if last is None or n - last[1] <= 1 else f" ({n - last[1] - 1} more since)"
        self._logged[topic] = (now, n)
        text = str(exc) or type(exc).__name__
        self.node.get_logger().warning(
            f"rejected a message on {topic} ({n} so far){since}: {text[:300]}")

    def diagnostic_values(self) -> dict[str, int]:
        """``rejected/<topic>`` counts for a diagnostics status."""
        return {f"rejected/{t}": n for t, n in self.rejected.items()}


def clock_time(msg: RosClock) -> float:
    """Validator of a ``/clock`` message: its time in seconds (tau)."""
    return clock_seconds("/clock", msg.clock.sec, msg.clock.nanosec)


def use_sim_time(node: Node, inputs: Inputs,
                 on_clock: Callable[[float], None] | None = None) -> None:
    """Run ``node`` on ``/clock``, each message validated first (and then ``on_clock(t)``).

    rclpy's own ``/clock`` subscription (its TimeSource) takes any message: one with
    negative seconds raised ValueError in it and killed the node. Here the TimeSource's
    callback is wrapped (rclpy has no public hook for it) and its subscription made anew,
    so a bad ``/clock`` is dropped and counted as ``rejected//clock``, like every input.
    """
    source = node._time_source  # no public access to the TimeSource
    plain = source.clock_callback
    inputs.rejected.setdefault("/clock", 0)

    def checked(msg: RosClock) -> None:
        t = inputs.check("/clock", clock_time, msg)
        if inputs.rejected_value(t):
            return
        plain(msg)
        if on_clock is not None:
            on_clock(t)

    source.clock_callback = checked  # type: ignore[method-assign]  # the wrap above
    if source._clock_sub is not None:  # made with the unchecked callback
        node.destroy_subscription(source._clock_sub)
        source._clock_sub = None
    node.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, True)])
    source._subscribe_to_clock_topic()  # a no-op if the parameter subscribed


def node_executor() -> Executor:
    """rclpy's C++ EventsExecutor, or the SingleThreadedExecutor with SEESAW_EXECUTOR=single.

    The events executor dispatches each callback without rebuilding a wait set: on the
    pipeline benchmark the experiment's wall time fell from 0.57 to 0.48 s (median of 8
    runs each), and an idle simulator uses 3 % of a core instead of 9 %. It is marked
    experimental in rclpy, hence the switch back.
    """
    choice = os.environ.get("SEESAW_EXECUTOR", "events")
    if choice == "single":
        return SingleThreadedExecutor()
    if choice != "events":
        msg = f"SEESAW_EXECUTOR={choice!r} is not 'events' or 'single'"
        raise SeesawError(msg)
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


class SignalWake:
    """Wakes the executor as soon as SIGINT, SIGTERM or SIGHUP arrives.

    Python runs a signal handler only between bytecodes of the main thread, and that thread
    waits inside the executor (rclpy's C++ events queue, or rcl_wait). Those waits take
    CLOCK_REALTIME deadlines, so when the clock steps back they stall: setting it back 20 s
    delayed an analysis node's exit after SIGINT by 20.2 s, with either executor. Analysis
    nodes that hung after SIGINT (one in CI, killed by the launcher; two in about 600
    shutdowns under load here) showed the same picture under py-spy and gdb: the 0.1 s wait
    and the 1 Hz timer's wait both pending, no CPU used (a clock step explains it; none was
    caught in the act). Python's C-level handler writes each signal to the wakeup fd at
    once, whatever the main thread is doing; this thread reads it and wakes the executor,
    which ends its wait (0.4-0.7 s to exit after the same 20 s step).
    """

    def __init__(self, executor: Executor, stop: dict) -> None:
        self._read, self._write = os.pipe()
        os.set_blocking(self._write, False)
        self._previous_fd = signal.set_wakeup_fd(self._write, warn_on_full_buffer=False)
        self._lock = threading.Lock()
        self._executor: Executor | None = executor
        self._thread = threading.Thread(target=self._watch, args=(stop,), daemon=True,
                                        name="seesaw-signal-wake")
        self._thread.start()

    def _watch(self, stop: dict) -> None:
        if os.read(self._read, 1):  # b"" once close() has closed the write end
            stop["now"] = True
            with self._lock:
                if self._executor is not None:
                    self._executor.wake()

    def close(self) -> None:
        """Restore the previous wakeup fd and end the thread; no wake after this."""
        signal.set_wakeup_fd(self._previous_fd)
        with self._lock:
            self._executor = None
        os.close(self._write)
        self._thread.join()
        os.close(self._read)


#: How long a stopping node waits, in all, for its subscribers to acknowledge what its
#: ``close()`` published, before it destroys its publishers.
CLOSE_ACK_SECONDS = 3.0


def _wait_acked(node: Node, seconds: float) -> None:
    """Wait up to ``seconds`` in all until every reliable sample the node sent is
    acknowledged: a publisher destroyed right after its last publish cannot repair a sample
    its subscriber missed (seen on a loaded machine: the analysis's final plateau lost)."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + seconds
    for pub in list(node.publishers):
        left = deadline - time.monotonic()
        if left <= 0.0:
            return
        pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Init rclpy, build the node, spin until SIGINT, SIGTERM or SIGHUP, shut down cleanly.

    The signals only set a flag, so no callback is cut short, and the node's ``close()``
    (if any) still runs with a live context: it can publish its last results before the
    node is destroyed. A :class:`~seesaw_ros.errors.SeesawError` or a ROS parameter error
    while building the node (a bad parameter) prints the reason and returns 2; a node that
    stopped itself on a failure returns its ``exit_code``.
    """
    rclpy.init(args=list(sys.argv if args is None else args),
               signal_handler_options=SignalHandlerOptions.NO)
    stop = {"now": False}

    def on_signal(_signum: int, _frame: object) -> None:
        stop["now"] = True

    # SIGHUP (a closed terminal) too: it used to kill every node at once, leaving the
    # recorder's bag without metadata.yaml and the analysis without its final output.
    previous = {sig: signal.signal(sig, on_signal) for sig in STOP_SIGNALS}
    # The launcher starts nodes with these blocked, so that one sent during start-up waits
    # for the handlers: it is delivered now.
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    # SIGUSR1 prints every thread's Python stack to stderr, from the C signal handler, so
    # it works even in a node that is stuck: the launcher sends it before it kills one.
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    node = None
    executor: Executor | None = None
    wake: SignalWake | None = None
    code = 0
    try:
        executor = node_executor()
        wake = SignalWake(executor, stop)
        node = factory()
        check_overrides(node)
        executor.add_node(node)
        while not stop["now"] and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (SeesawError, ParameterException) as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = 2
    except ExternalShutdownException:
        pass
    finally:
        try:
            if wake is not None:
                wake.close()
            if node is not None:
                code = _close_node(node, code)
        finally:
            # Always, even when close() raised: a process that leaves rclpy initialised
            # can hang at exit (CI's full-disk test timed out where the recorder's close()
            # raised and skipped all of this).
            _teardown(node, executor, previous)
    # A node that stopped itself on a failure it reported sets exit_code.
    return code or int(getattr(node, "exit_code", 0))


#: Longest wait (s) for the executor's running callbacks when a node stops.
SHUTDOWN_SECONDS = 5.0


def _close_node(node: Node, code: int) -> int:
    """Run the node's ``close()``; a SeesawError there (a bag that cannot be finalized on
    a full disk) is reported like one while spinning, and makes the exit code non-zero."""
    close = getattr(node, "close", None)
    if close is None:
        return code
    try:
        close()
    except SeesawError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return code or 1
    if node.context.ok():  # a node that shut rclpy down itself waited already
        _wait_acked(node, CLOSE_ACK_SECONDS)
    return code


def _teardown(node: Node | None, executor: Executor | None,
              previous: dict[signal.Signals, Any]) -> None:
    if node is not None:
        if executor is not None:
            executor.remove_node(node)
        node.destroy_node()
    if executor is not None and executor.shutdown(timeout_sec=SHUTDOWN_SECONDS) is False:
        print(f"warning: callbacks still running {SHUTDOWN_SECONDS:g} s after shutdown",
              file=sys.stderr)
    if rclpy.ok():
        rclpy.shutdown()
    for sig, handler in previous.items():
        signal.signal(sig, handler)
