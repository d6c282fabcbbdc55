"""The run directory's lock: a second run into the same directory is refused at once."""

from __future__ import annotations

import os

import pytest

from seesaw_ros.experiments.runner import LOCK_FILE, RunDirectoryInUse, locked_run_directory


def test_a_locked_run_directory_names_the_pid_that_holds_it(tmp_path):
    with locked_run_directory(tmp_path):
        assert (tmp_path / LOCK_FILE).read_text() == f"{os.getpid()}\n"
        with pytest.raises(RunDirectoryInUse,
                           match=f"{tmp_path} is in use by PID {os.getpid()} .*another --out"):
            with locked_run_directory(tmp_path):
                pass
    assert not (tmp_path / LOCK_FILE).exists()
    with locked_run_directory(tmp_path):
        pass


def test_a_stale_lock_file_of_a_dead_run_does_not_block(tmp_path):
    """The flock, not the file, is the lock: a file left by a killed run is taken over."""
    (tmp_path / LOCK_FILE).write_text("999999\n")
    with locked_run_directory(tmp_path):
        assert (tmp_path / LOCK_FILE).read_text() == f"{os.getpid()}\n"
