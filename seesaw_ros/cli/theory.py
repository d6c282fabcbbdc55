"""``seesaw-rig theory``: linear boundaries, asymptotic critical wind, optimum tuning."""

from __future__ import annotations

import argparse
import json

from seesaw_ros.cli.options import add_model_arguments, model_parameters, number


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser("theory", help="what the paper's theory predicts for a parameter set")
    add_model_arguments(p)
    p.add_argument("--u-max", type=number(low=0.0, low_open=True, high=1000.0), default=12.0,
                   help="largest wind to scan, at most 1000 (default 12)")
    p.add_argument("--optimum", action="store_true",
                   help="also search (Q, beta2) for the highest first instability")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the theory summary."""
    from seesaw_ros.theory.summary import format_summary, theory_summary

    d = theory_summary(model_parameters(args), u_max=args.u_max, variant=args.variant,
                       optimum=args.optimum)
    print(json.dumps(d) if args.json else format_summary(d))
    return 0
