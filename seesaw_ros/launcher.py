"""Start the rig's nodes as separate OS processes, and stop every one of them.

No rclpy here: nodes are started as ``python -m seesaw_ros.nodes.<name> --ros-args ...``.
Every child runs with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless ``network=True``
is asked for explicitly. Children get their own session (so a terminal Ctrl-C reaches
the launcher, which stops them in order) and die with the launcher if it is killed.
:class:`StopSignals` makes SIGINT, SIGTERM and SIGHUP a request to stop, even where SIGINT
was inherited as ignored (a background job of a script).
"""

from __future__ import annotations

import ctypes
import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, cast

from seesaw_ros import distro
from seesaw_ros.errors import SeesawError
from seesaw_ros.network import NetworkOptions, apply_network, fast_dds_2_dialect, write_profile
from seesaw_ros.topics import recorded_topics

#: Node short names and their modules, in start order. Stopping goes in reverse.
NODES = {
    "recorder": "seesaw_ros.nodes.recorder",
    "replay": "seesaw_ros.nodes.replay",
    "analysis": "seesaw_ros.nodes.analysis",
    "wind": "seesaw_ros.nodes.wind",
    "live_view": "seesaw_ros.nodes.live_view",
    "simulator": "seesaw_ros.nodes.simulator",
}
DEFAULT_NODES = ("simulator", "wind", "analysis")


#: Fast DDS profile of every rig process discovering on localhost: participants announce
#: themselves every 0.5 s and reliable writers send heartbeats every 50 ms, Fast DDS's 3 s
#: for both being what made a rig take 3.7 s to come up and a missed sample wait; and a
#: UDPv4 transport on 127.0.0.1 only, so the rig listens on loopback (the file says more).
FASTDDS_PROFILE = Path(__file__).with_name("fastdds_profile.xml")
#: The same timings with Fast DDS's own transports, for discovery beyond this host.
FASTDDS_NETWORK_PROFILE = Path(__file__).with_name("fastdds_profile_network.xml")
_PROFILES_VAR = "FASTDDS_DEFAULT_PROFILES_FILE"
#: Distributions on Fast DDS 2, which reads FASTRTPS_DEFAULT_PROFILES_FILE instead and
#: spells the writers' times in camel case (heartbeatPeriod): its parser drops a whole
#: file that has a Fast DDS 3 name in it. Their rig processes get the profile in that
#: dialect (:func:`seesaw_ros.network.fast_dds_2_dialect`), written to the temp directory.
FAST_DDS_2 = frozenset({"humble", "iron", "jazzy"})
_PROFILES_VAR_2 = "FASTRTPS_DEFAULT_PROFILES_FILE"


def fast_dds_2(env: Mapping[str, str]) -> bool:
    """Whether the distribution ``env`` runs (:func:`~seesaw_ros.distro.running_distro`)
    is on Fast DDS 2."""
    return distro.running_distro(env) in FAST_DDS_2


def _profiles_var(env: Mapping[str, str]) -> tuple[str, bool]:
    """(the variable Fast DDS reads its profiles file from, whether it is Fast DDS 2)."""
    old = fast_dds_2(env)
    return (_PROFILES_VAR_2 if old else _PROFILES_VAR), old


def _rig_profiles(old: bool) -> dict[Path, str]:
    """The paths of the rig's two profiles as Fast DDS 3 (or 2, ``old``: a copy in its
    names, written now) reads them, by the shipped file."""
    if not old:
        return {p: str(p) for p in (FASTDDS_PROFILE, FASTDDS_NETWORK_PROFILE)}
    return {p: str(write_profile(fast_dds_2_dialect(p.read_text(encoding="utf-8"))))
            for p in (FASTDDS_PROFILE, FASTDDS_NETWORK_PROFILE)}


def use_fastdds_profile(env: MutableMapping[str, str]) -> None:
    """Point Fast DDS's profiles variable (``FASTDDS_DEFAULT_PROFILES_FILE``; on Fast DDS 2
    ``FASTRTPS_DEFAULT_PROFILES_FILE``) at the rig's profile for ``env``'s discovery range:
    :data:`FASTDDS_PROFILE` for ``LOCALHOST``, else :data:`FASTDDS_NETWORK_PROFILE`.

    A user's own profile file wins; it then decides timings and transports too.
    """
    var, old = _profiles_var(env)
    files = _rig_profiles(old)
    local = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE") == "LOCALHOST"
    mine = files[FASTDDS_PROFILE if local else FASTDDS_NETWORK_PROFILE]
    if env.get(var, mine) in files.values():
        env[var] = mine


