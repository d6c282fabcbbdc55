"""Benchmark: one 24-run study on 1, 2, 4 and 8 local rigs; speed-up, CPU and overhead.

The study: Q (6 values) x beta2 (4 values), each run the sweep U = 3 .. 10 .. 3 in steps
of 0.5 with 2000 tau per level (58000 tau). For each pool size it prints the wall time,
the speed-up over one rig, the CPU used (this process and its children, over wall x
cores: where the cores saturate), the machine's load average before and after (other
work on the machine counts), and per run: the time a rig is held outside the experiment
itself (parameters and reset, recorder matched, recorder caught up and bag closed: the
coordinator's own overhead), the coordinator process's CPU, and the analysis time in
the worker processes. Localhost only, a domain of its own.

    .venv/bin/python bench/study_scaling.py [--rigs 1,2,4,8] [--runs 24]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import resource
import statistics
import tempfile
import time
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(102, 200)))

from seesaw_ros.study.coordinator import Coordinator
from seesaw_ros.study.spec import study_from_dict

BASE = {"description": "sweep 3 .. 10 .. 3, step 0.5, 2000 tau per level",
        "model": {"preset": "paper"},
        "wind": {"profile": {"type": "sweep", "u_lo": 3.0, "u_hi": 10.0, "step": 0.5,
                             "dwell": 2000, "kick": 0.001}}}
QS = [1.0, 1.008, 1.016, 1.024, 1.032, 1.04]
BETA2 = [0.02, 0.026, 0.032, 0.038]


def study(n_runs: int):
    combos = [{"Q": q, "beta2": b} for q in QS for b in BETA2][:n_runs]
    doc = {"description": f"{n_runs}-run scaling study", "experiment": BASE, "runs": combos}
    return study_from_dict(doc, name="scaling", source=Path("scaling.yaml"))


def cpu_seconds() -> tuple[float, float]:
    """(this process, its waited-for children) user + system CPU seconds."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime, kids.ru_utime + kids.ru_stime


def one(n_rigs: int, n_runs: int, root: Path) -> dict:
    s = study(n_runs)
    load0 = os.getloadavg()[0]
    cpu0 = cpu_seconds()
    t0 = time.perf_counter()
    summary = Coordinator(s, root / f"rigs{n_rigs}", local_rigs=n_rigs).run()
    wall = time.perf_counter() - t0
    cpu1 = cpu_seconds()
    if summary["done"] != n_runs:
        rows = json.loads((root / f"rigs{n_rigs}" / "table.json").read_text())["rows"]
        bad = [(r["run"], r["error"]) for r in rows if r["status"] != "completed"]
        msg = f"{n_rigs} rig(s): {summary['failed']} run(s) failed: {bad}"
        raise SystemExit(msg)
    recs = [json.loads(p.read_text()) for p in (root / f"rigs{n_rigs}").glob("runs/*/run.json")]
    held = [sum(r["timings"][k] for k in ("prepare", "recorder", "settle")) for r in recs]
    return {
        "rigs": n_rigs, "runs": n_runs, "wall_s": wall,
        "study_wall_s": summary["wall_seconds"],
        "cpu_share": (cpu1[0] - cpu0[0] + cpu1[1] - cpu0[1]) / (wall * (os.cpu_count() or 1)),
        "load_before": load0, "load_after": os.getloadavg()[0],
        "experiment_s_per_run": statistics.mean(r["timings"]["experiment"] for r in recs),
        "overhead_s_per_run": statistics.mean(held), "overhead_s_max": max(held),
        "coordinator_cpu_s_per_run": (cpu1[0] - cpu0[0]) / n_runs,
        "analysis_s_per_run": statistics.mean(r["analysis"]["seconds"] for r in recs),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rigs", default="1,2,4,8")
    ap.add_argument("--runs", type=int, default=24)
    ap.add_argument("--out", help="keep the study directories here (default: a temporary one)")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="study_scaling_") as tmp:
        for n in (int(x) for x in args.rigs.split(",")):
            rows.append(one(n, args.runs, Path(args.out or tmp)))
            r = rows[-1]
            print(f"{r['rigs']} rig(s): {r['wall_s']:.1f} s wall for {r['runs']} runs "
                  f"(speed-up {rows[0]['wall_s'] / r['wall_s']:.2f}), CPU "
                  f"{100 * r['cpu_share']:.0f} % of {os.cpu_count()} cores, load "
                  f"{r['load_before']:.1f} -> {r['load_after']:.1f}; per run: experiment "
                  f"{r['experiment_s_per_run']:.2f} s, overhead {r['overhead_s_per_run']:.2f} s "
                  f"(max {r['overhead_s_max']:.2f}), coordinator CPU "
                  f"{r['coordinator_cpu_s_per_run']:.2f} s, analysis "
                  f"{r['analysis_s_per_run']:.2f} s", flush=True)
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
