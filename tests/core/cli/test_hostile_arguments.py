"""Every sub-command over hostile arguments: one line on stderr, exit 2, no traceback.

Each case must be refused before anything runs: ``subprocess.Popen`` (how every node is
started) fails the test if it is called. Most cases run in-process through ``main(argv)``;
a subset runs as real ``python -m seesaw_ros.cli`` processes, and one writes into a closed
pipe.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from seesaw_ros.cli import build_parser, main

EXAMPLE_BAG = Path(__file__).resolve().parents[3] / "bags" / "no-absorber"
STAIRS = '{"action": "start", "profile": {"type": "staircase"}}'


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, str]:
    """Hostile files: binary, FIFO, an existing file, a bag whose metadata count is a word."""
    d = tmp_path_factory.mktemp("hostile")
    (d / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    (d / "binary.json").write_bytes(b"\xff\xfe\x00" * 100)
    os.mkfifo(d / "fifo.yaml")
    (d / "file").write_text("not a directory\n")
    (d / "params.yaml").write_text("- just\n- a list\n")
    bag = d / "badcount"
    shutil.copytree(EXAMPLE_BAG, bag)
    meta = bag / "metadata.yaml"
    text = meta.read_text()
    at = text.index("    message_count:", text.index("topics_with_message_count")) + 4
    end = text.index("\n", at)
    meta.write_text(text[:at] + "message_count: many" + text[end:])
    return {k: str(v) for k, v in {
        "BIN": d / "binary.yaml", "BINJSON": d / "binary.json", "FIFO": d / "fifo.yaml",
        "FILE": d / "file", "LIST": d / "params.yaml", "BADCOUNT": bag,
        "UNDER_FILE": d / "file" / "sub", "DIR": d}.items()}


NUMBERS = ("nan", "inf", "-inf", "-1", "1e300", "", "x")

#: (sub-command words, hostile argument list); upper-case words are fixture files.
CASES = [
    # simulate
    *[(["simulate", "--duration", v], "duration") for v in (*NUMBERS, "0", "1e9")],
    *[(["simulate", "--sample-rate", v], "sample-rate") for v in (*NUMBERS, "0", "1e9")],
    *[(["simulate", "--window", v], "window") for v in NUMBERS],
    *[(["simulate", "--wind", v], "wind") for v in ("nan", "inf", "1e300", "")],
    (["simulate", "--duration", "1e7", "--sample-rate", "1000"], "samples"),
    (["simulate", "--ramp", "0:nan"], "ramp"),
    (["simulate", "--ramp", "{a: b}"], "ramp"),
    (["simulate", "--initial", "psi=1,psi=2"], "psi"),
    (["simulate", "--initial", "theta=1"], "theta"),
    (["simulate", "--set", "beta_2=0.5"], "beta_2"),
    (["simulate", "--set", "Q=nan"], "'q'"),
    (["simulate", "--set", "Q=1.1", "--set", "q=1.2"], "already set"),
    (["simulate", "--set", "=1"], "KEY=VALUE"),
    (["simulate", "--set", "#: {x}"], "KEY=VALUE"),
    (["simulate", "--params", "BIN"], "UTF-8"),
    (["simulate", "--params", "FIFO"], "regular file"),
    (["simulate", "--params", "/dev/zero"], "regular file"),
    (["simulate", "--params", "LIST"], "mapping"),
    (["simulate", "--params", "/proc/nope.yaml"], "/proc/nope.yaml"),
    (["simulate", "--out", "UNDER_FILE.csv"], "not a directory"),
    (["simulate", "--out", "/proc/nope.csv"], "/proc/nope.csv"),
    (["simulate", "--out", "DIR"], "directory"),
    (["simulate", "--out", "run.txt"], ".csv or .npz"),
    (["simulate", "--bogus"], "bogus"),
    # theory, figures
    *[(["theory", "--u-max", v], "u-max") for v in (*NUMBERS, "0")],
    (["theory", "--set", "Q:=x"], "'q'"),
    (["theory", "--set", "beta_2:=1"], "beta_2"),
    (["theory", "--params", "BINJSON"], "UTF-8"),
    (["theory", "--preset", "päper"], "preset"),
    (["figures", "--out", "UNDER_FILE"], "not a directory"),
    (["figures", "--out", "/proc/nope"], "/proc/nope"),
    (["figures", "--out", "x", "--set", "beta_2=1"], "beta_2"),
    # up
    (["up", "--nodes", ""], "nodes"),
    (["up", "--interface", "bad name!"], "bad name!"),
    (["up", "--max-message-size", "100"], "576..65500"),
    (["status", "--peers", ","], "--peers"),
    (["wind", "--discovery-server", "10.0.0.1:0", "stop"], "1..65535"),
    (["experiment", "restabilization", "--out", "x", "--on", "simulator"], "NODE[,NODE]"),
    (["experiment", "restabilization", "--out", "x", "--on", "simulatr=ssh a"], "simulatr"),
    (["discovery-server", "--port", "0"], "--port"),
    (["discovery-server", "--listen", "a b"], "a b"),
    (["up", "--nodes", ","], "nodes"),
    (["up", "--nodes", "simulator,windy"], "windy"),
    *[(["up", "--namespace", v], "namespace")
      for v in ("bad ns", "#", "a:b", "{x}", "1rig", "a//b", "rïg", "~")],
    (["up", "--preset", "nope"], "preset"),
    (["up", "--set", "beta_2:=0.5"], "beta_2"),
    (["up", "--set", "Q:=-1"], "'q'"),
    (["up", "--set", "q:=nan"], "'q'"),
    (["up", "--set", "c3:=inf"], "c3"),
    (["up", "--set", "real_time_factor:=nan"], "real_time_factor"),
    (["up", "--set", "real_time_factor:=-1"], "real_time_factor"),
    (["up", "--set", "batch_size:=1.5"], "batch_size"),
    (["up", "--set", "batch_size:=0"], "batch_size"),
    (["up", "--set", "sample_rate:=0"], "sample_rate"),
    (["up", "--set", "variant:=fool"], "variant"),
    (["up", "--set", "preset:=nope"], "preset"),
    (["up", "--preset", "paper", "--set", "preset:=paper"], "already set"),
    (["up", "--set", "initial:=psi=1,psi=2"], "psi"),
    (["up", "--set", "params_file:=BIN"], "UTF-8"),
    (["up", "--set", "Q:=1.1", "--set", "q:=1.2"], "already set"),
    (["up", "--experiment", "not json"], "experiment"),
    (["up", "--experiment", STAIRS], "experiment"),
    (["up", "--experiment", "[]"], "experiment"),
    (["up", "--params-file", "BIN"], "UTF-8"),
    (["up", "--params-file", "FIFO"], "regular file"),
    (["up", "--params-file", "/dev/zero"], "regular file"),
    (["up", "--params-file", "LIST"], "ROS parameter file"),
    (["up", "--params-file", "/proc/nope.yaml"], "/proc/nope.yaml"),
    (["up", "--log-dir", "/proc/nope"], "/proc/nope"),
    (["up", "--log-dir", "UNDER_FILE"], "not a directory"),
    (["up", "--log-dir", "FILE"], "not a directory"),
    (["up", "--record", "FILE"], "exists"),
    (["up", "--record", ""], "empty"),
    (["up", "--record", "/proc/nope/bag"], "/proc/nope"),
    # wind, status
    *[(["wind", "--timeout", v, "constant", "1"], "timeout") for v in (*NUMBERS, "0")],
    (["wind", "--namespace", "bad ns", "stop"], "namespace"),
    *[(["wind", "constant", v], "u") for v in ("nan", "inf", "1e300", "")],
    (["wind", "ramp", "0", "1", "--duration", "-1"], "duration"),
    (["wind", "staircase", "1", "2", "--step", "0", "--dwell", "1"], "step"),
    (["wind", "sweep", "1", "2", "--step", "0.1", "--dwell", "nan"], "dwell"),
    (["wind", "staircase", "1", "2", "--step", "0.1", "--dwell", "1", "--transition", "-1"],
     "transition"),
    (["wind", "gust"], "gust"),
    *[(["status", "--timeout", v], "timeout") for v in ("nan", "0", "-1", "1e300")],
    (["status", "--namespace", "{x}"], "namespace"),
    # record
    (["record", ""], "empty"),
    (["record", "FILE"], "exists"),
    (["record", "UNDER_FILE"], "not a directory"),
    (["record", "/proc/nope/bag"], "/proc/nope"),
    *[(["record", "x", "--split-max-duration", v], "split-max-duration") for v in NUMBERS],
    (["record", "x", "--split-max-bytes", "-1"], "split-max-bytes"),
    (["record", "x", "--split-max-bytes", "1.5"], "split-max-bytes"),
    (["record", "x", "--regex", "["], "regex"),
    (["record", "x", "--regex", "^nothing$"], "no topic left"),
    (["record", "x", "--topics", "no_such_topic"], "no_such_topic"),
    (["record", "x", "--namespace", "bad ns"], "namespace"),
    (["record", "x", "--storage", "zip"], "storage"),
    # replay
    (["replay", "BADCOUNT", "--namespace", "bad ns"], "namespace"),
    *[(["replay", "BADCOUNT", "--rate", v], "rate") for v in NUMBERS],
    *[(["replay", "BADCOUNT", "--start-offset", v], "start-offset") for v in NUMBERS],
    *[(["replay", "BADCOUNT", "--progress", v], "progress") for v in NUMBERS],
    (["replay", "BADCOUNT"], "message_count"),
    (["replay", str(EXAMPLE_BAG), "--remap", "state"], "old:=new"),
    (["replay", str(EXAMPLE_BAG), "--remap", ":=x"], "old:=new"),
    (["replay", "BIN"], "not a storage file"),
    (["replay", "FIFO"], "not a bag"),
    (["replay", "/dev/zero"], "not a bag"),
    (["replay", ""], "empty"),
    (["bag", "info", ""], "empty"),
    # bag
    (["bag", "info", "BADCOUNT"], "message_count"),
    (["bag", "info", "FIFO"], "not a bag"),
    (["bag", "info", "/dev/zero"], "not a bag"),
    (["bag", "info", "BIN"], "not a storage file"),
    (["bag", "info", "/proc/nope"], "does not exist"),
    (["bag", "export", "BADCOUNT", "--topic", "state", "--out", "UNDER_FILE.csv"],
     "not a directory"),
    (["bag", "export", "BADCOUNT", "--topic", "state", "--out", "/proc/x.csv"], "/proc/x.csv"),
    (["bag", "export", "BADCOUNT", "--topic", "state", "--out", "DIR"], "directory"),
    (["bag", "export", "BADCOUNT", "--topic", "state", "--out", "x", "--format", "xls"],
     "format"),
    (["bag", "recover", "BADCOUNT", "FILE"], "exists"),
    (["bag", "recover", "BADCOUNT", ""], "empty"),
    (["bag", "recover", "BADCOUNT", "/proc/nope/out"], "/proc/nope"),
    *[(["bag", "make-examples", "--out", "x", "--timeout", v], "timeout")
      for v in (*NUMBERS, "0")],
    (["bag", "make-examples", "--out", "UNDER_FILE"], "not a directory"),
    (["bag", "make-examples", "--out", "x", "--only", "nope"], "only"),
    (["bag", "frobnicate"], "frobnicate"),
    # experiment, compare, demo
    *[(["experiment", "restabilization", "--out", "x", "--timeout", v], "timeout")
      for v in (*NUMBERS, "0")],
    (["experiment", "restabilization", "--out", "/proc/nope"], "/proc/nope"),
    (["experiment", "restabilization", "--out", "UNDER_FILE"], "not a directory"),
    (["experiment", "restabilization"], "--out"),
    (["experiment", "BIN", "--check"], "UTF-8"),
    (["experiment", "FIFO", "--check"], "not a regular file"),
    (["experiment", "/dev/zero", "--check"], "not a regular file"),
    (["experiment", "no-such-experiment"], "no-such-experiment"),
    (["compare", "BADCOUNT"], "message_count"),
    (["compare", "FIFO"], "not a bag"),
    (["compare", "BIN"], "not a storage file"),
    (["compare", "BADCOUNT", "--out", "UNDER_FILE"], "not a directory"),
    (["demo", "--rig"], "--rig"),
    (["study", "FIFO", "--check"], "not a regular file"),
    (["study", "BIN", "--check"], "binary.yaml"),
    (["study", "LIST", "--check"], "must be a mapping"),
    (["study", "no-such-study"], "no-such-study"),
    (["study", "tuning-map"], "--out"),
    (["study", "tuning-map", "--out", "x", "--local-rigs", "0"], "--local-rigs"),
    *[(["study", "tuning-map", "--out", "x", "--local-rigs", v], "local-rigs")
      for v in (*NUMBERS, "65", "1.5")],
    *[(["study", "tuning-map", "--out", "x", "--retries", v], "retries") for v in NUMBERS],
    (["study", "tuning-map", "--out", "UNDER_FILE"], "not a directory"),
]


def _argv(words: list[str], files: dict[str, str]) -> list[str]:
    """The words with fixture names (``BIN``, ``x:=BIN``, ``UNDER_FILE.csv``) as paths."""
    out = []
    for w in words:
        head, sep, tail = w.rpartition("=")
        key = tail.split(".")[0]
        out.append(head + sep + files[key] + tail[len(key):] if key in files else w)
    return out


@pytest.fixture
def no_processes(monkeypatch):
    """Fail the test if the CLI starts any process (every node is started by Popen)."""
    def refuse(*a, **k):
        raise AssertionError(f"a process was started for a rejected command: {a[:1]}")
    monkeypatch.setattr(subprocess, "Popen", refuse)


def test_every_sub_command_is_probed():
    """The table covers every sub-command ``seesaw-rig --help`` lists."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    covered = {words[0] for words, _ in CASES}
    assert covered == set(sub.choices)


