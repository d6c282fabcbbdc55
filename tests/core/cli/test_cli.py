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


def test_up_set_is_typed_checked_and_shares_the_model_names():
    """``up --set``: aliases as in theory, integers for doubles, c3 into cn, unknown refused."""
    from seesaw_ros.cli.rig import simulator_parameters
    from seesaw_ros.errors import ParameterError

    p = simulator_parameters(["Q:=1.022", "real_time_factor:=500", "batch_size:=4096",
                              "c3=5", "epsilon:=0.002", "initial:=psi=0.1,w=0.2",
                              "variant:=no_absorber"], preset_name="paper")
    assert p == {"preset": "paper", "q": 1.022, "real_time_factor": 500.0,
                 "batch_size": 4096, "cn": [-3.0, 5.0], "eps": 0.002,
                 "initial": "psi=0.1,w=0.2", "variant": "no_absorber"}
    assert type(p["real_time_factor"]) is float and type(p["batch_size"]) is int
    assert simulator_parameters(["q=1"]) == {"q": 1.0}
    with pytest.raises(ParameterError, match=r"unknown parameter 'beta_2' \(did you mean "
                                             r"'beta2'.*simulator: preset, params_file, eps, "
                                             r".*Q=q"):
        simulator_parameters(["beta_2:=0.5"])
    with pytest.raises(ParameterError, match=r"'q' is already set by 'Q:=1\.1'"):
        simulator_parameters(["Q:=1.1", "q:=1.2"])
    with pytest.raises(ParameterError, match="max_step"):
        simulator_parameters(["max_step:=0"])


def test_up_set_resolves_model_names_over_the_params_file(tmp_path):
    """``c3:=`` replaces only c3 of the params file's C_N, as the node reads preset + file."""
    from seesaw_ros.cli.rig import simulator_parameters

    f = tmp_path / "model.yaml"
    f.write_text("cn: [-0.5, 2.0]\n", encoding="utf-8")
    p = simulator_parameters([f"params_file:={f}", "c3:=-1.5"])
    assert p == {"params_file": str(f), "cn": [-0.5, -1.5]}


def test_theory_takes_ros_style_overrides_like_plain_ones():
    """``--set Q:=1.022`` and ``--set Q=1.022`` are the same override everywhere."""
    from seesaw_ros.model.parameters import parse_override, resolve

    assert parse_override("Q:=1.022") == parse_override("Q=1.022") == ("Q", "1.022")
    assert parse_override("cn:=[-3, 5]") == ("cn", "[-3, 5]")
    assert resolve(overrides=["Q:=1.022"]) == resolve(overrides=["q=1.022"])


def test_initial_state_components_are_given_once():
    """``--initial psi=1,psi=2`` is refused instead of keeping the last."""
    from seesaw_ros.errors import ParameterError
    from seesaw_ros.model.options import parse_state

    assert list(parse_state("psi=1,dw=2")) == [1.0, 0.0, 0.0, 2.0]
    with pytest.raises(ParameterError, match="'psi' is given twice"):
        parse_state("psi=1, psi=2")
