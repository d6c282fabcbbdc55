"""The launcher's command lines and start gate (no ROS started)."""

import pytest

from seesaw_ros.errors import ParameterError
from seesaw_ros.launcher import (
    FASTDDS_NETWORK_PROFILE,
    FASTDDS_PROFILE,
    LaunchError,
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


def test_fast_dds_2_gets_the_profile_in_its_own_variable_and_dialect():
    """Fast DDS 2 (Humble to Jazzy) reads FASTRTPS_DEFAULT_PROFILES_FILE and drops a file
    with Fast DDS 3 names in it (heartbeat_period): the rig writes it the same profile with
    the camel-case names, for localhost, the network, and an allowlist alike."""
    import xml.etree.ElementTree as ET

    from seesaw_ros.network import NetworkOptions, network_profile

    def tags(path: str) -> list[str]:
        return [el.tag.rsplit("}", 1)[-1] for el in ET.parse(path).getroot().iter()]

    def renamed(base: str) -> list[str]:
        return [{"heartbeat_period": "heartbeatPeriod"}.get(t, t) for t in tags(base)]

    local = rig_environment(base={"ROS_DISTRO": "jazzy"})
    assert "FASTDDS_DEFAULT_PROFILES_FILE" not in local
    assert tags(local["FASTRTPS_DEFAULT_PROFILES_FILE"]) == renamed(str(FASTDDS_PROFILE))
    net = rig_environment(network=True, base=local)
    assert tags(net["FASTRTPS_DEFAULT_PROFILES_FILE"]) == renamed(str(FASTDDS_NETWORK_PROFILE))
    # Back to localhost from the network profile: it is the rig's own, so it is replaced.
    assert rig_environment(base=net)["FASTRTPS_DEFAULT_PROFILES_FILE"] == \
        local["FASTRTPS_DEFAULT_PROFILES_FILE"]
    allow = rig_environment(network=NetworkOptions(interfaces=("eth0",),
                                                   max_message_size=1400),
                            base={"ROS_DISTRO": "jazzy"})
    path = allow["FASTRTPS_DEFAULT_PROFILES_FILE"]
    kilted = ET.fromstring(network_profile(FASTDDS_NETWORK_PROFILE, ("eth0",), 1400).split(
        "\n", 1)[1])
    assert tags(path) == [{"heartbeat_period": "heartbeatPeriod"}.get(el.tag.rsplit("}")[-1],
                                                                      el.tag.rsplit("}")[-1])
                          for el in kilted.iter()]
    assert "heartbeat_period" not in open(path, encoding="utf-8").read()
    # A user's own file in Fast DDS 2's variable wins, as in Fast DDS 3's.
    own = rig_environment(base={"ROS_DISTRO": "jazzy",
                                "FASTRTPS_DEFAULT_PROFILES_FILE": "/etc/mine.xml"})
    assert own["FASTRTPS_DEFAULT_PROFILES_FILE"] == "/etc/mine.xml"
    with pytest.raises(LaunchError, match=r"FASTRTPS_DEFAULT_PROFILES_FILE=/etc/mine\.xml"):
        rig_environment(network=NetworkOptions(interfaces=("eth0",)), base=own)
    # Fast DDS 3 (Kilted) keeps the shipped file itself.
    assert rig_environment(base={"ROS_DISTRO": "kilted"})[
        "FASTDDS_DEFAULT_PROFILES_FILE"] == str(FASTDDS_PROFILE)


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
            # Fast DDS's own transports, with 4 MB socket buffers.
            assert tags == ["builtinTransports", "builtin"] and not descriptors
            builtin = rtps.find("d:builtinTransports", ns)
            assert (builtin.text, builtin.attrib) == ("DEFAULT", {"sockets_size": "4194304"})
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


def test_string_parameters_are_quoted_to_arrive_verbatim():
    """Every ``-p`` value reads back (as YAML, as rcl reads it) exactly as given."""
    import yaml

    values = {"output": "runs/x #1", "hash": "#x", "colon": "a: b", "bracket": "[",
              "json": '{"action": "start", "name": "é"}', "quotes": "it's \"q\"",
              "empty": "", "number_text": "1.5", "true_text": "true", "newline": "a\nb",
              "topics": ["state", "a:b", "#c"], "n": 3, "x": 0.5, "flag": True}
    cmd = node_command("recorder", parameters=values)
    got = {}
    for i, word in enumerate(cmd):
        if cmd[i - 1] == "-p" and word.split(":=", 1)[0] in values:
            key, text = word.split(":=", 1)
            got[key] = yaml.safe_load(text)
    assert got == values


def test_describe_exits_names_the_node_its_code_and_the_last_error_line(tmp_path):
    """A node that exited non-zero is one line: name, code, last error line of its log."""
    from seesaw_ros.launcher import last_error_line

    (tmp_path / "recorder.log").write_text(
        "recording 12 topics\nTraceback (most recent call last):\n  File 'x', line 1\n"
        "OSError: [Errno 28] No space left on device\n\n", encoding="utf-8")
    (tmp_path / "wind.log").write_text("started\nstill fine\n", encoding="utf-8")
    rig = Rig(log_dir=tmp_path)
    text = rig.describe_exits({"recorder": 1, "simulator": 0, "wind": -9, "analysis": 2})
    assert text.splitlines() == [
        f"recorder exited with code 1: OSError: [Errno 28] No space left on device "
        f"(log: {tmp_path / 'recorder.log'})",
        f"wind killed by SIGKILL: still fine (log: {tmp_path / 'wind.log'})",
        f"analysis exited with code 2 (log: {tmp_path / 'analysis.log'})"]
    assert Rig().describe_exits({"recorder": 1, "wind": 3}, sep="; ") == (
        "recorder exited with code 1; wind exited with code 3")
    assert last_error_line(tmp_path / "missing.log") == ""


def test_stop_signals_record_the_first_signal_and_restore_the_handlers():
    """INT, TERM and HUP only set `received` while active; SIGHUP ignored (nohup) stays so."""
    import os
    import signal

    from seesaw_ros.launcher import StopSignals

    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a script's background job
        with StopSignals() as stop:
            assert not stop.requested
            os.kill(os.getpid(), signal.SIGINT)
            os.kill(os.getpid(), signal.SIGHUP)
            assert stop.received == signal.SIGINT
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
        signal.signal(signal.SIGHUP, signal.SIG_IGN)  # nohup
        with StopSignals() as stop:
            assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGTERM)
            assert stop.received == signal.SIGTERM
    finally:
        for s, h in before.items():
            signal.signal(s, h)


def test_the_python_3_10_form_keeps_the_working_directory_off_sys_path(tmp_path):
    """Without -P (Python 3.10) nodes still run with the working directory off sys.path: a
    module there named like the one to run is not found, while an installed one runs."""
    import subprocess
    import sys

    from seesaw_ros.launcher import _RUN_MODULE_SAFELY

    (tmp_path / "shadow_probe.py").write_text("print('ran from cwd')\n", encoding="utf-8")
    shadow = subprocess.run([sys.executable, "-c", _RUN_MODULE_SAFELY, "shadow_probe"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert shadow.returncode != 0 and "ran from cwd" not in shadow.stdout
    assert "No module named shadow_probe" in shadow.stderr
    ok = subprocess.run([sys.executable, "-c", _RUN_MODULE_SAFELY, "json.tool", "-", "x"],
                        cwd=tmp_path, input='{"a": 1}', capture_output=True, text=True,
                        timeout=60)
    assert ok.returncode == 0, ok.stderr
