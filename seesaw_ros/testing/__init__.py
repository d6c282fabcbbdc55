"""Test and benchmark helpers that need no ROS: namespaced hosts (netns), a netem hub, and
a process's children (processes)."""
