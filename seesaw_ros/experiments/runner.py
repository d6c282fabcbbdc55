"""Run a named experiment end to end on the live rig, then compare the bag with theory.

:func:`run_experiment` starts recorder, simulator, wind and analysis as separate node
processes in a namespace of their own (localhost-only discovery), drives the wind through
``wind/command``, waits until the experiment ended, every plateau was reported and the
recorder holds every state block, stops the nodes (each must exit 0) and runs
:func:`~seesaw_ros.compare.compare_bags` on the bag. rclpy is imported inside the
function only, so this module imports without ROS.

A run that ends early (a node failed, the simulation diverged, the timeout, a stop signal)
still writes ``experiment.json``, with ``status`` saying why and what was received. A run
directory is locked (``experiment.lock``) while a run uses it.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import shutil
import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from seesaw_ros.errors import ExperimentError
from seesaw_ros.experiments.clearance import prediction_record
from seesaw_ros.experiments.spec import ExperimentSpec
from seesaw_ros.launcher import Rig, use_rig_environment
from seesaw_ros.network import NetworkOptions

RIG_NODES = ("recorder", "simulator", "wind", "analysis")
#: Topics the runner follows: matched before the experiment starts (and its clock).
FOLLOWED = ("wind/status", "wind/progress", "simulator/status", "analysis/plateaus",
            "analysis/events", "analysis/prediction", "recorder/status")
#: Nodes of the rig that subscribe to ``state`` (the simulator waits for them).
STATE_SUBSCRIBERS = 2
BAG_DIR, COMPARE_DIR, LOG_DIR, RESULT_FILE = "bag", "compare", "logs", "experiment.json"
LOCK_FILE = "experiment.lock"
#: Wall seconds allowed for discovery, for the last plateau report, for the recorder to
#: catch up, each.
STARTUP_TIMEOUT = 30.0
SETTLE_TIMEOUT = 30.0
#: Wall seconds without a ``recorder/status`` (sent every second) after which the recorder
#: counts as lost: its host cut off (a split rig) or the node hung.
RECORDER_SILENCE = 10.0


class ExperimentInterrupted(ExperimentError):
    """A stop signal ended the run early; ``bag`` holds what was recorded."""

    def __init__(self, message: str, *, bag: Path) -> None:
        super().__init__(message)
        self.bag = bag


class ExperimentDiverged(ExperimentError):
    """The simulation diverged; the run ended at once."""


class RunDirectoryInUse(ExperimentError):
    """Another run holds the run directory's lock."""


@contextlib.contextmanager
def locked_run_directory(out: Path):
    """Hold ``out/experiment.lock`` (flock, with our PID in it) for the block.

    Raises:
        RunDirectoryInUse: another process holds it.
    """
    path = out / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EACCES):
                raise
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "?"
            msg = (f"{out} is in use by PID {holder} (another experiment runs there); "
                   f"wait for it to end or choose another --out")
            raise RunDirectoryInUse(msg) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        try:
            yield
        finally:
            with contextlib.suppress(OSError):
                os.unlink(path)
    finally:
        os.close(fd)


def fresh_namespace(name: str) -> str:
    """A namespace no other rig on this machine uses: ``/exp_<name>_<pid>_<random>``."""
    safe = "".join(c if c.isalnum() else "_" for c in name)
    return f"/exp_{safe}_{os.getpid()}_{uuid.uuid4().hex[:6]}"


def rig_parameters(spec: ExperimentSpec, *, bag: Path, command: str = "") -> dict[str, dict]:
    """Per-node ROS parameters of the experiment's rig.

    The simulator gets every model field explicitly (not only the preset), so a tuned or
    overridden parameter set runs exactly as resolved; the analysis node gets every
    setting, so the live analysis and :func:`compare_bags` use the same numbers.
    """
    model: dict[str, Any] = {k: (list(map(float, v)) if k == "cn" else float(v))
                             for k, v in spec.params.to_dict().items()}
    recorder: dict[str, Any] = {"output": str(bag), "storage": spec.storage}
    if spec.compression:
        recorder["compression"] = spec.compression
    if command:
        recorder["command_line"] = command
    return {
        "simulator": {"preset": spec.preset, "variant": spec.variant, **model},
        "analysis": spec.analysis.to_dict(),
        "recorder": recorder,
    }


