"""A study's result table: one row per run from its bag, written as CSV and JSON.

:func:`analyse_run` compares a run's bag with theory (:mod:`seesaw_ros.compare`, the
analysis recomputed from the recorded state blocks as the live node computes it) and
keeps what the table shows: the located boundaries (onsets, re-stabilizations,
collapses, jumps) against the linear theory, the saturated amplitudes, and the
verdicts. No ROS here; it runs in a worker process of the coordinator.
"""

from __future__ import annotations

import csv
import json
import math
import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

#: Kinds of boundary a run can locate, as the compare module names them.
BOUNDARY_KINDS = ("onset", "restabilization", "collapse", "jump")
TABLE_CSV, TABLE_JSON = "table.csv", "table.json"
#: Columns after the study axes (lists are ';'-joined ``kind@U(leg)`` texts in the CSV).
COLUMNS = ("run", "status", "attempts", "rig", "wall_seconds", "tau_run", "first_onset_u",
           "linear_first_u", "onsets", "restabilizations", "collapses", "jumps",
           "linear_boundaries", "asymptotic_critical_u", "saturated", "amplitude_max",
           "verdict_linear", "verdict_asymptotic", "verdict_limit_cycle", "bag", "error")


def _num(x: Any) -> float | None:
    return float(x) if isinstance(x, (int, float)) and math.isfinite(x) else None


