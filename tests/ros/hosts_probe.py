"""Probe rigs from one host: which of them this participant sees, and whether it can drive
their wind. Run on a namespaced host (``python hosts_probe.py --peers A NS...``); prints
one JSON object ``{NS: {"nodes": [...], "wind_listens": bool, "answer": {...} | None}}``.

Each namespace gets ``--seconds`` to show up; a rig that does is sent 'constant U = 2'
(``--drive``) or 'stop' (hold the wind).
"""

from __future__ import annotations

import argparse
import json
import time

from seesaw_ros.launcher import use_rig_environment
from seesaw_ros.network import NetworkOptions, comma_list


def main() -> int:
    """Probe and print."""
    ap = argparse.ArgumentParser()
    ap.add_argument("namespaces", nargs="+")
    ap.add_argument("--peers", type=comma_list, default=())
    ap.add_argument("--interface", type=comma_list, default=())
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--drive", action="store_true")
    args = ap.parse_args()
    use_rig_environment(network=NetworkOptions(interfaces=args.interface, peers=args.peers))
    from seesaw_ros.nodes.client import RigClient, RigClientError

    out = {}
    for ns in args.namespaces:
        with RigClient(ns, name="seesaw_rig_probe") as c:
            def wind_listens(c: RigClient = c) -> bool:
                return c._pub.get_subscription_count() > 0

            listens = c.spin_until(wind_listens, args.seconds)
            answer = None
            if listens:
                cmd = ({"action": "start", "profile": {"type": "constant", "u": 2.0}}
                       if args.drive else {"action": "stop"})
                try:
                    answer = c.send(cmd, timeout=args.seconds)
                except RigClientError as exc:
                    answer = {"error": str(exc)}

            def nodes(c: RigClient = c, ns: str = ns) -> list[str]:
                return sorted(f"{a.rstrip('/')}/{b}" for a, b in c.node_names()
                              if a == "/" + ns.strip("/") and not b.startswith("seesaw_rig_"))

            # The graph can trail the answer: take it once it stopped changing for 1 s.
            seen, since = nodes(), time.monotonic()
            deadline = since + args.seconds
            while time.monotonic() < deadline and time.monotonic() - since < 1.0:
                c.spin_until(lambda: False, 0.1)
                now = nodes()
                if now != seen:
                    seen, since = now, time.monotonic()
            out[ns] = {"nodes": seen, "wind_listens": listens, "answer": answer}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
