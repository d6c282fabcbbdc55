"""``seesaw-rig simulate``: one run of the model core, summarised."""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from seesaw_ros.cli.options import (
    add_model_arguments, finite_float, model_parameters, number, positive_float,
    writable_location,
)
from seesaw_ros.analysis.oscillation import steady_oscillation
from seesaw_ros.errors import ParameterError
from seesaw_ros.model.integrator import COLUMNS
from seesaw_ros.model.options import SimulatorOptions, parse_state
from seesaw_ros.model.simulator import Simulator
from seesaw_ros.wind.schedule import WindSchedule


#: Longest run, tau, and most samples (6 float64 each) one ``simulate`` may produce:
#: 10 million tau is about 160 million RK4 steps; 5 million samples are 240 MB.
MAX_DURATION = 1e7
MAX_SAMPLES = 5_000_000


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser("simulate", help="integrate the model under a constant wind or a ramp")
    add_model_arguments(p)
    wind = p.add_mutually_exclusive_group()
    wind.add_argument("--wind", type=finite_float, default=None, metavar="U",
                      help="constant wind U (default 2.0)")
    wind.add_argument("--ramp", metavar="U0:U1", help="linear ramp over the whole run")
    p.add_argument("--duration", type=number(low=0.0, low_open=True, high=MAX_DURATION),
                   default=20000.0, metavar="TAU",
                   help=f"run length in tau (default 20000, at most {MAX_DURATION:g})")
    p.add_argument("--initial", default="psi=0.01", help="e.g. psi=0.5,dpsi=0,w=0,dw=0")
    p.add_argument("--sample-rate", type=number(low=0.0, low_open=True, high=1000.0),
                   default=8.0, help="samples per tau, at most 1000; duration x sample "
                                     f"rate is at most {MAX_SAMPLES:,} samples (default 8)")
    p.add_argument("--window", type=positive_float, default=500.0,
                   help="final window (tau) for the steady amplitude (default 500)")
    p.add_argument("--out", metavar="FILE", help="write the samples as .csv or .npz")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def wind_schedule(args: argparse.Namespace) -> WindSchedule:
    """The schedule of --wind or --ramp."""
    if args.ramp:
        try:
            u0, u1 = (finite_float(x) for x in args.ramp.split(":"))
        except (ValueError, argparse.ArgumentTypeError):
            msg = f"--ramp needs U0:U1 (two finite numbers, e.g. 0:3), got {args.ramp!r}"
            raise ParameterError(msg) from None
        return WindSchedule((0.0, args.duration), (u0, u1))
    return WindSchedule.constant(2.0 if args.wind is None else args.wind)


def write_samples(path: str, samples: np.ndarray) -> None:
    """Samples to .csv (header row) or .npz (one array per column)."""
    suffix = Path(path).suffix.lower()
    if suffix == ".npz":
        np.savez(path, allow_pickle=False, **{c: samples[:, i] for i, c in enumerate(COLUMNS)})
    elif suffix == ".csv":
        np.savetxt(path, samples, delimiter=",", header=",".join(COLUMNS), comments="",
                   fmt="%.17g")
    else:
        msg = f"--out {path!r}: use a .csv or .npz file name"
        raise ParameterError(msg)


def run(args: argparse.Namespace) -> int:
    """Integrate, then print the summary."""
    samples = args.duration * args.sample_rate
    if samples > MAX_SAMPLES:
        msg = (f"--duration {args.duration:g} x --sample-rate {args.sample_rate:g} is "
               f"{samples:.3g} samples; the limit is {MAX_SAMPLES:,}: shorten the run or "
               "lower the sample rate")
        raise ParameterError(msg)
    if args.out:
        if Path(args.out).is_dir():
            msg = f"--out {args.out!r} is a directory; give a .csv or .npz file name"
            raise ParameterError(msg)
        if Path(args.out).suffix.lower() not in (".csv", ".npz"):
            msg = f"--out {args.out!r}: use a .csv or .npz file name"
            raise ParameterError(msg)
        writable_location(args.out, what="--out", probe=True)
    params = model_parameters(args)
    y0 = parse_state(args.initial)
    schedule = wind_schedule(args)
    sim = Simulator(params, variant=args.variant, schedule=schedule, initial=y0,
                    options=SimulatorOptions(sample_rate=args.sample_rate))
    sim.advance(1)  # compiled code is loaded (or built) outside the timed run
    sim.reset()
    start = time.perf_counter()
    chunk = sim.run(args.duration)
    wall = time.perf_counter() - start
    samples = np.vstack([np.array([[0.0, *y0, schedule.at(0.0)]]), chunk.samples])
    final = samples[samples[:, 0] >= samples[-1, 0] - args.window]
    amp, freq = steady_oscillation(final[:, 0], final[:, 1])
    if args.out:
        write_samples(args.out, samples)
    result = {
        "status": chunk.status, "variant": args.variant, "t_end": float(samples[-1, 0]),
        "u_end": float(samples[-1, 5]), "amplitude": amp,
        "frequency": None if math.isnan(freq) else freq, "window": args.window,
        "samples": int(samples.shape[0]), "wall_seconds": wall,
        "tau_per_second": float(samples[-1, 0]) / wall if wall > 0 else None,
        "params": params.to_dict(), "out": args.out,
    }
    if args.json:
        print(json.dumps(result))
    else:
        print(f"{args.variant} model, {result['t_end']:g} tau, U = {result['u_end']:g} at the "
              f"end: status {chunk.status}")
        print(f"  steady amplitude over the last {args.window:g} tau: {amp:.6g}")
        print(f"  frequency: {freq:.6g} rad/tau" if not math.isnan(freq) else "  no full cycle")
        print(f"  speed: {result['tau_per_second']:.3g} tau per wall second")
        if args.out:
            print(f"  samples written to {args.out}")
    return 0 if chunk.status == "ok" else 1
