"""``record``, ``replay``/``play`` and ``bag info`` accept the flags of ``ros2 bag``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.bag import bag_info, export_state
from seesaw_ros.cli import build_parser, main
from seesaw_ros.cli.bag import cmd_replay, record_parameters

BAGS = Path(__file__).resolve().parents[3] / "bags"


def _record(tmp_path: Path, *words: str) -> dict[str, object]:
    return record_parameters(build_parser().parse_args(["record", *words]))


def test_record_takes_ros2_bag_flags(tmp_path):
    out = str(tmp_path / "bag")
    short = _record(tmp_path, "-o", out, "-s", "sqlite3", "-e", "wind", "-x", "status$",
                    "-b", "1000000", "-d", "500", "--compression-mode", "message",
                    "--compression-format", "zstd", "--bag-version", "8")
    long = _record(tmp_path, out, "--storage", "sqlite3", "--regex", "wind",
                   "--exclude", "wind/status", "simulator/status", "recorder/status",
                   "--split-max-bytes", "1000000", "--split-max-duration", "500",
                   "--compression", "zstd", "--bag-version", "8")
    assert short == long
    assert short["exclude"] == ["recorder/status", "simulator/status", "wind/status"]
    assert (short["output"], short["storage"], short["version"]) == (out, "sqlite3", 8)
    assert (short["split_max_bytes"], short["split_max_duration"]) == (1000000, 500.0)
    assert short["compression"] == "zstd"
    topics = _record(tmp_path, out, "--exclude-topics", "joint_states")
    assert topics["exclude"] == ["joint_states"] and "compression" not in topics


def test_record_default_output_is_ros2_bag_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    params = _record(tmp_path)
    assert str(params["output"]).startswith("rosbag2_") and params["version"] == 9


def test_play_is_replay_with_short_flags():
    args = build_parser().parse_args(["play", "BAG", "-r", "2.5", "-l", "-m", "state:=s2"])
    assert args.func is cmd_replay
    assert (args.bag, args.rate, args.loop, args.remap) == ("BAG", 2.5, True, ["state:=s2"])


def test_bag_info_reports_chunk_compression_and_sim_time(tmp_path):
    """The example bags are zstd-chunked MCAP; their first stamp is the end of the first
    state block, and the sim time line shows the first and last state sample instead."""
    bag = BAGS / "restabilization"
    info = bag_info(bag)
    assert info.compression_format == "" and info.chunk_compression == ("zstd",)
    assert "Compression:  zstd (MCAP chunks)" in info.format()
    npz = tmp_path / "state.npz"
    export_state(bag, "/seesaw_example/state", out=npz, fmt="npz")
    t = np.load(npz)["t"]
    assert (info.sim_start, info.sim_end) == (t[0], t[-1])
    assert info.start_ns is not None and info.start_ns > info.sim_start * 1e9
    assert f"Sim time:     tau {t[0]:.9g} .. {t[-1]:.9g}" in info.format()


def test_bag_info_topic_names_and_verbose(capsys):
    bag = str(BAGS / "no-absorber")
    assert main(["bag", "info", "-t", bag]) == 0
    names = capsys.readouterr().out.split()
    assert names == [t.name for t in bag_info(bag).topics]
    assert main(["bag", "info", "-v", bag]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if "count=" in line]
    assert len(rows) == len(names) and all("bytes=" in r and "first=" in r for r in rows)


@pytest.mark.parametrize("flag", ["--version", "--version=8"])
def test_record_old_version_flag_names_the_new_one(flag, capsys):
    assert main(["record", "x", flag]) == 2
    err = capsys.readouterr().err
    assert "renamed --bag-version" in err and err.count("\n") == 1