class LaunchError(SeesawError):
    """A node could not be started or did not stop."""


def rig_environment(*, network: bool | NetworkOptions = False, domain_id: int | None = None,
                    base: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment for rig processes: localhost-only discovery unless ``network``, and the
    rig's Fast DDS profile unless the user has one.

    ``network`` may be :class:`NetworkOptions` (an interface allowlist, static peers, a
    Discovery Server); ``True`` is plain SUBNET discovery on every interface. Without
    ``network`` the peer and server variables are removed, so nothing leaves the host.
    """
    env = dict(os.environ if base is None else base)
    if network:
        options = network if isinstance(network, NetworkOptions) else NetworkOptions()
        var, old = _profiles_var(env)
        generated = options.interfaces or options.max_message_size
        if generated and env.get(var) not in (None, *_rig_profiles(old).values()):
            msg = (f"--interface and --max-message-size need the rig's Fast DDS profile, but "
                   f"{var}={env[var]} is set (its transports decide); "
                   f"unset it or put an interfaceWhiteList or maxMessageSize in that file")
            raise LaunchError(msg)
        if generated:
            env.pop(var, None)
        apply_network(env, options, base_profile=FASTDDS_NETWORK_PROFILE,
                      profiles_var=var, fast_dds_2=old)
    else:
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        for var in ("ROS_STATIC_PEERS", "ROS_DISCOVERY_SERVER", "ROS_SUPER_CLIENT"):
            env.pop(var, None)
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    env.setdefault("PYTHONUNBUFFERED", "1")
    # Every node's linear algebra is small (identification SVDs of ~100x100): OpenBLAS
    # threads only contend on a loaded machine (an SVD took 150 ms instead of 0.6 ms).
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    use_fastdds_profile(env)
    return env


def use_rig_environment(*, network: bool | NetworkOptions = False) -> None:
    """Make this process's environment :func:`rig_environment`'s (for an in-process client:
    rclpy reads it when the client starts)."""
    env = rig_environment(network=network)
    for key in set(os.environ) - set(env):
        del os.environ[key]
    os.environ.update(env)


def normalize_namespace(ns: str) -> str:
    """``rig1`` -> ``/rig1``; ``/`` stays ``/``."""
    ns = "/" + ns.strip("/")
    return ns


#: Python 3.10 has no ``-P``: run the module with the working directory taken off sys.path.
_RUN_MODULE_SAFELY = ("import runpy, sys; del sys.path[0]; del sys.argv[0]; "
                      "runpy.run_module(sys.argv[0], run_name='__main__', alter_sys=True)")


def _safe_module_command(module: str) -> list[str]:
    """``python -m module`` without the working directory on sys.path, so that a package
    there named like one the node imports (std_msgs/, numpy/) is never run in its place."""
    if sys.version_info >= (3, 11):
        return [sys.executable, "-P", "-m", module]
    return [sys.executable, "-c", _RUN_MODULE_SAFELY, module]


def node_command(name: str, *, namespace: str = "/", params_file: str | None = None,
                 parameters: Mapping[str, object] | None = None,
                 remaps: Sequence[str] = ()) -> list[str]:
    """The command line of one node process."""
    try:
        module = NODES[name]
    except KeyError:
        msg = f"unknown node {name!r} (known: {', '.join(NODES)})"
        raise LaunchError(msg) from None
    ns = normalize_namespace(namespace)
    cmd = [*_safe_module_command(module), "--ros-args", "-r", f"__ns:={ns}"]
    if ns != "/":
        cmd += ["-r", f"/clock:={ns}/clock"]
    for r in remaps:
        cmd += ["-r", r]
    if name != "simulator":
        cmd += ["-p", "use_sim_time:=true"]
    if params_file:
        cmd += ["--params-file", str(params_file)]
    for key, value in (parameters or {}).items():
        cmd += ["-p", f"{key}:={_ros_value(value)}"]
    return cmd


def _ros_value(value: object) -> str:
    """``value`` in the YAML of a ``-p name:=value`` override, read back exactly as given.

    A string is double-quoted (JSON string syntax is YAML's double-quoted style), so rcl
    takes it as a string verbatim: unquoted, ``runs/x #1`` lost its comment, ``#x`` became
    null, ``a: b`` and ``{...}`` became mappings and ``[`` a parse error.
    """
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_ros_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def die_with_parent(sig: signal.Signals) -> None:
    """Have the kernel send this process ``sig`` when its parent dies (Linux
    ``PR_SET_PDEATHSIG``; nothing where libc has no prctl)."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, sig)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def _die_with_parent() -> None:  # pragma: no cover - runs in the child
    os.setsid()
    # Stop signals wait (blocked, the mask survives exec) until the node has installed its
    # handlers (nodes.common.run_node unblocks them): a SIGINT during the imports killed a
    # simulator with -2 instead of stopping it cleanly.
    signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    die_with_parent(signal.SIGTERM)


@dataclass
class Rig:
    """The rig's node processes. Use as a context manager; leaving it stops them all.

    Attributes:
        nodes: short names of the nodes to start (see :data:`NODES`).
        namespace: ROS namespace of every node; ``/clock`` is remapped into it.
        network: allow DDS discovery beyond localhost (explicit opt-in); True, or
            :class:`NetworkOptions` (interface allowlist, static peers, Discovery Server).
        params_file: a ROS ``--params-file`` passed to every node.
        parameters: per-node ROS parameters, ``{'simulator': {'q': 1.022}}``.
        log_dir: write each node's output to ``<log_dir>/<node>.log`` instead of inheriting.
        extra_state_subscribers: state subscribers outside the rig (a test, a tool) the
            simulator must see matched before it starts.
        prefixes: per node, a command that runs the node's command line with this
            environment on another host, e.g. ``{'simulator': ['ip', 'netns', 'exec',
            'hostA']}``. The prefix must exec the node (signals go to its process).
    """

    nodes: Sequence[str] = DEFAULT_NODES
    namespace: str = "/"
    network: bool | NetworkOptions = False
    params_file: str | None = None
    parameters: Mapping[str, Mapping[str, object]] = field(default_factory=dict)
    log_dir: str | Path | None = None
    domain_id: int | None = None
    extra_state_subscribers: int = 0
    prefixes: Mapping[str, Sequence[str]] = field(default_factory=dict)
    procs: dict[str, subprocess.Popen] = field(default_factory=dict, init=False)
    #: The ``-p`` parameters each node was started with (what ``up`` echoes).
    node_parameters: dict[str, dict[str, object]] = field(default_factory=dict, init=False)
    _logs: list[IO] = field(default_factory=list, init=False)

    def start(self) -> None:
        """Start every node, in :data:`NODES` order."""
        env = rig_environment(network=self.network, domain_id=self.domain_id)
        order = [n for n in NODES if n in self.nodes]
        unknown = set(self.nodes) - set(NODES)
        if unknown:
            msg = f"unknown node(s) {', '.join(sorted(unknown))} (known: {', '.join(NODES)})"
            raise LaunchError(msg)
        stray = set(self.prefixes) - set(order)
        if stray:
            msg = (f"a prefix is given for node(s) {', '.join(sorted(stray))} that this rig "
                   f"does not start (it starts: {', '.join(order)})")
            raise LaunchError(msg)
        # The simulator holds its first sample until every consumer started here (and any
        # state subscriber the caller announces) is matched.
        gate = self._consumers(order)
        for name in order:
            params = dict(self.parameters.get(name) or {})
            if name == "simulator":
                params.setdefault("min_state_subscribers", gate["state"])
                params.setdefault("min_applied_subscribers", gate["wind/applied"])
            self.node_parameters[name] = params
            cmd = [*self.prefixes.get(name, ()),
                   *node_command(name, namespace=self.namespace,
                                 params_file=self.params_file, parameters=params)]
            out: IO | None = None
            if self.log_dir is not None:
                Path(self.log_dir).mkdir(parents=True, exist_ok=True)
                out = open(Path(self.log_dir) / f"{name}.log", "wb")  # noqa: SIM115
                self._logs.append(out)
            self.procs[name] = subprocess.Popen(
                cmd, env=env, stdout=out, stderr=subprocess.STDOUT if out else None,
                stdin=subprocess.DEVNULL, preexec_fn=_die_with_parent)

    def _consumers(self, order: Sequence[str]) -> dict[str, int]:
        """How many of the nodes started here subscribe to 'state' and 'wind/applied'."""
        counts = {"state": int("analysis" in order) + int("live_view" in order)
                  + self.extra_state_subscribers,
                  "wind/applied": int("wind" in order)}
        if "recorder" in order and "simulator" in order:
            rec = self.parameters.get("recorder") or {}
            recorded = {t.name for t in recorded_topics(
                cast("Sequence[str] | None", rec.get("topics")), regex=str(rec.get("regex", "")),
                exclude=cast("Iterable[str]", rec.get("exclude") or ()))}
            for topic in counts:
                counts[topic] += topic in recorded
        return counts

    def failed(self) -> dict[str, int]:
        """Nodes that have exited, with their exit codes."""
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def describe_exits(self, codes: Mapping[str, int], *, sep: str = "\n") -> str:
        """Each node that exited non-zero, joined by `sep`: its name, exit code and the
        last error line of its log (when it has a log), e.g. ``recorder exited with code 1:
        OSError: [Errno 28] No space left on device (log: DIR/recorder.log)``."""
        lines = []
        for name, code in codes.items():
            if code == 0:
                continue
            text = f"{name} {exit_text(code)}"
            if self.log_dir is not None:
                log = Path(self.log_dir) / f"{name}.log"
                last = last_error_line(log)
                text += f": {last} (log: {log})" if last else f" (log: {log})"
            lines.append(text)
        return sep.join(lines)

    def stop(self, *, timeout: float = 10.0) -> dict[str, int]:
        """SIGINT every node (reverse start order), then SIGTERM, then SIGKILL stragglers.

        A node that outlives SIGTERM first gets SIGUSR1, on which it prints the stack of
        each of its threads (to its log), so that the kill leaves a trace of where it hung.
        Returns the exit code of each node.
        """
        for name in reversed(list(self.procs)):
            p = self.procs[name]
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
            # The simulator goes first so the recorder sees the end of the stream.
            if name == "simulator":
                _wait(p, timeout / 2)
        codes: dict[str, int] = {}
        for name, p in self.procs.items():
            if not _wait(p, timeout):
                p.terminate()
                if not _wait(p, 3.0):
                    p.send_signal(signal.SIGUSR1)
                    _wait(p, 1.0)
                    p.kill()
                    p.wait()
            codes[name] = p.returncode
        for f in self._logs:
            f.close()
        self._logs.clear()
        return codes

    def __enter__(self) -> Rig:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def _own_session_dying_with_parent() -> None:  # pragma: no cover - runs in the child
    os.setsid()
    die_with_parent(signal.SIGTERM)


def discovery_server_command() -> tuple[list[str], dict[str, str]]:
    """``fast-discovery-server``'s path (in this environment's bin) and the environment it
    needs: the wheel keeps its libraries in ``lib`` and ``ros_fastdds.libs``."""
    import sysconfig

    exe = Path(sys.prefix) / "bin" / "fast-discovery-server"
    if not exe.exists():
        msg = (f"fast-discovery-server is not in {exe.parent} (it comes with the ros-fastdds "
               f"wheel: pip install ros-fastdds, or seesaw_ros[ros])")
        raise LaunchError(msg)
    libs = [str(Path(sys.prefix) / "lib"),
            str(Path(sysconfig.get_paths()["purelib"]) / "ros_fastdds.libs")]
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = os.pathsep.join(
        [*libs, *filter(None, env.get("LD_LIBRARY_PATH", "").split(os.pathsep))])
    # Fast DDS 3's binary is a wrapper that takes the tool's command index first (42: the
    # server); Fast DDS 2's is the server itself, which takes its id (0: the first of
    # ROS_DISCOVERY_SERVER) and exits on any other argument.
    first = ["-i", "0"] if fast_dds_2(env) else ["42"]
    return [str(exe), *first], env


@dataclass
class DiscoveryServer:
    """A Fast DDS Discovery Server process (``fast-discovery-server``), listening on
    ``listen``:``port`` (UDPv4). Use as a context manager; leaving it stops the server."""

    listen: str = "127.0.0.1"
    port: int = 11811
    log: str | Path | None = None
    proc: subprocess.Popen | None = field(default=None, init=False)
    _out: IO | None = field(default=None, init=False)

    def start(self) -> None:
        """Start the server (it is up once its port is bound: a few tens of ms)."""
        cmd, env = discovery_server_command()
        if self.log is not None:
            self._out = open(self.log, "wb")  # noqa: SIM115
        self.proc = subprocess.Popen(
            [*cmd, "-l", self.listen, "-p", str(self.port)], env=env, stdin=subprocess.DEVNULL,
            stdout=self._out, stderr=subprocess.STDOUT if self._out else None,
            preexec_fn=_own_session_dying_with_parent)

    @property
    def pid(self) -> int | None:
        """The server's process id (None before start)."""
        return self.proc.pid if self.proc else None

    def poll(self) -> int | None:
        """Its exit code once it has exited, else None."""
        return self.proc.poll() if self.proc else None

    def stop(self, timeout: float = 5.0) -> int:
        """SIGINT, then SIGKILL after ``timeout``; returns the exit code."""
        if self.proc is None:
            return 0
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            if not _wait(self.proc, timeout):
                self.proc.kill()
        code = self.proc.wait()
        if self._out is not None:
            self._out.close()
            self._out = None
        return code

    def __enter__(self) -> DiscoveryServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def exit_text(code: int) -> str:
    """'exited with code 1' or 'killed by SIGKILL' for a Popen return code."""
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exited with code {code}"


_ERROR_LINE = re.compile(r"error|exception|fatal|no space left|denied|traceback", re.I)


def last_error_line(log: str | Path, *, tail_bytes: int = 65536) -> str:
    """The last line of a node log that reads like an error ('' if none or no log).

    Only the log's last `tail_bytes` are read. A line with 'error', 'exception', 'fatal',
    'denied' or 'no space left' wins; else the last non-empty line.
    """
    try:
        with open(log, "rb") as f:
            f.seek(max(0, os.fstat(f.fileno()).st_size - tail_bytes))
            lines = [ln.strip() for ln in f.read().decode("utf-8", "replace").splitlines()]
    except OSError:
        return ""
    lines = [ln for ln in lines if ln]
    errors = [ln for ln in lines if _ERROR_LINE.search(ln) and not ln.startswith("Traceback")]
    return (errors or lines or [""])[-1][:300]


#: Signals that ask a rig (or a CLI command that runs nodes) to stop cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class StopSignals:
    """While active, SIGINT, SIGTERM and SIGHUP only record that a stop was asked for.

    Installed whatever the inherited disposition of SIGINT and SIGTERM: a script's
    background job inherits SIGINT as ignored, and ``seesaw-rig up`` then never stopped on
    it. SIGHUP stays ignored when it was inherited ignored (``nohup``), as asked for. Use as
    a context manager; leaving it restores the previous handlers.

    Attributes:
        received: the first stop signal received, or None.
    """

    def __init__(self) -> None:
        self.received: signal.Signals | None = None
        self._previous: dict[int, object] = {}

    @property
    def requested(self) -> bool:
        """True once a stop signal arrived."""
        return self.received is not None

    def _on_signal(self, signum: int, _frame: object) -> None:
        if self.received is None:
            self.received = signal.Signals(signum)

    def __enter__(self) -> StopSignals:
        for sig in STOP_SIGNALS:
            if sig == signal.SIGHUP and signal.getsignal(sig) == signal.SIG_IGN:
                continue
            self._previous[sig] = signal.signal(sig, self._on_signal)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)  # type: ignore[arg-type]
        self._previous.clear()


def supervise(rig: Rig, stop: StopSignals, *, poll: float = 0.1) -> dict[str, int]:
    """Wait until a stop signal arrives or a node exits; returns the nodes that exited."""
    while not stop.requested:
        dead = rig.failed()
        if dead:
            return dead
        time.sleep(poll)
    return {}


def _wait(p: subprocess.Popen, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while p.poll() is None:
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True
