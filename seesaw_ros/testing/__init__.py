"""Test and benchmark helpers that need no ROS: namespaced hosts (netns) and a netem hub."""
