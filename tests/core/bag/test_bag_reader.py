"""open_bag: reading split and single-file bags, and a BagError for every kind of bad bag."""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

import pytest

from seesaw_ros.bag import BagWriter, open_bag
from seesaw_ros.errors import BagError
from tests.core.bag.samples import TOPICS, Written, stream, write_stream


@pytest.fixture(scope="module")
def messages() -> list[Written]:
    return list(stream(200))


def _bag(path: Path, messages: list[Written], **options: object) -> Path:
    with BagWriter(path, flush_every_bytes=4096, **options) as writer:  # type: ignore[arg-type]
        write_stream(writer, messages)
    return path


def test_topics_counts_and_time_span(tmp_path: Path, messages: list[Written]) -> None:
    """Topics, per-topic counts, first/last stamps and custom metadata are reported."""
    path = _bag(tmp_path / "b", messages, custom_metadata={"k": "v"})
    with open_bag(path) as bag:
        assert {t.name: t.msgtype for t in bag.topics.values()} == TOPICS
        assert sum(t.message_count for t in bag.topics.values()) == len(messages)
        assert bag.start_ns == messages[0].timestamp_ns
        assert bag.end_ns == messages[-1].timestamp_ns
        assert bag.custom_metadata == {"k": "v"}


def test_filters_by_topic_and_time(tmp_path: Path, messages: list[Written]) -> None:
    """messages() keeps only the asked topics and stamps in [start, stop)."""
    path = _bag(tmp_path / "b", messages)
    lo, hi = messages[20].timestamp_ns, messages[60].timestamp_ns
    with open_bag(path) as bag:
        got = list(bag.messages(topics=["/clock", "/rig/wind"], start_ns=lo, stop_ns=hi))
        with pytest.raises(BagError, match=r"no topic \['/nope'\]"):
            list(bag.messages(topics=["/nope"]))
        assert list(bag.messages(topics=[])) == []
    expected = [m for m in messages[20:60] if m.topic in {"/clock", "/rig/wind"}]
    assert [tuple(m) for m in got] == [tuple(m) for m in expected]


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_split_bag_and_single_file(tmp_path: Path, messages: list[Written], storage: str) -> None:
    """A split bag reads as one stream; a single storage file opens on its own."""
    path = _bag(tmp_path / "b", messages, storage=storage, split_max_duration_ns=40_000_000)
    files = sorted(p for p in path.iterdir() if p.name != "metadata.yaml")
    assert len(files) == 5
    with open_bag(path) as bag:
        assert [tuple(m) for m in bag] == [tuple(m) for m in messages]
    with open_bag(files[1]) as part:
        assert [tuple(m) for m in part] == [tuple(m) for m in messages[40:80]]
        assert part.custom_metadata == {}


def test_missing_path(tmp_path: Path) -> None:
    """A path that does not exist is named in the error."""
    with pytest.raises(BagError, match=r"nope: bag does not exist"):
        open_bag(tmp_path / "nope")


def test_directory_that_is_not_a_bag(tmp_path: Path) -> None:
    """A directory without metadata.yaml or storage files is not a bag."""
    (tmp_path / "readme.txt").write_text("hello")
    with pytest.raises(BagError, match=r"not a rosbag2 bag \(no metadata.yaml and no"):
        open_bag(tmp_path)


def test_unfinished_recording_points_to_recovery(tmp_path: Path, messages: list[Written]) -> None:
    """Storage files without metadata.yaml are reported as an unclosed recording."""
    path = _bag(tmp_path / "b", messages)
    (path / "metadata.yaml").unlink()
    with pytest.raises(BagError, match=r"no metadata.yaml beside b_0.mcap.*bag recover"):
        open_bag(path)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_zero_message_bag(tmp_path: Path, storage: str) -> None:
    """A bag without messages raises unless allow_empty=True."""
    path = tmp_path / "b"
    with BagWriter(path, storage=storage) as writer:
        writer.add_topic("/x", "std_msgs/msg/Float64")
    with pytest.raises(BagError, match=r"b: bag holds no messages"):
        open_bag(path)
    with open_bag(path, allow_empty=True) as bag:
        assert bag.message_count == 0 and bag.start_ns is None and list(bag) == []


