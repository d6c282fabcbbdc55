"""compare on core-simulated rig bags: recomputed analysis, tables, verdicts, outputs.

References are independent of the comparison code: the paper's boundaries U1..U3 =
4.048, 5.953, 8.507 (Q = 1.022, beta2 = 0.028), U = 1 without absorber, the asymptotic
critical wind 1 + beta2 eta3 / (beta1 D0) written out here, and the recorded analysis
topics computed by the one-block offline analyzer.
"""

from __future__ import annotations

import json
import struct
import time
from pathlib import Path

import pytest

from seesaw_ros.cli import main
from seesaw_ros.compare import Tolerances, compare_bags, compare_run, load_run
from seesaw_ros.errors import BagError, TheoryError
from tests.core.compare.bags import no_absorber_bag, q1022_bag

PAPER_U = (4.048, 5.953, 8.507)


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bags")
    return {"noabs": no_absorber_bag(root / "noabs", with_analysis=True),
            "q1022": q1022_bag(root / "q1022", with_analysis=True)}


@pytest.fixture(scope="module")
def q1022(bags: dict[str, Path], tmp_path_factory: pytest.TempPathFactory) -> dict:
    t = time.perf_counter()
    doc = compare_bags([bags["q1022"]], out_dir=tmp_path_factory.mktemp("out") / "q")
    print(f"compare wall time, Q = 1.022 bag: {time.perf_counter() - t:.2f} s")
    return doc


def test_recomputed_analysis_equals_recorded_topics(bags: dict[str, Path]) -> None:
    """The block-by-block recomputation equals the recorded payloads exactly (rtol 1e-12)."""
    for path in bags.values():
        run = load_run(path)
        assert [x.topic for x in run.cross_checks] == ["/analysis/events", "/analysis/plateaus"]
        assert all(x.ok and x.recorded == x.recomputed > 0 for x in run.cross_checks)
        assert run.end_markers == 1 and run.runs == 1


def test_cross_check_reports_a_changed_recorded_value(tmp_path: Path) -> None:
    """A recorded plateau amplitude 1 % off is reported as a mismatch naming the field."""
    run = load_run(no_absorber_bag(tmp_path / "bag", with_analysis=True, tamper=True))
    plateaus = next(x for x in run.cross_checks if x.topic == "/analysis/plateaus")
    assert not plateaus.ok
    assert len(plateaus.mismatches) == 1 and "amplitude recorded" in plateaus.mismatches[0]


def test_no_absorber_onset_and_both_theories_agree(bags: dict[str, Path], tmp_path: Path
                                                   ) -> None:
    """Onset within 0.05 of U = 1; A0 within 2 % on every saturated plateau; both agree."""
    doc = compare_bags([bags["noabs"]], out_dir=tmp_path)
    onsets = [o for o in doc["onsets"] if o["kind"] == "onset"]
    assert onsets and all(abs(o["u"] - 1.0) <= 0.05 for o in onsets)
    sat = [p for p in doc["plateaus"] if p["regime"] == "saturated"]
    assert len(sat) >= 3
    for p in sat:
        assert p["amplitude_compared"]
        assert abs(p["amplitude"] / p["amplitude_theory"] - 1.0) <= 0.02
    assert doc["verdict"]["linear"]["status"] == "agrees"
    assert doc["verdict"]["asymptotic"]["status"] == "agrees"
    assert doc["theory"]["asymptotic_critical_u"]["noabs"] == 1.0


def test_q1022_boundaries_match_the_paper(q1022: dict) -> None:
    """Up-leg boundaries within 0.1 of the paper's 4.048, 5.953, 8.507, in that order
    and of kind onset, restabilization, onset (interpolated rates, not collapses)."""
    up = sorted((o for o in q1022["onsets"] if o["direction"] == "up"), key=lambda o: o["u"])
    assert [o["kind"] for o in up] == ["onset", "restabilization", "onset"]
    assert all(o["method"] == "plateau_sigma_interp" for o in up)
    for o, ref in zip(up, PAPER_U):
        assert abs(o["u"] - ref) <= 0.1
        assert abs(o["linear_u"] - ref) <= 5e-4
    theory_u = [b["u"] for b in q1022["theory"]["boundaries"]]
    assert theory_u == pytest.approx(PAPER_U, abs=5e-4)


def test_q1022_verdicts_linear_agrees_asymptotic_fails(q1022: dict) -> None:
    """Linear theory agrees; the asymptotic one is said to fail with its numbers: onset
    at 1 + beta2 eta3 / (beta1 D0) = 3.60 vs the measured 4.05, and a re-stabilization
    it does not have."""
    beta1, beta2, eta3, q = 1.285, 0.028, 0.33, 1.022
    uc = 1 + beta2 * eta3 / (beta1 * ((q * q - 1) ** 2 + beta2 ** 2))
    assert uc == pytest.approx(3.6026, abs=1e-4)
    lin, asym = q1022["verdict"]["linear"], q1022["verdict"]["asymptotic"]
    assert lin["status"] == "agrees"
    assert asym["status"] == "disagrees"
    text = " ".join([asym["summary"], *asym["details"]])
    assert f"predicts onset at U={uc:.4f}" in text
    assert "loses stability at U=4.05" in text and "linear theory 4.0480" in text
    assert "re-stabilizes at U=5.94" in text and "no re-stabilization" in text
    assert "saturated amplitudes differ from A(U) (3.43)" in text


