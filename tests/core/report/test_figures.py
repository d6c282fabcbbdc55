"""``seesaw-rig figures``: the CSV data against the paper's numbers, and the PNGs."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import struct
import sys

import numpy as np
import pytest

from seesaw_ros.cli import main
from seesaw_ros.errors import ParameterError
from seesaw_ros.model.parameters import preset
from seesaw_ros.report.figures import (
    QUICK,
    FigureSettings,
    Table,
    write_figures,
)
from seesaw_ros.theory.asymptotic import amplitude_no_absorber
from seesaw_ros.theory.bifurcation_map import (
    FOLD_DU,
    FOLD_SLOPE,
    branch_set,
    hopf_curves,
    map_q_grid,
)
from seesaw_ros.theory.linear import growth_rate

PNGS = ("fig2a.png", "fig2b.png", "fig3a.png", "fig3b.png", "fig4.png", "fig5.png",
        "bifurcation_q1.png", "bifurcation_q1022.png", "bifurcation_q1022_eta7_0.png",
        "stability_map.png")


class Terminal(io.StringIO):
    """A stderr that says it is a terminal, so the progress line is drawn."""

    def isatty(self) -> bool:
        return True


@pytest.fixture(scope="module")
def out(progress_run):
    """The output directory of that run; every test reads its files."""
    return progress_run[0]


@pytest.fixture(scope="module")
def progress_run(tmp_path_factory):
    """One quick run of the command with stderr a terminal: (out dir, stdout, stderr)."""
    d = tmp_path_factory.mktemp("figures")
    err, stdout = Terminal(), io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sys, "stderr", err)
        mp.setattr(sys, "stdout", stdout)
        assert main(["figures", "--out", str(d), "--quick"]) == 0
    return d, stdout.getvalue(), err.getvalue()


def test_progress_on_stderr_and_stdout_clean(progress_run):
    """Every stage is shown on the terminal's stderr; stdout holds only the summary."""
    _, stdout, stderr = progress_run
    stages = [d for d in stderr.split("\r") if d]
    assert stages[0].startswith("figures: [1/10] Fig. 2(a)")
    assert stages[-1].startswith("figures: [10/10] figures.json, done")
    assert stderr.endswith("\n")
    assert stdout.startswith("wrote ") and "\r" not in stdout and "figures: [" not in stdout


def rows(path):
    with path.open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def col(table, header, *, where=None):
    return np.array([float(r[header]) for r in table if where is None or where(r)])


def test_paper_point_first_instability(out):
    """At the paper's (Q, beta2) = (1.021, 0.028) the first instability is 8.375 (abs 0.01)."""
    t = rows(out / "fig2a_first_instability.csv")
    u = col(t, "U_first (dimensionless wind)",
            where=lambda r: float(r["Q (absorber tuning)"]) == 1.021
            and float(r["beta2 (absorber damping)"]) == 0.028)
    assert u.size == 1
    assert u[0] == pytest.approx(8.375, abs=0.01)
    assert json.loads((out / "figures.json").read_text())["paper_point"]["u_first"] \
        == pytest.approx(u[0], rel=1e-9)


def test_first_instability_is_the_lowest_branch(out):
    """Every Fig. 2(a) first instability is the lowest harmonic-balance boundary (abs 1e-6)."""
    first = rows(out / "fig2a_first_instability.csv")
    branches = rows(out / "fig2a_branches.csv")
    lowest: dict[tuple[str, str], float] = {}
    for r in branches:
        k = (r["beta2 (absorber damping)"], r["Q (absorber tuning)"])
        lowest[k] = min(lowest.get(k, math.inf), float(r["U (dimensionless wind)"]))
    for r in first[::25]:
        k = (r["beta2 (absorber damping)"], r["Q (absorber tuning)"])
        assert float(r["U_first (dimensionless wind)"]) == pytest.approx(lowest[k], abs=1e-6)


