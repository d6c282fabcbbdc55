"""Benchmark: simulated tau per wall second of the core, against plain scipy DOP853.

Full model, paper values, Q = 1, U = 6, 40 000 tau. Prints figures; asserts nothing about
time. Run: ``.venv/bin/python bench/sim_core.py`` (or ``make bench``).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

from figures_out import print_figures
from seesaw_ros.analysis.oscillation import steady_oscillation
from seesaw_ros.model.parameters import preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.schedule import WindSchedule

T, U, Y0 = 40_000.0, 6.0, [0.1, 0.0, 0.0, 0.0]
P = preset("paper")


def plain_rhs(t, y):
    """(2.19)-(2.20) as a researcher would type them, with numpy's solver for the accelerations."""
    s, ds, w, dw = y
    e, b1, c1, c3 = P.eps, P.beta1, P.c1, P.c3
    bracket = (-b1 * (1 - U) * ds + b1**2 / c1 * U**2 * s - 2 * P.eta1 * w * dw * ds
               + P.eta2 * dw * ds + P.eta4 * w * s
               + c3 * (b1**2 * U**2 / c1**2 * s**3 + 3 * b1 * U / c1 * s**2 * ds
                       + 3 * s * ds**2 + c1 / (b1 * U) * ds**3))
    m = np.array([[1 + e * P.eta1 * w**2 - e * P.eta2 * w, e * P.eta3], [1.0, 1.0]])
    r2 = -P.q**2 * w - P.beta2 * dw - P.eta5 * ds**2 + P.eta6 * s**2 + P.eta7 * w * ds**2
    a, b = np.linalg.solve(m, [-s + e * bracket, r2])
    return [ds, a, dw, b]


def compile_times() -> dict:
    """Import-and-first-step time with an empty numba cache, then with the cache filled."""
    code = ("import time; t=time.perf_counter();"
            "from seesaw_ros.model.simulator import Simulator;"
            "from seesaw_ros.model.parameters import preset;"
            "from seesaw_ros.wind.schedule import WindSchedule;"
            "Simulator(preset('paper'), schedule=WindSchedule.constant(6.0)).advance(1);"
            "print(time.perf_counter()-t)")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        first = float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                     capture_output=True, text=True).stdout)
        cached = float(subprocess.run([sys.executable, "-c", code], env=env, check=True,
                                      capture_output=True, text=True).stdout)
    return {"jit_first_run_s": first, "jit_cached_s": cached}


def turbulent_rate() -> dict:
    """The same run with 5 % von Karman gusts (T_L = 10 tau) and buffeting, if supported."""
    try:
        from seesaw_ros.wind.profiles import profile_from_dict
    except ImportError:
        return {}
    try:
        prof = profile_from_dict({"type": "constant", "u": U, "turbulence": {
            "intensity": 0.05, "time_scale": 10.0, "seed": 1, "buffeting": {"intensity": 0.05}}})
    except Exception:  # noqa: BLE001 - a tree without turbulence
        return {}
    sim = Simulator(P, schedule=prof.schedule(0.0, U), initial=Y0)
    sim.advance(1)
    best = np.inf
    for _ in range(3):
        sim.reset()
        t0 = time.perf_counter()
        sim.run(T)
        best = min(best, time.perf_counter() - t0)
    return {"turbulent_tau_per_s": T / best, "turbulent_wall_s": best}


def main() -> None:
    """Run and print the figures."""
    out = compile_times()
    sim = Simulator(P, schedule=WindSchedule.constant(U), initial=Y0)
    sim.advance(1)
    best = np.inf
    for _ in range(3):
        sim.reset()
        t0 = time.perf_counter()
        chunk = sim.run(T)
        best = min(best, time.perf_counter() - t0)
    tail = chunk.samples[-4000:]
    out.update(turbulent_rate())
    amp_core, _ = steady_oscillation(tail[:, 0], tail[:, 1])
    t0 = time.perf_counter()
    ref = solve_ivp(plain_rhs, (0.0, T), Y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=tail[:, 0])
    scipy_wall = time.perf_counter() - t0
    amp_ref, _ = steady_oscillation(ref.t, ref.y[0])
    out.update({
        "case": "full model, paper values, Q=1, U=6, 40000 tau, 8 samples/tau",
        "core_tau_per_s": T / best, "core_steps_per_s": T / sim.options.step / best,
        "core_wall_s": best,
        "scipy_dop853_tau_per_s": T / scipy_wall, "scipy_wall_s": scipy_wall,
        "scipy_nfev": int(ref.nfev), "speedup_vs_scipy": scipy_wall / best,
        "amplitude_core": amp_core, "amplitude_scipy": amp_ref,
        "amplitude_rel_diff": abs(amp_core / amp_ref - 1.0),
    })
    print_figures(out)


if __name__ == "__main__":
    main()
