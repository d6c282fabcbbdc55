"""``seesaw-rig theory``: linear boundaries, asymptotic critical wind, optimum tuning, cycles,
the (Q, U) map."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from seesaw_ros.cli.options import add_model_arguments, model_parameters, number
from seesaw_ros.cli.theory_map import (
    add_map_arguments, extend_summary, run_map, wants_map, write_plot,
)
from seesaw_ros.errors import TheoryError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser("theory", help="what the paper's theory predicts for a parameter set")
    add_model_arguments(p)
    p.add_argument("--u-max", type=number(low=0.0, low_open=True, high=1000.0), default=12.0,
                   help="largest wind to scan, at most 1000 (default 12)")
    p.add_argument("--optimum", action="store_true",
                   help="also search (Q, beta2) for the highest first instability and for the "
                        "highest safe wind, side by side, with the distance to the cliff")
    p.add_argument("--branches", action="store_true",
                   help="also continue the limit cycles from every Hopf point (stability, "
                        "folds, safe wind)")
    p.add_argument("--u-range", metavar="LO:HI",
                   help="wind range of --branches, --map and --eta-scan (default 0:U_MAX)")
    p.add_argument("--plot", metavar="FILE.png",
                   help="with --branches: bifurcation diagram; with --map: the (Q, U) map; with "
                        "--eta-scan: the branches for each value")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_map_arguments(p)
    p.set_defaults(func=run)


def parse_u_range(text: str | None, u_max: float) -> tuple[float, float]:
    """(LO, HI) from ``'LO:HI'``; (0, u_max) when not given."""
    if text is None:
        return 0.0, float(u_max)
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        msg = f"--u-range {text!r} must be LO:HI with two numbers, e.g. 3:12"
        raise TheoryError(msg) from None
    return lo, hi


def run(args: argparse.Namespace) -> int:
    """Print the theory summary."""
    from seesaw_ros.theory.summary import format_summary, theory_summary

    if (args.plot or args.u_range) and not (args.branches or wants_map(args) or args.eta_scan):
        msg = "--plot and --u-range need --branches, --map or --eta-scan"
        raise TheoryError(msg)
    if args.plot and not Path(args.plot).resolve().parent.is_dir():
        msg = f"--plot {args.plot!r} cannot be written: its folder does not exist"
        raise TheoryError(msg)
    params = model_parameters(args)
    u_range = parse_u_range(args.u_range, args.u_max)
    if wants_map(args):
        return run_map(args, params, u_range)
    d = theory_summary(params, u_max=args.u_max, variant=args.variant, optimum=args.optimum)
    if args.branches:
        from seesaw_ros.theory.continuation import format_branches, limit_cycle_branches

        bs = limit_cycle_branches(params, variant=args.variant, u_range=u_range)
        d.update(bs.to_dict())
        if args.plot:
            from seesaw_ros.report.bifurcation_plots import save_bifurcation_diagram

            write_plot(lambda b, path: save_bifurcation_diagram(b, params, path), bs, args.plot)
    extra = extend_summary(args, params, d, u_range)
    text = format_summary(d)
    if args.branches and not args.json:
        text += "\n" + format_branches(bs)
    if extra:
        text += "\n" + extra
    print(json.dumps(d) if args.json else text)
    return 0
