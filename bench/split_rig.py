"""Benchmark: the rig split across two namespaced hosts against the same rig on one host.

The paper's sweep (Q = 1.022, beta2 = 0.028, U = 3 -> 10 -> 3 step 0.25, dwell 2000 tau)
through ``seesaw-rig experiment --no-compare``: on one host (host a: every node and the
client, localhost discovery), and split (a: simulator and wind; b: analysis, recorder
and the client; multicast discovery on a private 10.213.1.0/24 bridge), and split with
``--max-message-size 1400``. Throughput = state samples recorded / the experiment's wall
seconds (from the command to the last plateau). Runs alternate; medians are printed.
Needs root (network namespaces).
"""

from __future__ import annotations

import json
import os
import random
import shlex
import statistics
import sys
import tempfile
from pathlib import Path

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(102, 200)))

from seesaw_ros.bag import open_bag
from seesaw_ros.testing.netns import Lab, lab_unavailable

SPEC = """\
description: the paper's sweep, for the split-rig benchmark
model: {preset: paper-q1022, variant: full}
wind:
  profile: {type: sweep, u_lo: 3.0, u_hi: 10.0, step: 0.25, dwell: 2000, kick: 0.001}
analysis: {}
recording: {storage: mcap, compression: zstd}
"""
CLI = [sys.executable, "-m", "seesaw_ros.cli"]
REPEATS = int(os.environ.get("SPLIT_RIG_REPEATS", "3"))


def samples(bag: Path) -> int:
    """State samples in the bag (each state message's rows)."""
    from seesaw_ros.bag.export import state_block

    with open_bag(bag) as b:
        topic = [t for t in b.topics if t.endswith("/state")]
        return sum(state_block(b.deserialize(m), where=str(bag))[1].shape[0]
                   for m in b.messages(topics=topic))


def run(lab: Lab, spec: Path, out: Path, how: str) -> dict:
    """One experiment; returns its timings and samples per second."""
    cmd = [*CLI, "experiment", str(spec), "--out", str(out), "--overwrite", "--no-compare",
           "--json"]
    host = "a"
    if how != "one host":
        host = "b"
        cmd += ["--network", "--on", "simulator,wind=" + shlex.join(lab.hosts["a"].prefix())]
        if "1400" in how:
            cmd += ["--max-message-size", "1400"]
    done = lab.run(host, cmd, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        msg = f"{how}: exit {done.returncode}: {done.stderr.strip().splitlines()[-1:]}"
        raise SystemExit(msg)
    r = json.loads(done.stdout)
    n = samples(Path(r["bag"]))
    lost = {t: (r["sent"][t], r["received"][t]) for t in ("state", "wind/applied")
            if r["sent"][t] != r["received"][t]}
    if lost:
        raise SystemExit(f"{how}: messages lost (sent, received): {lost}")
    exp = r["timings"]["experiment"]
    return {"samples": n, "experiment_s": exp, "samples_per_s": n / exp,
            "tau_per_s": r["tau_run"] / exp, "startup_s": r["timings"]["startup"]}


def main() -> int:
    """Print the figures."""
    why = lab_unavailable()
    if why:
        print(f"split_rig: skipped: {why}")
        return 0
    ways = ("one host", "split", "split, 1400 B datagrams")
    rows: dict[str, list[dict]] = {w: [] for w in ways}
    with tempfile.TemporaryDirectory() as tmp, Lab({"a": [1], "b": [1]}) as lab:
        spec = Path(tmp) / "sweep.yaml"
        spec.write_text(SPEC, encoding="utf-8")
        for i in range(REPEATS):
            for how in ways:
                rows[how].append(run(lab, spec, Path(tmp) / f"{i}-{len(rows[how])}", how))
    base = statistics.median(r["samples_per_s"] for r in rows["one host"])
    print(f"split rig (median of {REPEATS}; samples {rows['one host'][0]['samples']}):")
    for how in ways:
        sps = statistics.median(r["samples_per_s"] for r in rows[how])
        exp = statistics.median(r["experiment_s"] for r in rows[how])
        start = statistics.median(r["startup_s"] for r in rows[how])
        print(f"  {how:<24} {sps:>11,.0f} samples/s  experiment {exp:5.2f} s  startup "
              f"{start:4.1f} s  {100 * sps / base:5.1f} % of one host  (runs: "
              + ", ".join(f"{r['samples_per_s']:,.0f}" for r in rows[how]) + ")")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
