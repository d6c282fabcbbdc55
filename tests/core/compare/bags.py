"""Rig-like bags written without ROS: a core simulation in the recorder's layout.

The layout follows ``seesaw_ros/nodes/recorder.py``: topic ``<ns>/state`` with
Float64MultiArray blocks of (t, psi, dpsi, w, dw, u) rows and an empty block at the end
of the schedule, custom metadata ``seesaw/params``, ``seesaw/variant``,
``seesaw/version``, ``seesaw/wind_schedule`` and ``seesaw/namespace`` (JSON texts).
Optionally the analysis node's ``analysis/events`` and ``analysis/plateaus`` are added,
computed here by :func:`seesaw_ros.analysis.offline.analyze` (one block, a different
code path from the comparison's block-by-block stream).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from seesaw_ros import __version__
from seesaw_ros.analysis import analyze
from seesaw_ros.analysis.payload import record_payload
from seesaw_ros.analysis.records import BoundaryEstimate, OnsetEvent, PlateauReport
from seesaw_ros.bag import BagWriter, serialize
from seesaw_ros.bag.typestore import typestore
from seesaw_ros.model.parameters import ModelParameters, preset
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.commands import command_schedule, parse_command

STATE = "std_msgs/msg/Float64MultiArray"
STRING = "std_msgs/msg/String"
BLOCK = 8192  # the simulator node's default batch_size

NO_ABSORBER_STAIRCASE = {"type": "staircase", "u_start": 0.5, "u_stop": 2.0, "step": 0.1,
                         "dwell": 4000, "kick": 0.001}
Q1022_SWEEP = {"type": "sweep", "u_lo": 3, "u_hi": 10, "step": 0.25, "dwell": 2000,
               "kick": 0.001}


def _state_msg(rows: np.ndarray) -> Any:
    t = typestore().types
    n = rows.shape[0]
    layout = t["std_msgs/msg/MultiArrayLayout"](
        dim=[t["std_msgs/msg/MultiArrayDimension"](label="samples", size=n, stride=n * 6),
             t["std_msgs/msg/MultiArrayDimension"](label="t,psi,dpsi,w,dw,u", size=6,
                                                    stride=6)],
        data_offset=0)
    return t[STATE](layout=layout, data=np.ascontiguousarray(rows, dtype=np.float64).ravel())


def _string(text: str) -> bytes:
    return serialize(typestore().types[STRING](data=text), STRING)


def simulate(params: ModelParameters, variant: str, profile: dict) -> tuple[Any, np.ndarray]:
    """The schedule of a 'start' command with ``profile`` and the simulated rows."""
    cmd = parse_command(json.dumps({"action": "start", "profile": profile}))
    schedule = command_schedule(cmd, t0=0.0, u_now=0.0)
    sim = Simulator(params, variant=variant, schedule=schedule)
    return schedule, sim.run(cmd.profile.duration).samples


def write_rig_bag(path: Path, *, params: ModelParameters, variant: str, profile: dict,
                  namespace: str = "/", with_analysis: bool = False,
                  tamper: bool = False) -> Path:
    """Simulate ``profile`` and record it as the rig's recorder would; returns ``path``.

    ``tamper`` changes the first recorded plateau's amplitude (for the cross-check test).
    """
    schedule, rows = simulate(params, variant, profile)
    ns = namespace.rstrip("/")
    meta = {"seesaw/namespace": namespace, "seesaw/recorder_version": __version__,
            "seesaw/params": json.dumps(params.to_dict()), "seesaw/variant": json.dumps(variant),
            "seesaw/version": json.dumps(__version__),
            "seesaw/wind_schedule": json.dumps(schedule.to_dict())}
    with BagWriter(path, custom_metadata=meta, fsync_every_s=None) as w:
        h = w.add_topic(f"{ns}/state", STATE)
        for i in range(0, rows.shape[0], BLOCK):
            block = rows[i:i + BLOCK]
            w.write(h, int(round(block[-1, 0] * 1e9)), serialize(_state_msg(block), STATE))
        end_ns = int(round(rows[-1, 0] * 1e9))
        w.write(h, end_ns, serialize(_state_msg(np.empty((0, 6))), STATE))
        if with_analysis:
            r = analyze(list(rows.T))
            ev = w.add_topic(f"{ns}/analysis/events", STRING)
            pl = w.add_topic(f"{ns}/analysis/plateaus", STRING)
            first = True
            for rec in r.outputs:
                if isinstance(rec, (OnsetEvent, BoundaryEstimate)):
                    w.write(ev, int(round(rec.t * 1e9)), _string(json.dumps(record_payload(rec))))
                elif isinstance(rec, PlateauReport):
                    d = record_payload(rec)
                    if tamper and first:
                        d["amplitude"] = d["amplitude"] * 1.01
                    first = False
                    w.write(pl, int(round(rec.t1 * 1e9)), _string(json.dumps(d)))
    return path


def no_absorber_bag(path: Path, **kw: Any) -> Path:
    """Paper preset, no_absorber variant, staircase 0.5 -> 2.0 step 0.1, dwell 4000."""
    return write_rig_bag(path, params=preset("paper"), variant="no_absorber",
                         profile=NO_ABSORBER_STAIRCASE, **kw)


def q1022_bag(path: Path, **kw: Any) -> Path:
    """Paper Q = 1.022 preset, full model, sweep 3 -> 10 -> 3 step 0.25, dwell 2000."""
    return write_rig_bag(path, params=preset("paper-q1022"), variant="full",
                         profile=Q1022_SWEEP, **kw)
