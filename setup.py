"""Build shim for colcon (ament_python): metadata lives in pyproject.toml."""

from setuptools import setup

setup(
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/seesaw_ros"]),
        ("share/seesaw_ros", ["package.xml"]),
    ],
)
