"""Run code in a fresh interpreter (nothing imported yet) and return what it printed."""

from __future__ import annotations

import subprocess
import sys


def run_fresh(code: str) -> str:
    """stdout of ``python -c code``; a non-zero exit fails with its stderr."""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()
