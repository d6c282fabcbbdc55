"""Envelope clearance in the pure core: simulator, modal tracker and envelope loop, no ROS.

The same decisions as the live rig (the wind node runs :class:`EnvelopeLoop` on the
analysis node's ``analysis/prediction`` payloads), taken here in one process: the
simulator advances to the loop's gate, the tracker's predictions (as their payloads)
move the gate or stop the envelope. For tests, benchmarks and studies.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from seesaw_ros.analysis.modal_stream import ModalTracker, modal_payload
from seesaw_ros.analysis.prediction import Prediction
from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.envelope import Decision, Envelope, EnvelopeLoop


class Clearance(NamedTuple):
    """What an envelope run did.

    Attributes:
        highest_u: the highest level entered.
        stopped: the decision that stopped it (None: it reached ``u_max``).
        predictions: every prediction payload, in order.
        decisions: every decision, in order.
        tau: simulated time.
    """

    highest_u: float
    stopped: Decision | None
    predictions: list[dict]
    decisions: list[Decision]
    tau: float


def run_envelope(params: ModelParameters, profile: Envelope, *, variant: str = "full",
                 simulator: Simulator | None = None) -> Clearance:
    """Run ``profile`` from t = 0 (wind ``u_start``) until the envelope ends."""
    sched = profile.schedule(0.0, profile.u_start)
    loop = EnvelopeLoop(profile, sched)
    sim = simulator or Simulator(params, variant=variant)
    sim.set_schedule(sched)
    tracker = ModalTracker()
    rate = sim.options.sample_rate
    preds: list[dict] = []

    def take(outputs: list) -> None:
        for rec in outputs:
            if isinstance(rec, Prediction):
                payload = modal_payload(rec)
                preds.append(payload)
                d = loop.update(payload)
                if d is not None and not d.cleared:
                    sim.set_schedule(loop.schedule)

    while True:
        stop_at = min(loop.gate(), loop.schedule.end)
        n = round((stop_at - sim.time) * rate)
        if n <= 0:
            break
        chunk = sim.advance(n)
        take(tracker.feed(chunk.samples, chunk.wind))
        if chunk.status == "diverged":
            break
    take(tracker.feed(np.empty((0, 6))))
    entered = [p.u for p in loop.schedule.plateaus if p.t0 < sim.time]
    return Clearance(max(entered), loop.stopped, preds, loop.decisions, sim.time)


def prediction_limits(params: ModelParameters, variant: str = "full") -> dict[str, Any]:
    """Whether a linear onset prediction can be right for this model, from its theory.

    The prediction extrapolates the trivial state's modes to its first Hopf point. If a
    stable galloping cycle exists below that point (a subcritical Hopf point, or a fold of
    cycles below the linear boundary: the *safe wind* of
    :func:`~seesaw_ros.theory.bifurcation_map.safe_wind` is lower), a large enough
    disturbance gallops there and no prediction from small motions can see it.

    Returns:
        ``{"first_instability", "safe_wind", "applies", "note"}``.
    """
    from seesaw_ros.theory.bifurcation_map import first_root, safe_wind
    from seesaw_ros.theory.linear import stability_boundaries

    if variant == "no_absorber":
        uc = stability_boundaries(params, u_max=12.0, variant=variant)[0].u
    else:
        uc = first_root(params)
    sw = safe_wind(params, u_range=(0.0, 1.2 * uc), variant=variant)
    applies = not sw < uc - 1e-6 * uc
    note = ("the first instability is a soft onset: the linear prediction applies" if applies
            else f"a stable galloping cycle exists from U = {sw:.4f}, below the linear onset "
                 f"U = {uc:.4f} (subcritical Hopf point or fold of cycles): the prediction "
                 "finds the linear onset only and does not see the lower galloping wind")
    return {"first_instability": uc, "safe_wind": sw, "applies": applies, "note": note}


def prediction_record(params: ModelParameters, variant: str, payloads: list[dict],
                      envelope: list[dict], *, envelope_run: bool) -> dict[str, Any]:
    """The ``predictions`` list of an experiment result (one entry per plateau once a
    prediction exists) and, for an envelope run, its decisions and the theory's limits."""
    preds = [{"after_u": q["after_u"], "predicted_u": q["predicted_u"], "low": q["low"],
              "high": q["high"] if q["high"] is not None and math.isfinite(q["high"])
              else None, "method": q["method"]}
             for q in payloads if q.get("type") == "prediction" and q["predicted_u"] is not None]
    out: dict[str, Any] = {"predictions": preds}
    if envelope_run:
        out["envelope"] = envelope
        out["prediction_limits"] = prediction_limits(params, variant)
    return out
