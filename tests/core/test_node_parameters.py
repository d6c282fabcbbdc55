"""Node parameter names, aliases, types and ranges: one table for nodes, CLI and files."""

from __future__ import annotations

import math

import pytest

from seesaw_ros.analysis.settings import AnalysisSettings
from seesaw_ros.errors import ParameterError
from seesaw_ros.model.parameters import BOUNDS, ModelParameters, resolve
from seesaw_ros.node_parameters import (
    NODE_PARAMETERS, TYPES, coerce, convert, node_values, resolve_name, specs, unknown_names,
)


def test_every_parameter_is_described_typed_and_its_default_is_valid():
    """Each spec has a description and a known type, and its default passes its own check."""
    for node, table in NODE_PARAMETERS.items():
        assert len({s.name for s in table}) == len(table), node
        for spec in table:
            assert spec.description and spec.type in TYPES, spec
            if spec.default is not None and spec.validate is None:
                assert convert(spec, spec.default) == spec.default, spec
    # The analysis node: its AnalysisSettings, plus the switch of the modal identification.
    assert ({s.name for s in NODE_PARAMETERS["analysis"]}
            == {*AnalysisSettings().to_dict(), "identification"})


def test_model_ranges_come_from_the_model_and_agree_with_it():
    """The simulator's model ranges are the model's: a value at an open bound fails both."""
    sim = specs("simulator")
    for name, bound in BOUNDS.items():
        spec = sim[name]
        assert (spec.low, spec.high, spec.low_open) == (bound.low, bound.high, bound.low_open)
        if bound.low_open:
            with pytest.raises(ParameterError, match=f"'{name}' = 0.0 is out of range"):
                convert(spec, 0)
            with pytest.raises(ParameterError, match=f"'{name}' = 0.0 is out of range"):
                ModelParameters().replace(**{name: 0.0})


@pytest.mark.parametrize(("alias", "name"), [
    ("Q", "q"), ("q", "q"), ("β2", "beta2"), ("η3", "eta3"), ("epsilon", "eps"), ("ε", "eps"),
    ("c3_tilde", "c3"), ("c̃3", "c3"), ("c1", "c1"),
])
def test_aliases_name_the_same_parameter_in_every_front_end(alias, name):
    """Q, q, the Greek symbols and c~3 resolve alike for nodes, up --set and theory."""
    assert resolve_name("simulator", alias) == name
    value = "-2.5" if name in ("c1", "c3") else "0.5"
    for sep in ("=", ":="):
        assert resolve(overrides=[f"{alias}{sep}{value}"]) == resolve(
            overrides=[f"{name}={value}"])


def test_unknown_names_are_refused_with_the_closest_ones():
    """A misspelt name fails before anything runs, naming the close matches."""
    with pytest.raises(ParameterError, match=r"unknown parameter 'beta_2' of the simulator "
                                             r"node \(did you mean 'beta2'"):
        node_values("simulator", {"beta_2": "0.1"})
    with pytest.raises(ParameterError, match=r"'lookahead_min' .*it is a parameter of the wind"):
        node_values("simulator", {"lookahead_min": 3})
    with pytest.raises(ParameterError, match=r"'Amplitude_on' .*did you mean 'amplitude_on'"):
        node_values("analysis", {"Amplitude_on": 0.1})
    with pytest.raises(ParameterError, match="'q' is already set by 'Q'"):
        node_values("simulator", {"Q": 1.1, "q": 1.2})
    assert unknown_names(["q", "Q", "use_sim_time", "output", "qos_overrides./x.depth",
                          "colour"]) == ["colour"]


def test_integers_and_text_become_the_declared_type():
    """500 and '500' for a double are 500.0; '4096' and 4096.0 for an integer are 4096."""
    sim = specs("simulator")
    for raw in (500, "500", 500.0):
        value = convert(sim["real_time_factor"], raw)
        assert value == 500.0 and type(value) is float
    for raw in ("4096", 4096.0, 4096):
        value = convert(sim["batch_size"], raw)
        assert value == 4096 and type(value) is int
    assert coerce(sim["cn"], [-3, 5]) == [-3.0, 5.0]
    assert coerce(specs("recorder")["overwrite"], "true") is True
    assert coerce(specs("replay")["topics"], "state,/clock") == ["state", "/clock"]
    got = node_values("simulator", {"Q": "1.3", "real_time_factor": 500, "c3": "4"})
    assert got == {"q": 1.3, "real_time_factor": 500.0, "cn": [-3.0, 4.0]}


@pytest.mark.parametrize(("node", "name", "value", "match"), [
    ("simulator", "batch_size", 1.5, r"'batch_size' = 1.5 is not an integer >= 1"),
    ("simulator", "batch_size", 0, r"'batch_size' = 0 is out of range \(allowed: an integer >= 1"),
    ("simulator", "real_time_factor", -1, r"'real_time_factor' = -1.0 is out of range"),
    ("simulator", "real_time_factor", math.inf, r"'real_time_factor' must be finite"),
    ("simulator", "kick_size", "abc", r"'kick_size' = 'abc' is not a finite number"),
    ("simulator", "variant", "ful", r"'variant' = 'ful' is not one of .*did you mean 'full'"),
    ("simulator", "joint_state_rate", 0, r"'joint_state_rate' = 0.0 is out of range"),
    ("simulator", "initial", "psi=x", r"state component 'psi' needs a number"),
    ("simulator", "cn", [-3, math.nan], r"'cn\[3\]' must be finite"),
    ("simulator", "Q", -1, r"'q' = -1.0 is out of range \(allowed: Q > 0\)"),
    ("wind", "lookahead_min", 0, r"'lookahead_min' = 0.0 is out of range"),
    ("analysis", "persist_cycles", 0, r"'persist_cycles' = 0 is out of range"),
    ("recorder", "storage", "mcpa", r"did you mean 'mcap'"),
    ("recorder", "version", 7, r"'version' = 7 is out of range"),
    ("replay", "rate", -2.0, r"'rate' = -2.0 is out of range"),
    ("replay", "loop", 1, r"'loop' = 1 is not true or false"),
])
def test_bad_values_name_the_parameter_the_value_and_what_is_allowed(node, name, value, match):
    """Every bad value raises ParameterError naming it; nothing is clamped."""
    with pytest.raises(ParameterError, match=match):
        node_values(node, {name: value})


def test_the_parameter_page_is_generated_from_the_table():
    """msgs_docs/parameters.md is current (regenerate: python -m seesaw_ros.node_parameters)."""
    from pathlib import Path

    from seesaw_ros.node_parameters import markdown

    page = Path(__file__).resolve().parents[2] / "msgs_docs" / "parameters.md"
    assert page.read_text(encoding="utf-8") == markdown()
