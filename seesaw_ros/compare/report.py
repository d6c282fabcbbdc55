"""The comparison of one or more bags as a Markdown report and ``compare.json``.

:func:`compare_bags` is the whole pipeline: load each bag, compare it with theory, draw
the figures, write ``report.md`` and ``compare.json`` into ``out_dir``, and return the
JSON document (NaN written as null).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from seesaw_ros.analysis.payload import record_payload
from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.compare.compare import (
    THEORIES, RunComparison, Tolerances, Verdict, compare_run, overall_verdict,
)
from seesaw_ros.compare.load import RunData, load_run
from seesaw_ros.compare.prediction import onset_prediction, prediction_lines
from seesaw_ros.errors import BagError
from seesaw_ros.progress import Report, silent
from seesaw_ros.theory.linear import DESTABILIZING

REPORT_FILE = "report.md"
JSON_FILE = "compare.json"


def _num(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _row(row: Any, **extra: Any) -> dict[str, Any]:
    return {**extra, **{k: _num(v) for k, v in row._asdict().items()}}


def _verdict(v: Verdict) -> dict[str, Any]:
    return {"status": v.status, "summary": v.summary, "details": list(v.details)}


def _schedule_text(run: RunData) -> str:
    s = run.schedule
    if s is None:
        return "not recorded"
    levels = [p.u for p in s.plateaus]
    if not levels:
        return f"{len(s.times)} points"
    return (f"{len(levels)} plateaus, U {min(levels):g}..{max(levels):g}, "
            f"{len(s.kicks)} kicks")


def comparison_json(comparisons: Sequence[RunComparison], *, tolerances: Tolerances,
                    plots: dict[str, Path], report: Path) -> dict[str, Any]:
    """The JSON document of a comparison (see the module docstring of the CLI)."""
    bags, onsets, plateaus, transitions, bounds, per_bag = [], [], [], [], [], {}
    for c in comparisons:
        run, name = c.run, c.run.name
        bags.append({
            "name": name, "path": str(run.path), "variant": run.variant,
            "version": run.version, "params": run.params.to_dict(),
            "schedule": _schedule_text(run), "state_topic": run.state_topic,
            "samples": int(run.rows.shape[0]), "blocks": run.blocks,
            "end_markers": run.end_markers, "runs": run.runs,
            "cross_check": [{"topic": x.topic, "recorded": x.recorded,
                             "recomputed": x.recomputed, "ok": x.ok,
                             "mismatches": list(x.mismatches)} for x in run.cross_checks],
            "verdict": {t: _verdict(v) for t, v in c.verdicts.items()},
        })
        onsets += [_row(r, bag=name) for r in c.boundaries]
        growth = {(r.u, r.leg): r for r in c.growth}
        amps = {(r.u, r.leg): r for r in c.amplitudes}
        cyc = {(r.u, r.leg): r for r in c.cycles.amplitudes}
        for p in run.plateaus:
            d = {k: v for k, v in record_payload(p).items() if k != "type"}
            g, a = growth.get((p.u, p.leg)), amps.get((p.u, p.leg))
            d.update(bag=name,
                     sigma_linear=_num(g.linear) if g else None,
                     sigma_slow_flow=_num(g.slow_flow) if g else None,
                     amplitude_theory=_num(a.theory) if a else None,
                     amplitude_a0=_num(a.a0) if a else None,
                     amplitude_compared=bool(a.compared) if a else False,
                     amplitude_branch=_num(cyc[p.u, p.leg].branch) if (p.u, p.leg) in cyc
                     else None)
            plateaus.append(d)
        transitions += [{**record_payload(e), "bag": name} for e in run.events]
        bounds += [{"bag": name, "u": b.u, "direction": b.direction, "omega": b.omega,
                    "omega_sq": b.omega_sq} for b in c.theory.boundaries]
        per_bag[name] = {"critical_u": c.theory.critical_u, "u_max": c.theory.u_max,
                         "linear_boundaries": [b.u for b in c.theory.boundaries],
                         "limit_cycles": _cycles_json(c),
                         "onset_prediction": _prediction(c)}
    return {
        "bags": bags,
        "tolerances": {**vars(tolerances), "text": tolerances.describe()},
        "onsets": onsets,
        "plateaus": plateaus,
        "transitions": transitions,
        "growth_rates": [_row(r, bag=c.run.name) for c in comparisons for r in c.growth],
        "amplitudes": [_row(r, bag=c.run.name) for c in comparisons for r in c.amplitudes],
        "limit_cycle": {
            "amplitudes": [_row(r, bag=c.run.name) for c in comparisons
                           for r in c.cycles.amplitudes],
            "folds": [_row(r, bag=c.run.name) for c in comparisons for r in c.cycles.folds]},
        "theory": {"boundaries": bounds, "asymptotic_critical_u":
                   {c.run.name: c.theory.critical_u for c in comparisons}, "per_bag": per_bag},
        "verdict": {t: _verdict(overall_verdict(t, comparisons)) for t in THEORIES},
        "plots": {k: str(v) for k, v in plots.items()},
        "report": str(report),
    }


def _cycles_json(c: RunComparison) -> dict[str, Any]:
    bs = c.cycles.branches
    if bs is None:
        return {"error": c.cycles.error, "u_range": None, "safe_wind": None, "hopf_u": [],
                "special": []}
    return {"error": "", "u_range": list(bs.u_range), "safe_wind": bs.safe_wind,
            "hopf_u": list(bs.hopf_u),
            "special": [{"type": p.type, "u": p.u, "amplitude": p.amplitude,
                         "period": p.period} for b in bs.branches for p in b.special]}


def _fmt(x: Any, spec: str) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "**no**"
    return format(x, spec)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    if not rows:
        return ["(none)", ""]
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header),
            *("| " + " | ".join(r) + " |" for r in rows), ""]


def _prediction(c: RunComparison) -> dict[str, Any]:
    return onset_prediction(c.run.path, [b.u for b in c.theory.boundaries
                                         if b.direction == DESTABILIZING])


def _run_section(c: RunComparison) -> list[str]:
    run = c.run
    p = run.params
    lines = [f"## {run.name}", "",
             f"- bag: `{run.path}` (state topic `{run.state_topic}`, {run.rows.shape[0]} "
             f"samples in {run.blocks} blocks, {run.runs} run(s))",
             f"- model: variant `{run.variant}`, Q = {p.q:g}, beta2 = {p.beta2:g}, "
             f"eps = {p.eps:g}; simulator version {run.version or 'not recorded'}",
             f"- wind schedule: {_schedule_text(run)}",
             "- theory: linear boundaries U = "
             + (", ".join(f"{b.u:.4f} ({b.direction})" for b in c.theory.boundaries) or "none")
             + f" (U <= {c.theory.u_max:g}); asymptotic critical U = {c.theory.critical_u:.4f}"]
    for x in run.cross_checks:
        state = "equal to the recomputed ones" if x.ok else \
            f"**differ** ({len(x.mismatches)}): " + "; ".join(x.mismatches[:5])
        lines.append(f"- recorded `{x.topic}`: {x.recorded} payloads, {state}")
    lines.append("")
    lines += ["### Verdicts", ""]
    for v in c.verdicts.values():
        lines.append(f"- **{v.theory}: {v.status}** — {v.summary}")
        lines += [f"  - {d}" for d in v.details]
    lines += ["", *prediction_lines(_prediction(c))]
    lines += ["### Boundaries", ""]
    lines += _table(
        ["U", "leg", "kind", "method", "bracket", "linear U", "ΔU", "ok", "asympt. U", "ΔU",
         "ok"],
        [[_fmt(r.u, ".4f"), r.direction, r.kind, r.method, f"{r.u_lo:g}–{r.u_hi:g}",
          _fmt(r.linear_u, ".4f"), _fmt(r.diff_linear, "+.4f"), _fmt(r.agrees_linear, ""),
          _fmt(r.asymptotic_u, ".4f"), _fmt(r.diff_asymptotic, "+.4f"),
          _fmt(r.agrees_asymptotic, "")] for r in c.boundaries])
    lines += ["### Growth rates (linear plateaus, 1/tau)", ""]
    lines += _table(
        ["U", "leg", "σ measured", "± stderr", "linear max Re λ", "Δ", "ok", "slow flow", "Δ",
         "ok"],
        [[f"{r.u:g}", r.leg, _fmt(r.sigma, ".4e"), _fmt(r.sigma_stderr, ".1e"),
          _fmt(r.linear, ".4e"), _fmt(r.diff_linear, "+.2e"), _fmt(r.agrees_linear, ""),
          _fmt(r.slow_flow, ".4e"), _fmt(r.diff_slow_flow, "+.2e"),
          _fmt(r.agrees_slow_flow, "")] for r in c.growth])
    label = "A (3.43)" if run.variant != "no_absorber" else "A0 (3.44)"
    lines += ["### Amplitudes (galloping plateaus; only saturated ones are compared)", ""]
    lines += _table(
        ["U", "leg", "regime", "amplitude", "± std", label, "Δ rel", "ok", "A0 (3.44)",
         "Δ rel A0"],
        [[f"{r.u:g}", r.leg, r.regime, _fmt(r.amplitude, ".4f"), _fmt(r.amplitude_std, ".1e"),
          _fmt(r.theory, ".4f"), _fmt(100 * r.rel_diff, "+.2f") + " %",
          _fmt(r.agrees, "") if r.compared else "not compared", _fmt(r.a0, ".4f"),
          _fmt(100 * r.rel_diff_a0, "+.2f") + " %"] for r in c.amplitudes])
    lines += ["### Limit cycles (saturated plateaus against the continued stable cycle; "
              "collapses against the folds)", ""]
    if c.cycles.branches is None:
        lines += [f"No continued branches: {c.cycles.error}", ""]
        return lines
    lines += _table(
        ["U", "leg", "amplitude", "stable cycle", "Δ rel", "ok"],
        [[f"{r.u:g}", r.leg, _fmt(r.amplitude, ".5f"), _fmt(r.branch, ".5f"),
          _fmt(100 * r.rel_diff, "+.2f") + " %", _fmt(r.agrees, "")]
         for r in c.cycles.amplitudes])
    lines += _table(
        ["collapse U", "leg", "bracket", "fold U", "ΔU", "ok"],
        [[_fmt(r.u, ".4f"), r.direction, f"{r.u_lo:g}–{r.u_hi:g}", _fmt(r.fold_u, ".4f"),
          _fmt(r.diff, "+.4f"), _fmt(r.agrees, "")] for r in c.cycles.folds])
    return lines


def markdown_report(comparisons: Sequence[RunComparison], *, tolerances: Tolerances,
                    plots: dict[str, Path], out_dir: Path) -> str:
    """The Markdown text: overall verdicts, figures, then one section per bag."""
    lines = ["# Recorded runs vs theory", "",
             "Analysis recomputed from the recorded state blocks with the live analysis "
             "node's code path (StateStream). Agreement means: " + tolerances.describe()
             + ". A boundary bracketed by an amplitude collapse agrees when the theory's "
             "boundary lies in its bracket widened by the U tolerance.", "",
             "## Verdicts", ""]
    for t in THEORIES:
        v = overall_verdict(t, comparisons)
        lines.append(f"- **{t}: {v.status}** — {v.summary}")
    lines += ["", "## Figures", ""]
    for key, path in plots.items():
        rel = path.relative_to(out_dir) if path.is_relative_to(out_dir) else path
        lines.append(f"![{key}]({rel})")
    lines.append("")
    for c in comparisons:
        lines += _run_section(c)
    return "\n".join(lines) + "\n"


def _names(paths: Sequence[Path]) -> list[str]:
    names: list[str] = []
    for p in paths:
        base = p.stem if p.is_file() else p.name
        name, i = base, 2
        while name in names:
            name, i = f"{base}-{i}", i + 1
        names.append(name)
    return names


def compare_bags(paths: Sequence[Path | str], *, out_dir: Path | str,
                 settings: AnalysisSettings | None = None,
                 tolerances: Tolerances | None = None,
                 state_topic: str | None = None, progress: Report = silent,
                 formats: Sequence[str] = ("png",)) -> dict[str, Any]:
    """Compare bags with theory; write figures, ``report.md`` and ``compare.json``.

    Args:
        paths: one or more rig bags.
        out_dir: directory for the outputs (created).
        settings: analysis settings of the live run (defaults when omitted).
        tolerances: agreement tolerances (defaults when omitted).
        state_topic: the state topic, when not ``<seesaw/namespace>/state``.
        progress: called as each of the ``2 * len(paths) + 2`` stages starts.
        formats: figure formats (``png``, ``pdf``, ``svg``); the report links the first.

    Returns:
        The JSON document written to ``compare.json``.

    Raises:
        BagError: no bag given, or a bag is unreadable or not a rig recording.
        TheoryError: a bag's variant or parameters are outside the theory.
    """
    if not paths:
        msg = "no bag to compare"
        raise BagError(msg)
    tol = tolerances or Tolerances()
    bag_paths = [Path(p) for p in paths]
    runs = []
    for p, n in zip(bag_paths, _names(bag_paths)):
        progress(f"reading {n}")
        runs.append(load_run(p, settings=settings, state_topic=state_topic, name=n))
    comparisons = []
    for r in runs:
        progress(f"comparing {r.name}")
        comparisons.append(compare_run(r, tolerances=tol))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    progress("plots")
    # matplotlib only here: importing seesaw_ros.compare does not load it.
    from seesaw_ros.compare.plots import write_plots

    plots = write_plots(comparisons, out, formats=formats)
    progress("report")
    report = out / REPORT_FILE
    report.write_text(markdown_report(comparisons, tolerances=tol, plots=plots, out_dir=out),
                      encoding="utf-8")
    doc = comparison_json(comparisons, tolerances=tol, plots=plots, report=report)
    (out / JSON_FILE).write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n",
                                 encoding="utf-8")
    return doc
