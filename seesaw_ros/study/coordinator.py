"""Fan a study's runs out over a pool of rigs; record, analyse, retry, resume.

A pool rig is a simulator and a wind node in a ROS namespace of their own: started here
(``local_rigs``) or found on the ROS graph (``discover``: any namespace with both nodes,
for example ``seesaw-rig up --namespace lab2 --network`` on another host). One thread
per rig runs its runs one after the other, each as:

1. ``stop`` with U = 0 to the wind node (the next experiment then starts from U = 0, as
   on a fresh rig, so its first level's leg is the same);
2. the run's model parameters, variant and state-subscriber count set atomically through
   the simulator's ``set_parameters_atomically`` service, then ``simulator/reset``;
3. a recorder process in the rig's namespace writing ``runs/<id>/bag`` (the rig's
   latched event topics are left out: their history holds earlier runs); the simulator
   holds its first sample until that recorder is matched;
4. the experiment's wind command, followed to its end, and the recorder stopped once it
   holds every state block;
5. the bag compared with theory in a worker process (:func:`~.table.analyse_run`) while
   the rig already runs its next run; ``runs/<id>/run.json`` is then written, the run's
   done marker.

A run that fails is retried (on another rig when one is up); a rig whose processes exit
or whose simulator falls silent is retired and its run retried elsewhere. Every attempt
is kept in ``run.json`` and in the table. A run with a ``run.json`` saying completed or
diverged is not run again when the study is resumed. rclpy is imported in the threads
only, so this module imports without ROS.
"""

from __future__ import annotations

import contextlib
import fnmatch
import json
import os
import shutil
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from seesaw_ros.errors import SeesawError, StudyError
from seesaw_ros.experiments.runner import locked_run_directory, rig_parameters
from seesaw_ros.launcher import Rig, rig_environment, use_fastdds_profile
from seesaw_ros.study.spec import Study, StudyRun
from seesaw_ros.study.table import (
    analyse_run,
    table_row,
    theory_summary,
    warm_up,
    write_table,
)

MANIFEST, RUNS_DIR, RUN_FILE = "study.json", "runs", "run.json"
#: A run's attempts so far (kept across an interruption; run.json repeats them).
ATTEMPTS_FILE = "attempts.json"
#: Attempt statuses that use up a retry (an interrupted attempt does not).
FAILED_ATTEMPTS = ("failed", "rig_lost")
#: Statuses of a finished run (not redone on resume).
DONE = ("completed", "diverged")
#: Rig topics a study run does not record: transient-local with the history of earlier
#: runs on the same rig (the table recomputes the analysis from the state blocks).
NOT_RECORDED = ("wind/status", "wind/progress", "analysis/events", "analysis/plateaus")
#: Wall seconds: discovery of a rig and of a run's recorder; a simulator silent this long
#: while a run is on it is taken as lost (it reports its status every second).
STARTUP_TIMEOUT = 30.0
RIG_SILENT = 10.0
#: Wall seconds the coordinator watches the graph for rigs (--discover).
DISCOVERY_TIME = 3.0
SETTLE_TIMEOUT = 30.0


class RigLost(StudyError):
    """A pool rig's processes exited or its simulator fell silent."""


class RunFailed(StudyError):
    """One attempt of a run failed (it is retried)."""


class RunDiverged(StudyError):
    """The simulation of a run diverged (an outcome; not retried)."""


class StudyInterrupted(StudyError):
    """A stop was asked for; finished runs are kept."""


@dataclass
class PoolRig:
    """One rig of the pool: its namespace, and its processes when started here."""

    namespace: str
    rig: Rig | None = None
    network: bool = False
    alive: bool = True
    runs: int = 0

    @property
    def label(self) -> str:
        """Its namespace, marked remote when not started here."""
        return self.namespace if self.rig is not None else f"{self.namespace} (remote)"


@dataclass
class _Pending:
    run: StudyRun
    attempts: list[dict[str, Any]] = field(default_factory=list)


