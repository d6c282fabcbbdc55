"""Hosts for tests: Linux network namespaces joined by veth pairs on private subnets.

``Lab`` makes one namespace per host and one "switch" namespace per subnet
(10.213.<k>.0/24): a kernel bridge, or a user-space hub (``netem_hub.py`` beside this
module) that delays, jitters and drops frames where the kernel has no netem. Every host gets its own
``/etc/machine-id`` (bind-mounted in the process's mount namespace), so Fast DDS takes
the hosts for different machines and uses the network between them, not shared memory.
The hosts have loopback and their subnet interfaces only, no default route: traffic
cannot reach any other address. Leaving the ``Lab`` kills every process in its
namespaces and deletes them (links go with them); :func:`sweep_stale` removes what a
killed test run left behind. Needs root and ``ip``; :func:`lab_unavailable` says why not.

Usage::

    with Lab({"a": [1], "b": [1], "c": [1]}) as lab:
        lab.popen("a", [sys.executable, "-m", ...])
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import uuid
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

#: Namespaces this harness makes are named ``<PREFIX><pid>-<tag>-<host>``.
PREFIX = "seesawlab"
_NAME = re.compile(rf"^{PREFIX}(\d+)-[0-9a-f]+-")
HUB = Path(__file__).with_name("netem_hub.py")


def lab_unavailable() -> str | None:
    """Why namespaces cannot be made here (None: they can)."""
    if sys.platform != "linux":
        return "network namespaces need Linux"
    if os.geteuid() != 0:
        return "network namespaces need root (run the tests as root, as CI does)"
    if shutil.which("ip") is None:
        return "no 'ip' command (iproute2)"
    name = f"{PREFIX}{os.getpid()}-probe{uuid.uuid4().hex[:4]}-x"
    made = subprocess.run(["ip", "netns", "add", name], capture_output=True, text=True, check=False)
    if made.returncode != 0:
        return f"'ip netns add' failed: {made.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", name], capture_output=True, check=False)
    return None


def _ip(*args: str, ns: str | None = None) -> str:
    cmd = ["ip", *(["-n", ns] if ns else []), *args]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        msg = f"{shlex.join(cmd)} failed: {done.stderr.strip()}"
        raise RuntimeError(msg)
    return done.stdout


def _kill_namespace(ns: str) -> None:
    """SIGKILL every process in ``ns``, then delete it (its links go with it)."""
    for _ in range(50):
        pids = subprocess.run(["ip", "netns", "pids", ns], capture_output=True,
                              text=True, check=False).stdout.split()
        if not pids:
            break
        for pid in pids:
            try:
                os.kill(int(pid), signal.SIGKILL)
            except (ProcessLookupError, ValueError):
                pass
        time.sleep(0.05)
    subprocess.run(["ip", "netns", "del", ns], capture_output=True, check=False)


def sweep_stale() -> list[str]:
    """Delete the namespaces of test runs whose process is gone; returns their names."""
    listing = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True,
                             check=False).stdout
    stale = []
    for line in listing.splitlines():
        name = line.split()[0] if line.split() else ""
        m = _NAME.match(name)
        if m and not Path(f"/proc/{m.group(1)}").exists():
            _kill_namespace(name)
            stale.append(name)
    return stale


def _hub_options(settings: Mapping[str, float | bool]) -> list[str]:
    """``{"delay_ms": 20, "reorder": True}`` -> ``['--delay-ms=20', '--reorder']``."""
    out = []
    for key, value in settings.items():
        flag = "--" + key.replace("_", "-")
        if isinstance(value, bool):
            out += [flag] if value else []
        else:
            out.append(f"{flag}={value}")
    return out


@dataclass
class Host:
    """One namespaced host: its namespace and its address on each subnet."""

    name: str
    ns: str
    addresses: dict[int, str]
    interfaces: dict[int, str]
    machine_id: Path

    def prefix(self) -> list[str]:
        """Command words that run a command line on this host (exec'ed: same pid)."""
        script = f"mount --bind {shlex.quote(str(self.machine_id))} /etc/machine-id && exec \"$@\""
        return ["ip", "netns", "exec", self.ns, "sh", "-c", script, self.name]

    def address(self, subnet: int | None = None) -> str:
        """The host's address on ``subnet`` (its first subnet by default)."""
        return self.addresses[subnet if subnet is not None else next(iter(self.addresses))]


class Lab:
    """Hosts on subnets: ``{"a": [1, 2], "d": [2]}`` puts a on 10.213.1.0/24 and
    10.213.2.0/24 (interfaces eth0, eth1) and d on 10.213.2.0/24 (eth0).

    Args:
        hosts: per host, the subnets it is on (numbers 1..254).
        netem: per subnet, hub settings ``{"delay_ms": 20, "jitter_ms": 5, "loss": 0.01}``
            (and ``"reorder": True``): that subnet's switch is the user-space hub instead
            of a kernel bridge.
    """

    def __init__(self, hosts: Mapping[str, Sequence[int]],
                 netem: Mapping[int, Mapping[str, float | bool]] | None = None) -> None:
        self.spec = {h: list(s) for h, s in hosts.items()}
        self.netem = dict(netem or {})
        self.tag = f"{PREFIX}{os.getpid()}-{uuid.uuid4().hex[:6]}-"
        self.hosts: dict[str, Host] = {}
        self.switches: dict[int, str] = {}
        self.ports: dict[tuple[str, int], str] = {}
        self.hubs: dict[int, subprocess.Popen] = {}
        self.procs: list[subprocess.Popen] = []
        self._tmp = Path(tempfile.mkdtemp(prefix=self.tag))

    # -- building -------------------------------------------------------------------------
    def __enter__(self) -> Lab:
        sweep_stale()
        try:
            self._build()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _sysctl(self, ns: str, *settings: str) -> None:
        subprocess.run(["ip", "netns", "exec", ns, "sysctl", "-q", "-w", *settings],
                       check=True, capture_output=True)

    def _build(self) -> None:
        subnets = sorted({s for ss in self.spec.values() for s in ss})
        for k in subnets:
            sw = f"{self.tag}s{k}"
            _ip("netns", "add", sw)
            self.switches[k] = sw
            self._sysctl(sw, "net.ipv6.conf.all.disable_ipv6=1",
                         "net.ipv6.conf.default.disable_ipv6=1")
            if k not in self.netem:
                _ip("link", "add", "br0", "type", "bridge", "mcast_snooping", "0", ns=sw)
                _ip("link", "set", "br0", "up", ns=sw)
        for n, (host, nets) in enumerate(self.spec.items(), start=1):
            ns = f"{self.tag}{host}"
            _ip("netns", "add", ns)
            self._sysctl(ns, "net.ipv6.conf.all.disable_ipv6=1",
                         "net.ipv6.conf.default.disable_ipv6=1")
            _ip("link", "set", "lo", "up", ns=ns)
            mid = self._tmp / f"{host}.machine-id"
            mid.write_text(uuid.uuid4().hex + "\n", encoding="ascii")
            h = Host(host, ns, {}, {}, mid)
            for i, k in enumerate(nets):
                iface, port = f"eth{i}", f"p{n}"
                # Made inside the namespaces: no name is ever used in the host's own one.
                _ip("link", "add", iface, "netns", ns, "type", "veth", "peer", "name", port,
                    "netns", self.switches[k], ns=self.switches[k])
                addr = f"10.213.{k}.{n}"
                _ip("addr", "add", f"{addr}/24", "dev", iface, ns=ns)
                _ip("link", "set", iface, "up", ns=ns)
                if k not in self.netem:
                    _ip("link", "set", port, "master", "br0", ns=self.switches[k])
                _ip("link", "set", port, "up", ns=self.switches[k])
                if i == 0:  # multicast (DDS discovery) leaves by the first interface
                    _ip("route", "add", "224.0.0.0/4", "dev", iface, ns=ns)
                h.addresses[k], h.interfaces[k] = addr, iface
                self.ports[(host, k)] = port
            self.hosts[host] = h
        for k, settings in self.netem.items():
            ports = [p for (_h, s), p in self.ports.items() if s == k]
            stats = self._tmp / f"hub{k}.json"
            cmd = ["ip", "netns", "exec", self.switches[k], sys.executable, str(HUB),
                   "--stats", str(stats), *_hub_options(settings), *ports]
            self.hubs[k] = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
            out = self.hubs[k].stdout
            ready = out.readline() if out is not None else ""
            if "ready" not in ready:
                msg = f"the netem hub of subnet {k} did not start: {ready!r}"
                raise RuntimeError(msg)

    # -- using ----------------------------------------------------------------------------
    def popen(self, host: str, cmd: Sequence[str], **kwargs: object) -> subprocess.Popen:
        """Start ``cmd`` on ``host``; the lab kills it when it closes (if still running)."""
        p = subprocess.Popen([*self.hosts[host].prefix(), *cmd],  # type: ignore[call-overload]
                             **kwargs)
        self.procs.append(p)
        return p

    def run(self, host: str, cmd: Sequence[str], **kwargs: object) -> subprocess.CompletedProcess:
        """Run ``cmd`` on ``host`` to its end."""
        check = bool(kwargs.pop("check", False))
        return subprocess.run([*self.hosts[host].prefix(), *cmd],  # type: ignore[call-overload]
                              check=check, **kwargs)

    def link(self, host: str, subnet: int, up: bool) -> None:
        """Plug ``host``'s cable on ``subnet`` in or out (its switch port goes up/down)."""
        _ip("link", "set", self.ports[(host, subnet)], "up" if up else "down",
            ns=self.switches[subnet])

    def multicast(self, on: bool) -> None:
        """Give every host a multicast route (on) or none (off: multicast cannot be sent,
        so only unicast discovery, static peers or a Discovery Server, works)."""
        for h in self.hosts.values():
            iface = next(iter(h.interfaces.values()))
            have = any(r.startswith("224.0.0.0/4") for r in self.routes(h.name))
            if on and not have:
                _ip("route", "add", "224.0.0.0/4", "dev", iface, ns=h.ns)
            elif not on and have:
                _ip("route", "del", "224.0.0.0/4", "dev", iface, ns=h.ns)

    def counters(self, host: str) -> dict[str, dict[str, int]]:
        """Per interface of ``host``: rx/tx bytes and packets (from its /proc/net/dev)."""
        text = subprocess.run(["ip", "netns", "exec", self.hosts[host].ns, "cat",
                               "/proc/net/dev"], capture_output=True, text=True,
                              check=True).stdout
        out = {}
        for line in text.splitlines()[2:]:
            name, _, rest = line.partition(":")
            f = [int(x) for x in rest.split()]
            out[name.strip()] = {"rx_bytes": f[0], "rx_packets": f[1], "tx_bytes": f[8],
                                 "tx_packets": f[9]}
        return out

    def routes(self, host: str) -> list[str]:
        """``host``'s IPv4 routing table, one route a line."""
        return [ln for ln in _ip("-4", "route", "show", "table", "all",
                                 ns=self.hosts[host].ns).splitlines() if ln.strip()]

    def hub_stats(self, subnet: int) -> dict[str, int]:
        """Frames the hub of ``subnet`` forwarded and dropped (after it stopped)."""
        path = self._tmp / f"hub{subnet}.json"
        return json.loads(path.read_text()) if path.exists() else {}

    def stop_hubs(self) -> None:
        """Stop the hubs (they write their stats)."""
        for p in self.hubs.values():
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(5)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()

    def close(self) -> None:
        """Kill every process, delete every namespace of this lab."""
        self.stop_hubs()
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        for ns in [h.ns for h in self.hosts.values()] + list(self.switches.values()):
            _kill_namespace(ns)
        listing = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True,
                                 check=False)
        for line in listing.stdout.splitlines():
            if line.startswith(self.tag):
                _kill_namespace(line.split()[0])
        shutil.rmtree(self._tmp, ignore_errors=True)


@contextmanager
def lab(hosts: Mapping[str, Sequence[int]],
        netem: Mapping[int, Mapping[str, float | bool]] | None = None) -> Iterator[Lab]:
    """A :class:`Lab`, skipping the test (pytest) where namespaces cannot be made."""
    import pytest  # only this helper needs pytest

    why = lab_unavailable()
    if why:
        pytest.skip(why)
    with Lab(hosts, netem) as built:
        yield built
