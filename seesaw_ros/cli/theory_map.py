"""``seesaw-rig theory`` options of the two-parameter picture.

``--map`` (the (Q, U) stability map), ``--eta-scan`` (sensitivity to the couplings the
paper does not give: docs/model.md, "Parameters"), and the safe-wind, robust and cliff
parts of ``--optimum``.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from seesaw_ros.errors import TheoryError
from seesaw_ros.model.parameters import ModelParameters


def parse_pair(text: str, option: str, example: str) -> tuple[float, float]:
    """(A, B) from ``'A:B'``, or a one-line :class:`TheoryError` naming ``option``."""
    a, sep, b = text.partition(":")
    try:
        if not sep:
            raise ValueError
        return float(a), float(b)
    except ValueError:
        msg = f"{option} {text!r} must be two numbers A:B, e.g. {example}"
        raise TheoryError(msg) from None


def parse_scan(text: str) -> tuple[str, list[float] | None]:
    """(name, values) of one ``--eta-scan NAME[=V1,V2,...]``; values None if not given."""
    name, sep, values = text.partition("=")
    if not sep:
        return name.strip(), None
    try:
        return name.strip(), [float(v) for v in values.split(",") if v.strip()]
    except ValueError:
        msg = f"--eta-scan {text!r} must look like NAME=V1,V2,..., e.g. eta7=0,0.0727"
        raise TheoryError(msg) from None


def add_map_arguments(p: argparse.ArgumentParser) -> None:
    """Add ``--map``, ``--q-range``, ``--n-q``, ``--robust`` and ``--eta-scan``; ``--plot``
    and ``--u-range`` are shared with ``--branches``."""
    g = p.add_argument_group("two-parameter map, robust tuning, sensitivity")
    g.add_argument("--map", action="store_true",
                   help="(Q, U) stability map: Hopf curves, fold-of-cycles curves, shading "
                        "rest / both (hysteresis) / galloping")
    g.add_argument("--q-range", default="0.98:1.05", metavar="LO:HI",
                   help="Q range of --map (default 0.98:1.05)")
    g.add_argument("--n-q", type=int, default=36,
                   help="values of Q at which --map continues the branches (default 36)")
    g.add_argument("--robust", nargs="?", const="0.005:0.10", default=None,
                   metavar="DQ:DBETA2",
                   help="with --optimum: also the robust tunings for a tolerance band of "
                        "relative half-widths (default 0.005:0.10, Q +- 0.5 %%, beta2 +- 10 %%)")
    g.add_argument("--eta-scan", action="append", default=[], metavar="NAME=V,..",
                   help="branches, folds and safe wind for each value of an unknown coupling "
                        "(eta2, eta4, eta5, eta6, eta7); 'eta7' alone scans 0..eta1/eta3")


def wants_map(args: argparse.Namespace) -> bool:
    """Whether the map handles this invocation on its own."""
    return bool(args.map)


def write_plot(draw: Any, data: Any, path: str) -> None:
    """``draw(data, path)``; a file that cannot be written is one ``--plot`` error line."""
    try:
        draw(data, path)
    except OSError as exc:
        msg = f"--plot {path!r} cannot be written: {exc.strerror or exc}"
        raise TheoryError(msg) from None


def run_map(args: argparse.Namespace, p: ModelParameters, u_range: tuple[float, float]
            ) -> int:
    """Print the stability map over ``u_range`` (text or JSON); plot it with ``--plot``."""
    from seesaw_ros.theory.bifurcation_map import stability_map

    q_range = parse_pair(args.q_range, "--q-range", "0.98:1.05")
    m = stability_map(p, q_range=q_range, n_q=args.n_q, u_range=u_range,
                      variant=args.variant)
    if args.plot:
        from seesaw_ros.report.stability_map_plot import plot_stability_map

        write_plot(plot_stability_map, m, args.plot)
    print(json.dumps(m.to_dict()) if args.json else format_map(m))
    return 0


def format_map(m: Any) -> str:
    """Text of a :class:`~seesaw_ros.theory.bifurcation_map.StabilityMap`."""
    from seesaw_ros.theory.bifurcation_map import BOTH

    h = m.hopf
    lines = [f"(Q, U) stability map ({m.variant}, beta2 = {h.beta2:g}, Q {h.q_range[0]:g}.."
             f"{h.q_range[1]:g}, U {m.u_range[0]:g}..{m.u_range[1]:g})",
             f"  Hopf curves: {len(h.curves)}; turns:"]
    lines += [f"    {t.kind} of {'an' if t.window == 'unstable' else 'a'} {t.window} window "
              f"at Q = {t.q:.7f}, U = {t.u:.4f}"
              for t in h.turns] or ["    none"]
    lines.append(f"  fold-of-cycles curves: {len(m.folds)}")
    lines += [f"    Q {min(f.q):.5f}..{max(f.q):.5f}, U {min(f.u):.4f}..{max(f.u):.4f} "
              f"({len(f.q)} points)" for f in m.folds]
    lines.append("  Q         U_c      safe wind  hysteresis (rest and galloping coexist)")
    for i, q in enumerate(m.q):
        both = _spans([u for u, c in zip(m.u, m.region[i]) if c == BOTH], m.u)
        s = m.safe_wind[i]
        lines.append(f"  {q:.5f}  {m.first_instability[i]:7.4f}  "
                     f"{'failed' if s is None else format(s, '9.4f')}  {both or '-'}")
    for q, e in m.failures:
        lines.append(f"  at Q = {q:.5f}: {e}")
    return "\n".join(lines)


def _spans(us: list[float], grid: tuple[float, ...]) -> str:
    if not us:
        return ""
    step = grid[1] - grid[0]
    out, start, prev = [], us[0], us[0]
    for u in us[1:]:
        if u - prev > 1.5 * step:
            out.append((start, prev))
            start = u
        prev = u
    out.append((start, prev))
    return ", ".join(f"{a:.2f}-{b:.2f}" for a, b in out)


def eta_scans(args: argparse.Namespace, p: ModelParameters) -> dict[str, list[float]]:
    """The ``--eta-scan`` requests, defaults filled in."""
    from seesaw_ros.theory.bifurcation_map import default_eta_values

    scans = [parse_scan(t) for t in args.eta_scan]
    return {name: values if values is not None else default_eta_values(p, name)
            for name, values in scans}


def extend_summary(args: argparse.Namespace, p: ModelParameters, d: dict[str, Any],
                   u_range: tuple[float, float]) -> str:
    """Add the safe-wind optimum, the robust tunings, the cliff and the sensitivity to the
    theory summary ``d`` as the options ask (branches over ``u_range``); return their
    text lines."""
    from seesaw_ros.theory import bifurcation_map as bm

    lines: list[str] = []
    if args.optimum:
        from seesaw_ros.theory.optimum import Optimum

        o = d["optimum"]
        linear = Optimum(u=o["u"], q=o["q"], beta2=o["beta2"], omega=o["omega"],
                         omega_sq=o["omega"] ** 2)
        s = bm.safe_wind_optimum(p, u_range=u_range, variant=args.variant, linear=linear)
        lin = p.replace(q=s.linear_q, beta2=s.linear_beta2)
        cliff = bm.cliff_distance(lin)
        d["optimum_safe_wind"] = s.to_dict()
        d["optimum"]["safe_wind"] = s.linear_safe_wind
        d["optimum"]["cliff"] = cliff.to_dict()
        lines += _optimum_lines(s, cliff)
        if args.robust is not None:
            dq, db = parse_pair(args.robust, "--robust", "0.005:0.10")
            r = bm.robust_tuning(p, q_tol=dq, beta2_tol=db)
            rs = bm.robust_safe_tuning(p, q_tol=dq, beta2_tol=db, u_range=u_range,
                                       variant=args.variant, start=r)
            lin_worst = bm.worst_case(lin, q_tol=dq, beta2_tol=db)
            rc = bm.cliff_distance(p.replace(q=r.q, beta2=r.beta2), q_tol=dq, beta2_tol=db)
            d["robust"] = {"first_instability": r.to_dict(), "safe_wind": rs.to_dict(),
                           "linear_optimum_worst": lin_worst.to_dict(), "cliff": rc.to_dict()}
            lines += _robust_lines(r, rs, lin_worst, rc)
    elif args.robust is not None:
        msg = "--robust goes with --optimum (it compares the robust and the optimal tunings)"
        raise TheoryError(msg)
    if args.eta_scan:
        sens = bm.eta_sensitivity(p, eta_scans(args, p), u_range=u_range, variant=args.variant)
        d["sensitivity"] = sens
        lines += format_sensitivity(sens)
        if args.plot and not args.branches:
            from seesaw_ros.report.stability_map_plot import plot_eta_scan

            write_plot(plot_eta_scan, sens, args.plot)
    return "\n".join(lines)


def _optimum_lines(s: Any, cliff: Any) -> list[str]:
    out = [f"  optimum for the safe wind: U_s = {s.safe_wind:.4f} at Q = {s.q:.5f}, "
           f"beta2 = {s.beta2:.5f} (first instability {s.u_c:.4f})"]
    if s.proven:
        out.append("    the same tuning as the linear optimum: its safe wind equals its first "
                   "instability, so no tuning does better")
    else:
        out.append(f"    DIFFERS from the linear criterion: the linear optimum's safe wind is "
                   f"{s.linear_safe_wind:.4f}, below its first instability {s.linear_u:.4f}"
                   + (" (same tuning)" if s.same_as_linear else ""))
    out.append("  " + _cliff_text("linear optimum", cliff))
    return out


def _cliff_text(what: str, c: Any) -> str:
    if math.isinf(c.bands):
        return f"cliff: no unstable window opens within 4 bands of the {what}"
    return (f"cliff: {c.bands:.3g} tolerance bands from the {what} (dQ = {c.dq:+.3g}, "
            f"dbeta2 = {c.dbeta2:+.3g} opens an unstable window at U = {c.u:.3f}; along Q "
            f"alone {_num(c.q_plus)} / {_num(c.q_minus)})")


def _num(x: float | None) -> str:
    return "none" if x is None else f"{x:+.3g}"


def _robust_lines(r: Any, rs: Any, lin_worst: Any, rc: Any) -> list[str]:
    band = f"Q +- {100 * r.q_tol:g} %, beta2 +- {100 * r.beta2_tol:g} %"
    return [
        f"  robust tuning ({band}), worst-case first instability: Q = {r.q:.5f}, "
        f"beta2 = {r.beta2:.5f}: U_c = {r.u:.4f}, worst case {r.worst.value:.4f} "
        f"(the linear optimum's worst case is {lin_worst.value:.4f})",
        f"  robust tuning ({band}), worst-case safe wind: Q = {rs.q:.5f}, "
        f"beta2 = {rs.beta2:.5f}: safe wind {rs.u:.4f}, worst case {rs.worst.value:.4f}",
        "  " + _cliff_text("robust tuning", rc),
    ]


def format_sensitivity(sens: dict[str, Any]) -> list[str]:
    """Text lines of :func:`~seesaw_ros.theory.bifurcation_map.eta_sensitivity`."""
    probes = sens["probe_u"]
    out = ["  sensitivity to couplings the paper does not give (no value is singled out):"]
    for name, scan in sens["scans"].items():
        out.append(f"    {name}: largest stable amplitude at U = "
                   + ", ".join(f"{u:.3f}" for u in probes))
        for r in scan["values"]:
            amps = ", ".join("-" if a is None else f"{a:.4f}" for a in r["amplitude_at_probe"])
            folds = ", ".join(f"{f['u']:.4f}" for f in r["folds"]) or "none"
            out.append(f"      {name} = {r['value']:.5g}: {amps}; folds at U = {folds}; "
                       f"safe wind {r['safe_wind']:.4f}")
        sp = scan["spread"]
        rel = ", ".join("-" if a["relative"] is None else f"{100 * a['relative']:.0f} %"
                        for a in sp["amplitude"])
        fu = sp["fold_u"]
        out.append(f"      spread: amplitudes {rel}; folds "
                   + (f"at U = {fu[0]:.4f}..{fu[1]:.4f} for {sp['n_values_with_fold']} of "
                      f"{len(scan['values'])} values" if fu else "none")
                   + f"; safe wind {sp['safe_wind'][0]:.4f}..{sp['safe_wind'][1]:.4f}")
    return out
