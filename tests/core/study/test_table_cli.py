"""The study table and plot from run records (no rigs), and the CLI's check, list and
error paths."""

from __future__ import annotations

import csv
import json

import pytest

from seesaw_ros.cli import main
from seesaw_ros.study.plot import plot_study
from seesaw_ros.study.table import table_row, write_table

RECORD = {
    "run": "r0001-abcd", "status": "completed", "rig": "/lab2", "tau_run": 1000.0,
    "wall_seconds": 2.5, "bag": "runs/r0001-abcd/bag",
    "attempts": [{"rig": "/lab1", "status": "rig_lost", "error": "rig /lab1: gone"},
                 {"rig": "/lab2", "status": "completed"}],
    "analysis": {
        "boundaries": [
            {"kind": "onset", "u": 4.06, "direction": "up", "linear_u": 4.048},
            {"kind": "restabilization", "u": 5.95, "direction": "up", "linear_u": 5.953},
            {"kind": "collapse", "u": 6.75, "direction": "up", "linear_u": None},
            {"kind": "onset", "u": 3.9, "direction": "down", "linear_u": 4.048}],
        "linear_boundaries": [4.048, 5.953, 8.507], "asymptotic_critical_u": 3.6,
        "plateaus": [{"u": 4.5, "leg": "up", "regime": "saturated", "amplitude": 0.06},
                     {"u": 5.0, "leg": "up", "regime": "saturated", "amplitude": 0.08},
                     {"u": 3.0, "leg": "up", "regime": "decaying", "amplitude": 0.001}],
        "verdict": {"linear": "agrees", "asymptotic": "disagrees", "limit_cycle": "untested"}},
}


def test_a_row_holds_overrides_boundaries_amplitudes_verdicts_and_attempts():
    row = table_row(("Q", "seed"), {"Q": 1.022, "seed": 3}, RECORD)
    assert (row["Q"], row["seed"]) == (1.022, 3)
    assert row["first_onset_u"] == 3.9 and row["linear_first_u"] == 4.048
    assert [b["u"] for b in row["onsets"]] == [4.06, 3.9]
    assert [b["u"] for b in row["restabilizations"]] == [5.95]
    assert [b["u"] for b in row["collapses"]] == [6.75] and row["jumps"] == []
    assert row["amplitude_max"] == 0.08 and len(row["saturated"]) == 2
    assert (row["verdict_linear"], row["verdict_asymptotic"]) == ("agrees", "disagrees")
    assert row["attempts"] == 2 and row["rig"] == "/lab2"
    assert row["error"] == "rig /lab1: gone"
    pending = table_row(("Q",), {"Q": 1.0}, {"run": "r0000-x", "status": "pending"})
    assert pending["status"] == "pending" and pending["first_onset_u"] is None


def test_the_table_files_and_the_plot(tmp_path):
    rows = [table_row(("seed", "dwell"), {"seed": s, "dwell": d},
                      {**RECORD, "run": f"r{s}{d}"})
            for s in (1, 2) for d in (500, 1000)]
    rows[-1] = table_row(("seed", "dwell"), {"seed": 2, "dwell": 1000},
                         {"run": "r21000", "status": "failed",
                          "attempts": [{"rig": "/a", "status": "failed", "error": "boom"}]})
    study = {"name": "s", "axes": ["seed", "dwell"],
             "paths": {"seed": "wind.profile.seed", "dwell": "wind.profile.dwell"}}
    csv_path, json_path = write_table(tmp_path, ("seed", "dwell"), rows, study=study)
    with open(csv_path, newline="") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 4 and list(table[0])[:4] == ["seed", "dwell", "run", "status"]
    assert table[0]["onsets"] == "4.0600(up);3.9000(down)"
    assert table[0]["saturated"] == "0.06@4.5(up);0.08@5(up)"
    assert table[3]["status"] == "failed" and table[3]["error"] == "boom"
    doc = json.loads(json_path.read_text())
    assert doc["rows"][2]["first_onset_u"] == 3.9
    # Measured against linear: the first up-leg onset 4.06 - 4.048 in the three runs.
    c = doc["theory_comparison"]
    assert c["first_onset"]["runs"] == 3
    assert c["first_onset"]["max_abs"] == pytest.approx(0.012)
    assert c["verdicts"]["linear"] == {"agrees": 3}
    # Neither axis is Q: measured points over each run's linear boundaries only.
    png = plot_study(tmp_path)
    assert png.name == "stability_map.png" and png.stat().st_size > 10_000


def _write(tmp_path, text, name="s.yaml"):
    (tmp_path / "short.yaml").write_text(
        "description: d\nmodel: {preset: paper}\nwind:\n  profile: {type: staircase, "
        "u_start: 4, u_stop: 5, step: 1, dwell: 100, kick: 0.001}\n", encoding="utf-8")
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_cli_check_list_and_errors(tmp_path, capsys):
    path = _write(tmp_path, "description: d\nexperiment: short.yaml\ngrid: {Q: [1.0, 1.01]}\n")
    assert main(["study", str(path), "--check"]) == 0
    out = capsys.readouterr().out
    assert "study s: 2 runs of short over Q" in out and "Q = 1.01" in out
    assert main(["study", str(path), "--check", "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["runs"]) == 2
    assert main(["study", "list"]) == 0
    assert "tuning-map: 25 runs" in capsys.readouterr().out
    bad = _write(tmp_path, "description: d\nexperiment: short.yaml\ngrid: {Q: [0]}\n", "bad.yaml")
    assert main(["study", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("seesaw-rig study: error: bad.yaml: run 0 (Q = 0): short.yaml:")
    assert not (tmp_path / "o").exists()  # validated before anything is made
    assert main(["study", str(path)]) == 2
    assert "--out DIR is required" in capsys.readouterr().err
    assert main(["study", str(path), "--out", str(tmp_path / "o"), "--local-rigs", "0"]) == 2
    assert "give at least one local rig" in capsys.readouterr().err
