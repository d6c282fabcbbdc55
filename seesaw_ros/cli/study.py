"""``seesaw-rig study list`` and ``seesaw-rig study NAME|STUDY.yaml --out DIR``."""

from __future__ import annotations

import argparse
import json
import sys
from typing import TextIO

from seesaw_ros.cli.options import number, writable_location
from seesaw_ros.errors import SeesawError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser(
        "study", help="run a parameter study (a grid of experiments) over a pool of rigs",
        description="'study list' shows the shipped studies. 'study NAME|FILE --out DIR' "
                    "runs the study's base experiment once per grid point on a pool of rigs "
                    "(--local-rigs started here, each in its own namespace, plus, with "
                    "--discover, rigs found on the ROS graph: with --network too, rigs on other "
                    "hosts, e.g. 'seesaw-rig up --namespace lab2 --network'), records each "
                    "run to DIR/runs/<id>/bag "
                    "and writes DIR/table.csv, DIR/table.json and DIR/stability_map.png. "
                    "Interrupted, the same command resumes: finished runs are kept.")
    p.add_argument("target", metavar="list|NAME|FILE",
                   help="'list', a shipped study name, or a YAML study file")
    p.add_argument("--out", metavar="DIR", help="study directory (required to run)")
    count = number(low=0, high=64, integer=True)
    p.add_argument("--local-rigs", type=count, default=2, metavar="N",
                   help="rigs to start on this host (default: %(default)s)")
    p.add_argument("--discover", nargs="?", const=True, default=False, metavar="GLOB",
                   help="also use the rigs on the ROS graph (namespaces with a simulator and "
                        "a wind node; with GLOB only those it matches, e.g. 'lab*')")
    p.add_argument("--network", action="store_true",
                   help="discover beyond localhost, to find rigs on other hosts "
                        "(default: localhost only)")
    p.add_argument("--retries", type=count, default=2,
                   help="further attempts of a failed run, on another rig when there is one "
                        "(default: %(default)s)")
    p.add_argument("--check", action="store_true",
                   help="validate the study and print its runs; run nothing")
    p.add_argument("--no-plot", action="store_true", help="do not draw the stability map")
    p.add_argument("--json", action="store_true",
                   help="print the summary as one JSON object (progress goes to stderr)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """List, check or run a study."""
    from seesaw_ros.study.spec import list_studies, load_study

    if args.target == "list":
        for name in list_studies():
            s = load_study(name)
            print(f"{name}: {len(s.runs)} runs of {s.base.name} over "
                  f"{' x '.join(s.axes)}\n  {s.description}")
        return 0
    study = load_study(args.target)
    if args.check:
        doc = study.to_dict()
        if args.json:
            print(json.dumps(doc))
        else:
            print(f"study {study.name}: {len(study.runs)} runs of {study.base.name} over "
                  f"{' x '.join(study.axes)}")
            for r in study.runs:
                print(f"  {r.run_id}  {r.label()}")
        return 0
    if not args.out:
        raise SeesawError("--out DIR is required to run a study")
    if args.local_rigs == 0 and not args.discover:
        raise SeesawError("--local-rigs 0: give at least one local rig, or --discover the "
                          "rigs on the graph")
    writable_location(args.out, what="--out", create=True, directory=True)
    from seesaw_ros.launcher import StopSignals
    from seesaw_ros.study.coordinator import StudyInterrupted, run_study

    def line(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    with StopSignals() as stop:
        try:
            summary = run_study(study, args.out, local_rigs=args.local_rigs,
                                discover=args.discover, network=args.network,
                                retries=args.retries, on_line=line,
                                stop_requested=lambda: stop.requested)
        except StudyInterrupted as exc:
            print(f"seesaw-rig study: {exc}", file=sys.stderr)
            return 128 + int(stop.received or 2)
    if not args.no_plot:
        from seesaw_ros.study.plot import plot_study

        summary["plot"] = str(plot_study(args.out))
    out = sys.stdout
    if args.json:
        print(json.dumps(summary, allow_nan=False), file=out)
    else:
        print(f"study {study.name}: {summary['done']} of {summary['runs']} runs done, "
              f"{summary['failed']} failed, {summary['retried']} retried, "
              f"{summary['kept']} kept from before; {summary['wall_seconds']:.1f} s", file=out)
        _comparison(summary["theory_comparison"], out)
        print(f"table: {summary['table_csv']}", file=out)
        if "plot" in summary:
            print(f"plot: {summary['plot']}", file=out)
    return 1 if summary["failed"] else 0


def _comparison(c: dict, out: TextIO) -> None:
    """Measured boundaries against the linear theory, in two lines."""
    for key, what in (("first_onset", "first onsets (up leg)"),
                      ("down_leg", "re-stabilizations (down leg)")):
        d = c[key]
        if d["runs"]:
            print(f"  {what} minus the nearest linear boundary: median {d['median']:+.4f}, "
                  f"largest {d['max_abs']:.4f} ({d['max_run']}), {d['runs']} runs", file=out)
    for theory, counts in c["verdicts"].items():
        print(f"  {theory} verdicts: " + ", ".join(f"{n} {v}" for v, n in sorted(counts.items())),
              file=out)
