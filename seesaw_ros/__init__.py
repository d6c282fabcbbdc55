"""seesaw_ros: a ROS 2 virtual test rig for a galloping seesaw oscillator with a dynamic absorber.

The pure core (``model``, ``theory``, ``wind``, ``analysis``, ``bag``) never imports rclpy;
the ROS 2 shells live in ``seesaw_ros.nodes``.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