def run_experiment(spec: ExperimentSpec, *, out_dir: str | Path,
                   on_progress: Callable[[dict], None] | None = None,
                   timeout: float = 600.0, overwrite: bool = False,
                   command: str = "",
                   interrupted: Callable[[], str | None] | None = None,
                   network: bool | NetworkOptions = False,
                   prefixes: dict[str, list[str]] | None = None,
                   compare: bool = True) -> dict[str, Any]:
    """Run ``spec`` on the live rig, record it to ``out_dir/bag``, compare it with theory.

    Args:
        spec: the experiment.
        out_dir: run directory; gets ``bag/``, ``compare/`` (report.md, compare.json,
            PNGs), ``logs/`` (one log per node) and ``experiment.json`` (the result).
        on_progress: called with each ``wind/progress`` event (dicts with 'event' =
            'started', 'level', 'finished'; a 'level' has 'index', 'levels', 'u', 'leg').
        timeout: wall seconds the experiment itself may take.
        overwrite: replace an existing run directory's bag and comparison.
        command: provenance stored in the bag (``seesaw/command``).
        interrupted: polled while the rig runs; a non-empty answer (e.g. 'SIGINT') stops
            the run, which raises :class:`ExperimentInterrupted`.
        network: discover beyond localhost (True, or :class:`NetworkOptions`); the rig's
            nodes and this process's client alike. Default: localhost only.
        prefixes: per node, a command that starts it on another host (see
            :class:`~seesaw_ros.launcher.Rig`): a rig split across hosts.
        compare: compare the bag with theory; without it the result has status
            'recorded' and no comparison keys (onsets, plateaus, verdict, ...).

    Returns:
        JSON-ready result: ``bag``, ``onsets``, ``plateaus``, ``theory``, ``verdict``,
        ``limit_cycle``, ``tau`` (the planned end) and ``tau_run`` (where it ended: earlier
        when levels settled),
        ``report``, ``plots``, ``live`` (the analysis node's events and plateaus as
        received), ``cross_check``, ``exit_codes``, ``wall_seconds`` and ``timings``.

    Raises:
        ExperimentError: the bag exists, a node failed or exited non-zero, the wind node
            refused the experiment, or it did not finish in time. Once the rig started,
            ``experiment.json`` is written first, with what is known.
        ExperimentDiverged: the simulation diverged (reported at once).
        ExperimentInterrupted: ``interrupted()`` answered.
        RunDirectoryInUse: another run uses ``out_dir``.
        BagError, TheoryError: from the comparison.
    """
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        msg = f"--out {str(out)!r}: cannot create the run directory ({exc.strerror})"
        raise ExperimentError(msg) from None
    with locked_run_directory(out):
        return _run_locked(spec, out, on_progress=on_progress, timeout=timeout,
                           overwrite=overwrite, command=command, interrupted=interrupted,
                           network=network, prefixes=prefixes or {}, compare=compare)


