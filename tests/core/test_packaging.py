"""The package builds with colcon as a ROS 2 (ament_python) package, plain and symlinked.

A scratch workspace gets a copy of the package's sources (the repository itself is never
written to); colcon comes from the ``colcon`` extra (``colcon-common-extensions``,
``ros-ament-package``), which ``make test`` installs.
"""

from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

import seesaw_ros

REPO = Path(__file__).resolve().parents[2]
PACKAGE_FILES = ("setup.py", "setup.cfg", "package.xml", "pyproject.toml", "README.md")
EXECUTABLES = (
    "seesaw-rig",
    "seesaw-simulator",
    "seesaw-wind",
    "seesaw-analysis",
    "seesaw-recorder",
    "seesaw-replay",
    "seesaw-live-view",
)
# rosdep key in package.xml for each run-time requirement in setup.py.
ROSDEP_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "numba": "python3-numba",
    "rosbags": "python3-rosbags-pip",
    "pyyaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "zstandard": "python3-zstandard",
    "mcap": "python3-mcap-pip",
}


def _setup_kwargs() -> dict[str, object]:
    """The literal keyword arguments of setup() in setup.py, as colcon reads them."""
    tree = ast.parse((REPO / "setup.py").read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "setup":
            kwargs = {}
            for keyword in node.keywords:
                try:
                    kwargs[str(keyword.arg)] = ast.literal_eval(keyword.value)
                except ValueError:
                    continue
            return kwargs
    raise AssertionError("setup.py has no setup() call")


def test_versions_and_dependencies_agree() -> None:
    kwargs = _setup_kwargs()
    manifest = ET.parse(REPO / "package.xml").getroot()
    assert kwargs["version"] == manifest.findtext("version") == seesaw_ros.__version__
    assert kwargs["license"] == manifest.findtext("license") == "Apache-2.0"
    assert isinstance(kwargs["python_requires"], str)
    exec_depends = {element.text for element in manifest.iter("exec_depend")}
    install_requires = kwargs["install_requires"]
    assert isinstance(install_requires, list)
    names = {re.split(r"[<>=!~ \[;]", requirement)[0].lower() for requirement in install_requires}
    assert names == set(ROSDEP_KEYS), "map every run-time requirement to its rosdep key"
    missing = {ROSDEP_KEYS[name] for name in names} - exec_depends
    assert not missing, f"package.xml lacks exec_depend {sorted(missing)}"


def _colcon() -> str:
    colcon = Path(sys.executable).parent / "colcon"
    if not colcon.exists():
        pytest.fail(f"{colcon} not found: install the colcon extra, pip install -e '.[colcon]'")
    return str(colcon)


def _build(workspace: Path, name: str, *extra: str) -> Path:
    """Build the workspace's package into build-NAME/install-NAME and return the prefix."""
    env = dict(os.environ, COLCON_HOME=str(workspace / "colcon-home"))
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    result = subprocess.run(
        [
            _colcon(),
            "--log-base",
            f"log-{name}",
            "build",
            "--packages-select",
            "seesaw_ros",
            "--build-base",
            f"build-{name}",
            "--install-base",
            f"install-{name}",
            "--event-handlers",
            "console_cohesion+",
            *extra,
        ],
        cwd=workspace,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    # colcon-ros installs a missing ament index marker or package.xml itself, with a warning.
    assert "doesn't explicitly install" not in output, output
    return workspace / f"install-{name}"


# What `ros2 run seesaw_ros seesaw-rig` does: the ament index gives the package's prefix, the
# executable is in its lib/seesaw_ros; then which seesaw_ros that environment imports.
RUN_AS_ROS_USER = """
prefix=$("$PYTHON" -c 'import ament_index_python as a; print(a.get_package_prefix("seesaw_ros"))')
"$prefix/lib/seesaw_ros/seesaw-rig" --version
"$prefix/lib/seesaw_ros/seesaw-rig" experiment list
"$PYTHON" -c 'import pathlib, seesaw_ros; print(pathlib.Path(seesaw_ros.__file__).resolve())'
"""


def _run_installed(install: Path, script: str) -> str:
    """Source the install space as a ROS user does and run a shell line there."""
    line = f"set -e\n. {install}/local_setup.sh\n{script}"
    env = dict(os.environ, PYTHON=sys.executable)
    result = subprocess.run(
        ["bash", "-c", line], capture_output=True, text=True, timeout=120, cwd=install, env=env
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def test_colcon_build_plain_and_symlink_install(tmp_path: Path) -> None:
    source = tmp_path / "src" / "seesaw_ros"
    shutil.copytree(
        REPO / "seesaw_ros",
        source / "seesaw_ros",
        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc"),
    )
    shutil.copytree(REPO / "resource", source / "resource")
    for name in PACKAGE_FILES:
        shutil.copy2(REPO / name, source / name)

    for mode, extra in (("plain", ()), ("symlink", ("--symlink-install",))):
        install = _build(tmp_path, mode, *extra)
        prefix = install / "seesaw_ros"
        for executable in EXECUTABLES:
            assert (prefix / "lib" / "seesaw_ros" / executable).is_file(), (mode, executable)
        index = prefix / "share" / "ament_index" / "resource_index" / "packages" / "seesaw_ros"
        assert index.is_file(), mode
        assert (prefix / "share" / "seesaw_ros" / "package.xml").is_file(), mode

        # The installed executable runs the installed code (package data included), not the
        # venv's editable install.
        output = _run_installed(install, RUN_AS_ROS_USER)
        lines = output.strip().splitlines()
        assert lines[0] == f"seesaw_ros {seesaw_ros.__version__}", output
        assert any(line.split()[0] == "restabilization" for line in lines[1:-1] if line), output
        module = Path(lines[-1])
        if mode == "plain":
            assert module.is_relative_to(install), output
        else:  # symlinked: the installed package is the workspace's source itself
            assert module == source / "seesaw_ros" / "__init__.py", output
