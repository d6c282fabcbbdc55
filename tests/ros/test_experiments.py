"""Named experiments end to end on the live rig: record, stop, compare; compare == live."""

from __future__ import annotations

import math
import struct
from pathlib import Path

import pytest

from seesaw_ros.experiments import load_experiment
from seesaw_ros.experiments.runner import run_experiment
from seesaw_ros.theory.asymptotic import amplitude_no_absorber
from seesaw_ros.theory.linear import stability_boundaries

pytestmark = pytest.mark.ros

#: Values compared between live analysis and compare (JSON floats round-trip exactly).
REL = 1e-12


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Each experiment run once for the module, lazily."""
    cache: dict[str, dict] = {}

    def get(name: str) -> dict:
        if name not in cache:
            out = tmp_path_factory.mktemp(name)
            cache[name] = run_experiment(load_experiment(name), out_dir=out, timeout=300)
            t = cache[name]["timings"]
            print(f"\n{name}: {cache[name]['wall_seconds']:.1f} s wall end to end ("
                  + ", ".join(f"{k} {v:.1f} s" for k, v in t.items()) + ")")
        return cache[name]

    return get


def _same(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(a, b, rel_tol=REL, abs_tol=0.0) or (a == b)
    return a == b


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    assert data[12:16] == b"IHDR", path
    return struct.unpack(">II", data[16:24])


def test_no_absorber_onset_at_1_and_amplitudes_at_a0(results):
    r = results("no-absorber")
    assert set(r["exit_codes"].values()) == {0}
    onsets = [o for o in r["onsets"] if o["kind"] == "onset" and o["direction"] == "up"]
    assert len(onsets) == 1
    assert abs(onsets[0]["u"] - 1.0) <= 0.05
    params = load_experiment("no-absorber").params
    saturated = [p for p in r["plateaus"] if p["regime"] == "saturated"]
    assert len(saturated) >= 3
    for p in saturated:
        a0 = float(amplitude_no_absorber(params, p["u"]))
        assert abs(p["amplitude"] / a0 - 1.0) <= 0.02, (p["u"], p["amplitude"], a0)


def test_restabilization_finds_the_three_boundaries(results):
    r = results("restabilization")
    assert set(r["exit_codes"].values()) == {0}
    up = [(o["kind"], o["u"]) for o in r["onsets"] if o["direction"] == "up"]
    down = [(o["kind"], o["u"]) for o in r["onsets"] if o["direction"] == "down"]

    def near(found, kind, u):
        return any(k == kind and abs(x - u) <= 0.1 for k, x in found)

    assert near(up, "onset", 4.048), up
    assert near(up, "onset", 8.507), up
    assert near(up, "restabilization", 5.953), up
    # Kinds are named along the leg: falling through 5.953 the trivial state loses stability.
    assert near(down, "onset", 5.953), down
    # Theory in the JSON is the linear theory of the bag's parameters.
    expected = stability_boundaries(load_experiment("restabilization").params, u_max=10.0)
    got = [b["u"] for b in r["theory"]["boundaries"]]
    assert got == pytest.approx([b.u for b in expected], abs=1e-9)


@pytest.mark.parametrize("name", ["no-absorber", "restabilization"])
def test_compare_numbers_equal_the_live_analysis(results, name):
    r = results(name)
    live = r["live"]
    assert all(x["ok"] for x in r["cross_check"]), r["cross_check"]
    assert len(live["plateaus"]) == len(r["plateaus"]) == r["levels"]
    for lp, cp in zip(live["plateaus"], r["plateaus"]):
        for key in ("u", "leg", "regime", "amplitude", "growth_rate", "frequency"):
            assert _same(lp[key], cp[key]), (key, lp, cp)
    live_bounds = [e for e in live["events"] if e["type"] == "boundary"]
    assert len(live_bounds) == len(r["onsets"]) >= 1
    for lb, cb in zip(live_bounds, r["onsets"]):
        for key in ("u", "direction", "kind", "method", "u_lo", "u_hi"):
            assert _same(lb[key], cb[key]), (key, lb, cb)


@pytest.mark.parametrize("name", ["no-absorber", "restabilization"])
def test_report_and_plots_are_written(results, name):
    r = results(name)
    report = Path(r["report"])
    text = report.read_text(encoding="utf-8")
    assert text.startswith("# Recorded runs vs theory")
    assert len(r["plots"]) >= 3
    for path in map(Path, r["plots"].values()):
        width, height = _png_size(path)
        assert width > 300 and height > 300, (path, width, height)
        assert path.stat().st_size > 10_000, path
        assert path.name in text
    assert (Path(r["bag"]) / "metadata.yaml").exists()
