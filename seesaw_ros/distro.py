"""The ROS 2 distribution this process runs, for the bags it records (no rclpy import).

A sourced ROS 2 sets ``ROS_DISTRO``; the PyPI wheels name it in the distribution
(``ros-jazzy-rclpy``) or, unprefixed (``ros-rclpy``), by rclpy's major version.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping
from importlib import metadata

#: rclpy's major version in each distribution's release line (rolling moves on).
RCLPY_MAJOR = {3: "humble", 4: "iron", 7: "jazzy", 9: "kilted"}

_NAME = re.compile(r"^[a-z][a-z0-9_]*$")
_PREFIXED = re.compile(r"^ros[-_]([a-z][a-z0-9]*)[-_]rclpy$")


def _installed() -> Iterable[tuple[str, str]]:
    for dist in metadata.distributions():
        name = dist.name or ""
        if name.lower().replace("_", "-").endswith("rclpy"):
            yield name.lower(), dist.version


def _known_wheel() -> str:
    """The distribution of an installed ``ros-<known distro>-rclpy`` or ``ros-rclpy`` wheel,
    by name lookups (under a millisecond; scanning every installed distribution took 22 ms,
    80 ms in a fresh process, and every node start asks, for its Fast DDS profile)."""
    for name in sorted(set(RCLPY_MAJOR.values())):
        try:
            metadata.version(f"ros-{name}-rclpy")
        except metadata.PackageNotFoundError:
            continue
        return name
    try:
        major = metadata.version("ros-rclpy").split(".", 1)[0]
    except metadata.PackageNotFoundError:
        return ""
    return RCLPY_MAJOR.get(int(major), "") if major.isdigit() else ""


def running_distro(
    environ: Mapping[str, str] = os.environ,
    packages: Iterable[tuple[str, str]] | None = None,
) -> str:
    """The distribution's name (``jazzy``, ``kilted``, ...), or '' when nothing says.

    Order: ``ROS_DISTRO`` in `environ`; an installed ``ros-<distro>-rclpy`` wheel; the
    version of an installed ``ros-rclpy`` wheel. `packages` ((name, version) pairs)
    replaces the installed distributions.
    """
    named = environ.get("ROS_DISTRO", "").strip().lower()
    if _NAME.match(named):
        return named
    if packages is None:
        known = _known_wheel()
        if known:
            return known
    pairs = list(_installed() if packages is None else packages)
    for name, _ in pairs:
        match = _PREFIXED.match(name.lower())
        if match:
            return match.group(1)
    for name, version in pairs:
        if name.lower().replace("_", "-") == "ros-rclpy":
            major = version.split(".", 1)[0]
            return RCLPY_MAJOR.get(int(major), "") if major.isdigit() else ""
    return ""
