"""csv paths of wind commands: confined to csv_dir, and no file text in any rejection."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from seesaw_ros.errors import WindSpecError
from seesaw_ros.wind.commands import parse_command
from seesaw_ros.wind.profiles import confined_path

GOOD = "t,U\n0,0.5\n100,0.5\n"


def csv_command(path: str) -> str:
    return json.dumps({"action": "start", "profile": {"type": "csv", "path": path}})


@pytest.fixture
def layout(tmp_path: Path) -> tuple[Path, Path]:
    """csv_dir with a good file and a subdirectory; a secret file beside csv_dir."""
    allowed = tmp_path / "allowed"
    (allowed / "sub").mkdir(parents=True)
    (allowed / "w.csv").write_text(GOOD)
    (allowed / "sub" / "v.csv").write_text(GOOD)
    secret = tmp_path / "secret.txt"
    secret.write_text("root:SECRET-HASH:19000:0:99999:7:::\n")
    (allowed / "link.csv").symlink_to(secret)
    (allowed / "up").symlink_to(tmp_path)
    return allowed, secret


@pytest.mark.parametrize("path", ["w.csv", "sub/v.csv", "./sub/../w.csv", "{allowed}/w.csv"])
def test_paths_inside_csv_dir_are_read(layout: tuple[Path, Path], path: str) -> None:
    """Relative paths resolve against csv_dir; absolute ones inside it are fine too."""
    allowed, _ = layout
    cmd = parse_command(csv_command(path.format(allowed=allowed)), csv_dir=allowed)
    assert cmd.profile.rows == ((0.0, 0.5), (100.0, 0.5))


@pytest.mark.parametrize("path", ["../secret.txt", "{secret}", "link.csv", "up/secret.txt",
                                  "sub/../../secret.txt", "/etc/passwd", "/dev/zero"])
def test_paths_outside_csv_dir_are_refused_unread(layout: tuple[Path, Path], path: str) -> None:
    """``..``, absolute paths and symlinks leading out of csv_dir are refused before reading."""
    allowed, secret = layout
    text = path.format(secret=secret)
    with pytest.raises(WindSpecError) as info:
        parse_command(csv_command(text), csv_dir=allowed)
    message = str(info.value)
    assert message == (f"wind command: profile.path {text!r} is outside the csv directory "
                       f"{str(allowed.resolve())!r}; put the file there (wind node parameter "
                       "csv_dir)")
    assert "SECRET" not in message


@pytest.mark.parametrize(("text", "problem"), [
    ("root:x:0:0,SECRET-HASH\n", "line 1: header must name columns t and U"),
    ("root:SECRET-HASH:19000:0:99999:7:::\n", "line 1: expected 2 columns t,U, got 1"),
    ("t,U\n0,1\nSECRET,x\n", "line 3: not a pair of numbers t,U"),
    ("t,U\n0,1\nSECRET,1,2\n", "line 3: expected 2 columns t,U, got 3"),
    ("t,U\n0,1\n\n# SECRET\nSECRET\n", "line 5: expected 2 columns t,U, got 1"),
])
def test_rejections_quote_no_file_text(tmp_path: Path, text: str, problem: str) -> None:
    """A file that is not a csv profile is rejected by line number and problem only."""
    (tmp_path / "f.csv").write_text(text)
    with pytest.raises(WindSpecError) as info:
        parse_command(csv_command("f.csv"), csv_dir=tmp_path)
    assert str(info.value).endswith(f"{tmp_path.resolve() / 'f.csv'} {problem}")
    assert "SECRET" not in str(info.value)


def test_confined_path_resolves_before_checking(tmp_path: Path) -> None:
    """The returned path is the resolved one, so the file read is the file checked."""
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "w.csv").write_text(GOOD)
    os.symlink(tmp_path / "a" / "w.csv", tmp_path / "a" / "l.csv")
    assert confined_path("l.csv", tmp_path / "a") == (tmp_path / "a" / "w.csv").resolve()
