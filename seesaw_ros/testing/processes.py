"""Processes from /proc (Linux): a process's status fields and children, for tests and
benchmarks."""

from __future__ import annotations

import os


def stat_fields(pid: int) -> list[str]:
    """The fields of ``/proc/<pid>/stat`` after the command name: the state first (index
    0), then the parent's PID (1); user and system CPU ticks at 11 and 12. Cut after the
    last ')', so a command name with spaces or parentheses cannot shift them.

    Raises:
        OSError: the process is gone.
    """
    with open(f"/proc/{pid}/stat", encoding="ascii") as f:
        return f.read().rsplit(")", 1)[1].split()


def alive(pid: int) -> bool:
    """Whether ``pid`` exists and is not a zombie."""
    try:
        return stat_fields(pid)[0] != "Z"
    except OSError:
        return False


def child_pids(pid: int) -> list[int]:
    """The PIDs whose parent is ``pid`` (zombies included), in ascending order."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            ppid = int(stat_fields(int(entry))[1])
        except (OSError, ValueError, IndexError):
            continue  # gone meanwhile
        if ppid == pid:
            out.append(int(entry))
    return sorted(out)
