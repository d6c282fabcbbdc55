"""Benchmark: identification accuracy, onset prediction and their cost per plateau.

Prints, all measured now (no ROS):

1. ambient identification (exact linear response to white forcing on psi'', 2e5 tau per
   record, 6 seeds): the least-damped sigma's error against the eigenvalue, per method;
2. onset prediction from six kicked plateaus at 50-89 % of the onset (dwell 500 tau), in
   smooth wind and in 5 % von Karman gusts (T_L = 10 tau, 3 seeds), per case and method,
   with the applied wind given to the tracker (as simulator/wind does) and without it;
3. cost per plateau: identification + prediction of a 2000 tau kicked plateau and of a
   2e5 tau ambient record.
"""

from __future__ import annotations

import dataclasses
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

from seesaw_ros.analysis.modal_id import identify
from seesaw_ros.analysis.modal_stream import ModalTracker, identify_plateau
from seesaw_ros.analysis.prediction import PlateauModes, Prediction, predict
from seesaw_ros.analysis.state_fit import StateAccumulator
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.theory.ambient import ambient_response
from seesaw_ros.theory.linear import stability_boundaries, state_matrix
from seesaw_ros.theory.optimum import optimal_tuning
from seesaw_ros.wind.profiles import profile_from_dict


def cases() -> dict[str, tuple[ModelParameters, str]]:
    """The four cases of the issue."""
    o = optimal_tuning(ModelParameters())
    return {"no_absorber": (ModelParameters(), "no_absorber"),
            "q1": (ModelParameters(q=1.0), "full"),
            "q1022": (ModelParameters(q=1.022), "full"),
            "optimum": (dataclasses.replace(ModelParameters(), q=o.q, beta2=o.beta2), "full")}


def ambient_table() -> None:
    """Least-damped sigma error (%) per method over 6 seeds at half the onset."""
    print("ambient identification, 2e5 tau, U = 0.5 U_c: sigma error % (6 seeds)")
    for name, (p, variant) in list(cases().items())[:3]:
        uc = stability_boundaries(p, u_max=12.0, variant=variant)[0].u
        u = round(0.5 * uc, 3)
        lam = np.linalg.eigvals(state_matrix(p, u, variant=variant))
        ref = lam.real.max()
        for method in ("ssi_cov", "random_decrement"):
            errs = []
            for seed in range(6):
                y = ambient_response(p, u, duration=2e5, dt=0.5, seed=seed, variant=variant)
                md = identify(y, 0.5, method=method).least_damped
                errs.append(100 * (md.sigma / ref - 1) if md else float("nan"))
            e = np.array(errs)
            print(f"  {name:<12} U={u:<6g} {method:<17} mean {e.mean():+6.1f}  rms "
                  f"{np.sqrt(np.mean(e**2)):5.1f}  max |e| {np.abs(e).max():5.1f}")


def _predict(p: ModelParameters, variant: str, uc: float, turbulence: dict | None, *,
             measured: bool = True) -> Prediction:
    levels = [round(x, 4) for x in np.linspace(0.5 * uc, 0.89 * uc, 6)]
    d = {"type": "staircase", "levels": levels, "dwell": 500.0, "kick": 0.001}
    if turbulence:
        d["turbulence"] = turbulence
    sch = profile_from_dict(d).schedule(0.0, levels[0])
    run = Simulator(p, variant=variant, schedule=sch).run(6 * 500.0)
    tr = ModalTracker()
    out = tr.feed(run.samples, run.wind if measured else None) + tr.finish()
    return [o for o in out if isinstance(o, Prediction)][-1]


def prediction_table() -> None:
    """Prediction error (%) per case and method, smooth and gusty."""
    print("prediction from 6 kicked plateaus of 500 tau at 0.50-0.89 U_c: error %")
    for name, (p, variant) in cases().items():
        uc = stability_boundaries(p, u_max=12.0, variant=variant)[0].u
        for label, turb in [("smooth", None)] + [
                (f"gusts 5% seed {s}{tag}", {"intensity": 0.05, "time_scale": 10.0, "seed": s})
                for tag in ("", " no wind") for s in (1, 2, 3)]:
            pr = _predict(p, variant, uc, turb, measured="no wind" not in label)
            parts = [f"{m.method} {100 * (m.u / uc - 1):+.2f}" if np.isfinite(m.u)
                     else f"{m.method} none" for m in pr.methods]
            print(f"  {name:<12} U_c={uc:.4f} {label:<25} {pr.method} {pr.status:<12} "
                  + ", ".join(parts))


def cost() -> None:
    """Wall seconds per plateau for identification and prediction."""
    p = ModelParameters(q=1.022)
    sch = profile_from_dict({"type": "staircase", "levels": [3.0], "dwell": 2000.0,
                             "kick": 0.001}).schedule(0.0, 3.0)
    rows = Simulator(p, schedule=sch).run(2000.0).samples
    y = rows[::4][:, [1, 3]]
    n = 5
    t0 = time.perf_counter()
    for _ in range(n):
        ident = identify_plateau(y, 0.5, u=3.0, t0=0.0, t1=2000.0, settle=800)
    t_kick = (time.perf_counter() - t0) / n
    # s0 small enough that |psi| stays in the linear range (the tracker skips |psi| > 0.02).
    amb = ambient_response(p, 3.0, duration=2e5, dt=0.5, seed=0, s0=1e-9)
    t0 = time.perf_counter()
    ident_amb = identify_plateau(amb, 0.5, u=3.0, t0=0.0, t1=2e5, settle=800)
    t_amb = time.perf_counter() - t0
    assert ident is not None and ident_amb is not None
    rows_p = [PlateauModes(u, float(i), ident.fits[0], 1.0, 0.5)
              for i, u in enumerate((2.0, 2.5, 3.0, 3.5, 3.8, 3.9))]
    t0 = time.perf_counter()
    for _ in range(n):
        predict(rows_p)
    t_pred = (time.perf_counter() - t0) / n
    gusty = profile_from_dict({"type": "staircase", "levels": [3.0], "dwell": 2000.0,
                               "kick": 0.001, "turbulence": {"intensity": 0.05,
                                                             "time_scale": 10.0, "seed": 1}}
                              ).schedule(0.0, 3.0)
    run = Simulator(p, schedule=gusty).run(2000.0)
    t0 = time.perf_counter()
    for _ in range(n):
        acc = StateAccumulator(3.0, 0.125)
        acc.feed(run.samples[:, 1:5], run.wind)
        acc.close()
    t_state = (time.perf_counter() - t0) / n
    print(f"cost: state-matrix fit of a 2000 tau plateau (16 000 samples, streamed) "
          f"{1e3 * t_state:.1f} ms")
    print(f"cost: identification of a 2000 tau kicked plateau {1e3 * t_kick:.1f} ms "
          f"({ident.method}); of a 2e5 tau ambient record {1e3 * t_amb:.0f} ms "
          f"({ident_amb.method} + random_decrement); prediction from 6 plateaus "
          f"{1e3 * t_pred:.1f} ms")


if __name__ == "__main__":
    cost()
    ambient_table()
    prediction_table()
