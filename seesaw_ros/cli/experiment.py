"""``seesaw-rig experiment list`` and ``seesaw-rig experiment NAME|FILE --out DIR``."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from typing import IO, Any

from seesaw_ros.cli.discovery import add_network_options, network_options, prefix_item, prefixes
from seesaw_ros.cli.options import timeout_seconds, writable_location
from seesaw_ros.errors import SeesawError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser(
        "experiment", help="list the named experiments, or run one end to end",
        description="'experiment list' shows the shipped experiments. 'experiment NAME|FILE "
                    "--out DIR' starts the rig (recorder, simulator, wind, analysis as "
                    "separate processes, localhost only unless a network option is given; "
                    "--on puts nodes on other hosts), records DIR/bag, drives the wind "
                    "through the command topic, stops every node, then compares the bag with "
                    "theory into DIR/compare (report.md, compare.json, PNGs).")
    p.add_argument("target", metavar="list|NAME|FILE",
                   help="'list', a shipped experiment name, or a YAML experiment file")
    p.add_argument("--out", metavar="DIR", help="run directory (required to run)")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (progress goes to stderr)")
    p.add_argument("--check", action="store_true",
                   help="validate and print the resolved experiment; run nothing")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the bag and comparison of a previous run in DIR")
    p.add_argument("--timeout", type=timeout_seconds, default=600.0,
                   help="wall seconds the experiment may take (default: %(default)s)")
    p.add_argument("--no-compare", dest="compare", action="store_false",
                   help="record only: no comparison with theory (JSON status 'recorded')")
    p.add_argument("--on", dest="placement", action="append", default=[], type=prefix_item,
                   metavar="NODE[,NODE]=COMMAND",
                   help="start these nodes through COMMAND, which runs them on another host "
                        "with this environment, e.g. 'simulator,wind=ip netns exec hostA' "
                        "(with --network or its options)")
    add_network_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """List, check or run an experiment."""
    from seesaw_ros.experiments.spec import list_experiments, load_experiment

    if args.target == "list":
        return _list(args, list_experiments(), load_experiment)
    spec = load_experiment(args.target)
    if args.check:
        print(json.dumps(spec.to_dict(), indent=None if args.json else 1))
        return 0
    if not args.out:
        msg = "--out DIR is required to run an experiment"
        raise SeesawError(msg)
    writable_location(args.out, what="--out", create=True, directory=True)
    placement, network = prefixes(args.placement), network_options(args)
    from seesaw_ros.experiments.runner import (
        ExperimentInterrupted, RunDirectoryInUse, run_experiment,
    )
    from seesaw_ros.launcher import StopSignals

    stream = sys.stderr if args.json else sys.stdout
    p = spec.params
    print(f"experiment {spec.name}: {spec.description}", file=stream)
    print(f"  model: preset {spec.preset}, variant {spec.variant}, Q = {p.q:.6g}, "
          f"beta2 = {p.beta2:.6g}{' (optimum)' if spec.tuning == 'optimum' else ''}",
          file=stream)
    print(f"  wind: {spec.profile.summary()}", file=stream)
    command = shlex.join(["seesaw-rig", *sys.argv[1:]]) if sys.argv[1:] else \
        f"seesaw-rig experiment {spec.name}"
    with StopSignals() as stop:
        try:
            result = run_experiment(
                spec, out_dir=args.out, on_progress=_Progress(stream), timeout=args.timeout,
                overwrite=args.overwrite, command=command,
                interrupted=lambda: stop.received.name if stop.received else None,
                network=network, prefixes=placement, compare=args.compare)
        except RunDirectoryInUse:
            raise  # a usage error: exit 2
        except ExperimentInterrupted as exc:
            where = (f"partial bag in {exc.bag}" if exc.bag.exists()
                     else "stopped before the bag was created")
            print(f"\nseesaw-rig experiment: interrupted; {where}", file=sys.stderr)
            return 128 + int(stop.received or 2)
        except SeesawError as exc:
            print(f"\nseesaw-rig experiment: failed: {exc}", file=sys.stderr)
            return 1
    if args.json:
        print(json.dumps(result, allow_nan=False))
    elif result["status"] == "recorded":
        t = result["timings"]
        print(f"recorded {len(result['live']['plateaus'])} plateaus, "
              f"{len(result['live']['events'])} events in {result['wall_seconds']:.1f} s "
              f"(experiment {t.get('experiment', 0.0):.1f} s); bag: {result['bag']}",
              file=stream)
    else:
        _summary(result, stream)
    return 0


def _list(args: argparse.Namespace, names: tuple[str, ...], load: Any) -> int:
    specs = [load(n) for n in names]
    if args.json:
        print(json.dumps([s.to_dict() for s in specs]))
        return 0
    width = max(len(n) for n in names)
    for s in specs:
        p = s.params
        print(f"{s.name:<{width}}  {s.variant}, Q = {p.q:.6g}, beta2 = {p.beta2:.6g}; "
              f"{s.profile.summary()}")
        print(f"{'':<{width}}  {s.description}")
    return 0


class _Progress:
    """Prints wind progress: one rewritten line on a terminal, one line per level else."""

    def __init__(self, stream: IO[str]) -> None:
        self.stream = stream
        self.tty = stream.isatty()

    def __call__(self, ev: dict) -> None:
        kind = ev.get("event")
        if kind == "started":
            end = ev.get("end")
            total = f", {end - ev['t']:g} tau" if end is not None else ""
            print(f"  started: {ev.get('levels')} levels{total}", file=self.stream, flush=True)
        elif kind == "level":
            text = (f"  level {ev['index'] + 1}/{ev['levels']}: U = {ev['u']:g} ({ev['leg']}),"
                    f" tau = {ev['t']:g}")
            end = "" if self.tty else "\n"
            print(f"\r{text:<60}" if self.tty else text, end=end, file=self.stream, flush=True)
        elif kind in ("finished", "stopped", "replaced"):
            lead = "\n" if self.tty else ""
            print(f"{lead}  {kind} at tau = {ev['t']:g}", file=self.stream, flush=True)


def _summary(r: dict, stream: IO[str]) -> None:
    print("\nboundaries found (compare, from the bag) against linear theory:", file=stream)
    print(f"  {'leg':<5} {'kind':<16} {'U':>8} {'linear U':>9} {'dU':>8}  method", file=stream)
    for o in r["onsets"]:
        lin = o.get("linear_u")
        du = o.get("diff_linear")
        print(f"  {o['direction']:<5} {o['kind']:<16} {o['u']:>8.4f} "
              f"{'-' if lin is None else format(lin, '.4f'):>9} "
              f"{'-' if du is None else format(du, '+.4f'):>8}  {o['method']}", file=stream)
    theory = ", ".join(f"{b['u']:.4f} ({b['direction']})" for b in r["theory"]["boundaries"])
    print(f"  linear boundaries: {theory or 'none'}; asymptotic critical U = "
          f"{r['theory']['asymptotic_critical_u']:.4f}", file=stream)
    for name, v in r["verdict"].items():
        print(f"{name}: {v['status']} — {v['summary']}", file=stream)
    for x in r["cross_check"]:
        if not x["ok"]:
            print(f"warning: recorded {x['topic']} differs from the recomputed analysis",
                  file=stream)
    t = r["timings"]
    stages = ", ".join(f"{k} {t[k]:.1f} s" for k in ("startup", "experiment", "settle",
                                                       "shutdown", "compare") if k in t)
    print(f"wall time {r['wall_seconds']:.1f} s ({stages}) for {r['tau']:g} tau", file=stream)
    print(f"bag: {r['bag']}", file=stream)
    print(f"report: {r['report']}", file=stream)
