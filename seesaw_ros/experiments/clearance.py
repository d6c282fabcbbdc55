"""Envelope clearance in the pure core: simulator, modal tracker and envelope loop, no ROS.

The same decisions as the live rig (the wind node runs :class:`EnvelopeLoop` on the
analysis node's ``analysis/prediction`` payloads), taken here in one process: the
simulator advances to the loop's gate, the tracker's predictions (as their payloads)
move the gate or stop the envelope. For tests, benchmarks and studies.
"""

from __future__ import annotations

from typing import NamedTuple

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
        take(tracker.feed(chunk.samples))
        if chunk.status == "diverged":
            break
    take(tracker.feed(np.empty((0, 6))))
    entered = [p.u for p in loop.schedule.plateaus if p.t0 < sim.time]
    return Clearance(max(entered), loop.stopped, preds, loop.decisions, sim.time)
