"""BagWriter: round trips over storage x version x compression, metadata, options, splitting."""

from __future__ import annotations

import threading
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosHistory, QosReliability

from seesaw_ros.bag import BagWriter, bag_info, message_definition, open_bag
from seesaw_ros.bag.typestore import typestore
from seesaw_ros.bag.writer import MIN_SPLIT_BYTES
from seesaw_ros.errors import BagError
from tests.core.bag.samples import (
    STATE,
    STEP_NS,
    TOPICS,
    Written,
    state_message,
    stream,
    write_stream,
)

CASES = [
    (storage, version, compression)
    for storage in ("mcap", "sqlite3")
    for version in (8, 9)
    for compression in (None, "zstd")
]

QOS_V9 = [
    {
        "history": "keep_last",
        "depth": 10,
        "reliability": "reliable",
        "durability": "transient_local",
        "deadline": {"sec": 0, "nsec": 0},
        "lifespan": {"sec": 0, "nsec": 0},
        "liveliness": "automatic",
        "liveliness_lease_duration": {"sec": 0, "nsec": 0},
        "avoid_ros_namespace_conventions": False,
    }
]


@pytest.fixture(scope="module")
def messages() -> list[Written]:
    return list(stream(300))


def _write(path: Path, messages: list[Written], **options: object) -> BagWriter:
    with BagWriter(path, **options) as writer:  # type: ignore[arg-type]
        write_stream(writer, messages)
    return writer


@pytest.mark.parametrize(("storage", "version", "compression"), CASES)
def test_round_trip_is_byte_identical(
    tmp_path: Path, messages: list[Written], storage: str, version: int, compression: str | None
) -> None:
    """Every message comes back with its topic, type, stamp and exact bytes, in order."""
    path = tmp_path / "bag"
    writer = _write(
        path,
        messages,
        storage=storage,
        version=version,
        compression=compression,
        flush_every_bytes=16 * 1024,
    )
    assert writer.counts == Counter(m.topic for m in messages)
    assert writer.flushed_message_count == writer.message_count == len(messages)
    with open_bag(path) as bag:
        got = [tuple(m) for m in bag]
        assert got == [tuple(m) for m in messages]
        first_state = next(m for m in bag.messages(topics=["/rig/state"]))
        decoded = bag.deserialize(first_state)
    np.testing.assert_array_equal(decoded.data, state_message(0).data)
    assert [d.label for d in decoded.layout.dim] == ["samples", "t,psi,dpsi,w,dw,u"]


@pytest.mark.parametrize(("storage", "version", "compression"), CASES)
def test_metadata_yaml_has_what_ros2_bag_info_reads(
    tmp_path: Path, messages: list[Written], storage: str, version: int, compression: str | None
) -> None:
    """metadata.yaml carries every field rosbag2's decoder reads for that version."""
    path = tmp_path / "bag"
    _write(
        path,
        messages,
        storage=storage,
        version=version,
        compression=compression,
        custom_metadata={"run": "r1", "q": "1.022"},
    )
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == version
    assert info["storage_identifier"] == storage
    suffix = ".mcap" if storage == "mcap" else ".db3"
    assert info["relative_file_paths"] == [f"bag_0{suffix}"]
    assert (path / f"bag_0{suffix}").is_file()
    assert info["message_count"] == len(messages)
    assert info["starting_time"] == {"nanoseconds_since_epoch": 0}
    assert info["duration"] == {"nanoseconds": messages[-1].timestamp_ns}
    expected_compression = ("zstd", "message") if storage == "sqlite3" and compression else ("", "")
    assert (info["compression_format"], info["compression_mode"]) == expected_compression
    assert info["files"] == [
        {
            "path": f"bag_0{suffix}",
            "starting_time": {"nanoseconds_since_epoch": 0},
            "duration": {"nanoseconds": messages[-1].timestamp_ns},
            "message_count": len(messages),
        }
    ]
    assert info["custom_data"] == {"run": "r1", "q": "1.022"}
    assert info["ros_distro"] == "kilted"
    counts = Counter(m.topic for m in messages)
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(topics) == set(TOPICS)
    for name, entry in topics.items():
        meta = entry["topic_metadata"]
        assert entry["message_count"] == counts[name]
        assert meta["type"] == TOPICS[name]
        assert meta["serialization_format"] == "cdr"
        assert meta["type_description_hash"] == typestore().hash_rihs01(TOPICS[name])
        assert meta["offered_qos_profiles"] == ("" if version == 8 else [])


