"""``seesaw-rig discovery-server``, and the network options of ``up``, ``wind``, ``status``
and ``experiment`` (``--network``, ``--interface``, ``--peers``, ``--discovery-server``)."""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from collections.abc import Callable

from seesaw_ros.errors import SeesawError
from seesaw_ros.network import (
    DISCOVERY_SERVER_PORT, NetworkError, NetworkOptions, check_host, check_interface,
    check_message_size, comma_list,
)


def _argtype(check: Callable[[str], object]) -> Callable[[str], tuple[str, ...]]:
    def parse(text: str) -> tuple[str, ...]:
        items = comma_list(text)
        if not items:
            msg = f"{text!r}: give a comma list"
            raise argparse.ArgumentTypeError(msg)
        try:
            for item in items:
                check(item)
        except NetworkError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return items
    return parse


def _server(text: str) -> str:
    try:
        NetworkOptions(discovery_server=text)
    except NetworkError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _message_size(text: str) -> int:
    try:
        return check_message_size(int(text))
    except (ValueError, NetworkError) as exc:
        msg = str(exc) if isinstance(exc, NetworkError) else f"{text!r} is not an integer"
        raise argparse.ArgumentTypeError(msg) from None


def add_network_options(parser: argparse.ArgumentParser) -> None:
    """``--network`` and the options that shape it (each implies ``--network``)."""
    g = parser.add_argument_group("network (default: localhost only)")
    g.add_argument("--network", action="store_true",
                   help="allow DDS discovery beyond localhost (multicast on the subnet)")
    g.add_argument("--interface", type=_argtype(check_interface), default=(),
                   metavar="IFACE[,IFACE]",
                   help="use only these network interfaces (UDPv4 there, no shared memory)")
    g.add_argument("--peers", type=_argtype(lambda h: check_host(h, what="--peers")),
                   default=(), metavar="HOST[,HOST]",
                   help="static peers (ROS_STATIC_PEERS): unicast discovery, no multicast "
                        "needed")
    g.add_argument("--discovery-server", type=_server, metavar="HOST[:PORT]",
                   help="discover through a Fast DDS Discovery Server (ROS_DISCOVERY_SERVER;"
                        f" port {DISCOVERY_SERVER_PORT} by default)")
    g.add_argument("--max-message-size", type=_message_size, metavar="BYTES",
                   help="largest UDP datagram (Fast DDS: 65500); 1400 for lossy links, so "
                        "a lost frame costs one fragment, not a 64 KB datagram")


def network_options(args: argparse.Namespace) -> bool | NetworkOptions:
    """False (localhost), or the :class:`NetworkOptions` the arguments ask for."""
    if not (args.network or args.interface or args.peers or args.discovery_server
            or args.max_message_size):
        return False
    return NetworkOptions(interfaces=tuple(args.interface), peers=tuple(args.peers),
                          discovery_server=args.discovery_server,
                          max_message_size=args.max_message_size)


def prefix_item(text: str) -> tuple[tuple[str, ...], list[str]]:
    """``NODE[,NODE]=COMMAND`` of ``experiment --on`` -> (nodes, command words)."""
    from seesaw_ros.launcher import NODES

    nodes_text, sep, command = text.partition("=")
    nodes = comma_list(nodes_text)
    unknown = [n for n in nodes if n not in NODES]
    try:
        words = shlex.split(command)
    except ValueError as exc:
        msg = f"{text!r}: the command does not parse ({exc})"
        raise argparse.ArgumentTypeError(msg) from None
    if not sep or not nodes or unknown or not words:
        msg = (f"{text!r}: give NODE[,NODE]=COMMAND with nodes from {', '.join(NODES)}, "
               f"e.g. 'simulator,wind=ip netns exec hostA'")
        raise argparse.ArgumentTypeError(msg)
    return nodes, words


def prefixes(items: list[tuple[tuple[str, ...], list[str]]]) -> dict[str, list[str]]:
    """Per node, its launch prefix; a node named twice is an error."""
    out: dict[str, list[str]] = {}
    for nodes, words in items:
        for node in nodes:
            if node in out:
                msg = f"--on: node {node!r} is placed twice; give each node one --on"
                raise SeesawError(msg)
            out[node] = words
    return out


def register(sub: argparse._SubParsersAction) -> None:
    """Add the sub-command."""
    p = sub.add_parser(
        "discovery-server", help="run a Fast DDS Discovery Server in the foreground",
        description="Runs fast-discovery-server (from the ros-fastdds wheel) until Ctrl-C. "
                    "Rigs then find each other through it: give them --discovery-server "
                    "HOST:PORT (or set ROS_DISCOVERY_SERVER). Listens on 127.0.0.1 unless "
                    "--listen names another address.")
    p.add_argument("--listen", default="127.0.0.1",
                   type=lambda t: _argtype(lambda h: check_host(h, what="--listen"))(t)[0],
                   help="address to listen on (default: %(default)s)")
    p.add_argument("--port", type=int, default=DISCOVERY_SERVER_PORT,
                   choices=range(1, 65536), metavar="PORT",
                   help="UDP port (default: %(default)s)")
    p.set_defaults(func=cmd_discovery_server)


def cmd_discovery_server(args: argparse.Namespace) -> int:
    """Run the server until a stop signal; its exit code."""
    from seesaw_ros.launcher import DiscoveryServer, StopSignals

    server = DiscoveryServer(listen=args.listen, port=args.port)
    with StopSignals() as stop:
        server.start()
        print(f"discovery server on {args.listen}:{args.port} [{server.pid}]: give rigs "
              f"--discovery-server {args.listen}:{args.port}", flush=True)
        try:
            while not stop.requested and server.poll() is None:
                time.sleep(0.2)
        finally:
            code = server.stop()
    if not stop.requested:
        print(f"discovery server exited with code {code}", file=sys.stderr, flush=True)
        return 1
    return 0
