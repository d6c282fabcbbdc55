"""Discovery beyond localhost: interface allowlist, static peers, Discovery Server.

Pure: no rclpy. :class:`NetworkOptions` says how the rig's participants find each other on
a network; :func:`apply_network` turns it into the environment of a rig process (the ROS 2
variables and a Fast DDS profile written for it). Rule: nothing here widens discovery
unless asked; an empty :class:`NetworkOptions` is the plain ``--network`` of before
(``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET``, Fast DDS's transports on every interface).
"""

from __future__ import annotations

import hashlib
import ipaddress
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import MutableMapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from seesaw_ros.errors import SeesawError

#: Fast DDS's XML namespace (profiles files).
_NS = "http://www.eprosima.com"
#: Default port of a Fast DDS Discovery Server.
DISCOVERY_SERVER_PORT = 11811
_IFACE = re.compile(r"^[A-Za-z0-9_.:@-]{1,15}$")
_HOST = re.compile(r"^[A-Za-z0-9]([A-Za-z0-9.-]{0,251}[A-Za-z0-9])?$")


class NetworkError(SeesawError, ValueError):
    """A network option (interface, peer, discovery server) is malformed."""


@dataclass(frozen=True)
class NetworkOptions:
    """How a networked rig discovers its peers.

    Attributes:
        interfaces: network interfaces the rig may use (names, e.g. ``eth0``); empty:
            every interface. Shared memory is then off too (UDPv4 on those interfaces only).
        peers: static peers (addresses or host names) for ``ROS_STATIC_PEERS``: unicast
            discovery, for networks without multicast.
        discovery_server: ``HOST:PORT`` of a Fast DDS Discovery Server
            (``ROS_DISCOVERY_SERVER``); the participants then discover through it only.
        max_message_size: largest UDP datagram, bytes (Fast DDS: 65500). On a lossy link
            1400 keeps each datagram in one Ethernet frame: a lost frame then costs one
            DDS fragment, repaired alone, instead of a whole 64 KB datagram of ~45 IP
            fragments (with 1 % frame loss, a third of those datagrams were lost).
    """

    interfaces: tuple[str, ...] = ()
    peers: tuple[str, ...] = ()
    discovery_server: str | None = None
    max_message_size: int | None = None

    def __post_init__(self) -> None:
        for name in self.interfaces:
            check_interface(name)
        for peer in self.peers:
            check_host(peer, what="--peers")
        if self.discovery_server is not None:
            parse_server(self.discovery_server)
        if self.max_message_size is not None:
            check_message_size(self.max_message_size)
        if self.discovery_server and self.peers:
            msg = ("--discovery-server and --peers exclude each other: with a Discovery "
                   "Server every participant finds the others through it; give one")
            raise NetworkError(msg)

    def describe(self) -> str:
        """One line for the user, e.g. 'SUBNET on eth0, static peers 10.0.0.2'."""
        parts = ["discovery server " + self.discovery_server if self.discovery_server
                 else "SUBNET"]
        if self.interfaces:
            parts.append("on " + ",".join(self.interfaces) + " only")
        if self.peers:
            parts.append("static peers " + ",".join(self.peers))
        if self.max_message_size:
            parts.append(f"datagrams <= {self.max_message_size} B")
        return ", ".join(parts)


#: Bounds of ``--max-message-size``: IPv4's minimum datagram, Fast DDS's UDP maximum.
MESSAGE_SIZE_RANGE = (576, 65500)


def check_message_size(size: int) -> int:
    """A UDP datagram size Fast DDS accepts, bytes."""
    lo, hi = MESSAGE_SIZE_RANGE
    if not lo <= size <= hi:
        msg = (f"--max-message-size {size}: give {lo}..{hi} bytes (1400 fits one Ethernet "
               f"frame)")
        raise NetworkError(msg)
    return size


def check_interface(name: str) -> str:
    """A network interface name (``eth0``), as Linux allows them."""
    if not _IFACE.match(name) or name in (".", ".."):
        msg = (f"--interface {name!r} is not an interface name (1-15 letters, digits, "
               f"'_.:@-'); see 'ip link' for this host's names")
        raise NetworkError(msg)
    return name


def check_host(text: str, *, what: str) -> str:
    """An IPv4/IPv6 address or a host name."""
    try:
        ipaddress.ip_address(text)
        return text
    except ValueError:
        pass
    if not _HOST.match(text):
        msg = f"{what} {text!r} is neither an IP address nor a host name (e.g. 10.0.0.2)"
        raise NetworkError(msg)
    return text


def parse_server(text: str) -> tuple[str, int]:
    """``HOST[:PORT]`` of a Discovery Server -> (host, port); port 11811 by default."""
    host, sep, port_text = text.rpartition(":")
    if not sep:
        host, port_text = text, str(DISCOVERY_SERVER_PORT)
    try:
        port = int(port_text)
    except ValueError:
        port = -1
    if not 1 <= port <= 65535:
        msg = f"--discovery-server {text!r}: the port must be 1..65535 (e.g. 10.0.0.1:11811)"
        raise NetworkError(msg)
    check_host(host, what="--discovery-server")
    return host, port


def comma_list(text: str) -> tuple[str, ...]:
    """``a,b , c`` -> ('a', 'b', 'c')."""
    return tuple(x.strip() for x in text.split(",") if x.strip())


