"""A user-space Ethernet hub with netem-like delay, jitter and loss, for test subnets.

This kernel has no ``sch_netem`` (``tc qdisc add ... netem``: "Specified qdisc kind is
unknown") and no tc action that drops at random; a hub in the switch namespace does the
same on layer 2: every frame received on one port is, unless dropped (probability
``--loss``), sent out of every other port ``--delay-ms`` +- ``--jitter-ms`` (uniform)
later, in the order received (as netem with a rate: jitter delays, never reorders;
``--reorder`` lets frames overtake each other, as plain netem jitter does). IPv4 UDP
checksums are set to 0 ("none") on the way. Run as root in the switch
namespace: ``netem_hub.py [--delay-ms D] [--jitter-ms J] [--loss P] [--seed S]
[--stats FILE] PORT...``. Prints ``ready`` once listening; SIGTERM ends it, writing the
counts (forwarded, dropped frames) to ``--stats``.
"""

from __future__ import annotations

import argparse
import heapq
import json
import random
import select
import signal
import socket
import time

ETH_P_ALL = 0x0003
PACKET_OUTGOING = 4


def without_udp_checksum(frame: bytes) -> bytes:
    """``frame`` with an IPv4 UDP checksum of 0 ('none', which IPv4 allows).

    A veth hands a captured frame over with its checksum still to be filled in (offload);
    sent on as is, the receiver dropped every UDP datagram as corrupt.
    """
    if len(frame) < 42 or frame[12:14] != b"\x08\x00" or frame[23] != 17:
        return frame
    if int.from_bytes(frame[20:22], "big") & 0x1FFF:  # a later fragment: no UDP header
        return frame
    at = 14 + (frame[14] & 0x0F) * 4 + 6
    return frame[:at] + b"\x00\x00" + frame[at + 2:]


def main() -> int:
    """Run the hub until SIGTERM or SIGINT."""
    ap = argparse.ArgumentParser()
    ap.add_argument("ports", nargs="+")
    ap.add_argument("--delay-ms", type=float, default=0.0)
    ap.add_argument("--jitter-ms", type=float, default=0.0)
    ap.add_argument("--loss", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--reorder", action="store_true")
    ap.add_argument("--stats")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    socks = {}
    for port in args.ports:
        s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
        s.bind((port, 0))
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        s.setblocking(False)
        socks[s.fileno()] = (port, s)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    queue: list[tuple[float, int, int, bytes]] = []
    seq = 0
    last = 0.0
    counts = {"forwarded": 0, "dropped": 0, "send_errors": 0}
    print("ready", flush=True)
    while not stop:
        now = time.monotonic()
        while queue and queue[0][0] <= now:
            _, _, src, frame = heapq.heappop(queue)
            for fd, (_name, s) in socks.items():
                if fd != src:
                    try:
                        s.send(frame)
                    except OSError:
                        counts["send_errors"] += 1
            counts["forwarded"] += 1
        wait = max(0.0, queue[0][0] - time.monotonic()) if queue else 0.2
        try:
            readable, _, _ = select.select(list(socks), [], [], wait)
        except InterruptedError:
            continue
        for fd in readable:
            s = socks[fd][1]
            while True:
                try:
                    frame, addr = s.recvfrom(65535)
                except BlockingIOError:
                    break
                if addr[2] == PACKET_OUTGOING:
                    continue  # our own send
                if args.loss and rng.random() < args.loss:
                    counts["dropped"] += 1
                    continue
                delay = args.delay_ms + (rng.uniform(-args.jitter_ms, args.jitter_ms)
                                         if args.jitter_ms else 0.0)
                seq += 1
                due = time.monotonic() + max(0.0, delay) / 1000.0
                if not args.reorder:
                    due = last = max(due, last)
                heapq.heappush(queue, (due, seq, fd, without_udp_checksum(frame)))
    if args.stats:
        with open(args.stats, "w", encoding="utf-8") as f:
            json.dump(counts, f)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