def test_truncated_mcap(tmp_path: Path, messages: list[Written]) -> None:
    """An MCAP file cut short (footer gone) is named, with the way out."""
    path = _bag(tmp_path / "b", messages)
    file = path / "b_0.mcap"
    data = file.read_bytes()
    file.write_bytes(data[: len(data) * 2 // 3])
    with pytest.raises(BagError, match=r"b_0.mcap: MCAP file is truncated or was not closed"):
        open_bag(path)


def test_garbage_instead_of_mcap(tmp_path: Path, messages: list[Written]) -> None:
    """Random bytes in place of the MCAP file are reported as not MCAP."""
    path = _bag(tmp_path / "b", messages)
    (path / "b_0.mcap").write_bytes(bytes(range(256)) * 40)
    with pytest.raises(BagError, match=r"b_0.mcap: not an MCAP file \(bad magic"):
        open_bag(path)


def test_garbage_instead_of_db3(tmp_path: Path, messages: list[Written]) -> None:
    """Random bytes in place of the sqlite3 file are reported as not a database."""
    path = _bag(tmp_path / "b", messages, storage="sqlite3")
    (path / "b_0.db3").write_bytes(b"\x00garbage" * 512)
    with pytest.raises(BagError, match=r"b_0.db3: not an sqlite3 database"):
        open_bag(path)


def test_empty_storage_file(tmp_path: Path, messages: list[Written]) -> None:
    """A zero-byte storage file is reported as empty."""
    path = _bag(tmp_path / "b", messages)
    (path / "b_0.mcap").write_bytes(b"")
    with pytest.raises(BagError, match=r"b_0.mcap: storage file is empty \(0 bytes\)"):
        open_bag(path)


def test_corrupt_chunk_inside_finished_mcap(tmp_path: Path, messages: list[Written]) -> None:
    """Damage inside a chunk of an otherwise intact file surfaces as BagError while reading."""
    path = _bag(tmp_path / "b", messages)
    file = path / "b_0.mcap"
    data = bytearray(file.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = b"\xff" * 64
    file.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"b: cannot read bag"), open_bag(path) as bag:
        for _ in bag:
            pass


def test_missing_split_file(tmp_path: Path, messages: list[Written]) -> None:
    """A storage file listed in metadata.yaml but absent is named."""
    path = _bag(tmp_path / "b", messages, split_max_duration_ns=50_000_000)
    (path / "b_2.mcap").unlink()
    with pytest.raises(BagError, match=r"b_2.mcap: storage file is missing"):
        open_bag(path)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("rosbag2_bagfile_information: [unclosed", "cannot read bag metadata"),
        ("just a string", "no rosbag2_bagfile_information mapping"),
        ("rosbag2_bagfile_information: {version: 9}", "relative_file_paths is missing or empty"),
    ],
)
def test_broken_metadata_yaml(
    tmp_path: Path, messages: list[Written], text: str, match: str
) -> None:
    """Unparsable or incomplete metadata.yaml is named with the problem."""
    path = _bag(tmp_path / "b", messages)
    (path / "metadata.yaml").write_text(text)
    with pytest.raises(BagError, match=match):
        open_bag(path)


def test_sqlite3_with_unmerged_wal_is_refused(tmp_path: Path, messages: list[Written]) -> None:
    """A .db3 whose -wal still holds commits is an unclosed recording, not silently partial."""
    path = _bag(tmp_path / "b", messages, storage="sqlite3")
    copy = tmp_path / "copy"
    shutil.copytree(path, copy)
    conn = sqlite3.connect(copy / "b_0.db3")
    conn.execute("PRAGMA journal_mode=WAL")
    conn.execute("PRAGMA wal_autocheckpoint=0")
    conn.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (1, 1, x'00')")
    conn.commit()
    shutil.copy(copy / "b_0.db3-wal", tmp_path / "wal")
    conn.close()
    shutil.copy(tmp_path / "wal", copy / "b_0.db3-wal")
    with pytest.raises(BagError, match=r"b_0.db3: sqlite3 recording was not closed"):
        open_bag(copy)
