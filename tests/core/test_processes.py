"""The /proc helper the live tests and benchmarks find child processes with."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from seesaw_ros.testing.processes import alive, child_pids, stat_fields


def test_child_pids_lists_this_process_s_children_and_no_others() -> None:
    kid = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        assert kid.pid in child_pids(os.getpid())
        assert kid.pid not in child_pids(kid.pid) and child_pids(kid.pid) == []
    finally:
        kid.kill()
        kid.wait()
    assert kid.pid not in child_pids(os.getpid())


def test_stat_fields_and_alive_see_a_child_then_its_zombie_then_nothing() -> None:
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        fields = stat_fields(proc.pid)
        assert int(fields[1]) == os.getpid() and fields[0] in "RSD"
        assert alive(proc.pid)
        proc.kill()
        deadline = time.monotonic() + 10
        while stat_fields(proc.pid)[0] != "Z" and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not alive(proc.pid)  # a zombie until reaped
    finally:
        proc.kill()
        proc.wait()
    assert not alive(proc.pid)
    with pytest.raises(OSError):
        stat_fields(proc.pid)
