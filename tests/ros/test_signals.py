"""Signals and child processes of the CLI: every stop signal stops cleanly, nothing leaks.

Each test starts real ``seesaw-rig`` processes over real DDS (localhost only) and, in a
``finally`` block, kills whatever it started that is still alive, checked by PID.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from seesaw_ros.launcher import rig_environment
from seesaw_ros.testing.processes import alive, child_pids

from .rig import namespace

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGHUP]
IDS = ["SIGINT", "SIGTERM", "SIGHUP"]


def _cli(*args: str, ignore_sigint: bool = False, **kw) -> subprocess.Popen:
    """``seesaw-rig ARGS`` as a child; with `ignore_sigint` as a script's background job
    starts it (SIGINT inherited as ignored)."""
    def preexec() -> None:  # pragma: no cover - runs in the child
        if ignore_sigint:
            signal.signal(signal.SIGINT, signal.SIG_IGN)

    return subprocess.Popen([sys.executable, "-m", "seesaw_ros.cli", *args],
                            env=rig_environment(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=preexec, **kw)


def _wait_gone(pids: list[int], timeout: float = 30.0) -> list[int]:
    """PIDs still alive after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while any(alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return [p for p in pids if alive(p)]


def _wait_for(path: Path, timeout: float = 30.0) -> bool:
    """True once `path` exists (the recorder creates its bag directory at start)."""
    deadline = time.monotonic() + timeout
    while not path.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    return path.exists()


def _kill_all(proc: subprocess.Popen, pids: list[int]) -> None:
    """The `finally` of every test: SIGKILL what is left, then reap."""
    for pid in pids:
        if alive(pid):
            os.kill(pid, signal.SIGKILL)
    if proc.poll() is None:
        proc.kill()
    proc.communicate(timeout=30)


def _wait_children(proc: subprocess.Popen, n: int, timeout: float = 30.0) -> list[int]:
    deadline = time.monotonic() + timeout
    kids = child_pids(proc.pid)
    while len(kids) < n and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
        kids = child_pids(proc.pid)
    assert len(kids) == n, (kids, proc.poll())
    return kids


@pytest.mark.parametrize("sig", SIGNALS, ids=IDS)
def test_up_started_in_the_background_stops_on_every_signal(tmp_path, sig):
    """SIGINT inherited as ignored: ``up --record`` still stops on SIGINT, TERM and HUP,
    every node exits 0, none is left, and the bag is complete (metadata.yaml)."""
    bag = tmp_path / "bag"
    proc = _cli("up", "--namespace", namespace(), "--record", str(bag), "--log-dir",
                str(tmp_path / "logs"), ignore_sigint=True)
    kids: list[int] = []
    try:
        line = proc.stdout.readline()
        assert "rig up" in line, (line, proc.stderr.read() if proc.poll() is not None else "")
        kids = _wait_children(proc, 4)
        assert _wait_for(bag)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
        assert proc.returncode == 0, (out, err)
        assert "rig down: " in out and all("exit 0" in p for p in out.split(", ")), out
        assert _wait_gone(kids) == []
        assert (bag / "metadata.yaml").exists()
    finally:
        _kill_all(proc, kids)


def test_sighup_makes_the_analysis_publish_its_open_plateau(tmp_path):
    """SIGHUP is a clean stop for a node: the analysis closes its plateau and exits 0."""
    from .rig import running_rig

    with running_rig(tmp_path) as (rig, client):
        answer = client.send({"action": "start", "name": "hup",
                              "profile": {"type": "constant", "u": 7.0, "kick": 0.01}},
                             timeout=30)
        assert answer["accepted"], answer
        assert client.spin_until(lambda: (client.sim_status or {}).get("t", 0) > 3000, 60.0)
        assert client.plateaus == []
        proc = rig.procs["analysis"]
        proc.send_signal(signal.SIGHUP)
        assert proc.wait(timeout=30) == 0
        assert client.spin_until(lambda: len(client.plateaus) == 1, 10.0)
        assert client.plateaus[0]["u"] == 7.0 and client.plateaus[0]["n_cycles"] > 0


@pytest.mark.parametrize("sig", [*SIGNALS, signal.SIGKILL], ids=[*IDS, "SIGKILL"])
def test_record_stops_its_recorder_on_every_signal(tmp_path, sig):
    """``record`` forwards INT/TERM/HUP to its recorder and returns; killed outright, its
    recorder still stops (it dies with its parent) and finalizes the bag."""
    bag = tmp_path / "bag"
    proc = _cli("record", str(bag), "--namespace", namespace())
    kids: list[int] = []
    try:
        kids = _wait_children(proc, 1)
        assert _wait_for(bag)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
        assert _wait_gone(kids) == [], f"recorder left running after {sig.name}"
        if sig != signal.SIGKILL:
            assert proc.returncode == 0, (out, err)
        assert _wait_for(bag / "metadata.yaml", 10.0), (out, err)
    finally:
        _kill_all(proc, kids)


@pytest.mark.parametrize("sig", [*SIGNALS, signal.SIGKILL], ids=[*IDS, "SIGKILL"])
def test_replay_stops_its_player_on_every_signal(tmp_path, sig):
    """``replay`` at real speed (the bag lasts ~22 h): every signal stops the player."""
    proc = _cli("replay", str(ROOT / "bags" / "no-absorber"), "--namespace", namespace(),
                "--progress", "0")
    kids: list[int] = []
    try:
        kids = _wait_children(proc, 1)
        time.sleep(1.0)
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=60)
        assert _wait_gone(kids) == [], f"replay node left running after {sig.name}"
        if sig != signal.SIGKILL:
            assert proc.returncode == 0, (out, err)
            assert "Traceback" not in err, err
    finally:
        _kill_all(proc, kids)


