"""Network options: environment, generated allowlist profile, argument checks (no ROS)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from seesaw_ros.cli.discovery import prefix_item, prefixes
from seesaw_ros.errors import SeesawError
from seesaw_ros.launcher import (
    FASTDDS_NETWORK_PROFILE, FASTDDS_PROFILE, LaunchError, Rig, rig_environment,
)
from seesaw_ros.network import NetworkError, NetworkOptions, network_profile, parse_server

NS = {"d": "http://www.eprosima.com"}


def _tree(node: ET.Element) -> list[tuple[str, str]]:
    return [(e.tag, (e.text or "").strip()) for e in node.iter()]


def test_each_option_sets_its_variables_and_localhost_clears_them():
    peers = rig_environment(network=NetworkOptions(peers=("10.0.0.2", "lab-ws")), base={})
    assert peers["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert peers["ROS_STATIC_PEERS"] == "10.0.0.2;lab-ws"
    assert peers["FASTDDS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_NETWORK_PROFILE)
    server = rig_environment(network=NetworkOptions(discovery_server="10.0.0.1"), base={})
    assert server["ROS_DISCOVERY_SERVER"] == "10.0.0.1:11811"
    assert server["ROS_SUPER_CLIENT"] == "TRUE"
    # Without a network option nothing of it survives: the rig stays on this host.
    local = rig_environment(base={**peers, **server})
    assert local["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert not {"ROS_STATIC_PEERS", "ROS_DISCOVERY_SERVER", "ROS_SUPER_CLIENT"} & set(local)
    assert local["FASTDDS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_PROFILE)


def test_interface_profile_keeps_the_timings_and_only_those_interfaces():
    env = rig_environment(network=NetworkOptions(interfaces=("eth0", "eth2")), base={})
    path = Path(env["FASTDDS_DEFAULT_PROFILES_FILE"])
    assert path.read_text(encoding="utf-8") == network_profile(FASTDDS_NETWORK_PROFILE,
                                                                 ("eth0", "eth2"))
    root = ET.parse(path).getroot()
    base = ET.parse(FASTDDS_NETWORK_PROFILE).getroot()
    for tag in ("d:profiles/d:participant/d:rtps/d:builtin", "d:profiles/d:data_writer"):
        assert _tree(root.find(tag, NS)) == _tree(base.find(tag, NS))
    rtps = root.find("d:profiles/d:participant/d:rtps", NS)
    assert rtps.findtext("d:useBuiltinTransports", namespaces=NS) == "false"
    (desc,) = root.findall("d:profiles/d:transport_descriptors/d:transport_descriptor", NS)
    assert desc.findtext("d:type", namespaces=NS) == "UDPv4"
    assert [i.text for i in desc.findall("d:interfaceWhiteList/d:interface", NS)] == [
        "eth0", "eth2"]
    assert rtps.find("d:builtinTransports", NS) is None
    assert [desc.findtext(f"d:{k}BufferSize", namespaces=NS) for k in ("send", "receive")] == [
        "4194304", "4194304"]
    assert rtps.findtext("d:userTransports/d:transport_id", namespaces=NS) == \
        desc.findtext("d:transport_id", namespaces=NS)
    # A user's own profile decides transports: an allowlist cannot be added to it.
    with pytest.raises(LaunchError, match="--max-message-size need the rig's Fast DDS profile"):
        rig_environment(network=NetworkOptions(interfaces=("eth0",)),
                        base={"FASTDDS_DEFAULT_PROFILES_FILE": "/etc/mine.xml"})


def test_message_size_goes_on_the_transports():
    env = rig_environment(network=NetworkOptions(max_message_size=1400), base={})
    root = ET.parse(env["FASTDDS_DEFAULT_PROFILES_FILE"]).getroot()
    rtps = root.find("d:profiles/d:participant/d:rtps", NS)
    builtin = rtps.find("d:builtinTransports", NS)
    assert (builtin.text, builtin.attrib) == ("DEFAULT", {"sockets_size": "4194304",
                                                          "max_msg_size": "1400"})
    both = ET.fromstring(network_profile(FASTDDS_NETWORK_PROFILE, ("eth0",), 1400).split(
        "?>", 1)[1])
    desc = both.find("d:profiles/d:transport_descriptors/d:transport_descriptor", NS)
    assert desc.findtext("d:maxMessageSize", namespaces=NS) == "1400"


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"interfaces": ("eth0; rm",)}, "--interface 'eth0; rm' is not an interface name"),
    ({"peers": ("10.0.0.2:7400",)}, "--peers '10.0.0.2:7400' is neither an IP address"),
    ({"discovery_server": "10.0.0.1:0"}, "the port must be 1..65535"),
    ({"discovery_server": "x", "peers": ("y",)}, "exclude each other"),
    ({"max_message_size": 100}, "--max-message-size 100: give 576..65500 bytes"),
])
def test_bad_network_options_name_the_option_and_value(kwargs, match):
    with pytest.raises(NetworkError, match=match):
        NetworkOptions(**kwargs)


def test_server_address_and_node_placement_parse():
    assert parse_server("lab-sim") == ("lab-sim", 11811)
    assert parse_server("10.0.0.1:12000") == ("10.0.0.1", 12000)
    assert parse_server("::1:11811") == ("::1", 11811)
    item = prefix_item("simulator,wind=ip netns exec 'host a'")
    assert item == (("simulator", "wind"), ["ip", "netns", "exec", "host a"])
    assert prefixes([item]) == {"simulator": item[1], "wind": item[1]}
    with pytest.raises(SeesawError, match="node 'wind' is placed twice"):
        prefixes([item, prefix_item("wind=ssh x")])
    with pytest.raises(LaunchError, match="does not start"):
        Rig(nodes=("simulator",), prefixes={"wind": ["true"]}).start()