class Coordinator:
    """Runs a :class:`Study` into ``out`` over a pool of rigs. See the module docstring.

    Args:
        study: the study.
        out: the study directory.
        local_rigs: rigs to start here, each in its own namespace.
        discover: also use the rigs found on the ROS graph (True: all; a glob: those whose
            namespace matches it, e.g. ``lab*``).
        network: the coordinator's own participants discover beyond localhost (as
            ``seesaw-rig up --network``), so that ``discover`` finds rigs on other hosts.
        retries: further attempts of a failed run.
        workers: analysis worker processes (default: one per rig, at most the CPUs; 0:
            each run is analysed in its rig's thread, which then waits for it).
        on_line: called with each progress line.
        stop_requested: polled; True stops the study (finished runs are kept).
        rig_timeout: wall seconds a rig may take to come up.
        simulator_settings: ROS parameters of the local rigs' simulators (e.g.
            ``real_time_factor``); the model's are set per run.
    """

    def __init__(self, study: Study, out: str | Path, *, local_rigs: int = 1,
                 discover: bool | str = False, network: bool = False, retries: int = 2,
                 workers: int | None = None,
                 on_line: Callable[[str], None] | None = None,
                 stop_requested: Callable[[], bool] | None = None,
                 rig_timeout: float = STARTUP_TIMEOUT,
                 simulator_settings: dict[str, Any] | None = None) -> None:
        if local_rigs < 0 or (local_rigs == 0 and not discover):
            msg = (f"local_rigs = {local_rigs}: give at least one local rig, or discover "
                   "rigs on the network (--discover)")
            raise StudyError(msg)
        if retries < 0:
            raise StudyError(f"retries = {retries} must be >= 0")
        self.study = study
        self.out = Path(out)
        self.local_rigs = local_rigs
        self.discover = discover
        self.network = network
        self.retries = retries
        self.workers = workers
        self.rig_timeout = rig_timeout
        self.simulator_settings = dict(simulator_settings or {})
        self._line = on_line or (lambda s: None)
        self._stop_requested = stop_requested or (lambda: False)
        self._lock = threading.Lock()
        self._queue: list[_Pending] = []
        self._wake = threading.Condition(self._lock)
        self.pool: list[PoolRig] = []
        self.records: dict[str, dict[str, Any]] = {}
        self.running: dict[str, str] = {}
        self.counts = {"done": 0, "failed": 0, "retried": 0, "skipped": 0}
        self._analysing = 0
        self._t0 = 0.0
        self._done_walls: list[float] = []
        self.overheads: list[dict[str, float]] = []

    # --- the study directory -------------------------------------------------------
    def run_dir(self, run: StudyRun) -> Path:
        """``out/runs/<id>``."""
        return self.out / RUNS_DIR / run.run_id

    def _check_manifest(self) -> None:
        path = self.out / MANIFEST
        doc = self.study.to_dict()
        if path.exists():
            try:
                old = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise StudyError(f"{path}: not a study manifest ({exc}); choose another "
                                 "--out") from None
            if old.get("fingerprint") != doc["fingerprint"]:
                msg = (f"{self.out} holds study {old.get('name')!r} with other runs or "
                       f"another base experiment (fingerprint {old.get('fingerprint')}, "
                       f"this one {doc['fingerprint']}); choose another --out")
                raise StudyError(msg)
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        os.replace(tmp, path)

    def finished_record(self, run: StudyRun) -> dict[str, Any] | None:
        """The ``run.json`` of a finished run (completed or diverged), else None."""
        try:
            rec = json.loads((self.run_dir(run) / RUN_FILE).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        return rec if rec.get("status") in DONE and rec.get("run") == run.run_id else None

    def _load_attempts(self, run: StudyRun) -> list[dict[str, Any]]:
        try:
            data = json.loads((self.run_dir(run) / ATTEMPTS_FILE).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return []
        return [a for a in data if isinstance(a, dict)] if isinstance(data, list) else []

    def _note_attempt(self, item: _Pending, attempt: dict[str, Any]) -> None:
        """Append ``attempt`` to the run's attempts, on disk at once."""
        item.attempts.append(attempt)
        d = self.run_dir(item.run)
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f"{ATTEMPTS_FILE}.tmp"
        tmp.write_text(json.dumps(item.attempts, indent=1) + "\n", encoding="utf-8")
        os.replace(tmp, d / ATTEMPTS_FILE)

    def _write_record(self, run: StudyRun, rec: dict[str, Any]) -> None:
        d = self.run_dir(run)
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f"{RUN_FILE}.tmp"
        tmp.write_text(json.dumps(rec, indent=1, allow_nan=False) + "\n", encoding="utf-8")
        os.replace(tmp, d / RUN_FILE)

    # --- progress -----------------------------------------------------------------
    def _progress(self, text: str) -> None:
        total = len(self.study.runs)
        c = self.counts
        left = total - c["done"] - c["failed"]
        eta = ""
        fresh = c["done"] + c["failed"] - c["skipped"]
        if fresh > 0 and left > 0:
            rate = fresh / max(1e-9, time.monotonic() - self._t0)
            eta = f", ETA {_duration(left / rate)}"
        self._line(f"[{c['done']}/{total} done, {len(self.running)} running, "
                   f"{c['failed']} failed{eta}] {text}")

    # --- the pool -----------------------------------------------------------------
    def _start_local(self) -> None:
        for k in range(self.local_rigs):
            ns = f"/study_{os.getpid()}_{uuid.uuid4().hex[:4]}_{k}"
            rig = Rig(nodes=("simulator", "wind"), namespace=ns,
                      log_dir=self.out / "rigs" / ns.strip("/"),
                      parameters={"simulator": self.simulator_settings})
            rig.start()
            self.pool.append(PoolRig(ns, rig=rig))

    def _discover(self) -> None:
        from seesaw_ros.nodes.client import RigClient
        from seesaw_ros.topics import SIMULATOR, WIND

        local = {p.namespace for p in self.pool}
        with RigClient("/", name="seesaw_study_discovery") as c:
            found: set[str] = set()
            # The graph for DISCOVERY_TIME; with no local rig, until a rig shows up (at
            # most rig_timeout): one started just before the study may still be starting.
            start = time.monotonic()
            while True:
                waited = time.monotonic() - start
                if waited >= DISCOVERY_TIME and (found - local or self.pool
                                                 or waited >= self.rig_timeout):
                    break
                c.spin_until(lambda: False, 0.2)
                names: dict[str, set[str]] = {}
                for ns, n in c.node_names():
                    names.setdefault(ns, set()).add(n)
                found = {ns for ns, n in names.items() if {SIMULATOR, WIND} <= n
                         and self._wanted(ns)}
        for ns in sorted(found - local):
            self.pool.append(PoolRig(ns, network=True))
        if not any(p.rig is None for p in self.pool):
            self._line("discover: no rig (a namespace with seesaw_simulator and seesaw_wind) "
                       "found on the graph")

    def _wanted(self, namespace: str) -> bool:
        if self.discover is True:
            return True
        pattern = str(self.discover)
        return fnmatch.fnmatchcase(namespace, pattern) or fnmatch.fnmatchcase(
            namespace.lstrip("/"), pattern.lstrip("/"))

    # --- the run queue --------------------------------------------------------------
    def _take(self, rig: PoolRig) -> _Pending | None:
        """The next run for ``rig`` (None: no run left); prefers runs not tried on it."""
        with self._wake:
            while True:
                if self._stop_requested() or not rig.alive:
                    return None
                others = [p for p in self.pool if p.alive and p is not rig]
                for i, item in enumerate(self._queue):
                    tried = {a["rig"] for a in item.attempts}
                    if rig.namespace not in tried or not others:
                        return self._queue.pop(i)
                if not self._queue and not self.running:
                    return None
                self._wake.wait(0.2)

    def _requeue(self, item: _Pending) -> None:
        with self._wake:
            self._queue.append(item)
            self._wake.notify_all()

    # --- running ---------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        """Run every unfinished run; write the table; return the summary.

        Raises:
            StudyInterrupted: a stop was asked for (the table of what finished is written).
            StudyError: no rig could be used.
        """
        self.out.mkdir(parents=True, exist_ok=True)
        with locked_run_directory(self.out):
            return self._run_locked()

    def _run_locked(self) -> dict[str, Any]:
        self._check_manifest()
        self._t0 = time.monotonic()
        for run in self.study.runs:
            rec = self.finished_record(run)
            if rec is not None:
                self.records[run.run_id] = rec
                self.counts["done"] += 1
                self.counts["skipped"] += 1
            else:
                self._queue.append(_Pending(run, self._load_attempts(run)))
        if self.counts["skipped"]:
            self._progress(f"resuming: {self.counts['skipped']} finished run(s) kept, "
                           f"{len(self._queue)} to run")
        env = rig_environment(network=self.network)
        saved = {k: os.environ.get(k) for k in ("ROS_AUTOMATIC_DISCOVERY_RANGE",
                                                 "FASTDDS_DEFAULT_PROFILES_FILE",
                                                 "FASTRTPS_DEFAULT_PROFILES_FILE")}
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = env["ROS_AUTOMATIC_DISCOVERY_RANGE"]
        use_fastdds_profile(os.environ)
        ctx = get_context("spawn")
        n_workers = (max(1, min(self.local_rigs or 1, os.cpu_count() or 1))
                     if self.workers is None else self.workers)
        pool = ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) \
            if self._queue and n_workers > 0 else None
        threads: list[threading.Thread] = []
        try:
            if pool is not None:
                for _ in range(n_workers):  # imports and kernels load while rigs start
                    pool.submit(warm_up)
            if self._queue:
                self._start_local()
                if self.discover:
                    self._discover()
                if not self.pool:
                    raise StudyError("no rig to run the study on")
                self._progress(f"{len(self.pool)} rig(s): "
                               + ", ".join(p.label for p in self.pool))
                for k, rig in enumerate(self.pool):
                    t = threading.Thread(target=self._rig_loop, args=(k, rig, pool),
                                         name=f"study-rig-{k}", daemon=True)
                    t.start()
                    threads.append(t)
                while any(t.is_alive() for t in threads):
                    for t in threads:
                        t.join(0.2)
                    if self._stop_requested():
                        with self._wake:
                            self._wake.notify_all()
                if pool is not None:
                    pool.shutdown(wait=True)
                    pool = None
        finally:
            if pool is not None:
                pool.shutdown(wait=True, cancel_futures=True)
            for p in self.pool:
                if p.rig is not None:
                    p.rig.stop()
            for name, value in saved.items():
                if value is None:
                    os.environ.pop(name, None)
                else:
                    os.environ[name] = value
            summary = self._finish()
        if self._stop_requested():
            raise StudyInterrupted(f"study {self.study.name}: interrupted with "
                                   f"{self.counts['done']} of {len(self.study.runs)} runs "
                                   f"done; rerun the same command to resume")
        return summary

    def _finish(self) -> dict[str, Any]:
        rows = []
        for run in self.study.runs:
            rec = self.records.get(run.run_id) or {
                "run": run.run_id, "status": "pending",
                "attempts": next((p.attempts for p in self._queue if p.run is run), [])}
            rows.append(table_row(self.study.axes, run.overrides, rec))
        csv_path, json_path = write_table(self.out, self.study.axes, rows,
                                          study=self.study.to_dict())
        summary = {"study": self.study.name, "out": str(self.out), "table_csv": str(csv_path),
                   "theory_comparison": theory_summary(rows),
                   "table_json": str(json_path), "runs": len(self.study.runs),
                   "done": self.counts["done"], "failed": self.counts["failed"],
                   "retried": self.counts["retried"], "kept": self.counts["skipped"],
                   "wall_seconds": time.monotonic() - self._t0,
                   "rigs": [{"namespace": p.namespace, "local": p.rig is not None,
                             "alive": p.alive, "runs": p.runs} for p in self.pool],
                   "overhead": self.overheads}
        return summary

    def _rig_loop(self, k: int, rig: PoolRig, pool: ProcessPoolExecutor | None) -> None:
        from seesaw_ros.nodes.client import RigClient

        try:
            client = RigClient(rig.namespace, name=f"seesaw_study_{os.getpid()}_{k}")
        except Exception as exc:  # noqa: BLE001 - a rig we cannot talk to is retired
            self._retire(rig, f"no client: {exc}")
            return
        with client as c:
            try:
                _RigDriver(self, rig, c).wait_ready(self.rig_timeout)
            except (RigLost, SeesawError) as exc:
                self._retire(rig, str(exc))
                return
            driver = _RigDriver(self, rig, c)
            try:
                self._runs_on(rig, driver, pool)
            finally:
                driver.restore()

    def _runs_on(self, rig: PoolRig, driver: _RigDriver,
                 pool: ProcessPoolExecutor | None) -> None:
        """Run queued runs on ``rig`` until none is left, it is lost, or a stop."""
        while True:
            item = self._take(rig)
            if item is None:
                return
            with self._lock:
                self.running[item.run.run_id] = rig.namespace
            self._progress(f"{item.run.run_id} ({item.run.label()}) started on "
                           f"{rig.namespace}")
            try:
                attempt = driver.execute(item.run)
            except RigLost as exc:
                self._failed_attempt(item, rig, exc, lost=True)
                self._retire(rig, str(exc))
                return
            except RunDiverged as exc:
                self._attempt_done(item, rig, {"status": "diverged", "error": str(exc),
                                               **driver.last}, pool, analyse=False)
                continue
            except StudyInterrupted:
                self._note_attempt(item, {"rig": rig.namespace, "status": "interrupted"})
                with self._lock:
                    self.running.pop(item.run.run_id, None)
                    self._queue.append(item)
                driver.stop_wind()
                return
            except SeesawError as exc:
                self._failed_attempt(item, rig, exc)
                continue
            self._attempt_done(item, rig, attempt, pool, analyse=True)

    def _retire(self, rig: PoolRig, why: str) -> None:
        with self._wake:
            rig.alive = False
            self._wake.notify_all()
            alive = [p for p in self.pool if p.alive]
        self._progress(f"rig {rig.label} retired: {why}")
        if not alive:
            with self._wake:
                left = list(self._queue)
                self._queue.clear()
            for item in left:
                self._final_failure(item, "no rig left to run it")

    def _failed_attempt(self, item: _Pending, rig: PoolRig, exc: Exception, *,
                        lost: bool = False) -> None:
        self._note_attempt(item, {"rig": rig.namespace,
                                  "status": "rig_lost" if lost else "failed", "error": str(exc)})
        with self._lock:
            self.running.pop(item.run.run_id, None)
        used = sum(a["status"] in FAILED_ATTEMPTS for a in item.attempts)
        if used <= self.retries:
            with self._lock:
                self.counts["retried"] += 1
            self._progress(f"{item.run.run_id} failed on {rig.namespace} ({exc}); retrying")
            self._requeue(item)
        else:
            self._final_failure(item, str(exc))

    def _final_failure(self, item: _Pending, why: str) -> None:
        rec = {"run": item.run.run_id, "index": item.run.index,
               "overrides": dict(item.run.overrides), "status": "failed",
               "attempts": item.attempts, "rig": None, "bag": None}
        self._write_record(item.run, rec)
        with self._wake:
            self.records[item.run.run_id] = rec
            self.counts["failed"] += 1
            self._wake.notify_all()
        self._progress(f"{item.run.run_id} FAILED after {len(item.attempts)} attempt(s): "
                       f"{why}")

    def _attempt_done(self, item: _Pending, rig: PoolRig, attempt: dict[str, Any],
                      pool: ProcessPoolExecutor | None, *, analyse: bool) -> None:
        rig.runs += 1
        self._note_attempt(item, {"rig": rig.namespace, "status": attempt["status"],
                                  **({"error": attempt["error"]} if "error" in attempt else {})})
        run = item.run
        rec: dict[str, Any] = {
            "run": run.run_id, "index": run.index, "overrides": dict(run.overrides),
            "status": attempt["status"], "rig": rig.namespace, "attempts": item.attempts,
            "bag": attempt.get("bag"), "tau_run": attempt.get("tau_run"),
            "wall_seconds": attempt.get("wall_seconds"), "timings": attempt.get("timings"),
            "experiment": run.spec.to_dict()}
        if not analyse:
            self._record_done(item, rec)
            return
        t_submit = time.monotonic()
        with self._lock:
            self._analysing += 1
            self.running.pop(run.run_id, None)
        args = (attempt["bag"],)
        kwargs: dict[str, Any] = {"analysis": run.spec.analysis.to_dict(),
                  "out": str(self.run_dir(run) / "compare.json")}
        if pool is None:  # workers = 0: in this rig's thread
            future: Future = Future()
            try:
                future.set_result(analyse_run(*args, **kwargs))
            except Exception as exc:  # noqa: BLE001 - reported as the run's failure
                future.set_exception(exc)
        else:
            future = pool.submit(analyse_run, *args, **kwargs)

        def done(f: Future) -> None:
            try:
                rec["analysis"] = f.result()
            except Exception as exc:  # noqa: BLE001 - reported as the run's failure
                item.attempts[-1].update(status="failed", error=f"analysis: {exc}")
                rec["status"] = "failed"
            rec["timings"]["analysis"] = time.monotonic() - t_submit
            with self._lock:
                self._analysing -= 1
            if rec["status"] == "failed":
                self._final_failure(item, item.attempts[-1]["error"])
            else:
                self._record_done(item, rec)

        future.add_done_callback(done)

    def _record_done(self, item: _Pending, rec: dict[str, Any]) -> None:
        t = rec.get("timings") or {}
        overhead = {k: t[k] for k in ("prepare", "recorder", "settle", "analysis") if k in t}
        self._write_record(item.run, rec)
        with self._wake:
            self.records[item.run.run_id] = rec
            self.running.pop(item.run.run_id, None)
            self.counts["done"] += 1
            self.overheads.append(overhead)
            self._wake.notify_all()
        self._progress(f"{item.run.run_id} {rec['status']} on {rec['rig']} "
                       f"({rec.get('wall_seconds') or 0:.1f} s)")


class _RigDriver:
    """Runs one run after the other on one pool rig through its client (see the module)."""

    def __init__(self, coord: Coordinator, rig: PoolRig, client: Any) -> None:
        self.coord = coord
        self.rig = rig
        self.c = client
        self.ns = rig.namespace.rstrip("/")
        self.last: dict[str, Any] = {}
        #: The simulator's min_state_subscribers before the study changed it.
        self.subscribers_before: int | None = None
        self._seen: Any = None
        self._seen_at = time.monotonic()

    # --- liveness -----------------------------------------------------------------
    def check(self) -> None:
        """Raise RigLost if the rig died, StudyInterrupted if a stop was asked for."""
        if self.coord._stop_requested():
            raise StudyInterrupted("stop requested")
        if self.rig.rig is not None:
            dead = self.rig.rig.failed()
            if dead:
                raise RigLost(f"rig {self.rig.namespace}: "
                              + (self.rig.rig.describe_exits(dead, sep='; ')
                                 or ', '.join(f'{n} exited {c}' for n, c in dead.items())))
        st = self.c.sim_status
        now = time.monotonic()
        if st is not self._seen:
            self._seen, self._seen_at = st, now
        elif now - self._seen_at > RIG_SILENT:
            raise RigLost(f"rig {self.rig.namespace}: no simulator status for "
                          f"{now - self._seen_at:.0f} s (host down or unreachable?)")

    def wait(self, done: Callable[[], bool], seconds: float, what: str,
             error: type[StudyError] = RunFailed) -> None:
        deadline = time.monotonic() + seconds
        while not self.c.spin_until(done, min(0.25, max(0.0, deadline - time.monotonic()))):
            self.check()
            if time.monotonic() >= deadline:
                raise error(f"{what} within {seconds:g} s")

    def wait_ready(self, timeout: float) -> None:
        """Until the rig's wind node listens and its simulator has reported."""
        from seesaw_ros.nodes.client import RigClientError

        self._seen_at = time.monotonic() + timeout
        try:
            self.c.wait_for_wind_node(timeout)
        except RigClientError as exc:
            raise RigLost(str(exc)) from None
        self.wait(lambda: self.c.sim_status is not None, timeout,
                  f"rig {self.rig.namespace}: no simulator status", RigLost)
        self._seen_at = time.monotonic()

    # --- services -----------------------------------------------------------------
    def _call(self, srv_type: Any, name: str, request: Any, timeout: float = 10.0) -> Any:
        cli = self.c.node.create_client(srv_type, f"{self.ns}/{name}")
        try:
            self.wait(cli.service_is_ready, timeout, f"service {self.ns}/{name} not ready",
                      RigLost)
            future = cli.call_async(request)
            self.wait(future.done, timeout, f"no answer from {self.ns}/{name}", RigLost)
            return future.result()
        finally:
            self.c.node.destroy_client(cli)

    def set_simulator(self, values: dict[str, Any]) -> None:
        """Set the simulator's parameters in one atomic call; raise RunFailed if refused."""
        from rcl_interfaces.srv import SetParametersAtomically
        from rclpy.parameter import Parameter

        from seesaw_ros.topics import SIMULATOR

        req = SetParametersAtomically.Request(
            parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in values.items()])
        res = self._call(SetParametersAtomically, f"{SIMULATOR}/set_parameters_atomically",
                         req)
        if not res.result.successful:
            raise RunFailed(f"the simulator refused the run's parameters: "
                            f"{res.result.reason}")

    def reset(self) -> None:
        """``simulator/reset``: the state back to rest (time runs on)."""
        from std_srvs.srv import Trigger

        res = self._call(Trigger, "simulator/reset", Trigger.Request())
        if not res.success:
            raise RunFailed(f"simulator/reset refused: {res.message}")

    def start_recorder(self, spec: Any, bag: Path, run_id: str) -> Any:
        """A recorder node in this rig's namespace, in the client's own context and
        executor (no process to start per run), writing ``bag``."""
        from rclpy.logging import LoggingSeverity
        from rclpy.parameter import Parameter

        from seesaw_ros.nodes.recorder import RecorderNode

        values: dict[str, Any] = {
            "output": str(bag), "storage": spec.storage, "exclude": list(NOT_RECORDED),
            "use_sim_time": True,
            "command_line": f"seesaw-rig study {self.coord.study.source} run {run_id}"}
        if spec.compression:
            values["compression"] = spec.compression
        node = RecorderNode(
            # the client's context
            quiet=True, context=self.c._context, namespace=self.rig.namespace,
            parameter_overrides=[Parameter(k, value=v) for k, v in values.items()],
            cli_args=["--ros-args", "-r", f"/clock:={self.ns}/clock"],
            use_global_arguments=False, start_parameter_services=False)
        # Its start-up line would interleave with the study's progress lines.
        node.get_logger().set_level(LoggingSeverity.WARN)
        self.c._exec.add_node(node)
        return node

    def stop_recorder(self, node: Any) -> None:
        """Finalize the bag and take the recorder node out of the executor."""
        try:
            node.close()
        finally:
            self.c._exec.remove_node(node)
            node.destroy_node()

    def restore(self) -> None:
        """Best effort: give a rig that outlives the study its subscriber count back."""
        if self.subscribers_before is None or not self.rig.alive:
            return
        with contextlib.suppress(Exception):
            self.set_simulator({"min_state_subscribers": self.subscribers_before})

    def stop_wind(self) -> None:
        """Best effort: stop the rig's experiment (a discovered rig would run on)."""
        with contextlib.suppress(Exception):
            self.c.publish({"action": "stop"})
            self.c.spin_until(lambda: False, 0.2)

    # --- one run -------------------------------------------------------------------
    def execute(self, run: StudyRun) -> dict[str, Any]:
        """Run ``run`` on this rig; returns the attempt (bag, tau_run, timings)."""
        from seesaw_ros.model.parameters import from_mapping
        from seesaw_ros.nodes.client import END_EVENTS, RigClientError

        spec = run.spec
        c = self.c
        t0 = time.monotonic()
        timings: dict[str, float] = {}
        run_dir = self.coord.run_dir(run)
        bag = run_dir / "bag"
        for old in ("bag", "logs", "compare.json", RUN_FILE):  # an unfinished attempt's
            path = run_dir / old
            if path.is_dir():
                shutil.rmtree(path)
            elif path.exists():
                path.unlink()
        run_dir.mkdir(parents=True, exist_ok=True)
        self.last = {"bag": None, "timings": timings}
        try:
            answer = c.send({"action": "stop", "u": 0.0}, timeout=10.0)
        except RigClientError as exc:
            raise RigLost(f"rig {self.rig.namespace}: {exc}") from None
        if not answer.get("accepted"):
            raise RunFailed(f"the wind node refused stop: {answer.get('reason')}")
        state_topic = f"{self.ns}/state"
        subscribers = c.node.count_subscribers(state_topic)
        params = rig_parameters(spec, bag=bag)["simulator"]
        params.pop("preset")
        params["min_state_subscribers"] = subscribers + 1
        if self.subscribers_before is None:
            self.subscribers_before = subscribers
        self.set_simulator(params)
        want = spec.params.to_dict()
        self.wait(lambda: c.sim_status is not None and from_mapping(
            c.sim_status["params"]).to_dict() == want and c.sim_status["variant"] == spec.variant,
            10.0, "the simulator did not report the run's parameters")
        self.reset()
        # The state count before the run: the simulator is idle, and holds its first
        # sample until the recorder below is matched, so no block goes out in between.
        sent0 = int(c.sim_status["sent"]["state"])
        timings["prepare"] = time.monotonic() - t0

        t_rec = time.monotonic()
        recorder = self.start_recorder(spec, bag, run.run_id)
        self.last["bag"] = str(bag)
        t_settle = time.monotonic()
        try:
            def received_state() -> int:
                return int(recorder.status()["received"].get("state", 0))

            self.wait(lambda: c.node.count_subscribers(state_topic) > subscribers,
                      STARTUP_TIMEOUT, "the run's recorder did not appear on the graph")
            timings["recorder"] = time.monotonic() - t_rec

            t_exp = time.monotonic()
            cmd = spec.command()
            cmd["name"] = run.run_id
            try:
                answer = c.send(cmd, timeout=10.0)
            except RigClientError as exc:
                raise RigLost(f"rig {self.rig.namespace}: {exc}") from None
            if not answer.get("accepted"):
                raise RunFailed(f"the wind node refused the run: {answer.get('reason')}")
            cid, end = answer["id"], answer["end"]
            shown = 0
            ended: dict[str, Any] = {}

            def finished() -> bool:
                nonlocal shown
                while shown < len(c.progress):
                    ev = c.progress[shown]
                    shown += 1
                    if ev.get("id") == cid and ev.get("event") in END_EVENTS:
                        ended.update(ev)
                        return True
                st = c.sim_status or {}
                if st.get("state") == "diverged":
                    raise RunDiverged(f"the simulation diverged at tau = {st['t']:g}")
                return (end is not None and st.get("state") == "idle"
                        and st["t"] >= end - 1.0)

            self.wait(finished, self.coord.study.timeout, "the run did not finish")
            if ended and ended.get("event") != "finished":
                raise RunFailed(f"the run was {ended.get('event')} by another command "
                                "(is another client using this rig?)")
            timings["experiment"] = time.monotonic() - t_exp
            t_settle = time.monotonic()

            def recorded() -> bool:
                # An idle simulator's status counts every block of the run, the end marker
                # included (it is published after the marker).
                st = c.sim_status
                if st is None or st.get("state") != "idle":
                    return False
                return received_state() >= st["sent"]["state"] - sent0

            self.wait(recorded, SETTLE_TIMEOUT, "the recorder did not receive every state "
                      "block")
            tau_run = float(c.sim_status["t"]) - float(answer["t"])
        finally:
            self.stop_recorder(recorder)
        timings["settle"] = time.monotonic() - t_settle
        return {"status": "completed", "bag": str(bag), "tau_run": tau_run,
                "wall_seconds": time.monotonic() - t0, "timings": timings}


def _duration(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s"


def run_study(study: Study, out: str | Path, **options: Any) -> dict[str, Any]:
    """Run ``study`` into ``out`` (see :class:`Coordinator` for the options)."""
    return Coordinator(study, out, **options).run()


def table_rows(out: str | Path) -> list[dict[str, Any]]:
    """The rows of ``out/table.json``."""
    return list(json.loads((Path(out) / "table.json").read_text(encoding="utf-8"))["rows"])


__all__: Sequence[str] = ("Coordinator", "PoolRig", "RigLost", "RunDiverged", "RunFailed",
                          "StudyInterrupted", "run_study", "table_rows")
