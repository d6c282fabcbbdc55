"""``seesaw-rig simulate`` and ``theory`` from the command line (no ROS)."""

import json
import subprocess
import sys

import numpy as np
import pytest


def rig(*args):
    return subprocess.run([sys.executable, "-m", "seesaw_ros.cli", *args], capture_output=True,
                          text=True, timeout=300)


def test_simulate_json_and_out(tmp_path):
    """simulate --json reports amplitude, frequency, status and speed; --out writes columns."""
    out = tmp_path / "run.npz"
    r = rig("simulate", "--variant", "no_absorber", "--wind", "2", "--duration", "20000",
            "--initial", "psi=0.3", "--json", "--out", str(out))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["status"] == "ok" and d["tau_per_second"] > 0
    assert d["amplitude"] == pytest.approx(0.37985, rel=5e-3)
    assert d["frequency"] == pytest.approx(1.0, abs=0.01)
    data = np.load(out)
    assert data["t"].size == 160001 and data["psi"][0] == 0.3
    csv = tmp_path / "run.csv"
    assert rig("simulate", "--ramp", "0:3", "--duration", "100", "--out", str(csv)).returncode == 0
    assert csv.read_text().splitlines()[0] == "t,psi,dpsi,w,dw,u"


def test_simulate_rejects_bad_input():
    """Bad overrides and options give exit 2 and a one-line reason."""
    r = rig("simulate", "--set", "beta2=-1")
    assert r.returncode == 2 and "'beta2' = -1.0 is out of range" in r.stderr
    r = rig("simulate", "--initial", "theta=1")
    assert r.returncode == 2 and "unknown state component 'theta'" in r.stderr


def test_theory_json_matches_the_paper():
    """theory --json gives the paper's boundaries; --optimum adds the tuning."""
    r = rig("theory", "--set", "Q=1.022", "--json", "--optimum")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["linear"]["boundaries"] == pytest.approx([4.048, 5.953, 8.507], abs=2e-3)
    assert d["linear"]["unstable_intervals"][-1][1] is None
    assert d["asymptotic"]["critical_u"] == pytest.approx(3.6026, abs=1e-3)
    assert set(d["optimum"]) >= {"u", "q", "beta2"}
    r = rig("theory", "--set", "Q=1", "--json")
    assert json.loads(r.stdout)["asymptotic"]["critical_u"] == pytest.approx(10.17, abs=0.01)
