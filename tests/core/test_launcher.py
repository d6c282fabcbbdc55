"""The launcher's command lines and start gate (no ROS started)."""

import pytest

from seesaw_ros.errors import ParameterError
from seesaw_ros.launcher import (
    FASTDDS_NETWORK_PROFILE,
    FASTDDS_PROFILE,
    Rig,
    node_command,
    rig_environment,
)
from seesaw_ros.topics import TOPICS, recorded_topics


def test_gate_counts_only_consumers_that_subscribe():
    """The simulator waits for the analysis node, the wind node and the recorder only on
    the topics the recorder records."""
    order = ("recorder", "analysis", "wind", "simulator")
    assert Rig(nodes=order)._consumers(order) == {"state": 2, "wind/applied": 2}
    only_state = Rig(nodes=order, parameters={"recorder": {"topics": ["state", "/clock"]}})
    assert only_state._consumers(order) == {"state": 2, "wind/applied": 1}
    no_state = Rig(nodes=order, parameters={"recorder": {"exclude": ["state"]}},
                   extra_state_subscribers=1)
    assert no_state._consumers(order) == {"state": 2, "wind/applied": 2}
    assert Rig()._consumers(("simulator",)) == {"state": 0, "wind/applied": 0}


def test_recorded_topics_selection():
    """Default all; names, regex and exclusions narrow it; mistakes are ParameterErrors."""
    assert [t.name for t in recorded_topics()] == [t.name for t in TOPICS]
    assert [t.name for t in recorded_topics(regex="^wind/")] == [
        "wind/applied", "wind/schedule", "wind/status", "wind/progress"]
    assert [t.name for t in recorded_topics(["state", "/clock"], exclude=["/clock"])] == ["state"]
    with pytest.raises(ParameterError, match="'sate' is not a rig topic"):
        recorded_topics(["sate"])
    with pytest.raises(ParameterError, match="not a regular expression"):
        recorded_topics(regex="(")
    with pytest.raises(ParameterError, match="no topic left"):
        recorded_topics(["state"], exclude=["state"])


def test_localhost_by_default_and_namespaced_clock():
    """Children discover over localhost unless --network; a namespace remaps /clock."""
    assert rig_environment(base={})["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert rig_environment(base={"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"})[
        "ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert rig_environment(network=True, base={})["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    cmd = node_command("analysis", namespace="rig1", parameters={"amplitude_on": 0.05})
    assert cmd[cmd.index("-r") + 1] == "__ns:=/rig1"
    assert "/clock:=/rig1/clock" in cmd and "use_sim_time:=true" in cmd
    assert "amplitude_on:=0.05" in cmd
    assert "/clock:=" not in " ".join(node_command("simulator"))


def test_rig_processes_get_the_fastdds_profile_unless_the_user_has_one():
    import xml.etree.ElementTree as ET

    env = rig_environment(base={})
    assert env["FASTDDS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_PROFILE)
    net = rig_environment(network=True, base=env)
    assert net["FASTDDS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_NETWORK_PROFILE)
    assert rig_environment(base=net)["FASTDDS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_PROFILE)
    # The files ship with the package: the writers' heartbeat period and the participants'
    # announcement timing in both; the localhost one adds a UDPv4 transport limited to
    # 127.0.0.1 (rmw_fastrtps adds shared memory itself in LOCALHOST mode).
    ns = {"d": "http://www.eprosima.com"}
    for profile in (FASTDDS_PROFILE, FASTDDS_NETWORK_PROFILE):
        root = ET.parse(profile).getroot()

        def duration(path: str, root=root) -> tuple[str, str]:
            node = root.find(path, ns)
            return node.findtext("d:sec", namespaces=ns), node.findtext("d:nanosec", namespaces=ns)

        assert duration("d:profiles/d:data_writer/d:times/d:heartbeat_period") == (
            "0", "50000000")
        disc = "d:profiles/d:participant/d:rtps/d:builtin/d:discovery_config"
        assert duration(f"{disc}/d:leaseAnnouncement") == ("0", "500000000")
        assert root.findtext(f"{disc}/d:initialAnnouncements/d:count", namespaces=ns) == "20"
        rtps = root.find("d:profiles/d:participant/d:rtps", ns)
        assert [c.tag.split("}")[1] for c in rtps.find("d:builtin", ns)] == ["discovery_config"]
        assert sorted(c.tag.split("}")[1] for c in root.find(disc, ns)) == [
            "initialAnnouncements", "leaseAnnouncement"]
        tags = [c.tag.split("}")[1] for c in rtps]
        descriptors = root.findall("d:profiles/d:transport_descriptors/d:transport_descriptor", ns)
        if profile == FASTDDS_NETWORK_PROFILE:
            assert tags == ["builtin"] and not descriptors
            continue
        assert tags == ["userTransports", "useBuiltinTransports", "builtin"]
        assert rtps.findtext("d:useBuiltinTransports", namespaces=ns) == "false"
        (udp,) = descriptors
        assert udp.findtext("d:type", namespaces=ns) == "UDPv4"
        assert [a.text for a in udp.findall("d:interfaceWhiteList/d:address", ns)] == [
            "127.0.0.1"]
        assert [t.text for t in rtps.findall("d:userTransports/d:transport_id", ns)] == [
            udp.findtext("d:transport_id", namespaces=ns)]
    own = rig_environment(base={"FASTDDS_DEFAULT_PROFILES_FILE": "/etc/mine.xml"})
    assert own["FASTDDS_DEFAULT_PROFILES_FILE"] == "/etc/mine.xml"
