"""Package metadata, for pip and for colcon (ament_python), as in the ros2/examples packages.

colcon reads the arguments of ``setup()`` with ``ast.literal_eval``, so every value here is a
plain literal (``python_requires`` a string, not a specifier object).
"""

from pathlib import Path

from setuptools import find_packages, setup

package_name = "seesaw_ros"
here = Path(__file__).resolve().parent

setup(
    name=package_name,
    version="0.1.0",
    description=(
        "ROS 2 virtual test rig for a galloping seesaw oscillator with a tuned dynamic"
        " absorber (Lumbantobing 2003)"
    ),
    long_description=(here / "README.md").read_text(encoding="utf-8"),
    long_description_content_type="text/markdown",
    maintainer="seesaw_ros developers",
    maintainer_email="dev@seesaw.local",
    license="Apache-2.0",
    python_requires=">=3.10,<3.14",
    packages=find_packages(include=[package_name, package_name + ".*"]),
    package_data={
        package_name: [
            "experiments/*.yaml",
            "experiments/studies/*.yaml",
            "fastdds_profile.xml",
            "foxglove_layout.json",
            "fastdds_profile_network.xml",
            "py.typed",
        ],
    },
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    zip_safe=False,
    install_requires=[
        "numpy>=1.24",
        "scipy>=1.10",
        "numba>=0.59",
        "rosbags>=0.10",
        "pyyaml>=6",
        "matplotlib>=3.7",
        "zstandard>=0.21",
        # MCAP files are written and scanned with it; 1.x: bag/mcap_stream.py extends its Writer.
        "mcap>=1.1,<2",
    ],
    extras_require={
        # PyPI builds of ROS 2; leave out when a system ROS 2 is sourced.
        "ros": [
            "ros-rclpy",
            "ros-rmw-fastrtps-cpp",
            "ros-std-msgs",
            "ros-sensor-msgs",
            "ros-rosgraph-msgs",
            "ros-diagnostic-msgs",
            "ros-std-srvs",
        ],
        # The same interfaces as the Jazzy (LTS) wheels, for `make test-jazzy`; install instead
        # of `ros`, in a venv of its own.
        "jazzy": [
            "ros-jazzy-rclpy",
            "ros-jazzy-rmw-fastrtps-cpp",
            "ros-jazzy-std-msgs",
            "ros-jazzy-sensor-msgs",
            "ros-jazzy-rosgraph-msgs",
            "ros-jazzy-diagnostic-msgs",
            "ros-jazzy-std-srvs",
        ],
        # The live view: Foxglove WebSocket server (`up --foxglove`) and terminal plots (`watch`).
        "live": ["foxglove-sdk>=0.30", "plotext>=5.2,<6"],
        "test": [
            "pytest>=7",
            "pytest-xdist>=3",
            "foxglove-sdk>=0.30",
            "plotext>=5.2,<6",
            "websockets>=12",
            "mcap-ros2-support>=0.5",
            "zstandard",
        ],
        "bench": ["pyinstrument"],
        # colcon and ament's package tools from PyPI: the colcon build test needs them.
        "colcon": [
            "colcon-common-extensions>=0.3",
            "ros-ament-package>=0.17",
        ],
        # Code-health gates (`make lint`); pinned so that CI and every developer agree.
        "dev": [
            "ruff==0.17.5",
            "mypy==2.4.1",
            "types-PyYAML==6.0.12.20261206",
        ],
    },
    entry_points={
        "console_scripts": [
            "seesaw-rig = seesaw_ros.cli:main",
            "seesaw-simulator = seesaw_ros.nodes.simulator:main",
            "seesaw-wind = seesaw_ros.nodes.wind:main",
            "seesaw-analysis = seesaw_ros.nodes.analysis:main",
            "seesaw-recorder = seesaw_ros.nodes.recorder:main",
            "seesaw-replay = seesaw_ros.nodes.replay:main",
            "seesaw-live-view = seesaw_ros.nodes.live_view:main",
        ],
    },
)
