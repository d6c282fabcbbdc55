"""``seesaw-rig experiment``: list, check, and a bad file exits 2 naming the key."""

from __future__ import annotations

import json

from seesaw_ros.cli import main


def test_list_shows_every_shipped_experiment(capsys):
    assert main(["experiment", "list"]) == 0
    out = capsys.readouterr().out
    for name in ("no-absorber", "absorber-q1", "restabilization", "optimal-tuning"):
        assert any(line.startswith(name) for line in out.splitlines()), name
    assert "sweep U=3 -> 10 -> 3 step 0.25 (57 levels)" in out


def test_check_prints_the_resolved_experiment(capsys):
    assert main(["experiment", "restabilization", "--check", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["params"]["q"] == 1.022
    assert doc["profile"]["type"] == "sweep"


def test_a_bad_file_exits_2_with_the_key(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("description: x\nmodel: {preset: paper}\n"
                   "wind: {profile: {type: sweep, u_lo: 3, u_hi: 10, step: 0.25, dwell: -2,"
                   " kick: 0.001}}\n", encoding="utf-8")
    assert main(["experiment", str(bad), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml: wind.profile.dwell must be > 0 tau, got -2" in err
    assert not (tmp_path / "run").exists()


def test_running_needs_out(capsys):
    assert main(["experiment", "no-absorber"]) == 2
    assert "--out DIR is required" in capsys.readouterr().err