def _run_locked(spec: ExperimentSpec, out: Path, *,
                on_progress: Callable[[dict], None] | None, timeout: float, overwrite: bool,
                command: str, interrupted: Callable[[], str | None] | None,
                network: bool | NetworkOptions,
                prefixes: dict[str, list[str]], compare: bool) -> dict[str, Any]:
    from seesaw_ros.compare import compare_bags

    bag = out / BAG_DIR
    compare_dir = out / COMPARE_DIR
    if bag.exists() or compare_dir.exists():
        if not overwrite:
            msg = f"{out}: holds a previous run ({BAG_DIR}/ or {COMPARE_DIR}/); use overwrite"
            raise ExperimentError(msg)
        shutil.rmtree(bag, ignore_errors=True)
        shutil.rmtree(compare_dir, ignore_errors=True)
    log_dir = out / LOG_DIR
    namespace = fresh_namespace(spec.name)

    t_start = time.perf_counter()
    rig = Rig(nodes=RIG_NODES, namespace=namespace, log_dir=log_dir, network=network,
              prefixes=prefixes, parameters=rig_parameters(spec, bag=bag, command=command))
    live: dict[str, Any] = {}
    partial: dict[str, Any] = {}
    timings: dict[str, float] = {}
    codes: dict[str, int] = {}
    try:
        try:
            rig.start()
            live = _drive(spec, rig, namespace, on_progress=on_progress, timeout=timeout,
                          timings=timings, t_start=t_start, log_dir=log_dir,
                          interrupted=interrupted, partial=partial, bag=bag,
                          network=network)
        finally:
            t_stop = time.perf_counter()
            codes = rig.stop()
            timings["shutdown"] = time.perf_counter() - t_stop
        bad = {n: c for n, c in codes.items() if c != 0}
        if bad:
            exits = rig.describe_exits(bad, sep="; ")
            msg = f"{spec.name}: rig node(s) failed: {exits}; logs in {log_dir}"
            raise ExperimentError(msg)
        _check_interrupted(spec, interrupted, bag)
    except ExperimentError as exc:
        _write_partial(out / RESULT_FILE, spec, exc, partial=partial, bag=bag,
                       namespace=namespace, codes=codes, timings=timings,
                       wall=time.perf_counter() - t_start)
        raise

    if not compare:
        result = {"status": "recorded", **_recorded(spec, live=live, bag=bag, namespace=namespace,
                                                    codes=codes, timings=timings,
                                                    wall=time.perf_counter() - t_start)}
        _write_result(out / RESULT_FILE, result)
        return result
    t_cmp = time.perf_counter()
    doc = compare_bags([bag], out_dir=compare_dir, settings=spec.analysis)
    timings["compare"] = time.perf_counter() - t_cmp
    wall = time.perf_counter() - t_start
    result = {"status": "completed",
              **_result(spec, doc, live=live, bag=bag, namespace=namespace, codes=codes,
                        timings=timings, wall=wall)}
    _write_result(out / RESULT_FILE, result)
    return result


def _write_result(path: Path, result: dict[str, Any]) -> None:
    path.write_text(json.dumps(result, indent=1, allow_nan=False) + "\n", encoding="utf-8")


def _check_interrupted(spec: ExperimentSpec, interrupted: Callable[[], str | None] | None,
                       bag: Path) -> None:
    why = interrupted() if interrupted is not None else None
    if why:
        msg = f"{spec.name}: interrupted by {why}; partial bag in {bag}"
        raise ExperimentInterrupted(msg, bag=bag)


def _status_of(exc: ExperimentError) -> str:
    if isinstance(exc, ExperimentInterrupted):
        return "interrupted"
    return "diverged" if isinstance(exc, ExperimentDiverged) else "failed"


def _write_partial(path: Path, spec: ExperimentSpec, exc: ExperimentError, *,
                   partial: dict[str, Any], bag: Path, namespace: str, codes: dict[str, int],
                   timings: dict[str, float], wall: float) -> None:
    """experiment.json of a run that ended early: why, and what the client received."""
    c = partial.get("client")
    sim = (c.sim_status if c is not None else None) or {}
    doc = {"status": _status_of(exc), "reason": str(exc), "experiment": spec.to_dict(),
           "namespace": namespace, "bag": str(bag) if bag.exists() else None,
           "tau": sim.get("t"), "sim_state": sim.get("state"),
           "live": {k: list(getattr(c, k)) if c is not None else []
                    for k in ("events", "plateaus", "progress", "predictions")},
           "exit_codes": codes, "wall_seconds": wall, "timings": timings}
    with contextlib.suppress(OSError, ValueError):
        path.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n", encoding="utf-8")


