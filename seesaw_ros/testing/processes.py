"""Processes from /proc (Linux): a process's children, for tests and benchmarks."""

from __future__ import annotations

import os


def child_pids(pid: int) -> list[int]:
    """The PIDs whose parent is ``pid`` (zombies included), in ascending order."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="ascii") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue  # gone meanwhile
        if ppid == pid:
            out.append(int(entry))
    return sorted(out)
