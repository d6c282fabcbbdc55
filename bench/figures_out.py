"""What the benchmarks share: timing a call, and printing the figures (one aligned line
each, then the whole as JSON)."""

from __future__ import annotations

import json
import time


def timed(fn, *args, **kwargs):
    """``(fn(*args, **kwargs), wall seconds, CPU seconds)``."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0, time.process_time() - c0


def print_figures(out: dict) -> None:
    """Print ``name  value`` lines (floats to 6 significant digits) and one JSON line."""
    width = max(map(len, out))
    for k, v in out.items():
        print(f"{k:<{width}}  {v:.6g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    print(json.dumps(out))
