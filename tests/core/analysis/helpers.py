"""Exact comparison of analysis records."""

from __future__ import annotations

import struct
from collections.abc import Sequence

import dataclasses
from collections.abc import Callable

import numpy as np

from seesaw_ros.model.parameters import ModelParameters
from seesaw_ros.theory.optimum import optimal_tuning


def assert_plain_types(records: Sequence[tuple]) -> None:
    """No record field is a numpy scalar (they would print and compare differently)."""
    for r in records:
        for name, v in zip(r._fields, r):
            assert not isinstance(v, np.generic), f"{type(r).__name__}.{name} is {type(v)}"


def _same(x: object, y: object) -> bool:
    """Bit-for-bit equality through tuples, named tuples and arrays (NaN equals NaN)."""
    if isinstance(x, float) and isinstance(y, float):
        return struct.pack("<d", x) == struct.pack("<d", y)
    if isinstance(x, np.ndarray) and isinstance(y, np.ndarray):
        return x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes()
    if isinstance(x, tuple) and isinstance(y, tuple):
        return (type(x) is type(y) and len(x) == len(y)
                and all(_same(a, b) for a, b in zip(x, y)))
    return type(x) is type(y) and bool(x == y)


def assert_identical(a: Sequence[tuple], b: Sequence[tuple]) -> None:
    """Same record types in the same order, every float equal bit for bit (NaN too), also
    inside nested records and arrays."""
    assert len(a) == len(b), f"{len(a)} records vs {len(b)}"
    for k, (x, y) in enumerate(zip(a, b)):
        assert type(x) is type(y), f"record {k}: {type(x).__name__} vs {type(y).__name__}"
        for name, fx, fy in zip(x._fields, x, y):
            assert _same(fx, fy), f"record {k} {type(x).__name__}.{name}: {fx!r} vs {fy!r}"


def optimum() -> ModelParameters:
    """The paper's parameters at the theory's optimal tuning (Q, beta2)."""
    o = optimal_tuning(ModelParameters())
    return dataclasses.replace(ModelParameters(), q=o.q, beta2=o.beta2)


#: The issue's four onset cases: (parameters, variant) by name, built on demand.
ONSET_CASES: dict[str, Callable[[], tuple[ModelParameters, str]]] = {
    "no_absorber": lambda: (ModelParameters(), "no_absorber"),
    "q1": lambda: (ModelParameters(q=1.0), "full"),
    "q1022": lambda: (ModelParameters(q=1.022), "full"),
    "optimum": lambda: (optimum(), "full")}
