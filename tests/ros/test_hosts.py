"""The rig split across hosts (network namespaces): the same results as on one host.

Hosts a (simulator, wind), b (analysis, recorder) and c (the experiment's client) are
namespaces on 10.213.1.0/24 (seesaw_ros/testing/netns.py); a shortened re-stabilization sweep (Q =
1.022, beta2 = 0.028, U = 3.5 .. 6.5 .. 3.5, across the onset at 4.05 and the
re-stabilization at 5.95) runs once on one host (localhost) as the reference.
"""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.bag import open_bag
from seesaw_ros.bag.export import state_block
from seesaw_ros.experiments import load_experiment
from seesaw_ros.experiments.runner import run_experiment

from seesaw_ros.testing.netns import lab as make_lab

pytestmark = pytest.mark.ros

SHORT = """\
description: shortened re-stabilization sweep (split-rig tests)
model: {preset: paper-q1022, variant: full}
wind:
  profile: {type: sweep, u_lo: 3.5, u_hi: 6.5, step: 1.0, dwell: 1500, kick: 0.001}
analysis: {}
recording: {storage: mcap, compression: zstd}
"""
#: Reliable topics whose every message the simulator counts as sent.
COUNTED = ("state", "wind/applied")
CLI = [sys.executable, "-m", "seesaw_ros.cli"]


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("spec") / "split-short.yaml"
    path.write_text(SHORT, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def reference(spec_file, tmp_path_factory) -> dict:
    """The experiment on one host, localhost only."""
    out = tmp_path_factory.mktemp("single")
    r = run_experiment(load_experiment(spec_file), out_dir=out, compare=False, timeout=120)
    r["table"] = state_table(Path(r["bag"]))
    print(f"\none host: experiment {r['timings']['experiment']:.2f} s, "
          f"wall {r['wall_seconds']:.1f} s")
    return r


@pytest.fixture(scope="module")
def lab():
    with make_lab({"a": [1], "b": [1], "c": [1]}) as built:
        yield built


def state_table(bag: Path) -> np.ndarray:
    """Every state sample in the bag (t, psi, dpsi, w, dw, u), in order."""
    with open_bag(bag) as b:
        topic = [t for t in b.topics if t.endswith("/state")]
        blocks = [state_block(b.deserialize(m), where=str(bag))[1]
                  for m in b.messages(topics=topic)]
    return np.concatenate([x for x in blocks if x.size])


def split_command(lab, spec_file: Path, out: Path, network: list[str]) -> list[str]:
    a, b = lab.hosts["a"], lab.hosts["b"]
    return [*CLI, "experiment", str(spec_file), "--out", str(out), "--no-compare", "--json",
            *network, "--on", "simulator,wind=" + shlex.join(a.prefix()),
            "--on", "analysis,recorder=" + shlex.join(b.prefix())]


def run_split(lab, spec_file: Path, out: Path, network: list[str],
              timeout: float = 120) -> subprocess.CompletedProcess:
    return lab.run("c", split_command(lab, spec_file, out, network), capture_output=True,
                   text=True, timeout=timeout)


def check_same_as_one_host(done: subprocess.CompletedProcess, reference: dict) -> dict:
    assert done.returncode == 0, done.stderr[-3000:]
    r = json.loads(done.stdout)
    assert set(r["exit_codes"].values()) == {0}, r["exit_codes"]
    # Same plateaus and events as on one host, and a bit-identical psi(t) in the bag.
    assert r["live"]["plateaus"] == reference["live"]["plateaus"]
    assert r["live"]["events"] == reference["live"]["events"]
    assert len(r["live"]["plateaus"]) == r["levels"] == 7
    table = state_table(Path(r["bag"]))
    assert table.shape == reference["table"].shape
    assert table.tobytes() == reference["table"].tobytes()
    # Zero loss per topic: the recorder on b received every message a sent, and every
    # plateau and event the client on c received.
    for topic in COUNTED:
        assert r["received"][topic] == r["sent"][topic], (topic, r["received"], r["sent"])
    assert r["received"]["analysis/plateaus"] == len(r["live"]["plateaus"])
    assert r["received"]["analysis/events"] == len(r["live"]["events"])
    return r


def test_hosts_reach_only_their_subnet(lab):
    for name in "abc":
        assert set(lab.counters(name)) == {"lo", "eth0"}
        routes = lab.routes(name)
        assert not [r for r in routes if r.startswith("default")], routes
        # The kernel finds no route to any address outside the test subnet.
        probe = lab.run(name, ["ip", "route", "get", "192.0.2.1"], capture_output=True,
                        text=True)
        assert probe.returncode != 0 and "unreachable" in probe.stderr, probe


def test_a_killed_runs_namespaces_are_swept(lab):
    from seesaw_ros.testing.netns import PREFIX, sweep_stale

    stale = f"{PREFIX}4194305-abcdef-a"  # above any pid_max: that run is gone
    subprocess.run(["ip", "netns", "add", stale], check=True)
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True,
                            check=True).stdout
    assert stale in listed
    assert sweep_stale() == [stale]
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True,
                            check=True).stdout
    assert stale not in listed
    assert all(h.ns in listed for h in lab.hosts.values())  # a live run's stay


