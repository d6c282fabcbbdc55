"""``seesaw-rig theory``: linear boundaries, asymptotic critical wind, optimum tuning, the
(Q, U) map."""

from __future__ import annotations

import argparse
import json

from seesaw_ros.cli.options import add_model_arguments, model_parameters
from seesaw_ros.cli.theory_map import add_map_arguments, extend_summary, run_map, wants_map


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser("theory", help="what the paper's theory predicts for a parameter set")
    add_model_arguments(p)
    p.add_argument("--u-max", type=float, default=12.0, help="largest wind to scan (default 12)")
    p.add_argument("--optimum", action="store_true",
                   help="also search (Q, beta2) for the highest first instability")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_map_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the theory summary."""
    from seesaw_ros.theory.summary import format_summary, theory_summary

    p = model_parameters(args)
    if wants_map(args):
        return run_map(args, p)
    d = theory_summary(p, u_max=args.u_max, variant=args.variant, optimum=args.optimum)
    extra = extend_summary(args, p, d)
    print(json.dumps(d) if args.json else "\n".join(filter(None, [format_summary(d), extra])))
    return 0