def network_profile(base: Path, interfaces: Sequence[str] = (),
                    max_message_size: int | None = None) -> str:
    """The XML of ``base`` (a rig profile) with ``interfaces`` and ``max_message_size``.

    With interfaces, Fast DDS's builtin transports (shared memory, UDPv4 on every
    interface) are replaced by one UDPv4 transport on those interfaces only: a participant
    then neither listens nor sends on any other. Without, the builtin transports stay
    (``max_msg_size`` set on them).
    """
    ET.register_namespace("", _NS)
    tree = ET.parse(base)
    profiles = tree.getroot().find(f"{{{_NS}}}profiles")
    participant = profiles.find(f"{{{_NS}}}participant") if profiles is not None else None
    rtps = participant.find(f"{{{_NS}}}rtps") if participant is not None else None
    if profiles is None or rtps is None:
        msg = f"{base}: not a seesaw_ros Fast DDS profile (no profiles/participant/rtps)"
        raise NetworkError(msg)

    def sub(parent: ET.Element, tag: str, text: str | None = None,
            index: int | None = None) -> ET.Element:
        el = ET.Element(f"{{{_NS}}}{tag}")
        el.text = text
        if index is None:
            parent.append(el)
        else:
            parent.insert(index, el)
        return el

    builtin = rtps.find(f"{{{_NS}}}builtinTransports")
    sockets = builtin.get("sockets_size") if builtin is not None else None
    if not interfaces:
        if max_message_size is not None:
            if builtin is None:
                builtin = sub(rtps, "builtinTransports", "DEFAULT", index=0)
            builtin.set("max_msg_size", str(max_message_size))
        ET.indent(tree)
        return ET.tostring(tree.getroot(), encoding="unicode", xml_declaration=True) + "\n"
    if builtin is not None:
        rtps.remove(builtin)
    descriptors = sub(profiles, "transport_descriptors", index=0)
    desc = sub(descriptors, "transport_descriptor")
    sub(desc, "transport_id", "seesaw_ros_udp_allowlist")
    sub(desc, "type", "UDPv4")
    if sockets is not None:  # the builtin transports' socket buffers, on this one
        sub(desc, "sendBufferSize", sockets)
        sub(desc, "receiveBufferSize", sockets)
    if max_message_size is not None:
        sub(desc, "maxMessageSize", str(max_message_size))
    allow = sub(desc, "interfaceWhiteList")
    for name in interfaces:
        sub(allow, "interface", name)
    users = sub(rtps, "userTransports", index=0)
    sub(users, "transport_id", "seesaw_ros_udp_allowlist")
    sub(rtps, "useBuiltinTransports", "false", index=1)
    ET.indent(tree)
    return ET.tostring(tree.getroot(), encoding="unicode", xml_declaration=True) + "\n"


#: Fast DDS 3 names of the QoS times that Fast DDS 2 spells in camel case (the rest of the
#: rig's profiles reads the same in both: the two schemas differ in these and in features
#: the profiles do not use).
_FAST_DDS_2_NAMES = {
    "heartbeat_period": "heartbeatPeriod",
    "initial_heartbeat_delay": "initialHeartbeatDelay",
    "nack_response_delay": "nackResponseDelay",
    "nack_supression_duration": "nackSupressionDuration",
    "initial_acknack_delay": "initialAcknackDelay",
    "heartbeat_response_delay": "heartbeatResponseDelay",
    "expects_inline_qos": "expectsInlineQos",
}


def fast_dds_2_dialect(text: str) -> str:
    """A Fast DDS 3 profile (XML ``text``) as Fast DDS 2 (Humble to Jazzy) parses it.

    Fast DDS 2's parser rejects the Fast DDS 3 names of the writer and reader times
    (``heartbeat_period``) and then drops the whole file; the same elements in its camel
    case (``heartbeatPeriod``) load.
    """
    ET.register_namespace("", _NS)
    root = ET.fromstring(text)
    for el in root.iter():
        local = el.tag.rsplit("}", 1)[-1]
        if local in _FAST_DDS_2_NAMES:
            el.tag = el.tag[:len(el.tag) - len(local)] + _FAST_DDS_2_NAMES[local]
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def write_profile(text: str, *, directory: str | Path | None = None) -> Path:
    """Write a generated profile once, named by its content hash; returns its path."""
    where = Path(directory or tempfile.gettempdir())
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
    path = where / f"seesaw_ros_fastdds_{digest}.xml"
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    return path


def apply_network(env: MutableMapping[str, str], options: NetworkOptions, *,
                  base_profile: Path, profiles_var: str, fast_dds_2: bool = False) -> None:
    """Set ``env`` for a networked rig process as ``options`` ask.

    Discovery range SUBNET unless the user set another non-LOCALHOST one;
    ``ROS_STATIC_PEERS`` for peers (semicolon list); ``ROS_DISCOVERY_SERVER`` and
    ``ROS_SUPER_CLIENT`` (so the graph lists every node) for a Discovery Server; a
    generated profile (the network profile with an interface allowlist, a datagram size)
    for interfaces or a maximum message size, in Fast DDS 2's dialect with ``fast_dds_2``.
    """
    if env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST") == "LOCALHOST":
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
    if options.peers:
        env["ROS_STATIC_PEERS"] = ";".join(options.peers)
    if options.discovery_server:
        host, port = parse_server(options.discovery_server)
        env["ROS_DISCOVERY_SERVER"] = f"{host}:{port}"
        env["ROS_SUPER_CLIENT"] = "TRUE"
    if options.interfaces or options.max_message_size:
        text = network_profile(base_profile, options.interfaces, options.max_message_size)
        env[profiles_var] = str(write_profile(fast_dds_2_dialect(text) if fast_dds_2
                                              else text))
