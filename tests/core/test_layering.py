"""Layering: what importing the pure core loads, checked in a fresh interpreter."""

from __future__ import annotations

import subprocess
import sys

# First seesaw_ros.compare alone (no matplotlib until a plot is drawn), then every core
# package: none loads rclpy, a node shell or a CLI module.
CHECK = """
import sys
import seesaw_ros.compare
assert not [m for m in sys.modules if m.split(".")[0] == "matplotlib"], "compare loads matplotlib"
import seesaw_ros.analysis, seesaw_ros.bag, seesaw_ros.model, seesaw_ros.report.figures
import seesaw_ros.theory, seesaw_ros.wind
shells = ("seesaw_ros.nodes", "seesaw_ros.cli")
loaded = sorted(m for m in sys.modules if m.split(".")[0] == "rclpy" or m.startswith(shells))
assert not loaded, loaded
print("ok")
"""


def test_core_imports_no_rclpy_cli_or_eager_matplotlib() -> None:
    result = subprocess.run(
        [sys.executable, "-c", CHECK], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0 and result.stdout.strip() == "ok", result.stderr
