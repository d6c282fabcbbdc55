"""Bag I/O on rosbags: crash-safe recording, recovery, reading, export and info."""
