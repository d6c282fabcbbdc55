"""Benchmark: a study on rigs split across two namespaced hosts, against the same rigs on
one host.

Hosts a and b (network namespaces on 10.213.1.0/24, seesaw_ros.testing.netns; root
needed) each run ``--per-host`` rigs (``seesaw-rig up --namespace ... --network --nodes
simulator,wind``); the coordinator runs on host c (``seesaw-rig study --local-rigs 0
--discover``), so every run's parameters, commands and state stream cross the network.
The same study then runs on ``2 x --per-host`` local rigs on this host. Prints both wall
times, their ratio, and the machine's load average. Traffic stays on the namespaces'
subnet (they have no default route).

    .venv/bin/python bench/study_hosts.py [--per-host 2] [--runs 24]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # bench.study_scaling
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(102, 200)))

from bench.study_scaling import BASE, BETA2, QS
from seesaw_ros.testing.netns import lab as make_lab
from seesaw_ros.testing.netns import lab_unavailable

CLI = [sys.executable, "-m", "seesaw_ros.cli"]


def study_file(tmp: Path, n_runs: int) -> Path:
    import yaml

    runs = [{"Q": q, "beta2": b} for q in QS for b in BETA2][:n_runs]
    path = tmp / "hosts-study.yaml"
    path.write_text(yaml.safe_dump({"description": f"{n_runs}-run study across hosts",
                                    "experiment": BASE, "runs": runs}), encoding="utf-8")
    return path


def run_study(cmd: list[str], runner) -> dict:
    t0 = time.perf_counter()
    done = runner(cmd)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"study failed ({done.returncode}): {done.stderr[-2000:]}")
    summary = json.loads(done.stdout)
    return {"wall_s": wall, "study_wall_s": summary["wall_seconds"], "done": summary["done"],
            "rigs": len(summary["rigs"])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-host", type=int, default=2)
    ap.add_argument("--runs", type=int, default=24)
    args = ap.parse_args()
    why = lab_unavailable()
    if why:
        raise SystemExit(f"cannot make namespaced hosts: {why}")
    with tempfile.TemporaryDirectory(prefix="study_hosts_") as tmp_name:
        tmp = Path(tmp_name)
        spec = study_file(tmp, args.runs)
        load0 = os.getloadavg()[0]
        with make_lab({"a": [1], "b": [1], "c": [1]}) as lab:
            rigs = []
            for host in ("a", "b"):
                for k in range(args.per_host):
                    rigs.append(lab.popen(host, [
                        *CLI, "up", "--namespace", f"{host}rig{k}", "--network",
                        "--nodes", "simulator,wind"],
                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            time.sleep(3.0)  # the rigs come up (the study waits for each, too)
            split = run_study(
                [*CLI, "study", str(spec), "--out", str(tmp / "split"), "--local-rigs", "0",
                 "--discover", "--network", "--no-plot", "--json"],
                lambda cmd: lab.run("c", cmd, capture_output=True, text=True, timeout=3600))
        local = run_study(
            [*CLI, "study", str(spec), "--out", str(tmp / "local"), "--local-rigs",
             str(2 * args.per_host), "--no-plot", "--json"],
            lambda cmd: subprocess.run(cmd, capture_output=True, text=True, timeout=3600,
                                       check=False))
        load1 = os.getloadavg()[0]
    n = 2 * args.per_host
    print(f"{args.runs} runs on {n} rigs split across hosts a and b (coordinator on c): "
          f"study {split['study_wall_s']:.1f} s (command {split['wall_s']:.1f} s); on {n} "
          f"local rigs: study {local['study_wall_s']:.1f} s (command {local['wall_s']:.1f} s);"
          f" split / local = {split['study_wall_s'] / local['study_wall_s']:.2f} (commands "
          f"{split['wall_s'] / local['wall_s']:.2f}); load {load0:.1f} -> {load1:.1f}")
    print(json.dumps({"split": split, "local": local, "load": [load0, load1]}))


if __name__ == "__main__":
    main()
