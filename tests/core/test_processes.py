"""The /proc helper the live tests and benchmarks find child processes with."""

from __future__ import annotations

import os
import subprocess
import sys

from seesaw_ros.testing.processes import child_pids


def test_child_pids_lists_this_process_s_children_and_no_others() -> None:
    kid = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        assert kid.pid in child_pids(os.getpid())
        assert kid.pid not in child_pids(kid.pid) and child_pids(kid.pid) == []
    finally:
        kid.kill()
        kid.wait()
    assert kid.pid not in child_pids(os.getpid())
