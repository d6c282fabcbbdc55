"""``seesaw-rig theory --branches`` from the command line (no ROS)."""

import json
import subprocess
import sys

import pytest


def rig(*args):
    return subprocess.run([sys.executable, "-m", "seesaw_ros.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_branches_json_and_plot(tmp_path):
    """--branches --json adds top-level branches and safe_wind; --plot writes a PNG."""
    png = tmp_path / "bif.png"
    r = rig("theory", "--set", "Q=1.022", "--set", "eta7=0", "--branches", "--u-range", "3:7",
            "--json", "--plot", str(png))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["safe_wind"] == pytest.approx(4.048, abs=1e-3)
    (b,) = d["branches"]
    assert b["from_hopf_u"] == pytest.approx(4.048, abs=1e-3)
    assert [s["type"] for s in b["special"]] == ["hopf", "fold", "hopf"]
    assert {p["stable"] for p in b["points"]} == {True, False}
    assert d["linear"]["boundaries"]  # the rest of the summary is kept
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_branches_text(capsys):
    """The text form names each branch, its special points and the safe wind."""
    from seesaw_ros.cli import main

    assert main(["theory", "--set", "Q=1.022", "--branches", "--u-range", "3:7"]) == 0
    out = capsys.readouterr().out
    assert "from Hopf U = 4.0480" in out and "hopf at U = 5.9534" in out
    assert "safe wind (lowest U with a stable galloping cycle): 4.0480" in out


@pytest.mark.parametrize(("args", "message"), [
    (("--u-range", "6:8"), "no Hopf point of the trivial state in U range [6, 8]"),
    (("--u-range", "6"), "--u-range '6' must be LO:HI"),
    (("--u-range", "8:6"), "u_range = (8.0, 6.0) must be two finite winds"),
    (("--variant", "linear"), "variant 'linear' has no periodic orbits"),
    (("--plot", "/nonexistent-dir/x.png"), "cannot be written"),
])
def test_branches_bad_input(args, message, capsys):
    """Bad input: exit 2 and one line on stderr, no traceback (in process: the same main)."""
    from seesaw_ros.cli import main

    assert main(["theory", "--set", "Q=1.022", "--branches", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_plot_needs_branches(capsys):
    """--plot or --u-range without --branches is refused."""
    from seesaw_ros.cli import main

    assert main(["theory", "--u-range", "3:7"]) == 2
    assert "need --branches" in capsys.readouterr().err
