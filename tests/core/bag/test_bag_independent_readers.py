"""Bags written here, checked by readers that share no code with the writer.

- the ``mcap`` package (stream reader with CRC checks, seeking reader with
  summary) and ``mcap_ros2``'s decoder, fed only the embedded schema text;
- rosbags' AnyReader for both storages (it also checks every RIHS01 hash
  against the embedded definitions);
- Python's ``sqlite3`` plus the ``zstandard`` package for sqlite3 bags;
- the type hashes in the installed ROS 2 ``share/<pkg>/msg/<Type>.json`` files.
"""

from __future__ import annotations

import json
import sqlite3
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
import zstandard
from mcap.reader import make_reader
from mcap.records import Chunk, DataEnd, Footer, Header
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.interfaces import MessageDefinitionFormat, Nodetype

from seesaw_ros.bag import BagWriter
from seesaw_ros.bag.typestore import typestore
from tests.core.bag.samples import TOPICS, Written, make_message, stream, write_stream

COUNT = 240


@pytest.fixture(scope="module")
def messages() -> list[Written]:
    return list(stream(COUNT))


def _plain(value: Any, msgtype: str) -> Any:
    """Field values as plain Python, walked by the typestore's field list (both decoders)."""
    store = typestore()
    out = {}
    for name, (kind, spec) in store.fielddefs[msgtype][1]:
        field = getattr(value, name)
        if kind == Nodetype.NAME:
            out[name] = _plain(field, spec)
        elif kind in {Nodetype.SEQUENCE, Nodetype.ARRAY} and spec[0][0] == Nodetype.NAME:
            out[name] = [_plain(x, spec[0][1]) for x in field]
        elif kind in {Nodetype.SEQUENCE, Nodetype.ARRAY}:
            out[name] = [x.item() if hasattr(x, "item") else x for x in list(field)]
        else:
            out[name] = field.item() if hasattr(field, "item") else field
    return out


@pytest.mark.parametrize("version", [8, 9])
@pytest.mark.parametrize("compression", [None, "zstd"])
def test_mcap_package_decodes_every_message_from_the_embedded_schema(
    tmp_path: Path, messages: list[Written], version: int, compression: str | None
) -> None:
    """mcap + mcap_ros2 decode every message to the same field values that were encoded."""
    path = tmp_path / "bag"
    with BagWriter(path, version=version, compression=compression, flush_every_bytes=8192) as w:
        write_stream(w, messages)
    (file,) = path.glob("*.mcap")
    with file.open("rb") as fh:
        reader = make_reader(fh, validate_crcs=True, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages(log_time_order=True))
        summary = reader.get_summary()
        assert reader.get_header().profile == "ros2"
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == COUNT
    assert len(summary.chunk_indexes) > 5
    assert {c.compression for c in summary.chunk_indexes} == {compression or ""}
    assert len(decoded) == COUNT
    for (schema, channel, message, obj), written in zip(decoded, messages):
        assert channel.topic == written.topic
        assert schema.name == written.msgtype
        assert schema.encoding == "ros2msg"
        assert channel.message_encoding == "cdr"
        assert message.log_time == written.timestamp_ns
        assert message.data == written.data
        i = written.timestamp_ns // 1_000_000
        expected = make_message(written.msgtype, i, written.timestamp_ns)
        assert _plain(obj, written.msgtype) == _plain(expected, written.msgtype)
    for channel in summary.channels.values():
        assert channel.metadata["topic_type_hash"] == typestore().hash_rihs01(TOPICS[channel.topic])
        qos = channel.metadata["offered_qos_profiles"]
        assert qos == ("" if version == 8 else "[]")
    rosbag2_meta = [m for m in reader_metadata(file) if m.name == "rosbag2"]
    assert len(rosbag2_meta) == 1
    info = yaml.safe_load(rosbag2_meta[0].metadata["serialized_metadata"])
    assert info["version"] == version
    assert info["message_count"] == COUNT


def reader_metadata(file: Path) -> list[Any]:
    with file.open("rb") as fh:
        return list(make_reader(fh).iter_metadata())