def analyse_run(bag: str | Path, *, analysis: Mapping[str, Any], out: str | Path
                ) -> dict[str, Any]:
    """Compare one run's bag with theory and return its table entries.

    Args:
        bag: the run's bag.
        analysis: the experiment's analysis settings (``AnalysisSettings.to_dict()``).
        out: file to write the run's full comparison document to (JSON).

    Returns:
        ``boundaries`` (each with kind, u, direction, linear_u, diff_linear), the
        linear boundaries and asymptotic critical U of the theory, ``plateaus`` (u, leg,
        regime, amplitude), ``verdict`` per theory and ``cross_check``.
    """
    from seesaw_ros.analysis.settings import AnalysisSettings
    from seesaw_ros.compare.compare import Tolerances, compare_run
    from seesaw_ros.compare.load import load_run
    from seesaw_ros.compare.report import comparison_json

    t0 = time.perf_counter()
    tol = Tolerances()
    run = load_run(bag, settings=AnalysisSettings.from_dict(dict(analysis)))
    comparison = compare_run(run, tolerances=tol)
    doc = comparison_json([comparison], tolerances=tol, plots={}, report=Path(out))
    text = json.dumps(doc, indent=1, allow_nan=False) + "\n"
    tmp = Path(f"{out}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, out)
    theory = doc["theory"]["per_bag"][run.name]
    return {
        "boundaries": [{"kind": o["kind"], "u": _num(o["u"]), "direction": o["direction"],
                        "linear_u": _num(o.get("linear_u")),
                        "diff_linear": _num(o.get("diff_linear")), "method": o["method"]}
                       for o in doc["onsets"]],
        "linear_boundaries": [_num(u) for u in theory["linear_boundaries"]],
        "asymptotic_critical_u": _num(theory["critical_u"]),
        "plateaus": [{"u": p["u"], "leg": p["leg"], "regime": p.get("regime"),
                      "amplitude": _num(p.get("amplitude"))} for p in doc["plateaus"]],
        "verdict": {k: v["status"] for k, v in doc["verdict"].items()},
        "cross_check": [x["ok"] for x in doc["bags"][0]["cross_check"]],
        "seconds": time.perf_counter() - t0,
    }


def warm_up() -> float:
    """Import the comparison and compile its kernels in a fresh worker; returns seconds."""
    t0 = time.perf_counter()
    import seesaw_ros.compare.report  # noqa: F401
    from seesaw_ros.model.parameters import preset
    from seesaw_ros.theory.continuation import limit_cycle_branches

    limit_cycle_branches(preset("paper-q1022"), u_range=(4.0, 4.3))
    return time.perf_counter() - t0


def table_row(axes: Sequence[str], overrides: Mapping[str, Any], record: Mapping[str, Any]
              ) -> dict[str, Any]:
    """The JSON table row of one run from its record (``runs/<id>/run.json``)."""
    a = record.get("analysis") or {}
    bounds = a.get("boundaries") or []
    by_kind = {k: [b for b in bounds if b["kind"] == k] for k in BOUNDARY_KINDS}
    onsets = [b["u"] for b in by_kind["onset"] if b["u"] is not None]
    linear = [u for u in a.get("linear_boundaries") or [] if u is not None]
    saturated = [p for p in a.get("plateaus") or [] if p.get("regime") == "saturated"
                 and p.get("amplitude") is not None]
    verdict = a.get("verdict") or {}
    row: dict[str, Any] = {k: overrides.get(k) for k in axes}
    row.update({
        "run": record["run"], "status": record["status"],
        "attempts": len(record.get("attempts") or []),
        "rig": record.get("rig"), "wall_seconds": record.get("wall_seconds"),
        "tau_run": record.get("tau_run"),
        "first_onset_u": min(onsets) if onsets else None,
        "linear_first_u": min(linear) if linear else None,
        "onsets": by_kind["onset"], "restabilizations": by_kind["restabilization"],
        "collapses": by_kind["collapse"], "jumps": by_kind["jump"],
        "linear_boundaries": linear,
        "asymptotic_critical_u": a.get("asymptotic_critical_u"),
        "saturated": [{"u": p["u"], "leg": p["leg"], "amplitude": p["amplitude"]}
                      for p in saturated],
        "amplitude_max": max((p["amplitude"] for p in saturated), default=None),
        "verdict_linear": verdict.get("linear"),
        "verdict_asymptotic": verdict.get("asymptotic"),
        "verdict_limit_cycle": verdict.get("limit_cycle"),
        "bag": record.get("bag"),
        "error": "; ".join(t.get("error", "") for t in record.get("attempts") or []
                           if t.get("error")) or None,
    })
    return row


def theory_summary(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """How the measured boundaries compare with the linear theory over the study.

    Returns ``first_onset``: for the runs with an onset on the up leg, the measured U
    minus the nearest linear boundary (count, median, largest magnitude, its run);
    ``down_leg``: the same for the re-stabilizations on the down leg; ``verdicts``:
    how many runs each theory's verdict agrees, disagrees or is untested in.
    """
    def diffs(kind: str, leg: str) -> dict[str, Any]:
        found = []
        for r in rows:
            lin = r.get("linear_boundaries") or []
            for b in r.get(kind) or []:
                if b.get("direction") == leg and b.get("u") is not None and lin:
                    near = min(lin, key=lambda u: abs(u - b["u"]))
                    found.append((b["u"] - near, r["run"]))
                    break
        if not found:
            return {"runs": 0}
        worst = max(found, key=lambda x: abs(x[0]))
        vals = sorted(d for d, _ in found)
        return {"runs": len(found), "median": vals[len(vals) // 2], "max_abs": abs(worst[0]),
                "max_run": worst[1]}

    verdicts: dict[str, dict[str, int]] = {}
    for r in rows:
        for theory in ("linear", "asymptotic", "limit_cycle"):
            v = r.get(f"verdict_{theory}")
            if v:
                d = verdicts.setdefault(theory, {})
                d[v] = d.get(v, 0) + 1
    return {"first_onset": diffs("onsets", "up"), "down_leg": diffs("restabilizations", "down"),
            "verdicts": verdicts}


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, list):
        parts = []
        for v in value:
            if isinstance(v, dict) and "kind" in v:
                parts.append(f"{v['u']:.4f}({v['direction']})" if v.get("u") is not None
                             else f"?({v['direction']})")
            elif isinstance(v, dict) and "amplitude" in v:
                parts.append(f"{v['amplitude']:.4g}@{v['u']:g}({v['leg']})")
            elif isinstance(v, float):
                parts.append(f"{v:.4f}")
            else:
                parts.append(str(v))
        return ";".join(parts)
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def write_table(out_dir: str | Path, axes: Sequence[str], rows: Sequence[Mapping[str, Any]],
                *, study: Mapping[str, Any]) -> tuple[Path, Path]:
    """Write ``table.csv`` and ``table.json`` (rows in study order); return both paths."""
    out = Path(out_dir)
    header = [*axes, *COLUMNS]
    csv_path, json_path = out / TABLE_CSV, out / TABLE_JSON
    tmp = csv_path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow([_cell(r.get(k)) for k in header])
    os.replace(tmp, csv_path)
    doc = {"study": dict(study), "columns": header, "rows": list(rows),
           "theory_comparison": theory_summary(rows)}
    tmp = json_path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(tmp, json_path)
    return csv_path, json_path
