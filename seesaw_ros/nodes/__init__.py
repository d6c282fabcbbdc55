"""ROS 2 shells: one thin node class per process; the only place rclpy is imported."""