def test_optimum_projection(out):
    """The Fig. 2(b) maximum is in 8.37-8.42 at Q in 1.021-1.022, as figures.json says."""
    t = rows(out / "fig2b.csv")
    u = col(t, "U_first_max (dimensionless wind)")
    q = col(t, "Q_best (absorber tuning)")
    b = col(t, "beta2 (absorber damping)")
    i = int(np.argmax(u))
    assert 8.37 <= u[i] <= 8.42
    assert 1.021 <= q[i] <= 1.022
    assert 0.026 <= b[i] <= 0.032
    opt = json.loads((out / "figures.json").read_text())["optimum"]
    assert 8.37 <= opt["u"] <= 8.42
    assert 1.021 <= opt["q"] <= 1.022
    assert opt["u"] >= u.max() - 1e-6
    assert opt["omega"] == pytest.approx(1.029, abs=0.001)


def test_boundaries_at_q1022(out):
    """Both routes give U1, U2, U3 = 4.048, 5.953, 8.507 (abs 0.002), Omega^2 = the paper's
    1.005, 1.018, 1.06 labels (abs 0.001)."""
    t = rows(out / "fig3b_boundaries.csv")
    for route in ("eigenvalues", "harmonic balance"):
        sel = [r for r in t if r["route"] == route]
        u = [float(r["U (dimensionless wind)"]) for r in sel]
        s = [float(r["Omega^2 (rad^2 per tau^2)"]) for r in sel]
        assert u == pytest.approx([4.048, 5.953, 8.507], abs=0.002)
        assert s == pytest.approx([1.005, 1.018, 1.06], abs=0.001)
        assert [r["direction"] for r in sel] == ["destabilizing", "restabilizing",
                                                  "destabilizing"]
    f3a = rows(out / "fig3a.csv")
    s = col(f3a, "Omega^2 (rad^2 per tau^2)",
            where=lambda r: float(r["Q (absorber tuning)"]) == 1.022)
    assert sorted(s) == pytest.approx([1.005, 1.018, 1.06], abs=0.001)


def test_stability_diagram_signs(out):
    """max Re(lambda) of Fig. 3(b) is < 0 on (0, U1) and (U2, U3), > 0 on (U1, U2) and > U3."""
    t = rows(out / "fig3b.csv")
    u = col(t, "U (dimensionless wind)")
    s = col(t, "max Re lambda (per tau)")
    for lo, hi, sign in ((0.0, 4.04, -1), (4.06, 5.94, 1), (5.97, 8.49, -1), (8.52, 12.0, 1)):
        m = (u > lo) & (u < hi)
        assert m.sum() > 10
        assert np.all(np.sign(s[m]) == sign)


def test_asymptotic_critical_wind(out):
    """(3.43) exists from U = 10.17 (abs 0.01); the linear first instability at Q = 1 is 5.463."""
    q1 = json.loads((out / "figures.json").read_text())["q1"]
    assert q1["asymptotic_critical_u"] == pytest.approx(10.17, abs=0.01)
    assert q1["first_instability"] == pytest.approx(5.463, abs=0.001)
    t = rows(out / "fig5_asymptotic.csv")
    u = col(t, "U (dimensionless wind)")
    a = col(t, "A with absorber (3.43) (psi amplitude)")
    assert np.all(np.isnan(a[u < 10.16]))
    assert np.all(np.isfinite(a[u > 10.18]) & (a[u > 10.18] > 0.0))
    ratio = rows(out / "fig4.csv")
    u4 = col(ratio, "U (dimensionless wind)")
    r1 = col(ratio, "A/A0 at Q=1")
    assert np.all(np.isnan(r1[u4 < 10.16]))
    above = r1[u4 > 10.18]
    assert np.all((above > 0.0) & (above < 1.0))


