"""Benchmark: the paper's up-then-down experiment through the live rig (three processes).

Q = 1.022, beta2 = 0.028, sweep 3 -> 10 -> 3 step 0.25, dwell 2000 tau, kick 0.001.
Reports wall time, simulated tau per wall second end to end, delivered state samples
per second, and the ratio against the simulation core alone on the same schedule.

``--turbulence`` runs the same sweep in 5 % von Karman gusts (T_L = 10 tau, seed 1).
``--throughput [ROUNDS]`` compares four configurations: smooth wind with the analysis's
identification off (the baseline), those gusts with it off, the gusts with it on, and
smooth wind with it on. One rig run first warms the machine up and is not counted (the
first rig run of a process took up to 1.7x longer); then ROUNDS rounds (default 3) run the
four in turn, so that a slow spell of the shared machine hits all of them. It prints each
configuration's median and range of the experiment's wall time and of the CPU seconds
each rig process (and the analysis's identification child) spent on it (Linux /proc),
and the throughput ratios of the medians: gusts with identification against the
baseline (the target is >= 0.8), gusts alone against the baseline, and gusts against
smooth wind both with identification.
"""

from __future__ import annotations

import json
import os
import random
import statistics
import sys
import time

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ.setdefault("ROS_DOMAIN_ID", str(random.SystemRandom().randint(102, 200)))

from seesaw_ros.launcher import Rig
from seesaw_ros.model.parameters import preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.testing.processes import child_pids, stat_fields
from seesaw_ros.wind.commands import command_schedule, parse_command

PROFILE = {"type": "sweep", "u_lo": 3.0, "u_hi": 10.0, "step": 0.25, "dwell": 2000,
           "kick": 0.001}
TURBULENCE = {"intensity": 0.05, "time_scale": 10.0, "seed": 1, "model": "von_karman"}


def core_alone(profile: dict = PROFILE) -> tuple[float, float]:
    """(tau, wall seconds) of the core integrating the same schedule."""
    cmd = parse_command(json.dumps({"action": "start", "profile": profile}))
    schedule = command_schedule(cmd, t0=0.0, u_now=0.0)
    sim = Simulator(preset("paper-q1022"), schedule=schedule)
    sim.advance(1)
    sim.reset()
    t0 = time.perf_counter()
    sim.run(cmd.profile.duration)
    return sim.time, time.perf_counter() - t0


