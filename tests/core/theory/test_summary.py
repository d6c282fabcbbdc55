"""The JSON-ready theory summary and its text form."""

from __future__ import annotations

import json

import pytest

from seesaw_ros.model.parameters import preset
from seesaw_ros.theory.harmonic_balance import harmonic_balance_boundaries
from seesaw_ros.theory.linear import stability_boundaries
from seesaw_ros.theory.summary import format_summary, theory_summary


def test_summary_is_strict_json_with_null_for_infinity():
    """Q = 1.022: three boundaries, (U3, inf) written as [U3, null], strict JSON round-trip."""
    p = preset("paper-q1022")
    d = theory_summary(p, u_max=12.0)
    back = json.loads(json.dumps(d, allow_nan=False))
    assert back == d
    ref = stability_boundaries(p, u_max=12.0)
    assert d["linear"]["boundaries"] == [b.u for b in ref]
    assert d["linear"]["directions"] == [b.direction for b in ref]
    assert d["linear"]["unstable_intervals"] == [[ref[0].u, ref[1].u], [ref[2].u, None]]
    assert d["linear"]["stable_intervals"] == [[0.0, ref[0].u], [ref[1].u, ref[2].u]]
    assert d["harmonic_balance"]["boundaries"] == [
        b.u for b in harmonic_balance_boundaries(p, u_max=12.0)]
    assert d["asymptotic"]["critical_u"] == pytest.approx(
        1 + p.beta2 * p.eta3 / (p.beta1 * ((p.q**2 - 1) ** 2 + p.beta2**2)), rel=1e-15)
    assert "optimum" not in d


def test_summary_with_optimum_and_text():
    """optimum=True adds u, q, beta2, omega; the text names every boundary."""
    d = theory_summary(preset("paper"), optimum=True)
    assert set(d["optimum"]) == {"u", "q", "beta2", "omega"}
    text = format_summary(d)
    for u in d["linear"]["boundaries"]:
        assert f"{u:.4f}" in text
    assert "optimum: U = " in text and "inf" in text


def test_no_absorber_summary():
    """No absorber: one boundary at U = 1 from both routes; asymptotic critical U = 1."""
    d = theory_summary(preset("paper"), u_max=3.0, variant="no_absorber")
    assert d["linear"]["boundaries"] == pytest.approx([1.0], abs=1e-9)
    assert d["harmonic_balance"]["boundaries"] == [1.0]
    assert d["asymptotic"]["critical_u"] == 1.0
    assert d["linear"]["unstable_intervals"][-1][1] is None
