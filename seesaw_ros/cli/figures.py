"""``seesaw-rig figures``: the paper's Figures 2(a)-5, bifurcation diagrams and the (Q, U) map."""

from __future__ import annotations

import argparse

from seesaw_ros.cli.options import (
    add_format_argument,
    add_quiet_argument,
    add_set_argument,
    model_parameters,
    writable_location,
)
from seesaw_ros.model.parameters import PRESETS


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser("figures", help="regenerate the paper's Figures 2-5, the bifurcation "
                                       "diagrams and the (Q, U) map (CSV, PNG/PDF/SVG, "
                                       "figures.json) "
                                       "from the theory and the rig's core")
    g = p.add_argument_group("model")
    g.add_argument("--preset", default="paper", choices=sorted(PRESETS),
                   help="parameter preset (default: paper)")
    g.add_argument("--params", metavar="FILE", help="YAML or JSON parameter file")
    add_set_argument(g, "override a parameter other than Q and beta2, which each figure "
                        "sets as in the paper")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--quick", action="store_true",
                   help="fewer simulated winds, shorter runs, a coarser Fig. 2(b) grid and a "
                        "coarser (Q, U) map")
    add_format_argument(p)
    add_quiet_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the figures and print what was written."""
    from seesaw_ros.progress import Progress
    from seesaw_ros.report.figures import FIGURE_STAGES, QUICK, FigureSettings, write_figures

    params = model_parameters(args)
    writable_location(args.out, what="--out", create=True, directory=True)
    with Progress("figures", FIGURE_STAGES, quiet=args.quiet) as progress:
        report = write_figures(args.out, params=params,
                               settings=QUICK if args.quick else FigureSettings(),
                               progress=progress, formats=args.formats)
    s = report.summary
    o, q1 = s["optimum"], s["q1"]
    bounds = ", ".join(f"{b['u']:.3f}" for b in s["boundaries_q1022"]["eigenvalues"])
    onset = q1["simulated_onset"]["full"]
    print(f"wrote {len(report.files)} files to {args.out} in {report.wall_seconds:.1f} s")
    print(f"  optimum: U = {o['u']:.4f} at Q = {o['q']:.4f}, beta2 = {o['beta2']:.4f}, "
          f"Omega = {o['omega']:.4f}")
    print(f"  paper point (Q, beta2) = (1.021, 0.028): U = {s['paper_point']['u_first']:.4f}")
    print(f"  boundaries at (1.022, 0.028): {bounds}")
    print(f"  Q = 1: first instability {q1['first_instability']:.3f}, asymptotic critical "
          f"U {q1['asymptotic_critical_u']:.3f}, simulated onset between "
          f"{onset['u_last_at_rest']} and {onset['u_first_galloping']}")
    for key, c in s["stability_map"]["cases"].items():
        births = ", ".join(f"Q = {b['q']:.5f}, U = {b['u']:.4f}" for b in c["window_birth"])
        folds = ", ".join(f"Q {f['start']['q']:.5f}..{f['end']['q']:.5f} (U {f['start']['u']:.3f}"
                          f"..{f['end']['u']:.3f})" for f in c["fold_curves"])
        print(f"  (Q, U) map, {key} (eta7 = {c['eta7']:.4g}): unstable window born at "
              f"{births or 'none'}; fold curves {folds or 'none'}")
    return 0
