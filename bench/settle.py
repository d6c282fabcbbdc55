"""What settling levels cost and save, in the simulator core (no ROS).

Run from the repository root::

    python bench/settle.py

Prints, for the shipped ``galloping-branch`` experiment (37 levels, dwell at most
30000 tau) driven through the core the way the rig drives it (the wind side ends each
settled level and moves the rest earlier):

- the simulated tau and wall seconds with settling, and the simulated tau a fixed
  dwell of 30000 tau would need;
- the cost of the checks: the same trajectory integrated again without settle rules
  (its schedule replayed with the settled level ends fixed), so the difference is the
  checks alone (one ``is_settled`` on the last 600 tau every 200 tau of sim time);
- the number of checks and the wall time per check.

Wall times vary with the machine's load; the simulated tau does not.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from seesaw_ros.experiments import load_experiment
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.profiles import after_settled
from seesaw_ros.wind.schedule import StateSet, WindSchedule


def drive(spec):
    """Run the experiment's profile with settling; return (samples, schedule, wall s)."""
    prof = spec.profile
    sched = prof.schedule(0.0, prof.levels[0])
    sched = dataclasses.replace(sched, states=(StateSet(0.0, spec.initial),))
    end = sched.end
    sim = Simulator(spec.params, variant=spec.variant, schedule=sched.with_horizon(end))
    rows = []
    start = time.perf_counter()
    while True:
        n = min(200_000, sim.available())
        if n:
            rows.append(sim.advance(n).samples)
        elif sim.holding():
            sched = after_settled(sched, prof, *sim.settled)
            end = sched.end
            sim.set_schedule(sched.with_horizon(end))
        else:
            break
    return np.concatenate(rows), sched, time.perf_counter() - start


def replay(spec, sched):
    """The same schedule with the settle rules removed: no checks, same trajectory."""
    plain = dataclasses.replace(sched, plateaus=tuple(dataclasses.replace(p, settle=None)
                                                      for p in sched.plateaus))
    sim = Simulator(spec.params, variant=spec.variant, schedule=plain.with_horizon(plain.end))
    start = time.perf_counter()
    out = sim.advance(sim.available())
    return out.samples, time.perf_counter() - start


def main() -> None:
    spec = load_experiment("galloping-branch")
    # Load the compiled kernel outside the timings.
    Simulator(spec.params, schedule=WindSchedule.constant(4.0)).run(1.0)
    rows, sched, wall = drive(spec)
    plain, wall_plain = replay(spec, sched)
    assert np.array_equal(rows, plain), "the settle checks changed the trajectory"
    rule = spec.profile.settle
    checks = sum(len(rule.check_times(p.t0, p.t1)) for p in sched.plateaus)
    fixed = spec.profile.duration
    print(f"galloping-branch: {len(sched.plateaus)} levels")
    print(f"  with settling : {rows[-1, 0]:10.0f} tau simulated in {wall:6.2f} s wall")
    print(f"  fixed dwell   : {fixed:10.0f} tau ({fixed / rows[-1, 0]:.1f} x as long)")
    print(f"  without checks: same trajectory (bit-identical) in {wall_plain:6.2f} s wall")
    print(f"  checks        : {checks} ({1e3 * (wall - wall_plain) / max(checks, 1):.2f} ms "
          f"each, {100 * (wall - wall_plain) / wall:.0f} % of the settling run)")


if __name__ == "__main__":
    main()
