"""Layering: what importing the pure core loads, checked in a fresh interpreter."""

from __future__ import annotations

from .fresh import run_fresh

# First seesaw_ros.compare alone (no matplotlib until a plot is drawn), then every module of
# every core package (a package's names may load their modules lazily): none loads rclpy, a
# node shell or a CLI module.
CHECK = """
import importlib, pkgutil, sys
import seesaw_ros.compare
assert not [m for m in sys.modules if m.split(".")[0] == "matplotlib"], "compare loads matplotlib"
import seesaw_ros.analysis, seesaw_ros.bag, seesaw_ros.model, seesaw_ros.report.figures
import seesaw_ros.theory, seesaw_ros.wind
for pkg in (seesaw_ros.analysis, seesaw_ros.bag, seesaw_ros.model, seesaw_ros.theory,
            seesaw_ros.wind, seesaw_ros.compare):
    for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
        importlib.import_module(info.name)
    for name in getattr(pkg, "__all__", ()):
        getattr(pkg, name)
shells = ("seesaw_ros.nodes", "seesaw_ros.cli")
loaded = sorted(m for m in sys.modules if m.split(".")[0] == "rclpy" or m.startswith(shells))
assert not loaded, loaded
print("ok")
"""


def test_core_imports_no_rclpy_cli_or_eager_matplotlib() -> None:
    assert run_fresh(CHECK) == "ok"
