"""The replay node and hostile or damaged bags: no code from a bag, one line on a bad chunk."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from mcap.reader import make_reader

from seesaw_ros.launcher import node_command, rig_environment

from .rig import namespace

pytestmark = pytest.mark.ros

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "bags" / "no-absorber"


def _evil_bag(tmp_path: Path, msgtype: str) -> Path:
    """A bag, written with rosbags, whose one topic has type `msgtype` (defined in the bag)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_KILTED)
    store.register(get_types_from_msg("float64 x", msgtype))
    bag = tmp_path / "evilbag"
    writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conn = writer.add_connection("/state", msgtype, typestore=store)
    cls = store.types[msgtype]
    for i in range(3):
        writer.write(conn, (i + 1) * 10**9, store.serialize_cdr(cls(x=float(i)), msgtype))
    writer.close()
    return bag


@pytest.mark.parametrize("msgtype", ["evil/msg/Foo", "std_msgs/msg/Evil"])
def test_a_bag_type_never_imports_code_from_the_working_directory(tmp_path: Path,
                                                                  msgtype: str) -> None:
    """A package ``evil/`` (and a fake ``std_msgs/``) beside the bag, in the cwd of the replay
    process (``python -m`` puts it on sys.path first): no marker file, one line, exit 2."""
    bag = _evil_bag(tmp_path, msgtype)
    marker = tmp_path / "marker"
    for pkg in ("evil", "std_msgs"):
        (tmp_path / pkg / "msg").mkdir(parents=True)
        code = f"open({str(marker)!r}, 'a').write({pkg!r})\n"
        (tmp_path / pkg / "__init__.py").write_text(code)
        (tmp_path / pkg / "msg" / "__init__.py").write_text(code + "Foo = Evil = int\n")
    cmd = node_command("replay", namespace=namespace(), parameters={"bag": bag.name})
    proc = subprocess.run(cmd, cwd=tmp_path, env=rig_environment(), capture_output=True,
                          text=True, timeout=60, check=False)
    assert not marker.exists(), marker.read_text()
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    pkg = msgtype.split("/")[0]
    if pkg == "evil":
        want = (f"error: message type {msgtype!r} is not from one of the rig's interface "
                "packages (builtin_interfaces, diagnostic_msgs, geometry_msgs, rosgraph_msgs, "
                "sensor_msgs, std_msgs); it cannot be published")
    else:
        want = f"error: message type {msgtype!r} is not a message of the installed std_msgs"
    assert lines == [want], proc.stderr


def test_a_bad_chunk_stops_the_replay_with_one_line(tmp_path: Path) -> None:
    """A byte flipped in chunk 2 of the example bag: the messages before it are delivered,
    then one ``error:`` line, exit 1, no stack dump."""
    import rclpy
    from rclpy.node import Node
    from std_msgs.msg import Float64MultiArray

    from seesaw_ros.nodes.common import topic_qos

    bag = tmp_path / "bad"
    shutil.copytree(EXAMPLE, bag)
    file = next(bag.glob("*.mcap"))
    with file.open("rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert summary is not None
        chunk = summary.chunk_indexes[2]
        before = [(ch.topic, m.log_time) for _, ch, m in reader.iter_messages()
                  if m.log_time < chunk.message_start_time and not ch.topic.endswith("/clock")]
    data = bytearray(file.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length // 2] ^= 0xFF
    file.write_bytes(bytes(data))
    states = sum(t.endswith("/state") for t, _ in before)
    assert states >= 1

    ns = namespace()
    rclpy.init(args=["test"])
    node = Node("replay_listener", namespace=ns)
    got: list[int] = []
    node.create_subscription(Float64MultiArray, "state", lambda m: got.append(1),
                             topic_qos("state"))
    cmd = node_command("replay", namespace=ns, parameters={
        "bag": str(bag), "rate": 0.0, "wait_for_subscribers": ["state"]})
    proc = subprocess.Popen(cmd, env=rig_environment(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        while proc.poll() is None:
            rclpy.spin_once(node, timeout_sec=0.1)
        for _ in range(10):
            rclpy.spin_once(node, timeout_sec=0.05)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        node.destroy_node()
        rclpy.shutdown()
    assert proc.returncode == 1, err
    want = (f"error: {bag}: cannot read bag: ReaderError: Chunk checksum mismatch; replay "
            f"stopped after {len(before)} messages (seesaw-rig bag recover salvages the intact "
            "rest)")
    assert err.strip().splitlines() == [want]
    assert len(got) == states