@pytest.mark.parametrize("version", [8, 9])
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_offered_qos_is_stored_in_the_versions_form(
    tmp_path: Path, storage: str, version: int
) -> None:
    """v8 stores QoS as a YAML string of integer enums, v9 as a list of named enums."""
    path = tmp_path / "bag"
    with BagWriter(path, storage=storage, version=version) as writer:
        handle = writer.add_topic("/rig/metadata", "std_msgs/msg/String", qos=QOS_V9)
        writer.write(handle, 5, next(stream(1)).data)
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    stored = info["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"]
    if version == 9:
        assert stored == QOS_V9
    else:
        assert isinstance(stored, str)
        parsed = yaml.safe_load(stored)
        # rmw enum values: KEEP_LAST=1, RELIABLE=1, TRANSIENT_LOCAL=1, AUTOMATIC=1
        assert parsed[0]["history"] == 1
        assert parsed[0]["reliability"] == 1
        assert parsed[0]["durability"] == 1
        assert parsed[0]["depth"] == 10
    with AnyReader([path], default_typestore=typestore()) as reader:
        (qos,) = reader.connections[0].ext.offered_qos_profiles
    assert qos.history == QosHistory.KEEP_LAST
    assert qos.reliability == QosReliability.RELIABLE
    assert qos.durability == QosDurability.TRANSIENT_LOCAL
    assert qos.depth == 10


def test_qos_given_as_yaml_string_equals_list(tmp_path: Path) -> None:
    """A rosbag2 YAML string of profiles is accepted and stored like the same list."""
    text = yaml.safe_dump(QOS_V9)
    with BagWriter(tmp_path / "a") as writer:
        writer.add_topic("/x", "std_msgs/msg/Float64", qos=text)
    info = yaml.safe_load((tmp_path / "a" / "metadata.yaml").read_text())
    stored = info["rosbag2_bagfile_information"]["topics_with_message_count"][0]
    assert stored["topic_metadata"]["offered_qos_profiles"] == QOS_V9


def test_bad_qos_names_the_topic(tmp_path: Path) -> None:
    """A QoS entry missing keys raises BagError naming the topic."""
    with BagWriter(tmp_path / "a") as writer, pytest.raises(BagError, match="'/x'"):
        writer.add_topic("/x", "std_msgs/msg/Float64", qos=[{"history": "keep_last"}])


def test_existing_bag_is_not_overwritten(tmp_path: Path, messages: list[Written]) -> None:
    """An existing bag raises BagError unless overwrite=True; overwrite replaces it."""
    path = tmp_path / "bag"
    _write(path, messages[:10])
    with pytest.raises(BagError, match="exists already; replace it with --overwrite"):
        BagWriter(path)
    with open_bag(path) as bag:
        assert bag.message_count == 10
    _write(path, messages[:4], overwrite=True)
    with open_bag(path) as bag:
        assert bag.message_count == 4