@pytest.mark.parametrize(("words", "needle"), CASES,
                         ids=[" ".join(w) or "''" for w, _ in CASES])
def test_hostile_argument_is_one_line_exit_2(words, needle, files, no_processes, capsys,
                                             tmp_path, monkeypatch):
    """Exit 2, one stderr line naming the argument or value, no traceback, nothing run."""
    monkeypatch.chdir(tmp_path)
    argv = _argv(words, files)
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, (argv, code, err)
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    assert err.startswith("seesaw-rig"), err
    assert _argv([needle], files)[0] in err, (needle, err)
    assert not (tmp_path / "x").exists(), "a rejected command created its output"


#: The same rule through real processes (with this run's domain and localhost discovery).
PROCESS_CASES = [
    ["simulate", "--duration", "1e9"],
    ["up", "--nodes", ""],
    ["up", "--set", "beta_2:=0.5"],
    ["up", "--experiment", STAIRS],
    ["record", ""],
    ["replay", "BADCOUNT", "--namespace", "bad ns"],
    ["experiment", "restabilization", "--out", "x", "--timeout", "nan"],
    ["bag", "info", "BADCOUNT"],
    ["wind", "--timeout", "-1", "stop"],
]


def test_hostile_arguments_in_real_processes(files, tmp_path):
    """As subprocesses: exit 2 and one stderr line each; they run side by side."""
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    procs = [subprocess.Popen([sys.executable, "-m", "seesaw_ros.cli", *_argv(w, files)],
                              cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for w in PROCESS_CASES]
    try:
        results = [(w, p.communicate(timeout=120), p.returncode)
                   for w, p in zip(PROCESS_CASES, procs)]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
    for words, (out, err), code in results:
        assert code == 2, (words, code, err)
        assert err.count("\n") == 1 and "Traceback" not in err, (words, err)
        assert out == "", (words, out)


def test_closed_stdout_ends_quietly():
    """``seesaw-rig bag info BAG | head -1``: writing into a closed pipe is no traceback."""
    read, write = os.pipe()
    os.close(read)
    try:
        r = subprocess.run([sys.executable, "-m", "seesaw_ros.cli", "bag", "info",
                            str(EXAMPLE_BAG)], stdout=write, stderr=subprocess.PIPE,
                           text=True, timeout=120, check=False)
    finally:
        os.close(write)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