@pytest.mark.parametrize("compression", [None, "zstd"])
def test_mcap_stream_reader_validates_every_crc(
    tmp_path: Path, messages: list[Written], compression: str | None
) -> None:
    """The mcap stream reader accepts all records with chunk and data-section CRCs checked."""
    path = tmp_path / "bag"
    with BagWriter(path, compression=compression, flush_every_bytes=4096) as w:
        write_stream(w, messages)
    (file,) = path.glob("*.mcap")
    records = list(StreamReader(str(file), validate_crcs=True).records)
    assert isinstance(records[0], Header)
    assert isinstance(records[-1], Footer)
    data_end = [r for r in records if isinstance(r, DataEnd)]
    assert len(data_end) == 1 and data_end[0].data_section_crc != 0
    chunks = [r for r in records if isinstance(r, Chunk)]
    assert all(c.uncompressed_crc != 0 for c in chunks)
    raw = file.read_bytes()
    footer = records[-1]
    summary_crc_end = len(raw) - 8 - 4
    assert footer.summary_crc == zlib.crc32(raw[footer.summary_start : summary_crc_end])


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
@pytest.mark.parametrize("version", [8, 9])
@pytest.mark.parametrize("compression", [None, "zstd"])
def test_rosbags_anyreader_reads_both_storages(
    tmp_path: Path, messages: list[Written], storage: str, version: int, compression: str | None
) -> None:
    """AnyReader sees the topics, embedded ros2msg definitions, hashes and exact bytes."""
    path = tmp_path / "bag"
    with BagWriter(
        path, storage=storage, version=version, compression=compression, custom_metadata={"a": "b"}
    ) as w:
        write_stream(w, messages)
    with AnyReader([path]) as reader:  # no default typestore: definitions must be embedded
        assert {c.topic: c.msgtype for c in reader.connections} == TOPICS
        for conn in reader.connections:
            assert conn.msgdef.format == MessageDefinitionFormat.MSG
            assert conn.digest == typestore().hash_rihs01(conn.msgtype)
        got = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
        assert reader.readers[0].storage.metadata.custom == {"a": "b"}
        assert reader.readers[0].ros_distro == "kilted"
        state = next(d for c, t, d in reader.messages() if c.topic == "/rig/state")
        msg = reader.deserialize(state, "std_msgs/msg/Float64MultiArray")
    assert got == [(m.topic, m.timestamp_ns, m.data) for m in messages]
    np.testing.assert_array_equal(msg.data, make_message(messages[0].msgtype, 0, 0).data)


@pytest.mark.parametrize("compression", [None, "zstd"])
def test_sqlite3_tables_match_rosbag2_schema(
    tmp_path: Path, messages: list[Written], compression: str | None
) -> None:
    """Plain sqlite3 sees rosbag2's schema v4 tables; blobs (zstd-decoded) equal the input."""
    path = tmp_path / "bag"
    with BagWriter(path, storage="sqlite3", compression=compression, version=9) as w:
        write_stream(w, messages)
    assert sorted(p.name for p in path.iterdir()) == ["bag_0.db3", "metadata.yaml"]
    conn = sqlite3.connect(path / "bag_0.db3")
    try:
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "delete"
        assert conn.execute("SELECT schema_version, ros_distro FROM schema").fetchall() == [
            (4, "kilted")
        ]
        topics = {
            r[1]: r
            for r in conn.execute(
                "SELECT id, name, type, serialization_format, "
                "offered_qos_profiles, type_description_hash FROM topics"
            )
        }
        assert {k: v[2] for k, v in topics.items()} == TOPICS
        assert all(v[3] == "cdr" and v[4] == "[]" for v in topics.values())
        defs = conn.execute(
            "SELECT topic_type, encoding, encoded_message_definition, type_description_hash "
            "FROM message_definitions"
        ).fetchall()
        assert sorted(d[0] for d in defs) == sorted(TOPICS.values())
        for msgtype, encoding, text, thash in defs:
            assert encoding == "ros2msg"
            assert text == typestore().generate_msgdef(msgtype, ros_version=2)[0]
            assert thash == typestore().hash_rihs01(msgtype)
        (version, meta) = conn.execute("SELECT metadata_version, metadata FROM metadata").fetchone()
        assert version == 9
        assert yaml.safe_load(meta)["message_count"] == COUNT
        names = {v[0]: k for k, v in topics.items()}
        rows = conn.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY id").fetchall()
    finally:
        conn.close()
    decompress = zstandard.ZstdDecompressor().decompress
    got = [(names[t], ts, decompress(d) if compression else d) for t, ts, d in rows]
    assert got == [(m.topic, m.timestamp_ns, m.data) for m in messages]
    if compression:
        # rosbag2's zstd decompressor sizes its buffer from the frame header
        assert [zstandard.frame_content_size(d) for _, _, d in rows] == [
            len(m.data) for m in messages
        ]


def _share_dir() -> Path | None:
    for root in (Path(sys.prefix), *map(Path, sys.path)):
        candidate = root / "share" / "std_msgs" / "msg"
        if candidate.is_dir():
            return candidate.parents[1]
    return None


@pytest.mark.parametrize("msgtype", sorted(set(TOPICS.values())))
def test_type_hashes_match_the_installed_ros2_interfaces(msgtype: str) -> None:
    """The RIHS01 hash we store equals the one rosidl generated for the installed wheels."""
    share = _share_dir()
    if share is None:
        pytest.skip("no ROS 2 share/ directory with type description JSON files installed")
    pkg, _, name = msgtype.split("/")
    description = json.loads((share / pkg / "msg" / f"{name}.json").read_text())
    expected = next(
        h["hash_string"] for h in description["type_hashes"] if h["type_name"] == msgtype
    )
    assert typestore().hash_rihs01(msgtype) == expected