def test_simulated_onset_is_the_linear_one(out):
    """The full model rests below and gallops above the linear 5.463, far below 10.17;
    without absorber the simulated amplitude is (3.44) within 2 %."""
    sim = json.loads((out / "figures.json").read_text())["q1"]["simulated_onset"]
    full = sim["full"]
    assert full["u_last_at_rest"] < 5.463 < full["u_first_galloping"] < 10.17 - 2.0
    assert sim["no_absorber"]["u_first_galloping"] == min(QUICK.sim_winds)
    t = rows(out / "fig5_simulation.csv")
    u = col(t, "U (dimensionless wind)")
    a0 = col(t, "A no absorber (psi amplitude, last window)")
    ref = amplitude_no_absorber(preset("paper"), u)
    assert a0 == pytest.approx(ref, rel=0.02)
    states = [r["state full"] for r in t]
    assert states[list(u).index(5.0)] == "decayed"
    assert states[list(u).index(6.0)] == "galloping"


def png_size(path):
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("name", PNGS)
def test_png_is_a_sensible_image(out, name):
    """Each PNG has a valid header, is wider and taller than 300 px and larger than 10 kB."""
    w, h = png_size(out / name)
    assert w > 300 and h > 300
    assert (out / name).stat().st_size > 10_000


def test_output_that_is_a_file_is_rejected(tmp_path):
    """A --out naming an existing file is a ParameterError (exit 2 from the CLI)."""
    f = tmp_path / "taken"
    f.write_text("x")
    with pytest.raises(ParameterError, match="not a directory"):
        write_figures(f)
    assert main(["figures", "--out", str(f)]) == 2


def test_settings_are_checked():
    """A simulation window longer than half the run, or a map of one Q, is rejected, naming
    the setting."""
    with pytest.raises(ParameterError, match="'window'"):
        FigureSettings(duration=1000.0, window=600.0)
    with pytest.raises(ParameterError, match="'map_n_q' = 1 must be an integer >= 2"):
        FigureSettings(map_n_q=1)


def test_table_column_names_the_missing_header():
    """Asking a Table for an unknown column names it and lists the known ones."""
    t = Table(("a",), (np.zeros(2),))
    with pytest.raises(KeyError, match=r"'b'.*columns: a"):
        t.column("b")


def test_limit_cycles_show_hysteresis_only_with_eta7_zero(out):
    """At Q = 1.022 the preset's branch has no fold; with eta7 = 0 it folds near 6.72."""
    cycles = json.loads((out / "figures.json").read_text())["limit_cycles"]
    assert cycles["q1022"]["folds"] == []
    assert cycles["q1022"]["hopf_u"][:2] == pytest.approx([4.048, 5.953], abs=1e-3)
    (fold,) = cycles["q1022_eta7_0"]["folds"]
    assert 6.6 < fold < 6.8
    assert cycles["q1022_eta7_0"]["eta7"] == 0.0
    assert cycles["q1"]["safe_wind"] == pytest.approx(cycles["q1"]["hopf_u"][0], abs=1e-9)


MAP_P = dataclasses.replace(preset("paper"), q=1.022, beta2=0.028)
MAP_CASES = {"preset": MAP_P, "eta7_0": dataclasses.replace(MAP_P, eta7=0.0)}
Q_H, U_H = "Q (absorber tuning)", "U (dimensionless wind)"


def fold_curve(out, case):
    """(q, u) of the single fold-of-cycles curve of ``case`` in map_curves.csv."""
    t = [r for r in rows(out / "map_curves.csv") if r["case"] == case and r["curve"] == "fold"]
    assert {r["curve index"] for r in t} == {"0"}
    return col(t, Q_H), col(t, U_H)


