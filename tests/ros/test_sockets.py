"""A default rig listens on loopback only, and still uses shared memory between its processes.

Sockets are read from ``/proc/<pid>/fd`` (socket inodes) and ``/proc/<pid>/net/{udp,tcp}``.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path
from typing import NamedTuple

import pytest

from .rig import running_rig

pytestmark = pytest.mark.ros


class Bound(NamedTuple):
    proto: str
    address: str
    port: int


def _address(hex_addr: str) -> str:
    raw = bytes.fromhex(hex_addr)
    if len(raw) == 4:
        return socket.inet_ntop(socket.AF_INET, raw[::-1])
    words = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
    return socket.inet_ntop(socket.AF_INET6, words)


def bound_sockets(pid: int) -> list[Bound]:
    """Every UDP and TCP socket the process `pid` holds, with its local address."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(int(target[8:-1]))
    out = []
    for proto in ("udp", "udp6", "tcp", "tcp6"):
        path = Path(f"/proc/{pid}/net/{proto}")
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            if int(fields[9]) in inodes:
                addr, port = fields[1].split(":")
                out.append(Bound(proto, _address(addr), int(port, 16)))
    return out


def _external_addresses() -> int:
    """Non-loopback IPv4 addresses of this host (from the kernel's routing view)."""
    names = {line.split()[0] for line in Path("/proc/net/route").read_text().splitlines()[1:]}
    return max(len(names - {"lo"}), 1)


def test_default_rig_binds_loopback_only_and_maps_shared_memory(tmp_path):
    """Simulator, wind, analysis and this client: every discovery and data port (the
    domain's 7400 + 250 d range and Fast DDS's 7000s) is bound on 127.0.0.1, no TCP socket
    exists, and the only other sockets are the send sockets of rmw_fastrtps's own UDPv4
    transport (ephemeral ports: one on 0.0.0.0, one per external interface). Every process
    maps Fast DDS shared-memory segments: the fast path is in use."""
    domain = int(os.environ["ROS_DOMAIN_ID"])
    low, _ = (int(x) for x in Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split())
    with running_rig(tmp_path, collect_state=True) as (rig, c):
        answer = c.send({"action": "start", "profile": {"type": "constant", "u": 1.0}})
        assert answer["accepted"], answer
        assert c.spin_until(lambda: len(c.blocks) >= 3, 30.0)
        pids = {name: p.pid for name, p in rig.procs.items()} | {"client": os.getpid()}
        for name, pid in pids.items():
            sockets = bound_sockets(pid)
            assert sockets, name
            fixed = [s for s in sockets if s.port < low]
            assert fixed, (name, sockets)
            for s in fixed:
                in_domain = 7400 + 250 * domain <= s.port < 7400 + 250 * (domain + 1)
                assert in_domain or 7000 <= s.port < 7400, (name, s)
                assert s.address == "127.0.0.1", (name, sockets)
            assert not [s for s in sockets if s.proto.startswith("tcp")], (name, sockets)
            others = [s for s in sockets if s.address != "127.0.0.1"]
            assert all(s.proto == "udp" and s.port >= low for s in others), (name, sockets)
            assert len(others) <= 1 + _external_addresses(), (name, sockets)
            maps = Path(f"/proc/{pid}/maps").read_text()
            # Fast DDS 3 names its segments fastdds_*, Fast DDS 2 (Jazzy) fastrtps_*.
            assert "/dev/shm/fastdds_" in maps or "/dev/shm/fastrtps_" in maps, name
