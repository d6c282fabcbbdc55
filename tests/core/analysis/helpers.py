"""Exact comparison of analysis records."""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np


def assert_plain_types(records: Sequence[tuple]) -> None:
    """No record field is a numpy scalar (they would print and compare differently)."""
    for r in records:
        for name, v in zip(r._fields, r):
            assert not isinstance(v, np.generic), f"{type(r).__name__}.{name} is {type(v)}"


def assert_identical(a: Sequence[tuple], b: Sequence[tuple]) -> None:
    """Same record types in the same order, every float equal bit for bit (NaN too)."""
    assert len(a) == len(b), f"{len(a)} records vs {len(b)}"
    for k, (x, y) in enumerate(zip(a, b)):
        assert type(x) is type(y), f"record {k}: {type(x).__name__} vs {type(y).__name__}"
        for name, fx, fy in zip(x._fields, x, y):
            if isinstance(fx, float):
                same = struct.pack("<d", fx) == struct.pack("<d", fy)
            else:
                same = fx == fy
            assert same, f"record {k} {type(x).__name__}.{name}: {fx!r} vs {fy!r}"