def pipeline(profile: dict = PROFILE, *, identification: bool = True) -> dict:
    """Run the experiment through the rig until the analysis has reported every plateau.

    End to end means the analysis node has analysed every sample: its last plateau comes
    only after the end-of-schedule marker, which follows the last block. No other state
    subscriber loads the machine; the samples the analysis received are read from its
    ``/diagnostics`` afterwards (outside the timed interval) and must be all of them.
    With identification on, the experiment ends with the later of the last plateau and the
    last ``analysis/prediction`` message, waited for (untimed) until the analysis reports
    no identification pending after the last plateau.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import String

    from seesaw_ros.nodes.client import RigClient
    from seesaw_ros.nodes.common import topic_qos

    wall0 = time.perf_counter()
    with Rig(parameters={"simulator": {"q": 1.022},
                         "analysis": {"identification": identification}},
             log_dir="/tmp/seesaw_bench_logs") as rig:
        with RigClient() as c:
            analysis: dict[str, str] = {}
            drained = {"after": float("inf"), "at": float("inf")}
            last_prediction = [0.0]

            def on_diagnostics(msg: DiagnosticArray) -> None:
                for st in msg.status:
                    if st.name.endswith("seesaw_analysis"):
                        analysis.update({kv.key: kv.value for kv in st.values})
                        now = time.perf_counter()
                        if now > drained["after"] and analysis.get(
                                "identification/pending", "0") == "0":
                            drained["at"] = min(drained["at"], now)

            def on_prediction(_msg: String) -> None:
                last_prediction[0] = time.perf_counter()

            c.node.create_subscription(DiagnosticArray, "/diagnostics", on_diagnostics,
                                       topic_qos("/diagnostics"))
            c.node.create_subscription(String, "analysis/prediction", on_prediction,
                                       topic_qos("analysis/prediction"))
            c.wait_for_wind_node()
            c.wait_for_simulator_ready()
            # Discovery done, down to the topics followed: what follows is the experiment.
            c.wait_for_publishers(("wind/status", "wind/progress", "analysis/plateaus"))
            ready = time.perf_counter()
            cpu0 = cpu_seconds(rig)
            answer = c.send({"action": "start", "name": "bench", "profile": profile})
            c.wait_finished(timeout=600)
            c.spin_until(lambda: len(c.plateaus) >= answer["levels"], 60.0)
            done = plateaus_done = drained["after"] = time.perf_counter()
            expected = int(round(answer["end"] * 8))  # 8 samples per tau
            c.spin_until(lambda: int(analysis.get("received/samples", 0)) >= expected, 10.0)
            if identification:
                c.spin_until(lambda: drained["at"] < float("inf"), 120.0)
                done = max(done, last_prediction[0])
            cpu = {k: round(v - cpu0.get(k, 0.0), 3) for k, v in cpu_seconds(rig).items()}
    return {"startup_s": ready - wall0, "experiment_wall_s": done - ready,
            "identification_lag_s": max(0.0, last_prediction[0] - plateaus_done)
            if identification else 0.0,
            "total_wall_s": time.perf_counter() - wall0, "tau": answer["end"],
            "samples_expected": expected,
            "samples_received": int(analysis.get("received/samples", 0)),
            "plateaus": len(c.plateaus),
            "predictions": sum(p["type"] == "prediction" for p in c.predictions),
            "boundaries": [round(e["u"], 4) for e in c.events if e["type"] == "boundary"],
            "cpu_s": cpu}


def cpu_seconds(rig: Rig) -> dict[str, float]:
    """CPU seconds (user + system) so far of each rig process and of its children."""
    tick = os.sysconf("SC_CLK_TCK")

    def cpu(pid: int) -> float:
        st = stat_fields(pid)
        return (int(st[11]) + int(st[12])) / tick

    out: dict[str, float] = {}
    for name, p in rig.procs.items():
        out[name] = cpu(p.pid)
        for kid in child_pids(p.pid):
            out[f"{name}/child"] = cpu(kid)
    return out


def figures(profile: dict = PROFILE, *, identification: bool = True) -> dict:
    """One pipeline run and its core-alone reference."""
    tau_core, wall_core = core_alone(profile)
    out = pipeline(profile, identification=identification)
    out["core_tau_per_s"] = tau_core / wall_core
    out["pipeline_tau_per_s"] = out["tau"] / out["experiment_wall_s"]
    out["delivered_samples_per_s"] = out["samples_received"] / out["experiment_wall_s"]
    out["ratio_pipeline_vs_core"] = out["pipeline_tau_per_s"] / out["core_tau_per_s"]
    return out


def _print(out: dict) -> None:
    for k, v in out.items():
        print(f"{k:<26} {v:.6g}" if isinstance(v, float) else f"{k:<26} {v}")
    print(json.dumps(out))


#: The --throughput configurations: (title, gusts, identification).
CONFIGS = (("smooth wind, identification off", False, False),
           ("5 % gusts, identification off", True, False),
           ("5 % gusts, identification on", True, True),
           ("smooth wind, identification on", False, True))


def throughput(rounds: int) -> None:
    """Print the --throughput comparison (see the module docstring)."""
    pipeline(identification=False)  # warm-up, not counted
    runs: dict[str, list[dict]] = {title: [] for title, _, _ in CONFIGS}
    for _ in range(rounds):
        for title, gusty, ident in CONFIGS:
            prof = {**PROFILE, "turbulence": TURBULENCE} if gusty else PROFILE
            runs[title].append(pipeline(prof, identification=ident))
    median = {}
    for title, _, _ in CONFIGS:
        outs = runs[title]
        walls = [o["experiment_wall_s"] for o in outs]
        median[title] = statistics.median(walls)
        print(f"--- {title}: {len(outs)} runs")
        print(f"{'experiment_wall_s':<26} median {median[title]:.3f}  "
              f"range {min(walls):.3f} - {max(walls):.3f}")
        for name in sorted({k for o in outs for k in o["cpu_s"]}):
            cpu = [o["cpu_s"].get(name, 0.0) for o in outs]
            print(f"{'cpu_s ' + name:<26} median {statistics.median(cpu):.3f}  "
                  f"range {min(cpu):.3f} - {max(cpu):.3f}")
        if outs[0]["predictions"]:
            lag = [o["identification_lag_s"] for o in outs]
            print(f"{'identification_lag_s':<26} median {statistics.median(lag):.3f}")
        print(f"{'samples_received':<26} {[o['samples_received'] for o in outs]} of "
              f"{outs[0]['samples_expected']}")
        print(json.dumps({"config": title, "runs": outs}))
    base, gusts, target, smooth_id = (median[t] for t, _, _ in CONFIGS)
    print(f"{'throughput_ratio':<26} {base / target:.3f}  (gusts + identification / smooth "
          "without it; target >= 0.8)")
    print(f"{'throughput_ratio_gusts':<26} {base / gusts:.3f}  (gusts / smooth, both "
          "without identification)")
    print(f"{'throughput_ratio_both_id':<26} {smooth_id / target:.3f}  (gusts / smooth, both "
          "with identification)")


def main() -> None:
    """Print the figures (``--throughput``: the four configurations and their ratios)."""
    args = sys.argv[1:]
    if "--throughput" in args:
        rest = args[args.index("--throughput") + 1:]
        if rest and not (rest[0].isdigit() and int(rest[0]) > 0):
            sys.exit(f"--throughput takes a number of rounds >= 1, got {rest[0]!r}")
        throughput(int(rest[0]) if rest else 3)
        return
    profile = {**PROFILE, "turbulence": TURBULENCE} if "--turbulence" in args else PROFILE
    out = figures(profile)
    out["turbulence"] = json.dumps(profile.get("turbulence"))
    _print(out)


if __name__ == "__main__":
    main()
