"""``seesaw-rig compare``: recorded bags against the linear and asymptotic theories."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from seesaw_ros.cli.options import add_format_argument, add_quiet_argument, non_empty


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser(
        "compare", help="compare recorded rig bags with the theory (tables, verdicts, plots)",
        description="Recompute the analysis of each bag (as the live analysis node does), "
                    "compare amplitudes, growth rates and stability boundaries with the "
                    "linear and asymptotic theories and with the continued limit cycles "
                    "(saturated amplitudes, collapses against folds), and write report.md, "
                    "compare.json and PNG (or PDF, SVG) figures.")
    p.add_argument("bags", nargs="+", metavar="BAG", type=non_empty,
                   help="rig bag directory or storage file")
    p.add_argument("--out", metavar="DIR",
                   help="output directory (default: ./compare-<first bag name>)")
    p.add_argument("--state-topic", metavar="TOPIC",
                   help="state topic (default: <seesaw/namespace>/state)")
    p.add_argument("--json", action="store_true", help="print the JSON document")
    add_format_argument(p)
    add_quiet_argument(p)
    p.set_defaults(func=run)


def default_out_dir(bag: str) -> Path:
    """``./compare-<name>`` for the bag path ``bag``."""
    path = Path(bag)
    name = (path.stem if path.is_file() else path.resolve().name) or "bag"
    return Path(f"compare-{name}")


def run(args: argparse.Namespace) -> int:
    """Compare and print the verdicts (or the JSON)."""
    from seesaw_ros.cli.options import writable_location
    from seesaw_ros.compare.report import compare_bags
    from seesaw_ros.progress import Progress

    out = Path(args.out) if args.out else default_out_dir(args.bags[0])
    writable_location(out, what="--out", create=True, directory=True)
    with Progress("compare", 2 * len(args.bags) + 2, quiet=args.quiet) as progress:
        doc = compare_bags(args.bags, out_dir=out, state_topic=args.state_topic,
                           progress=progress, formats=args.formats)
    if args.json:
        print(json.dumps(doc, allow_nan=False))
        return 0
    for theory, v in doc["verdict"].items():
        print(f"{theory}: {v['status']}")
        for bag in doc["bags"]:
            print(f"  {bag['name']}: {bag['verdict'][theory]['summary']}")
    for bag in doc["bags"]:
        for x in bag["cross_check"]:
            if not x["ok"]:
                print(f"warning: {bag['name']}: recorded {x['topic']} differs from the "
                      f"recomputed analysis ({len(x['mismatches'])} differences)")
    print(f"report: {doc['report']}")
    return 0