def test_q1022_growth_rates_against_linear_theory(q1022: dict) -> None:
    """Every linear-plateau rate is within 10 % or 1e-5 /tau of max Re(lambda)."""
    rows = q1022["growth_rates"]
    assert len(rows) >= 40
    for r in rows:
        assert abs(r["sigma"] - r["linear"]) <= max(0.1 * abs(r["linear"]), 1e-5)
        assert r["agrees_linear"]


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


def test_outputs_pngs_report_and_json(bags: dict[str, Path], tmp_path: Path) -> None:
    """Two bags on one set of figures; valid PNGs > 300 px and > 10 kB; report links them;
    compare.json equals the returned document and has no NaN."""
    out = tmp_path / "both"
    stages: list[str] = []
    doc = compare_bags([bags["noabs"], bags["q1022"]], out_dir=out, progress=stages.append,
                       formats=("png", "pdf", "svg"))
    assert stages == ["reading noabs", "reading q1022", "comparing noabs", "comparing q1022",
                      "plots", "report"]
    for name in ("amplitude_vs_u", "growth_rate_vs_u", "boundaries"):
        assert (out / f"{name}.pdf").read_bytes().startswith(b"%PDF")
        assert b"<svg" in (out / f"{name}.svg").read_bytes()[:500]
    assert [b["name"] for b in doc["bags"]] == ["noabs", "q1022"]
    for name in ("amplitude", "growth_rate", "boundaries"):
        path = Path(doc["plots"][name])
        w, h = _png_size(path)
        assert w > 300 and h > 300 and path.stat().st_size > 10_000
    report = Path(doc["report"]).read_text(encoding="utf-8")
    for name in ("amplitude_vs_u.png", "growth_rate_vs_u.png", "boundaries.png"):
        assert f"]({name})" in report
    assert "## noabs" in report and "## q1022" in report and "**asymptotic: disagrees**" in report
    stored = json.loads((out / "compare.json").read_text(encoding="utf-8"))
    assert stored == json.loads(json.dumps(doc))
    assert doc["verdict"]["asymptotic"]["status"] == "disagrees"


def test_cli_json_and_default_out(bags: dict[str, Path], tmp_path: Path,
                                  monkeypatch: pytest.MonkeyPatch,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    """--json prints the document; the default output directory is ./compare-<bag>."""
    monkeypatch.chdir(tmp_path)
    assert main(["compare", str(bags["noabs"]), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert Path(doc["report"]) == Path("compare-noabs/report.md")
    assert (tmp_path / "compare-noabs" / "compare.json").exists()


def test_cli_bad_bag_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A missing bag is a usage error naming the path."""
    assert main(["compare", str(tmp_path / "nope"), "--out", str(tmp_path / "o")]) == 2
    assert "nope: bag does not exist" in capsys.readouterr().err


def test_bag_without_params_metadata_is_refused(tmp_path: Path) -> None:
    """A bag not recorded by the rig (no seesaw/params) gives a BagError naming the key."""
    from seesaw_ros.bag import BagWriter, serialize
    from seesaw_ros.bag.typestore import typestore

    with BagWriter(tmp_path / "b", fsync_every_s=None) as w:
        h = w.add_topic("/chatter", "std_msgs/msg/String")
        w.write(h, 1, serialize(typestore().types["std_msgs/msg/String"](data="x"),
                                "std_msgs/msg/String"))
    with pytest.raises(BagError, match="'seesaw/params' is missing"):
        load_run(tmp_path / "b")


def test_tolerances_are_validated() -> None:
    """A non-positive tolerance is a TheoryError naming it."""
    with pytest.raises(TheoryError, match="'boundary_u'"):
        Tolerances(boundary_u=0.0)
    assert Tolerances().sigma_ok(1.05e-4, 1e-4) and not Tolerances().sigma_ok(1.2e-4, 1e-4)
    assert Tolerances().sigma_ok(5e-6, 0.0)


def test_tight_boundary_tolerance_turns_linear_verdict(bags: dict[str, Path]) -> None:
    """With a 1e-4 tolerance in U, the 0.009 offset at the re-stabilization fails and the
    verdict names it."""
    c = compare_run(load_run(bags["q1022"]), tolerances=Tolerances(boundary_u=1e-4))
    v = c.verdicts["linear"]
    assert v.status == "disagrees"
    assert any("restabilization on the up leg at U=5.94" in d for d in v.details)
