"""``seesaw-rig theory --map``, ``--eta-scan`` and ``--optimum --robust`` (no ROS; in process,
the entry point itself is run by test_theory_branches)."""

import json

import pytest

from seesaw_ros.cli import main


def test_map_json_plot_and_text(tmp_path, capsys):
    """A narrow map: Hopf curves through the paper's boundaries, a fold, hysteresis cells;
    the same map as text."""
    png = tmp_path / "map.png"
    args = ["theory", "--set", "eta7=0", "--map", "--q-range", "1.0216:1.0224", "--n-q", "3",
            "--u-range", "3:9"]
    assert main([*args, "--json", "--plot", str(png)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["regions"] == ["rest", "both", "galloping", "unknown"]
    assert 1.022 in d["q"]
    assert any(abs(u - 6.72) < 0.01 for f in d["folds"] for u in f["u"])
    assert d["region"][d["q"].index(1.022)].count(d["regions"].index("both")) > 0
    assert png.stat().st_size > 10_000
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "Hopf curves: 3" in text and "fold-of-cycles curves: 1" in text
    row = next(line for line in text.splitlines() if line.startswith("  1.02200"))
    assert row.split()[1:3] == ["4.0480", "4.0480"] and "6." in row.split()[3]


def test_eta_scan_json(capsys):
    assert main(["theory", "--set", "Q=1.022", "--eta-scan", "eta7=0,0.0727", "--u-range",
                 "3:7", "--json"]) == 0
    scan = json.loads(capsys.readouterr().out)["sensitivity"]["scans"]["eta7"]
    assert [v["value"] for v in scan["values"]] == [0.0, 0.0727]
    assert scan["spread"]["n_values_with_fold"] == 1


def test_optimum_reports_both_criteria_and_the_robust_tuning(capsys):
    assert main(["theory", "--optimum", "--robust", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    s = d["optimum_safe_wind"]
    assert s["proven"] and s["safe_wind"] == pytest.approx(d["optimum"]["u"], abs=1e-9)
    assert d["optimum"]["cliff"]["bands"] < 1e-3
    rob = d["robust"]
    assert rob["first_instability"]["worst"]["value"] > rob["linear_optimum_worst"]["value"] + 1
    assert rob["safe_wind"]["worst"]["value"] <= rob["first_instability"]["worst"]["value"] + 1e-9


def test_optimum_text(capsys):
    assert main(["theory", "--optimum"]) == 0
    text = capsys.readouterr().out
    assert "optimum for the safe wind" in text and "same tuning as the linear optimum" in text
    cliff = next(line for line in text.splitlines() if "from the linear optimum" in line)
    assert float(cliff.split("cliff: ")[1].split()[0]) < 1e-3


@pytest.mark.parametrize(("args", "message"), [
    (("--map", "--q-range", "1.05:0.98"), "0 < LO < HI"),
    (("--map", "--q-range", "abc"), "--q-range 'abc' must be two numbers"),
    (("--map", "--variant", "no_absorber"), "needs the absorber"),
    (("--map", "--u-range", "0:0.9"), "no Hopf point of the trivial state in U range [0, 0.9]"),
    (("--eta-scan", "eta1=0,1"), "only the couplings the paper leaves open"),
    (("--eta-scan", "eta5"), "give the values"),
    (("--robust",), "--robust goes with --optimum"),
])
def test_bad_input_is_one_line(args, message, capsys):
    assert main(["theory", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