def _drive(spec: ExperimentSpec, rig: Rig, namespace: str, *,
           on_progress: Callable[[dict], None] | None, timeout: float,
           timings: dict[str, float], t_start: float, log_dir: Path,
           interrupted: Callable[[], str | None] | None, partial: dict[str, Any],
           bag: Path, network: bool | NetworkOptions) -> dict[str, Any]:
    """Send the experiment, follow it to its end; returns what the client received.

    ``partial['client']`` is the client, whose events, plateaus, progress and simulator
    status are written should the run end early."""
    # The in-process client discovers as the node processes do (localhost-only by default).
    use_rig_environment(network=network)
    from seesaw_ros.nodes.client import END_EVENTS, RigClient, RigClientError

    # Armed once the rig is up (the recorder's status publisher matched): from then on a
    # recorder/status is due every second, the first one included.
    heard: dict[str, Any] = {"count": 0, "at": time.monotonic(), "armed": False}

    def alive() -> None:
        _check_interrupted(spec, interrupted, bag)
        failed = rig.failed()
        if failed:
            exits = rig.describe_exits(failed, sep="; ")
            msg = f"{spec.name}: rig node(s) exited early: {exits}; logs in {log_dir}"
            raise ExperimentError(msg)
        now = time.monotonic()
        if len(recorder) != heard["count"]:
            heard.update(count=len(recorder), at=now)
        elif heard["armed"] and now - heard["at"] > RECORDER_SILENCE:
            got = recorder[-1].get("received", {}) if recorder else {}
            msg = (f"{spec.name}: no recorder/status for {RECORDER_SILENCE:g} s (the "
                   f"recorder sends one every second): the recorder's host is unreachable "
                   f"or the node hangs; the bag holds what it received until then "
                   f"(state blocks: {got.get('state', 0)}, plateaus: "
                   f"{got.get('analysis/plateaus', 0)}); logs in {log_dir}")
            raise ExperimentError(msg)

    with RigClient(namespace, name="seesaw_experiment") as c:
        partial["client"] = c  # what it received is written should the run end early
        recorder = c.recorder

        def wait(done: Callable[[], bool], seconds: float, what: str) -> None:
            deadline = time.monotonic() + seconds
            while not c.spin_until(done, min(0.5, max(0.0, deadline - time.monotonic()))):
                alive()
                if time.monotonic() >= deadline:
                    msg = f"{spec.name}: {what} within {seconds:g} s; logs in {log_dir}"
                    raise ExperimentError(msg)

        wait(lambda: c.node.count_subscribers("state") >= STATE_SUBSCRIBERS,
             STARTUP_TIMEOUT, "recorder and analysis did not subscribe to state")
        try:
            c.wait_for_wind_node(STARTUP_TIMEOUT)
            c.wait_for_simulator_ready(STARTUP_TIMEOUT)
            c.wait_for_publishers(FOLLOWED, STARTUP_TIMEOUT)
        except RigClientError as exc:
            raise ExperimentError(f"{spec.name}: {exc}") from None
        timings["startup"] = time.perf_counter() - t_start
        heard.update(count=len(recorder), at=time.monotonic(), armed=True)

        t_exp = time.perf_counter()
        try:
            answer = c.send(spec.command(), timeout=STARTUP_TIMEOUT)
        except RigClientError as exc:
            raise ExperimentError(f"{spec.name}: {exc}") from None
        if not answer.get("accepted"):
            msg = f"{spec.name}: the wind node refused the experiment: {answer}"
            raise ExperimentError(msg)
        levels = int(answer["levels"])
        end = answer["end"]
        shown = 0
        finished: dict | None = None

        def check_diverged() -> None:
            st = c.sim_status
            if st is not None and st.get("state") == "diverged":
                msg = f"{spec.name}: the simulation diverged at τ = {st['t']:g}"
                raise ExperimentDiverged(msg)

        def progressed() -> bool:
            nonlocal shown, finished
            while shown < len(c.progress):
                ev = c.progress[shown]
                shown += 1
                if ev.get("id") != answer["id"]:
                    continue  # another command's
                if on_progress is not None:
                    on_progress(ev)
                if ev.get("event") in END_EVENTS:
                    finished = ev
                    return True
            # A diverged simulation never reaches the end: say so now, not at the timeout.
            check_diverged()
            st = c.sim_status
            # The simulator idle at the end of the final schedule also ends it, should the
            # wind node's 'finished' not come (the result says which one ended it).
            if (end is not None and st is not None and st.get("state") == "idle"
                    and st["t"] >= end - 1.0):
                finished = {"event": "idle", "t": st["t"]}
                return True
            return False

        wait(progressed, timeout, "the experiment did not finish")
        assert finished is not None  # noqa: S101 - set by progressed()
        if finished["event"] not in ("finished", "idle"):
            msg = f"{spec.name}: the experiment was {finished['event']} by another command"
            raise ExperimentError(msg)
        check_diverged()
        # An envelope that stopped early ran fewer levels than it was sent with.
        levels = int(finished.get("levels", levels))
        wait(lambda: len(c.plateaus) >= levels, SETTLE_TIMEOUT,
             f"the analysis did not report all {levels} plateaus "
             f"(got {len(c.plateaus)})")
        timings["experiment"] = time.perf_counter() - t_exp

        # The recorder must hold every state block (end marker included) and every
        # analysis output before the nodes are stopped. A simulator status sent after the
        # end counts its final blocks.
        seen_status = c.sim_status

        def recorded() -> bool:
            st = c.sim_status
            if st is None or st is seen_status or st.get("state") == "running" or not recorder:
                return False
            got = recorder[-1]["received"]
            return (got.get("state", 0) >= st["sent"]["state"]
                    and got.get("analysis/plateaus", 0) >= len(c.plateaus)
                    and got.get("analysis/events", 0) >= len(c.events)
                    and got.get("analysis/prediction", 0) >= len(c.predictions))

        wait(recorded, SETTLE_TIMEOUT, "the recorder did not receive every state block")
        timings["settle"] = time.perf_counter() - t_exp - timings["experiment"]
        return {"events": list(c.events), "plateaus": list(c.plateaus), "levels": levels,
                "predictions": list(c.predictions),
                "envelope": [ev for ev in c.progress
                             if ev.get("id") == answer["id"] and ev.get("event") == "envelope"],
                "end": end, "ended_by": "wind" if finished["event"] == "finished" else
                "simulator", "sim_status": c.sim_status, "recorder": recorder[-1]}