def test_stability_map_keys(out):
    """figures.json has the map's window birth, fold-curve ends and safe wind for both
    eta7; the birth is where the linear theory opens the unstable window; the fold at
    Q = 1.022 is the one of the bifurcation diagrams (eta7 = 0) or absent (preset)."""
    summary = json.loads((out / "figures.json").read_text())
    sm, cycles = summary["stability_map"], summary["limit_cycles"]
    assert sm["q_range"] == [0.98, 1.05] and sm["beta2"] == 0.028
    assert set(sm["cases"]) == set(MAP_CASES)
    for case, p in MAP_CASES.items():
        c = sm["cases"][case]
        assert c["eta7"] == p.eta7
        assert c["failures"] == []
        (birth,) = c["window_birth"]
        for dq, unstable in ((-1e-5, False), (1e-5, True)):
            pq = dataclasses.replace(p, q=birth["q"] + dq)
            assert (growth_rate(pq, birth["u"]).sigma > 0.0) is unstable
        (fc,) = c["fold_curves"]
        q, u = fold_curve(out, case)
        ends = (fc["start"]["q"], fc["end"]["q"], fc["start"]["u"], fc["end"]["u"])
        assert ends == pytest.approx((q[0], q[-1], u[0], u[-1]), rel=1e-11)
        assert fc["points"] == q.size
        safe = rows(out / "map_safe_wind.csv")
        s = col(safe, "safe wind (dimensionless wind)", where=lambda r, k=case: r["case"] == k)
        first = col(safe, "U_first (dimensionless wind)", where=lambda r, k=case: r["case"] == k)
        assert np.all(s <= first + 1e-9)
        assert [a for _, a in c["safe_wind"]["at_q"]] == pytest.approx(list(s), rel=1e-11)
        assert c["safe_wind"]["best_on_grid"]["u"] == pytest.approx(s.max(), rel=1e-11)
    q0, u0 = fold_curve(out, "eta7_0")
    (fold,) = cycles["q1022_eta7_0"]["folds"]
    assert float(np.interp(1.022, q0, u0)) == pytest.approx(fold, abs=0.05)
    assert fold_curve(out, "preset")[0][0] > 1.022 and cycles["q1022"]["folds"] == []


def test_stability_map_hopf_curves_are_boundaries(out):
    """Every 10th Hopf-curve point of map_curves.csv has max Re lambda = 0 (abs 1e-9)."""
    t = [r for r in rows(out / "map_curves.csv") if r["curve"] == "hopf"]
    assert {r["case"] for r in t} == set(MAP_CASES)
    for r in t[::10]:
        pq = dataclasses.replace(MAP_CASES[r["case"]], q=float(r[Q_H]))
        assert growth_rate(pq, float(r[U_H])).sigma == pytest.approx(0.0, abs=1e-9)


#: The quick map's fold curves against the default map's (36 Q, 2 end bisections): U within
#: FOLD_U_TOL at the default grid's Q, ends within FOLD_Q_TOL in Q (the default's own end
#: resolution, a quarter of its step). Measured: 0.09 and 2.4e-4 (eta7 = 0).
FOLD_U_TOL = 0.15
FOLD_Q_TOL = 3e-4


@pytest.mark.parametrize("case", sorted(MAP_CASES))
def test_quick_map_fold_curves_match_the_default_grid(out, case):
    """The quick map's fold curve, interpolated at (every other) Q of the default map's
    grid inside it, is the fold computed there with the map's continuation (within
    FOLD_U_TOL); FOLD_Q_TOL beyond each end that is inside the Q range, no fold continues
    the curve, and FOLD_Q_TOL inside it one does."""
    p = MAP_CASES[case]
    q, u = fold_curve(out, case)
    grid = np.array(map_q_grid(hopf_curves(p), 36))
    inner = grid[(grid > q[0]) & (grid < q[-1])][::3]
    assert inner.size >= 2

    def folds(qq):
        return np.array([f.u for f in branch_set(dataclasses.replace(p, q=float(qq)),
                                                 u_range=(0.0, 12.0)).folds()])

    for qq in inner:
        f = folds(qq)
        assert f.size, f"no fold at Q = {qq}"
        assert np.min(np.abs(f - np.interp(qq, q, u))) <= FOLD_U_TOL
    near = FOLD_DU + FOLD_SLOPE * FOLD_Q_TOL
    assert q[0] - FOLD_Q_TOL > 0.98
    outside, inside = folds(q[0] - FOLD_Q_TOL), folds(q[0] + FOLD_Q_TOL)
    assert not np.any(np.abs(outside - u[0]) <= near), outside
    assert np.any(np.abs(inside - u[0]) <= near), inside
