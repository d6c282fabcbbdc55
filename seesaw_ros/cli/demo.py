"""``seesaw-rig demo``: theory, one core simulation, then the paper's experiment on the live rig."""

from __future__ import annotations

import argparse
import os
import time


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser("demo", help="the paper's Q = 1.022 case: theory, simulation, live rig")
    p.add_argument("--no-rig", action="store_true", help="skip the live-rig part")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the demo and print what it found."""
    import numpy as np

    from seesaw_ros.analysis.oscillation import steady_oscillation
    from seesaw_ros.model.parameters import preset
    from seesaw_ros.model.simulator import Simulator
    from seesaw_ros.theory.summary import format_summary, theory_summary
    from seesaw_ros.wind.schedule import WindSchedule

    p = preset("paper-q1022")
    print("== Theory, paper values with Q = 1.022, beta2 = 0.028 ==")
    summary = theory_summary(p, u_max=12.0, optimum=True)
    print(format_summary(summary))
    print("\n== Core simulation: full model at U = 9 (above U3), 40 000 tau ==")
    sim = Simulator(p, schedule=WindSchedule.constant(9.0), initial=np.array([0.01, 0, 0, 0]))
    sim.advance(1)
    sim.reset()
    t0 = time.perf_counter()
    chunk = sim.run(40000)
    wall = time.perf_counter() - t0
    tail = chunk.samples[-4000:]
    amp, freq = steady_oscillation(tail[:, 0], tail[:, 1])
    print(f"status {chunk.status}; steady amplitude {amp:.4f}, frequency {freq:.4f} rad/tau; "
          f"{40000 / wall:,.0f} tau per wall second")
    if args.no_rig:
        return 0
    print("\n== Live rig: simulator, wind and analysis nodes over DDS (localhost only) ==")
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    from seesaw_ros.launcher import Rig
    from seesaw_ros.nodes.client import RigClient

    profile = {"type": "sweep", "u_lo": 3.0, "u_hi": 10.0, "step": 0.25, "dwell": 2000,
               "kick": 0.001}
    t0 = time.perf_counter()
    with Rig(parameters={"simulator": {"preset": "paper-q1022"}}, log_dir="out/demo-logs"):
        with RigClient() as client:
            answer = client.send({"action": "start", "name": "demo", "profile": profile},
                                 timeout=30)
            print(answer["summary"])
            client.wait_finished(timeout=600, on_progress=lambda ev: print(
                f"\r  level {ev['index'] + 1}/{ev['levels']}: U = {ev['u']:g} ({ev['leg']})   ",
                end="", flush=True) if ev.get("event") == "level" else None)
            client.spin_until(lambda: len(client.plateaus) >= answer["levels"], 30.0)
    print(f"\nexperiment of {answer['end']:g} tau done in {time.perf_counter() - t0:.1f} s wall")
    linear = summary["linear"]["boundaries"]
    print("\nboundaries the analysis node measured, against linear theory:")
    print(f"  {'leg':<5} {'kind':<16} {'measured U':>10} {'theory U':>9} {'diff':>8}  method")
    for e in (e for e in client.events if e["type"] == "boundary"):
        near = min(linear, key=lambda u: abs(u - e["u"]))
        print(f"  {e['direction']:<5} {e['kind']:<16} {e['u']:>10.4f} {near:>9.4f} "
              f"{e['u'] - near:>+8.4f}  {e['method']}")
    print("  (amplitude_collapse brackets the loss of an existing limit cycle; near a boundary"
          "\n   it decays slowly, so that bracket lags the linear boundary by a plateau)")
    print(f"\nasymptotic critical U (3.42): {summary['asymptotic']['critical_u']:.4f} "
          f"(the two-time-scale analysis misses U1..U3 here)")
    return 0