def _result(spec: ExperimentSpec, doc: dict[str, Any], *, live: dict[str, Any], bag: Path,
            namespace: str, codes: dict[str, int], timings: dict[str, float],
            wall: float) -> dict[str, Any]:
    def strip(row: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in row.items() if k != "bag"}

    bag_doc = doc["bags"][0]
    recorded = _recorded(spec, live=live, bag=bag, namespace=namespace, codes=codes,
                         timings=timings, wall=wall)
    return {
        **{k: recorded[k] for k in ("experiment", "namespace", "bag")},
        "onsets": [strip(r) for r in doc["onsets"]],
        "plateaus": [strip(r) for r in doc["plateaus"]],
        "transitions": [strip(r) for r in doc["transitions"]],
        "limit_cycle": {k: [strip(r) for r in v] for k, v in doc["limit_cycle"].items()},
        "theory": {"boundaries": [strip(b) for b in doc["theory"]["boundaries"]],
                   "asymptotic_critical_u":
                       doc["theory"]["per_bag"][bag_doc["name"]]["critical_u"],
                   "limit_cycles": doc["theory"]["per_bag"][bag_doc["name"]]["limit_cycles"]},
        "verdict": doc["verdict"],
        "cross_check": bag_doc["cross_check"],
        "report": doc["report"],
        "plots": doc["plots"],
        **{k: v for k, v in recorded.items() if k not in ("experiment", "namespace", "bag")},
    }


def _recorded(spec: ExperimentSpec, *, live: dict[str, Any], bag: Path, namespace: str,
              codes: dict[str, int], timings: dict[str, float], wall: float) -> dict[str, Any]:
    """The result's keys that need no comparison: what ran and what the client received."""
    return {
        "experiment": spec.to_dict(),
        "namespace": namespace,
        "bag": str(bag),
        "live": {"events": live["events"], "plateaus": live["plateaus"]},
        **prediction_record(spec.params, spec.variant, live["predictions"], live["envelope"],
                            envelope_run=spec.profile.kind == "envelope"),
        "levels": live["levels"],
        "tau": live["end"],
        "tau_run": live["sim_status"]["t"] if live.get("sim_status") else None,
        "ended_by": live["ended_by"],
        "sent": (live.get("sim_status") or {}).get("sent", {}),
        "received": live["recorder"].get("received", {}),
        "exit_codes": codes,
        "wall_seconds": wall,
        "timings": timings,
    }