def _read_until(proc: subprocess.Popen, text: str, timeout: float = 90.0) -> list[str]:
    """Lines of stdout up to the first that contains `text`."""
    lines: list[str] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return lines
    raise AssertionError((lines, proc.poll()))


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGHUP], ids=["SIGINT", "SIGHUP"])
def test_an_interrupted_experiment_says_so_and_writes_what_it_knows(tmp_path, sig):
    """INT or HUP mid-experiment: 'interrupted; partial bag in DIR/bag', the bag is
    complete, experiment.json says 'interrupted'; meanwhile a second run into the same
    directory is refused with the first one's PID (exit 2). SIGTERM goes through the same
    handler (launcher.StopSignals, unit-tested) and is left out to keep the suite lean."""
    # A stable level held for 1e7 tau: the run cannot end on its own before the signal,
    # however slowly the second CLI process starts on a loaded machine.
    spec = tmp_path / "long.yaml"
    spec.write_text("description: a stable level held until interrupted\n"
                    "model: {preset: paper}\n"
                    "wind: {profile: {type: staircase, u_start: 0.5, u_stop: 0.5, step: 1.0,"
                    " dwell: 10000000, kick: 0.01}}\n", encoding="utf-8")
    out_dir = tmp_path / "run"
    proc = _cli("experiment", str(spec), "--out", str(out_dir), start_new_session=True)
    kids: list[int] = []
    try:
        _read_until(proc, "started:")
        kids = child_pids(proc.pid)
        assert len(kids) == 4, kids
        if sig == signal.SIGINT:
            second = subprocess.run(
                [sys.executable, "-m", "seesaw_ros.cli", "experiment", str(spec), "--out",
                 str(out_dir)], env=rig_environment(), capture_output=True, text=True,
                timeout=60, check=False)
            assert second.returncode == 2, second
            assert f"{out_dir} is in use by PID {proc.pid}" in second.stderr, second.stderr
            assert second.stderr.count("\n") == 1, second.stderr
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=90)
        assert proc.returncode == 128 + sig, (out, err)
        assert f"interrupted; partial bag in {out_dir / 'bag'}" in err, err
        assert "Traceback" not in err, err
        assert _wait_gone(kids) == []
        assert (out_dir / "bag" / "metadata.yaml").exists()
        doc = json.loads((out_dir / "experiment.json").read_text())
        assert doc["status"] == "interrupted" and sig.name in doc["reason"], doc
        assert doc["exit_codes"] == {"recorder": 0, "simulator": 0, "wind": 0,
                                     "analysis": 0}
        assert doc["tau"] > 0 and doc["live"]["progress"], doc
        assert not (out_dir / "experiment.lock").exists()
    finally:
        _kill_all(proc, kids)


def test_a_diverging_experiment_ends_at_once(tmp_path):
    """The linear model above its onset runs away: the runner says 'diverged at τ = …'
    as soon as the simulator reports it, instead of waiting out its 600 s timeout (the
    profile would take 1e7 tau), exits 1 and writes experiment.json."""
    spec = tmp_path / "runaway.yaml"
    spec.write_text("description: linear model above onset\n"
                    "model: {preset: paper, variant: linear}\n"
                    "wind: {profile: {type: staircase, u_start: 8.0, u_stop: 8.0, step: 1.0,"
                    " dwell: 10000000, kick: 0.01}}\n", encoding="utf-8")
    out_dir = tmp_path / "run"
    proc = _cli("experiment", str(spec), "--out", str(out_dir), "--timeout", "600",
                start_new_session=True)
    try:
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 1, (out, err)
        assert "the simulation diverged at τ = " in err, err
        doc = json.loads((out_dir / "experiment.json").read_text())
        assert doc["status"] == "diverged" and doc["sim_state"] == "diverged", doc
        assert doc["tau"] > 0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate(timeout=30)


def _mount_tmpfs(where: Path, size: str) -> str | None:
    """Mount a tmpfs of `size`; the reason why not, or None."""
    if os.geteuid() != 0:
        return "not root: cannot mount a small tmpfs to fill"
    where.mkdir()
    out = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                         capture_output=True, text=True, check=False)
    return None if out.returncode == 0 else f"mount failed: {out.stderr.strip()}"


def test_a_full_disk_is_named_on_the_console(tmp_path):
    """Recording onto a 1 MiB tmpfs: ``up`` reports the recorder, its exit code and the
    'No space left on device' line of its log, not only {'recorder': 1}."""
    disk = tmp_path / "disk"
    why = _mount_tmpfs(disk, "1m")
    if why:
        pytest.skip(why)
    ns = namespace()
    proc = None
    kids: list[int] = []
    try:
        proc = _cli("up", "--namespace", ns, "--record", str(disk / "bag"), "--log-dir",
                    str(tmp_path / "logs"))
        assert "rig up" in proc.stdout.readline()
        kids = _wait_children(proc, 4)
        wind = subprocess.run(
            [sys.executable, "-m", "seesaw_ros.cli", "wind", "--namespace", ns, "--kick",
             "0.01", "constant", "7"], env=rig_environment(), capture_output=True, text=True,
            timeout=60, check=False)
        assert wind.returncode == 0, wind
        out, err = proc.communicate(timeout=90)
        assert proc.returncode == 1, (out, err)
        line = next(ln for ln in err.splitlines() if "recorder exited with code" in ln)
        assert "No space left on device" in line, err
        assert _wait_gone(kids) == []
    finally:
        if proc is not None:
            _kill_all(proc, kids)
        subprocess.run(["umount", "-l", str(disk)], check=False)
