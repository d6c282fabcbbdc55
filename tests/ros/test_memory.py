"""Memory stays bounded under an endless constant wind: every node's RSS stays flat.

The rig runs a galloping constant wind (U = 7, above the onset at 5.46) at 5e4 tau per
wall second: 1e5 tau of warm-up, then four intervals of 1e5 tau (as far as the analysis
got), the resident set of each node process (with its children: the analysis's
identification process) read from /proc at each interval's end. The analysis node used to
keep every cycle of the open plateau, ~340 bytes each: 5 MB per interval here (11-142 MB
per 3e5 tau, 2.3 GB in 150 s in the issue). It now keeps 24 bytes per cycle, up to a fixed
number of cycles.

Why paced, not flat out: at 2 samples per tau a galloping cycle is 6 samples, and the
online analysis (about 15 us of Python per cycle) then costs about twice the integrator's
time per block. Flat out, its backlog grows in DDS's reader history (up to the topic's
depth of 1000 state blocks, ~390 KB each), which a CI run read as 6-43 MB of growth in
every interval: memory of the transport, not of the node. At 5e4 tau/s the analysis needs
about a quarter of a core, so what is measured is the node's own memory.

A leak of that kind grows in every interval; the test takes each node's smallest growth
over the intervals, so a step of allocator or transport noise in one interval is ignored.
"""

from __future__ import annotations

import itertools
import math
import statistics

import pytest

from seesaw_ros.testing.processes import child_pids

from .rig import running_rig

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: Sim time of the warm-up (start-up allocations, the oscillation growing) and intervals.
WARMUP_TAU, INTERVAL_TAU, INTERVALS = 1e5, 1e5, 4
#: Sim tau per wall second: a quarter of what the analysis sustains here.
PACE = 5e4
#: Growth allowed in the calmest interval: allocator noise, and for the analysis 48 bytes
#: per cycle (it keeps 24 until its fixed limit). Measured with ~16000 cycles per interval:
#: analysis 0.6-1.9 MB per interval, smallest 0.56-0.86, against 1.26 MB allowed; with the
#: cycle objects kept again (the old leak) 6.2-7.2 MB, the smallest 5x over.
SLACK_KIB, PER_CYCLE_BYTES = 512, 48


def rss_kib(pid: int) -> int:
    """VmRSS of a process and of its children (the analysis's identification) in KiB."""
    return _own_rss_kib(pid) + sum(_own_rss_kib(k) for k in child_pids(pid))


def _own_rss_kib(pid: int) -> int:
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    msg = f"no VmRSS for pid {pid}"
    raise AssertionError(msg)


def test_rss_stays_flat_under_an_endless_constant_wind(tmp_path) -> None:
    nodes = ("recorder", "simulator", "wind", "analysis")
    params = {"simulator": {"sample_rate": 2.0, "real_time_factor": PACE},
              "recorder": {"output": str(tmp_path / "bag")}}
    with running_rig(tmp_path, nodes=nodes, parameters=params) as (rig, client):
        answer = client.send({"action": "start", "name": "endless",
                              "profile": {"type": "constant", "u": 7.0, "kick": 0.01}},
                             timeout=30)
        assert answer["accepted"], answer

        def tau() -> float:
            """Sim time the analysis has reached (it may lag the simulator)."""
            return client.estimate["t"] if client.estimate else -math.inf

        readings: list[tuple[float, dict[str, int]]] = []
        target = WARMUP_TAU
        for _ in range(INTERVALS + 1):
            assert client.spin_until(lambda t=target: tau() >= t, 120.0), (tau(), target)
            assert not rig.failed(), rig.failed()
            readings.append((tau(), {n: rss_kib(p.pid) for n, p in rig.procs.items()}))
            target += INTERVAL_TAU
        # Galloping: a cycle every ~6 tau, each of which the old analysis kept.
        est = client.estimate
        assert est is not None and est["amplitude"] > 0.01, est
    period = 2 * math.pi / est["frequency"]
    steps = list(itertools.pairwise(readings))
    cycles = statistics.median((b[0] - a[0]) / period for a, b in steps)
    growth = {n: [b[1][n] - a[1][n] for a, b in steps] for n in nodes}
    print(f"tau {readings[0][0]:.4g} -> {readings[-1][0]:.4g}, median {cycles:.0f} cycles "
          f"per interval; RSS KiB after warm-up {readings[0][1]}; growth KiB per interval "
          f"{growth}")
    for n in nodes:
        allowed = SLACK_KIB + (PER_CYCLE_BYTES * cycles / 1024 if n == "analysis" else 0)
        assert min(growth[n]) <= allowed, (n, growth[n], allowed)