@pytest.mark.parametrize("mode", ["multicast", "peers", "discovery-server"])
def test_split_rig_matches_one_host(mode, lab, spec_file, reference, tmp_path):
    a, b, c = (lab.hosts[h] for h in "abc")
    server = None
    if mode == "multicast":
        lab.multicast(True)
        network = ["--network"]
    else:
        lab.multicast(False)  # no multicast at all: the peers or the server carry discovery
        if mode == "peers":
            network = ["--peers", ",".join(h.address() for h in (a, b, c))]
        else:
            server = lab.popen("a", [*CLI, "discovery-server", "--listen", a.address()],
                               stdout=subprocess.PIPE, text=True)
            assert "discovery server on" in (server.stdout.readline() if server.stdout else "")
            network = ["--discovery-server", f"{a.address()}:11811"]
    before = lab.counters("b")["eth0"]["rx_bytes"]
    try:
        done = run_split(lab, spec_file, tmp_path / "run", network)
    finally:
        if server is not None:
            server.terminate()
            server.wait(10)
        lab.multicast(True)
    check_same_as_one_host(done, reference)
    # The samples crossed b's cable (not shared memory): at least the state's bytes.
    assert lab.counters("b")["eth0"]["rx_bytes"] - before > reference["table"].nbytes


def test_cut_off_analysis_host_is_reported(lab, spec_file, tmp_path):
    """b (analysis, recorder) loses its link mid-run: the client on c says so."""
    long_spec = tmp_path / "long.yaml"
    long_spec.write_text(SHORT.replace("step: 1.0, dwell: 1500", "step: 0.5, dwell: 20000"),
                         encoding="utf-8")
    end = 13 * 20000.0  # 7 levels up, 6 down
    out = tmp_path / "run"
    proc = lab.popen("c", split_command(lab, long_spec, out, ["--network"]),
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stderr is not None
        for line in proc.stderr:  # progress goes to stderr with --json
            if "level 2/" in line:
                lab.link("b", 1, up=False)
                break
        _out, err = proc.communicate(timeout=90)
    finally:
        lab.link("b", 1, up=True)
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, err[-2000:]
    assert "no recorder/status for 10 s" in err and "unreachable" in err, err[-2000:]
    result = json.loads((out / "experiment.json").read_text())
    assert result["status"] == "failed"
    # The bag holds the samples that arrived before the cut: from the first sample step,
    # gap-free, and short of the sweep's end.
    table = state_table(out / "bag")
    t = table[:, 0]
    dt = t[1] - t[0]
    assert np.isclose(t[0], dt) and np.allclose(np.diff(t), dt, rtol=1e-9)
    assert t[-1] < end
    print(f"\ncut off: the bag holds tau 0 .. {t[-1]:g} of {end:g}; the user sees: "
          + err.strip().splitlines()[-1][:400])


def test_netem_delay_jitter_loss_loses_nothing(spec_file, reference, tmp_path):
    """20 ms +- 5 ms (frames reordered, as netem's jitter does) and 1 % frame loss on the
    subnet: with datagrams of one frame each, reliable topics lose nothing."""
    netem = {1: {"delay_ms": 20, "jitter_ms": 5, "loss": 0.01, "reorder": True}}
    with make_lab({"a": [1], "b": [1], "c": [1]}, netem=netem) as slow:
        done = run_split(slow, spec_file, tmp_path / "run",
                         ["--network", "--max-message-size", "1400"], timeout=180)
        slow.stop_hubs()
        stats = slow.hub_stats(1)
    r = check_same_as_one_host(done, reference)
    assert stats["dropped"] > 0 and stats["forwarded"] > 50 * stats["dropped"], stats
    print(f"\nnetem 20+-5 ms, 1 % loss: {stats}; experiment {r['timings']['experiment']:.2f} s"
          f" (one host {reference['timings']['experiment']:.2f} s), startup "
          f"{r['timings']['startup']:.1f} s, settle {r['timings']['settle']:.1f} s")


def test_interface_allowlist_keeps_other_subnets_out(tmp_path):
    """a is on 10.213.1.0/24 (eth0) and 10.213.2.0/24 (eth1); d only on the second. A rig
    on a restricted to eth0 is neither seen nor driven from d, even with a's eth1 address
    as a static peer; one on every interface (the control) is both. b, on eth0's subnet,
    reaches both."""
    probe = [sys.executable, str(Path(__file__).with_name("hosts_probe.py"))]
    with make_lab({"a": [1, 2], "b": [1], "d": [2]}) as lab:
        rigs = [lab.popen("a", [*CLI, "up", "--nodes", "simulator,wind", "--namespace", name,
                                *opts, "--log-dir", str(tmp_path / name)],
                          stdout=subprocess.PIPE, text=True)
                for name, opts in (("closed", ["--interface", "eth0"]),
                                   ("open", ["--network"]))]
        try:
            for p in rigs:
                assert p.stdout is not None and "rig up" in p.stdout.readline()
            # b first (and it waits long enough for the rigs to come up); 'stop' holds U.
            ok = lab.run("b", [*probe, "--interface", "eth0", "--seconds", "30", "closed",
                               "open"], capture_output=True, text=True, timeout=120)
            intruder = lab.run("d", [*probe, "--peers", lab.hosts["a"].address(2), "--drive",
                                     "closed", "open"], capture_output=True, text=True,
                               timeout=120)
        finally:
            for p in rigs:
                p.terminate()
            for p in rigs:
                p.wait(30)
    seen = json.loads(ok.stdout)
    for ns in ("closed", "open"):
        assert seen[ns]["wind_listens"] and seen[ns]["answer"]["accepted"], seen
        assert f"/{ns}/seesaw_simulator" in seen[ns]["nodes"], seen
    got = json.loads(intruder.stdout)
    assert got["closed"] == {"nodes": [], "wind_listens": False, "answer": None}, got
    assert got["open"]["wind_listens"] and got["open"]["answer"]["accepted"], got
    assert "/open/seesaw_simulator" in got["open"]["nodes"], got
