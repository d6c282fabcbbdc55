"""Parameter records: presets, validation, files and overrides."""

import json
import math

import pytest

from seesaw_ros.errors import ParameterError, ParameterFileError
from seesaw_ros.model.parameters import (
    ModelParameters, from_mapping, load_parameters, preset, resolve,
)


def test_paper_preset_holds_the_paper_values():
    """The paper preset has section 3's values and eta7 = eta1/eta3."""
    p = preset("paper")
    assert (p.eps, p.eta1, p.eta3, p.beta1, p.c1, p.c3, p.beta2, p.q) == (
        1.33e-3, 0.024, 0.33, 1.285, -3.0, 5.867, 0.028, 1.0)
    assert (p.eta2, p.eta4, p.eta5, p.eta6) == (0.0, 0.0, 0.0, 0.0)
    assert p.eta7 == pytest.approx(0.024 / 0.33, rel=1e-15)
    assert "eta2" in preset.__doc__ and "eta7" in preset.__doc__
    assert preset("paper-q1022").q == 1.022


def test_records_are_immutable_and_round_trip():
    """A record is frozen, and to_dict/from_mapping round-trip it exactly."""
    p = preset("paper").replace(Q=1.022, beta2=0.03, cn=[-3.0, 5.867, 0.0, -12.0])
    with pytest.raises(AttributeError):
        p.q = 2.0  # type: ignore[misc]
    assert from_mapping(json.loads(json.dumps(p.to_dict()))) == p
    assert p.cn == (-3.0, 5.867, 0.0, -12.0)


@pytest.mark.parametrize(("key", "value", "match"), [
    ("beta2", -0.1, r"'beta2' = -0.1 is out of range \(allowed: beta2 >= 0\)"),
    ("beta1", 0.0, r"'beta1' = 0.0 is out of range"),
    ("eta1", -1.0, r"'eta1' = -1.0 is out of range .*>= 0"),
    ("eta3", -0.33, r"'eta3' = -0.33 is out of range"),
    ("eps", 0.0, r"'eps' = 0.0 is out of range \(allowed: 0 < eps < 1\)"),
    ("eps", 1.5, r"'eps' = 1.5 is out of range"),
    ("eps", math.nan, r"'eps' must be finite, got nan"),
    ("q", math.inf, r"'q' must be finite"),
    ("Q", -1.0, r"'q' = -1.0 is out of range"),
    ("c1", 3.0, r"'c1' = 3.0 is out of range \(allowed: c1 < 0"),
    ("u_min", 0.0, r"'u_min' = 0.0 is out of range"),
    ("beta2", "abc", r"'beta2' must be a number, got 'abc'"),
    ("colour", 1.0, r"unknown parameter 'colour'"),
])
def test_bad_values_raise_naming_parameter_value_and_range(key, value, match):
    """Every invalid value raises ParameterError naming it; nothing is clamped."""
    with pytest.raises(ParameterError, match=match):
        preset("paper").replace(**{key: value})


def test_even_cn_terms_are_rejected():
    """A C_N with a non-zero even power is rejected; odd power maps are accepted."""
    with pytest.raises(ParameterError, match=r"even term alpha\^2 has coefficient 0.5"):
        ModelParameters(cn={1: -3.0, 2: 0.5, 3: 5.867})
    assert ModelParameters(cn={1: -3.0, 3: 5.867, 7: -1.0}).cn == (-3.0, 5.867, 0.0, -1.0)
    with pytest.raises(ParameterError, match=r"power 0 is not allowed"):
        ModelParameters(cn={0: 1.0, 1: -3.0})


def test_inertia_must_stay_positive_definite():
    """eps*eta3 >= 1 would make the mass matrix singular."""
    with pytest.raises(ParameterError, match=r"eps\*eta3 < 1"):
        ModelParameters(eps=0.5, eta3=2.0)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_files_load_with_preset_base(tmp_path, suffix):
    """YAML and JSON files load, a preset key picks the base."""
    f = tmp_path / f"p{suffix}"
    data = {"preset": "paper", "Q": 1.021, "beta2": 0.029}
    f.write_text(json.dumps(data))  # JSON is valid YAML
    p = load_parameters(f)
    assert (p.q, p.beta2, p.eta1) == (1.021, 0.029, 0.024)


def test_file_errors_name_the_file_and_key(tmp_path):
    """Unknown keys, malformed text and missing files raise ParameterFileError."""
    f = tmp_path / "bad.yaml"
    f.write_text("Q: 1.0\nbeta3: 0.1\n")
    with pytest.raises(ParameterFileError, match=r"bad.yaml.*unknown parameter 'beta3'"):
        load_parameters(f)
    f.write_text("Q: [1.0\n")
    with pytest.raises(ParameterFileError, match=r"not valid yaml"):
        load_parameters(f)
    f.write_text("- 1\n- 2\n")
    with pytest.raises(ParameterFileError, match=r"must hold a mapping"):
        load_parameters(f)
    with pytest.raises(ParameterFileError,
                       match=r"parameter file .*nope.json. cannot be read: No such file"):
        load_parameters(tmp_path / "nope.json")


def test_resolve_applies_preset_file_then_overrides(tmp_path):
    """Overrides win over the file, which wins over the preset."""
    f = tmp_path / "p.yaml"
    f.write_text("Q: 1.05\nbeta2: 0.04\n")
    p = resolve(preset_name="paper", params_file=f, overrides=["beta2=0.028", "cn=-3,5.867,0,-1"])
    assert (p.q, p.beta2, p.cn) == (1.05, 0.028, (-3.0, 5.867, 0.0, -1.0))
    with pytest.raises(ParameterError, match=r"KEY=VALUE"):
        resolve(overrides=["Q1.0"])
    with pytest.raises(ParameterError, match=r"unknown preset 'papr'"):
        resolve(preset_name="papr")
