"""A live wind node reads csv files only inside its csv_dir, and never replies with their text."""

from __future__ import annotations

import json

import pytest

from .rig import running_rig

pytestmark = pytest.mark.ros

SECRET = "root:$6$SECRET-HASH:19000:0:99999:7:::\nx,SECRET\n0,SECRET\n"


def test_csv_paths_are_confined_to_csv_dir_and_never_echoed(tmp_path):
    """Outside csv_dir (``..``, absolute, symlink): refused unread; a non-csv file inside it:
    refused by line number; a good file: accepted. No reply holds the files' text."""
    allowed = tmp_path / "allowed"
    allowed.mkdir()
    (allowed / "good.csv").write_text("t,U\n0,0.5\n10,0.5\n")
    (allowed / "notes.txt").write_text(SECRET)
    secret = tmp_path / "shadow"
    secret.write_text(SECRET)
    (allowed / "link.csv").symlink_to(secret)
    root = str(allowed.resolve())
    params = {"wind": {"csv_dir": str(allowed)}}
    with running_rig(tmp_path, nodes=("wind",), parameters=params) as (_, c):
        replies = {}
        for path in ("../shadow", str(secret), "link.csv", "notes.txt", "good.csv"):
            command = {"action": "start", "profile": {"type": "csv", "path": path}}
            replies[path] = c.send(command, timeout=20)
        for path in ("../shadow", str(secret), "link.csv"):
            assert replies[path]["accepted"] is False, replies[path]
            assert replies[path]["reason"] == (
                f"wind command: profile.path {path!r} is outside the csv directory {root!r}; "
                "put the file there (wind node parameter csv_dir)")
        assert replies["notes.txt"]["accepted"] is False
        assert replies["notes.txt"]["reason"] == (
            f"wind command: {root}/notes.txt line 1: expected 2 columns t,U, got 1")
        assert replies["good.csv"]["accepted"] is True, replies["good.csv"]
        assert "SECRET" not in json.dumps(replies)
        assert "SECRET" not in json.dumps(c.status)
