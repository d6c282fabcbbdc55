"""Benchmark: continued limit-cycle branches against brute-force simulation at the same U.

Q = 1.022, beta2 = 0.028 (preset otherwise), U in [3, 12]. Continuation: every branch from
every Hopf point, Floquet stability included (best of 3 runs). Brute force: the compiled
simulator at each U of the continued cycles for a fixed dwell, once from rest (psi = 0.01)
and once as a sweep along each branch from the previous wind's final state; a U counts as
settled when its amplitude over the last 100 tau is within 0.5 % of the continued one. Next
to a Hopf point the relaxation time T/|ln mu| of a cycle grows without bound (mu -> 1), so
no fixed dwell settles there; the figures say how far from the Hopf points that reaches.
Also one orbit by shooting against scipy's solve_bvp. Prints figures; asserts nothing.
Run: ``.venv/bin/python bench/branches.py [--dwell TAU]`` (or ``make bench``).
"""

from __future__ import annotations

import argparse
import math
import time

from figures_out import print_figures, timed
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.continuation import limit_cycle_branches
from seesaw_ros.theory.direct import settled_amplitude
from seesaw_ros.theory.orbits import collocation_orbit, periodic_orbit

P = ModelParameters(q=1.022, beta2=0.028)
U_RANGE = (3.0, 12.0)
MAX_STEP = 0.1  # arclength step of the bench's branch: about 250 cycles over [3, 12]


def _brute_force(bs, dwell: float, *, sweep: bool):
    """Simulate at every U of the continued cycles; (dwell, wall, cpu, settled, worst).

    ``sweep=False`` starts each wind from rest (psi = 0.01); ``sweep=True`` walks each
    branch in order and starts each wind from the previous wind's final state, as a slow
    wind sweep of the rig would.
    """
    t0, c0 = time.perf_counter(), time.process_time()
    settled, worst = 0, 0.0
    slow = []  # (relaxation time T/|ln mu|, distance to the nearest Hopf point) if unsettled
    for b in bs.branches:
        state = [0.01, 0.0, 0.0, 0.0]
        for q in b.points:
            s = settled_amplitude(P, q.u, state0=state if sweep else [0.01, 0.0, 0.0, 0.0],
                                  duration=dwell, sample_rate=8.0)
            state = list(s.state)
            err = abs(s.amplitude / q.amplitude - 1.0) if q.amplitude > 0 else float("inf")
            if err < 5e-3:
                settled += 1
                worst = max(worst, err)
            else:
                slow.append((q.period / abs(math.log(q.max_multiplier)),
                             min(abs(q.u - h) for h in bs.hopf_u)))
    return (dwell, time.perf_counter() - t0, time.process_time() - c0, settled, worst,
            min((r for r, _ in slow), default=math.nan), max((d for _, d in slow), default=0.0))


def main() -> None:
    """Run and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dwell", type=float, default=60_000.0,
                    help="dwell per wind from rest, in tau (default 60000)")
    ap.add_argument("--sweep-dwell", type=float, default=20_000.0,
                    help="dwell per wind of the sweep from the previous state (default 20000)")
    args = ap.parse_args()
    _, first_wall, _ = timed(limit_cycle_branches, P, u_range=(3.0, 4.5), max_step=MAX_STEP)
    runs = [timed(limit_cycle_branches, P, u_range=U_RANGE, max_step=MAX_STEP)
            for _ in range(3)]
    bs, wall, cpu = min(runs, key=lambda r: r[1])  # best of 3: the machine is shared
    pts = [q for b in bs.branches for q in b.points]
    out: dict = {
        "case": "Q=1.022, beta2=0.028, eta7=eta1/eta3, U in [3, 12], full model",
        "first_call_s (numba cache load, short branch)": first_wall,
        "continuation_wall_s": wall, "continuation_cpu_s": cpu,
        "cycles": len(pts), "stable_cycles": sum(q.stable for q in pts),
        "branches": len(bs.branches),
        "special_points": [f"{s.type} {s.u:.4f}" for b in bs.branches for s in b.special],
        "safe_wind": bs.safe_wind,
    }
    eta0, wall0, _ = timed(limit_cycle_branches, ModelParameters(q=1.022, eta7=0.0),
                            u_range=U_RANGE, max_step=MAX_STEP)
    pts0 = [q for b in eta0.branches for q in b.points]
    out.update({"eta7=0 continuation_wall_s": wall0, "eta7=0 cycles": len(pts0),
                "eta7=0 unstable_cycles": sum(not q.stable for q in pts0),
                "eta7=0 folds": [round(f.u, 5) for f in eta0.folds()]})

    brute = {"rest": _brute_force(bs, args.dwell, sweep=False),
             "sweep": _brute_force(bs, args.sweep_dwell, sweep=True)}
    for mode, (dwell, b_wall, b_cpu, settled, worst, relax, dist) in brute.items():
        out.update({
            f"brute {mode} dwell_tau": dwell, f"brute {mode} winds": len(pts),
            f"brute {mode} wall_s": b_wall, f"brute {mode} cpu_s": b_cpu,
            f"brute {mode} tau_per_s": len(pts) * dwell / b_wall,
            f"brute {mode} settled_within_0.5%": settled,
            f"brute {mode} worst_rel_diff_of_settled": worst,
            f"brute {mode} unsettled: shortest relaxation time T/|ln mu| (tau)": relax,
            f"brute {mode} unsettled: farthest from a Hopf point (U)": dist,
            f"brute {mode} speedup_wall (brute / continuation)": b_wall / wall,
            f"brute {mode} speedup_cpu": b_cpu / cpu,
        })
    out["unstable cycles brute force cannot find (eta7=0)"] = sum(not q.stable for q in pts0)

    guess = periodic_orbit(P, 4.5, state0=[0.15, 0.0, 0.0, 0.0])
    shoot, shoot_wall, _ = timed(periodic_orbit, P, 4.5, state0=guess.state0,
                                  period=guess.period)
    coll, coll_wall, _ = timed(collocation_orbit, P, 4.5, state0=guess.state0,
                                period=guess.period)
    out.update({"orbit U=4.5 shooting_s": shoot_wall, "orbit U=4.5 solve_bvp_s": coll_wall,
                "orbit amplitude shooting": shoot.amplitude,
                "orbit amplitude solve_bvp": coll.amplitude})
    print_figures(out)


if __name__ == "__main__":
    main()
