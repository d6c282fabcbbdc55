"""Memory stays bounded under an endless constant wind: every node's RSS stays flat.

The rig runs a galloping constant wind (U = 7, above the onset at 5.46) as fast as it
goes, 2e5 tau of warm-up then two halves of 1e6 tau each, while the resident set of each
node process is read from /proc. The analysis node used to keep every cycle of the open
plateau, ~340 bytes each: 113 MB in the second half here, 2.3 GB in 150 s in the issue.
It now keeps 24 bytes per cycle, up to a fixed number of cycles.
"""

from __future__ import annotations

import math

import pytest

from .rig import running_rig

pytestmark = [pytest.mark.ros, pytest.mark.slow]

#: Sim time of the warm-up (start-up allocations, the oscillation growing) and of each half.
WARMUP_TAU, HALF_TAU = 2e5, 1e6
#: Growth allowed in the second half: allocator and DDS noise, and for the analysis 64
#: bytes per cycle (it keeps 24 until its fixed limit; the old leak kept ~340).
SLACK_KIB, PER_CYCLE_BYTES = 8 * 1024, 64


def rss_kib(pid: int) -> int:
    """VmRSS of a process in KiB."""
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    msg = f"no VmRSS for pid {pid}"
    raise AssertionError(msg)


def test_rss_stays_flat_under_an_endless_constant_wind(tmp_path) -> None:
    nodes = ("recorder", "simulator", "wind", "analysis")
    params = {"simulator": {"sample_rate": 2.0}, "recorder": {"output": str(tmp_path / "bag")}}
    with running_rig(tmp_path, nodes=nodes, parameters=params) as (rig, client):
        answer = client.send({"action": "start", "name": "endless",
                              "profile": {"type": "constant", "u": 7.0, "kick": 0.01}},
                             timeout=30)
        assert answer["accepted"], answer

        def tau() -> float:
            return client.sim_status["t"] if client.sim_status else -math.inf

        readings: list[tuple[float, dict[str, int]]] = []
        target = 0.0
        for span in (WARMUP_TAU, HALF_TAU, HALF_TAU):
            target += span
            assert client.spin_until(lambda t=target: tau() >= t, 120.0), (tau(), target)
            assert not rig.failed(), rig.failed()
            readings.append((tau(), {n: rss_kib(p.pid) for n, p in rig.procs.items()}))
        (tau0, r0), (tau1, r1), (tau2, r2) = readings
        first = {n: r1[n] - r0[n] for n in nodes}
        second = {n: r2[n] - r1[n] for n in nodes}
        # Galloping: a cycle every ~6 tau, each of which the old analysis kept.
        est = client.estimate
        assert est is not None and est["amplitude"] > 0.01, est
        cycles = (tau2 - tau1) * est["frequency"] / (2 * math.pi)
        print(f"tau {tau0:.4g} -> {tau1:.4g} -> {tau2:.4g} (~{cycles:.0f} cycles in the "
              f"second half); RSS KiB after warm-up {r0}; growth KiB first half {first}, "
              f"second half {second}")
        for n in nodes:
            allowed = SLACK_KIB + (PER_CYCLE_BYTES * cycles / 1024 if n == "analysis" else 0)
            assert second[n] <= allowed, (n, first[n], second[n], allowed, readings)
