"""running_distro: ROS_DISTRO first, then the rclpy wheel's name or version."""

from __future__ import annotations

from seesaw_ros.distro import running_distro


def test_ros_distro_variable_wins() -> None:
    wheels = [("ros-jazzy-rclpy", "7.1.6")]
    assert running_distro({"ROS_DISTRO": "Humble "}, wheels) == "humble"
    assert running_distro({"ROS_DISTRO": ""}, wheels) == "jazzy"
    # not a distribution's name: ignored
    assert running_distro({"ROS_DISTRO": "../x"}, wheels) == "jazzy"


def test_wheel_name_then_version() -> None:
    assert running_distro({}, [("numpy", "2.0"), ("ros-jazzy-rclpy", "7.1.6")]) == "jazzy"
    assert running_distro({}, [("ros_kilted_rclpy", "9.1.2")]) == "kilted"
    assert running_distro({}, [("ros-rclpy", "9.1.2")]) == "kilted"
    assert running_distro({}, [("ros-rclpy", "7.1.6")]) == "jazzy"
    assert running_distro({}, [("ros-rclpy", "10.0.1")]) == ""  # rolling: not a release line
    assert running_distro({}, [("rclpy", "9.1.2")]) == ""  # the module itself names nothing
    assert running_distro({}, []) == ""


def test_the_installed_rclpy_wheel_names_one() -> None:
    """The venv's ROS 2 wheels (the ros or jazzy extra) say which distribution they are;
    the name lookups find the one that scanning every installed distribution finds."""
    from seesaw_ros.distro import _installed

    assert running_distro({}) != ""
    assert running_distro({}) == running_distro({}, list(_installed()))