def test_overwrite_refuses_directories_that_are_not_bags(tmp_path: Path) -> None:
    """overwrite=True never deletes a directory holding foreign files, nor a plain file."""
    folder = tmp_path / "notes"
    folder.mkdir()
    (folder / "thesis.tex").write_text("keep me")
    with pytest.raises(BagError, match="refusing to delete"):
        BagWriter(folder, overwrite=True)
    assert (folder / "thesis.tex").read_text() == "keep me"
    plain = tmp_path / "file.txt"
    plain.write_text("x")
    with pytest.raises(BagError, match="not a bag directory"):
        BagWriter(plain, overwrite=True)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_split_by_size(tmp_path: Path, storage: str) -> None:
    """Files split before they would pass split_max_bytes; reading the directory gives all."""
    messages = list(stream(1500))
    limit = max(sum(len(m.data) for m in messages) // 4, MIN_SPLIT_BYTES[storage])
    path = tmp_path / "bag"
    writer = _write(path, messages, storage=storage, split_max_bytes=limit)
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    files = info["files"]
    assert len(files) >= 4
    assert [f["path"] for f in files] == list(writer.files) == info["relative_file_paths"]
    assert sum(f["message_count"] for f in files) == len(messages)
    start = 0
    for entry in files:
        chunk = messages[start : start + entry["message_count"]]
        assert sum(len(m.data) for m in chunk) <= limit
        assert entry["starting_time"]["nanoseconds_since_epoch"] == chunk[0].timestamp_ns
        start += entry["message_count"]
    with open_bag(path) as bag:
        assert [tuple(m) for m in bag] == [tuple(m) for m in messages]
    for entry in files:
        with open_bag(path / entry["path"]) as single:
            assert single.message_count == entry["message_count"]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_split_by_duration(tmp_path: Path, messages: list[Written], storage: str) -> None:
    """A new file starts when a message is split_max_duration_ns after the file's first."""
    span = 50 * STEP_NS
    path = tmp_path / "bag"
    _write(path, messages, storage=storage, split_max_duration_ns=span)
    files = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"][
        "files"
    ]
    assert [f["starting_time"]["nanoseconds_since_epoch"] for f in files] == [
        k * span for k in range(len(messages) // 50)
    ]
    assert all(f["duration"]["nanoseconds"] == span - STEP_NS for f in files)
    assert all(f["message_count"] == 50 for f in files)
    with open_bag(path) as bag:
        assert [tuple(m) for m in bag] == [tuple(m) for m in messages]


@pytest.mark.parametrize("flush_ns", [None, 7 * STEP_NS])
def test_flush_policy_bounds_the_pending_batch(
    tmp_path: Path, messages: list[Written], flush_ns: int | None
) -> None:
    """Unflushed messages always span < flush_every_ns and < flush_every_bytes, and no flush
    happens before a batch reaches one of the two (MCAP counts 31 header bytes a message)."""
    flush_bytes = 5000
    limit_ns = flush_ns or 2**63

    def size(batch: list[Written]) -> int:
        return sum(len(m.data) + 31 for m in batch)

    def span(batch: list[Written]) -> int:
        return batch[-1].timestamp_ns - batch[0].timestamp_ns

    with BagWriter(tmp_path / "b", flush_every_ns=flush_ns, flush_every_bytes=flush_bytes) as w:
        handles = {name: w.add_topic(name, t) for name, t in TOPICS.items()}
        flushes = 0
        for i, m in enumerate(messages):
            before = w.flushed_message_count
            w.write(handles[m.topic], m.timestamp_ns, m.data)
            if w.flushed_message_count != before:
                flushes += 1
                assert w.flushed_message_count == i + 1
                batch = messages[before : i + 1]
                assert size(batch) >= flush_bytes or span(batch) >= limit_ns
            pending = messages[w.flushed_message_count : i + 1]
            if pending:
                assert span(pending) < limit_ns
                assert size(pending) < flush_bytes
    assert flushes >= size(messages) // (flush_bytes + max(size([m]) for m in messages))


def test_explicit_flush(tmp_path: Path, messages: list[Written]) -> None:
    """flush() makes every message written so far count as flushed."""
    with BagWriter(tmp_path / "b") as writer:
        handles = {name: writer.add_topic(name, t) for name, t in TOPICS.items()}
        for m in messages[:5]:
            writer.write(handles[m.topic], m.timestamp_ns, m.data)
        assert writer.flushed_message_count == 0
        writer.flush()
        assert writer.flushed_message_count == 5


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"storage": "rosbag1"}, "storage 'rosbag1' is not supported"),
        ({"version": 5}, "version 5 is not supported"),
        ({"compression": "lz4"}, "compression 'lz4' is not supported"),
        ({"split_max_bytes": 0}, "split_max_bytes must be a positive integer or None, got 0"),
        ({"split_max_duration_ns": -1}, "split_max_duration_ns must be a positive"),
        ({"split_max_bytes": 1000}, "split_max_bytes 1000 is below the mcap minimum of 1024"),
        ({"flush_every_ns": 0.5}, "flush_every_ns must be a positive integer"),
        ({"flush_every_bytes": None}, "flush_every_bytes must be a positive integer, got None"),
        ({"fsync_every_s": -1.0}, "fsync_every_s must be a number >= 0 or None, got -1.0"),
        ({"custom_metadata": {"gain": 2.0}}, r"custom_metadata\['gain'\] = 2.0 must be a string"),
        ({"custom_metadata": {"": "x"}}, "custom_metadata key '' must be a non-empty string"),
    ],
)
def test_invalid_options_raise(tmp_path: Path, options: dict[str, object], match: str) -> None:
    """Each invalid option raises BagError naming the option and value; nothing is created."""
    with pytest.raises(BagError, match=match):
        BagWriter(tmp_path / "bag", **options)  # type: ignore[arg-type]
    assert not (tmp_path / "bag").exists()


def test_add_topic_errors_and_idempotence(tmp_path: Path) -> None:
    """Bad names or types raise; re-adding a topic with its type returns the same handle."""
    with BagWriter(tmp_path / "b") as writer:
        with pytest.raises(BagError, match="topic name 'state' must be a fully qualified"):
            writer.add_topic("state", STATE)
        with pytest.raises(BagError, match="'std_msgs/Float64' is not of the form"):
            writer.add_topic("/x", "std_msgs/Float64")
        with pytest.raises(BagError, match="'my_msgs/msg/Thing' is not in the ROS2_KILTED"):
            writer.add_topic("/x", "my_msgs/msg/Thing")
        first = writer.add_topic("/x", "std_msgs/msg/Float64")
        assert writer.add_topic("/x", "std_msgs/msg/Float64") == first
        with pytest.raises(BagError, match="'/x' was added as 'std_msgs/msg/Float64'"):
            writer.add_topic("/x", "std_msgs/msg/String")


