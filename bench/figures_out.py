"""Printing of a benchmark's figures: one aligned line each, then the whole as JSON."""

from __future__ import annotations

import json


def print_figures(out: dict) -> None:
    """Print ``name  value`` lines (floats to 6 significant digits) and one JSON line."""
    width = max(map(len, out))
    for k, v in out.items():
        print(f"{k:<{width}}  {v:.6g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    print(json.dumps(out))