def test_explicit_definition_for_types_outside_the_typestore(tmp_path: Path) -> None:
    """A type unknown to the typestore is written with the definition the caller passes."""
    known = message_definition("std_msgs/msg/Float64")
    custom = known._replace(msgtype="rig_msgs/msg/Gain", type_hash="")
    path = tmp_path / "b"
    with BagWriter(path) as writer:
        handle = writer.add_topic("/gain", "rig_msgs/msg/Gain", definition=custom)
        writer.write(handle, 1, next(stream(1)).data[:4] + b"\x00" * 8)
    with open_bag(path) as bag:
        (message,) = list(bag)
        assert message.msgtype == "rig_msgs/msg/Gain"
        assert bag.deserialize(message).data == 0.0


def test_write_errors(tmp_path: Path) -> None:
    """Bad stamps, non-bytes data, foreign handles and writes after close raise BagError."""
    other = BagWriter(tmp_path / "other")
    foreign = other.add_topic("/y", "std_msgs/msg/Float64")
    other.close()
    writer = BagWriter(tmp_path / "b")
    handle = writer.add_topic("/x", "std_msgs/msg/Float64")
    data = b"\x00\x01\x00\x00" + b"\x00" * 8
    with pytest.raises(BagError, match="timestamp_ns must be an integer"):
        writer.write(handle, 1.5, data)  # type: ignore[arg-type]
    with pytest.raises(BagError, match=r"timestamp_ns -1 is outside \[0, 2\*\*63\)"):
        writer.write(handle, -1, data)
    with pytest.raises(BagError, match="data must be bytes-like"):
        writer.write(handle, 1, "text")  # type: ignore[arg-type]
    with pytest.raises(BagError, match="was not returned by add_topic"):
        writer.write(foreign._replace(topic="/x", id=7), 1, data)
    writer.write(handle, np.int64(3), memoryview(data))  # type: ignore[arg-type]
    writer.close()
    assert writer.close().message_count == 1
    with pytest.raises(BagError, match="bag writer is closed"):
        writer.write(handle, 4, data)
    with open_bag(tmp_path / "b") as bag:
        assert [(m.timestamp_ns, m.data) for m in bag] == [(3, data)]


def test_exception_inside_with_block_keeps_written_data(
    tmp_path: Path, messages: list[Written]
) -> None:
    """Leaving the with-block by an exception still closes the bag with what was written."""
    path = tmp_path / "b"
    with pytest.raises(RuntimeError, match="node crashed"), BagWriter(path) as writer:
        write_stream(writer, messages[:20])
        raise RuntimeError("node crashed")
    with open_bag(path) as bag:
        assert [tuple(m) for m in bag] == [tuple(m) for m in messages[:20]]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_concurrent_writers_lose_nothing(
    tmp_path: Path, messages: list[Written], storage: str
) -> None:
    """Writes from four threads all land; per-topic counts match."""
    path = tmp_path / "b"
    with BagWriter(path, storage=storage, flush_every_bytes=8192) as writer:
        handles = {name: writer.add_topic(name, t) for name, t in TOPICS.items()}
        parts = [messages[k::4] for k in range(4)]

        def run(part: list[Written]) -> None:
            for m in part:
                writer.write(handles[m.topic], m.timestamp_ns, m.data)

        threads = [threading.Thread(target=run, args=(p,)) for p in parts]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    with open_bag(path) as bag:
        assert sorted(tuple(m) for m in bag) == sorted(tuple(m) for m in messages)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_empty_bag_is_valid_but_refused_by_open_bag(tmp_path: Path, storage: str) -> None:
    """A closed bag without messages is valid; open_bag refuses it, bag_info reports it."""
    path = tmp_path / "b"
    with BagWriter(path, storage=storage) as writer:
        writer.add_topic("/x", "std_msgs/msg/Float64")
    with pytest.raises(BagError, match="bag holds no messages"):
        open_bag(path)
    info = bag_info(path)
    assert info.message_count == 0
    assert [(t.name, t.message_count) for t in info.topics] == [("/x", 0)]


def test_set_custom_metadata_before_close(tmp_path: Path) -> None:
    """Entries set while recording reach metadata.yaml; non-strings are refused."""
    path = tmp_path / "b"
    with BagWriter(path, custom_metadata={"a": "1"}) as writer:
        writer.set_custom_metadata("status", "completed")
        with pytest.raises(BagError, match=r"custom_metadata\['n'\] = 3 must be a string"):
            writer.set_custom_metadata("n", 3)  # type: ignore[arg-type]
    assert bag_info(path).custom_metadata == {"a": "1", "status": "completed"}
