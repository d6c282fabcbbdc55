"""recover_bag: truncation at arbitrary offsets, corruption, split bags, and a real SIGKILL."""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Footer, Message
from mcap.stream_reader import StreamReader, breakup_chunk

from seesaw_ros.bag import BagWriter, bag_info, open_bag, recover_bag
from seesaw_ros.bag.mcap_stream import McapMessage, McapScanner
from seesaw_ros.errors import BagError
from tests.core.bag import samples
from tests.core.bag.samples import Written, stream, write_stream

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def messages() -> list[Written]:
    return list(stream(400))


def _finished(path: Path, messages: list[Written], **options: object) -> Path:
    with BagWriter(path, flush_every_bytes=6000, **options) as writer:  # type: ignore[arg-type]
        write_stream(writer, messages)
    return path


def _read(path: Path) -> list[tuple[object, ...]]:
    with open_bag(path) as bag:
        return [tuple(m) for m in bag]


def _chunk_ends(file: Path) -> list[tuple[int, int]]:
    """(end offset, message count) of every chunk, from the mcap package alone."""
    with file.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    chunks = [r for r in StreamReader(str(file), emit_chunks=True).records if isinstance(r, Chunk)]
    assert len(chunks) == len(summary.chunk_indexes)
    return [
        (
            c.chunk_start_offset + c.chunk_length,
            sum(isinstance(r, Message) for r in breakup_chunk(k)),
        )
        for c, k in zip(summary.chunk_indexes, chunks)
    ]


def _data_end(file: Path) -> int:
    """Offset just past the DataEnd record (where the summary starts)."""
    footer = StreamReader(str(file)).records
    *_, last = footer
    assert isinstance(last, Footer)
    return int(last.summary_start)


@pytest.mark.parametrize("compression", [None, "zstd"])
def test_truncation_at_arbitrary_offsets(
    tmp_path: Path, messages: list[Written], compression: str | None
) -> None:
    """Cut anywhere, recovery returns exactly the messages of the chunks wholly before the cut."""
    source = _finished(tmp_path / "src", messages, compression=compression)
    file = source / "src_0.mcap"
    data = file.read_bytes()
    ends = _chunk_ends(file)
    data_end = _data_end(file)
    assert len(ends) >= 10
    assert sum(n for _, n in ends) == len(messages)
    rng = random.Random(20030)
    offsets = {0, 5, 8, 20, data_end - 1, data_end, len(data) - 1, len(data)}
    offsets |= {e + d for e, _ in ends[:4] for d in (-1, 0, 1)}
    offsets |= set(rng.sample(range(len(data)), 40))
    for k, cut in enumerate(sorted(offsets)):
        broken = tmp_path / f"cut{k}"
        broken.mkdir()
        (broken / "cut_0.mcap").write_bytes(data[:cut])
        expected = sum(n for end, n in ends if end <= cut)
        out = tmp_path / f"rec{k}"
        if expected == 0:
            with pytest.raises(BagError, match="nothing to recover"):
                recover_bag(broken, out)
            continue
        report = recover_bag(broken, out)
        assert report.message_count == expected, cut
        assert _read(out) == [tuple(m) for m in messages[:expected]], cut
        assert bag_info(out).custom_metadata == {}
        (file_report,) = report.files
        assert file_report.valid_bytes <= cut
        assert file_report.complete == (cut >= data_end)
        assert (file_report.problem is None) == file_report.complete


def test_recovery_keeps_version_custom_data_qos_and_compression(
    tmp_path: Path, messages: list[Written]
) -> None:
    """The recording record restores metadata version, custom_data, QoS and chunk compression."""
    qos = [
        {
            "history": "keep_last",
            "depth": 7,
            "reliability": "best_effort",
            "durability": "volatile",
            "deadline": {"sec": 0, "nsec": 0},
            "lifespan": {"sec": 0, "nsec": 0},
            "liveliness": "automatic",
            "liveliness_lease_duration": {"sec": 0, "nsec": 0},
            "avoid_ros_namespace_conventions": False,
        }
    ]
    source = tmp_path / "src"
    with BagWriter(
        source,
        version=8,
        compression="zstd",
        custom_metadata={"q": "1.022"},
        flush_every_bytes=1024,
    ) as writer:
        handle = writer.add_topic("/rig/joint_states", samples.JOINTS, qos=qos)
        joints = [m for m in messages if m.topic == "/rig/joint_states"]
        for m in joints:
            writer.write(handle, m.timestamp_ns, m.data)
    (source / "metadata.yaml").unlink()
    file = source / "src_0.mcap"
    file.write_bytes(file.read_bytes()[: file.stat().st_size * 3 // 5])
    report = recover_bag(source, tmp_path / "out")
    assert report.version == 8
    info = bag_info(tmp_path / "out")
    assert info.version == 8
    assert info.custom_metadata == {"q": "1.022"}
    with (tmp_path / "out" / "out_0.mcap").open("rb") as fh:
        summary = make_reader(fh).get_summary()
    assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
    text = (tmp_path / "out" / "metadata.yaml").read_text()
    assert "depth: 7" in text and "reliability: 2" in text
    assert 0 < report.message_count < len(joints)


def test_corrupt_chunk_is_skipped_and_the_rest_kept(tmp_path: Path, messages: list[Written]
                                                    ) -> None:
    """Bytes flipped inside chunk k: every other chunk is recovered, the CRC mismatch and the
    chunk's message count reported."""
    source = _finished(tmp_path / "src", messages)
    file = source / "src_0.mcap"
    ends = _chunk_ends(file)
    data = bytearray(file.read_bytes())
    k = 5
    data[ends[k][0] - 100] ^= 0xFF
    file.write_bytes(bytes(data))
    report = recover_bag(source, tmp_path / "out")
    before = sum(n for _, n in ends[:k])
    after = before + ends[k][1]
    assert report.message_count == len(messages) - ends[k][1]
    assert "chunk CRC mismatch" in (report.files[0].problem or "")
    (skip,) = report.files[0].skipped
    assert skip.messages == ends[k][1]
    assert ends[k - 1][0] <= skip.start < ends[k][0] <= skip.end
    assert _read(tmp_path / "out") == [tuple(m) for m in messages[:before] + messages[after:]]


def test_zero_filled_tail_is_not_taken_for_records(tmp_path: Path, messages: list[Written]) -> None:
    """A tail of zero bytes (as after a power cut) ends the scan with 'invalid opcode'."""
    source = _finished(tmp_path / "src", messages)
    file = source / "src_0.mcap"
    ends = _chunk_ends(file)
    data = file.read_bytes()
    file.write_bytes(data[: ends[3][0]] + b"\x00" * 5000)
    scanner = McapScanner(file)
    found = sum(isinstance(x, McapMessage) for x in scanner)
    assert found == sum(n for _, n in ends[:4])
    assert "invalid opcode 0x00" in (scanner.problem or "")
    assert scanner.valid_bytes == ends[3][0]


def test_split_bag_with_truncated_last_file(tmp_path: Path, messages: list[Written]) -> None:
    """All closed split files plus the sound prefix of the last one are recovered in order."""
    source = _finished(tmp_path / "src", messages, split_max_duration_ns=100_000_000)
    (source / "metadata.yaml").unlink()
    last = source / "src_3.mcap"
    ends = _chunk_ends(last)
    last.write_bytes(last.read_bytes()[: ends[2][0] + 10])
    report = recover_bag(source, tmp_path / "out")
    expected = 300 + sum(n for _, n in ends[:3])
    assert report.message_count == expected
    assert [f.complete for f in report.files] == [True, True, True, False]
    assert _read(tmp_path / "out") == [tuple(m) for m in messages[:expected]]


def test_sqlite3_committed_rows_are_recovered(tmp_path: Path, messages: list[Written]) -> None:
    """An unclosed sqlite3 recording (WAL still present) gives back every committed message."""
    source = tmp_path / "src"
    writer = BagWriter(
        source,
        storage="sqlite3",
        compression="zstd",
        flush_every_bytes=5000,
        fsync_every_s=None,
        custom_metadata={"a": "b"},
    )
    handles = {name: writer.add_topic(name, t) for name, t in samples.TOPICS.items()}
    for m in messages:
        writer.write(handles[m.topic], m.timestamp_ns, m.data)
    flushed = writer.flushed_message_count
    assert 0 < flushed < len(messages)
    crashed = tmp_path / "crashed"
    shutil.copytree(source, crashed)  # the files as a killed process would leave them
    writer.close()
    assert (crashed / "src_0.db3-wal").exists()
    assert not (crashed / "metadata.yaml").exists()
    report = recover_bag(crashed, tmp_path / "out")
    assert report.message_count == flushed
    assert _read(tmp_path / "out") == [tuple(m) for m in messages[:flushed]]
    info = bag_info(tmp_path / "out")
    assert (info.compression_format, info.compression_mode) == ("zstd", "message")
    assert info.custom_metadata == {"a": "b"}


def test_truncated_sqlite3_gives_back_a_prefix(tmp_path: Path) -> None:
    """A .db3 cut short yields an exact prefix of the messages, longer for later cuts."""
    messages = list(stream(2000))
    source = _finished(tmp_path / "src", messages, storage="sqlite3")
    data = (source / "src_0.db3").read_bytes()
    counts = []
    for k, fraction in enumerate((0.2, 0.4, 0.6, 0.8, 0.99)):
        broken = tmp_path / f"cut{k}"
        broken.mkdir()
        (broken / "cut_0.db3").write_bytes(data[: int(len(data) * fraction)])
        report = recover_bag(broken, tmp_path / f"rec{k}")
        assert "truncated" in (report.files[0].problem or "")
        recovered = _read(tmp_path / f"rec{k}")
        assert recovered == [tuple(m) for m in messages[: len(recovered)]]
        counts.append(len(recovered))
    assert 0 < counts[0] < counts[1] < counts[2] < counts[3] < counts[4] < len(messages)


def test_single_storage_file_can_be_recovered(tmp_path: Path, messages: list[Written]) -> None:
    """recover_bag also takes one .mcap file instead of a bag directory."""
    source = _finished(tmp_path / "src", messages)
    report = recover_bag(source / "src_0.mcap", tmp_path / "out")
    assert report.files[0].complete and report.files[0].problem is None
    assert _read(tmp_path / "out") == [tuple(m) for m in messages]


def test_recovery_errors(tmp_path: Path, messages: list[Written]) -> None:
    """Missing source, output inside the source, existing output, and nothing to recover."""
    with pytest.raises(BagError, match="bag to recover does not exist"):
        recover_bag(tmp_path / "nope", tmp_path / "out")
    source = _finished(tmp_path / "src", messages)
    with pytest.raises(BagError, match="must not be the source bag or inside it"):
        recover_bag(source, source / "inner")
    recover_bag(source, tmp_path / "out")
    with pytest.raises(BagError, match="exists already; replace it with --overwrite"):
        recover_bag(source, tmp_path / "out")
    assert recover_bag(source, tmp_path / "out", overwrite=True).message_count == len(messages)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(BagError, match=r"no \.mcap or \.db3 storage files"):
        recover_bag(empty, tmp_path / "out2")
    (empty / "x_0.mcap").write_bytes(b"\x89MCAP0\r\n\x01\x00")
    with pytest.raises(BagError, match=r"nothing to recover.*truncated record header"):
        recover_bag(empty, tmp_path / "out3")
    assert not (tmp_path / "out3").exists()


def _run_and_kill(
    bag: Path,
    storage: str,
    compression: str,
    flush_ns: int,
    flush_bytes: int,
    flushes_before_kill: int,
    writes_after: int,
) -> tuple[int, int]:
    """Start the recording child and SIGKILL it once it reported `flushes_before_kill` flushes
    and `writes_after` more writes; return (last message reported written, last flushed count).
    """
    env = dict(os.environ, PYTHONPATH=str(REPO))
    child = subprocess.Popen(
        [
            sys.executable,
            samples.__file__,
            str(bag),
            storage,
            compression,
            str(flush_ns),
            str(flush_bytes),
        ],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    assert child.stdout is not None
    lines = []
    try:
        flushes = 0
        after = -1
        for line in child.stdout:
            lines.append(line)
            flushes += line.startswith("flushed")
            after += flushes >= flushes_before_kill and line.startswith("wrote")
            if after == writes_after:
                break
        assert child.poll() is None, "the child stopped before it was killed"
        child.send_signal(signal.SIGKILL)
        lines.extend(child.stdout.read().splitlines())
    finally:
        child.kill()
        child.wait()
    assert child.returncode == -signal.SIGKILL
    wrote = [int(x.split()[1]) for x in lines if x.startswith("wrote")]
    flushed = [int(x.split()[1]) for x in lines if x.startswith("flushed")]
    assert len(flushed) >= flushes_before_kill
    return wrote[-1], flushed[-1]


@pytest.mark.parametrize("writes_after", [0, 9, 31])
@pytest.mark.parametrize(
    ("storage", "compression"), [("mcap", "none"), ("mcap", "zstd"), ("sqlite3", "none")]
)
def test_sigkill_mid_recording(
    tmp_path: Path, storage: str, compression: str, writes_after: int
) -> None:
    """After SIGKILL, everything before the last flush comes back byte-identical.

    Checks the documented bound: recovered count >= the last flushed count the
    child printed, and every message stamped at least flush_every_ns before the
    last message the child reported written is recovered, and the lost messages
    that were reported written carry less than flush_every_bytes of payload.
    """
    flush_ns, flush_bytes = 40 * samples.STEP_NS, 20_000
    bag = tmp_path / "run"
    last_written, last_flushed = _run_and_kill(
        bag, storage, compression, flush_ns, flush_bytes, 25, writes_after
    )
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(BagError, match="seesaw-rig bag recover"):
        open_bag(bag)
    report = recover_bag(bag, tmp_path / "recovered")
    recovered = _read(tmp_path / "recovered")
    expected = list(stream(max(last_written + 1, len(recovered))))
    assert recovered == [tuple(m) for m in expected[: len(recovered)]]
    assert report.message_count == len(recovered) >= max(last_flushed, 1)
    cutoff = expected[last_written].timestamp_ns - flush_ns
    assert all(
        i < len(recovered)
        for i, m in enumerate(expected[: last_written + 1])
        if m.timestamp_ns <= cutoff
    )
    lost = expected[len(recovered) : last_written + 1]
    assert sum(len(m.data) for m in lost) < flush_bytes
    assert bag_info(tmp_path / "recovered").custom_metadata == {"experiment": "sigkill"}


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_durable_custom_metadata_survives_a_kill(
    tmp_path: Path, messages: list[Written], storage: str
) -> None:
    """set_custom_metadata(durable=True) is in the storage file at once: a copy taken while
    the writer is open (as a SIGKILL leaves it) recovers with the latest durable values,
    while a plain entry set after opening is lost, as documented."""
    writer = BagWriter(tmp_path / "src", storage=storage, custom_metadata={"a": "0"},
                       fsync_every_s=None)
    try:
        write_stream(writer, messages[:50])
        writer.set_custom_metadata("seesaw/params", '{"q": 1.0}', durable=True)
        write_stream(writer, messages[50:100])
        writer.set_custom_metadata("seesaw/params", '{"q": 1.022}', durable=True)
        writer.set_custom_metadata("plain", "x")
        writer.flush()
        shutil.copytree(tmp_path / "src", tmp_path / "killed")
    finally:
        writer.close()
    report = recover_bag(tmp_path / "killed", tmp_path / "out")
    assert report.message_count == 100
    with open_bag(tmp_path / "out") as bag:
        custom = bag.custom_metadata
    assert custom["seesaw/params"] == '{"q": 1.022}'
    assert custom["a"] == "0"
    assert "plain" not in custom


def test_sqlite3_corrupt_page_is_skipped_and_the_rest_kept(
    tmp_path: Path, messages: list[Written]
) -> None:
    """A leaf page of the messages table overwritten with garbage: its rows are skipped,
    reading resumes at the next readable row id, and the skipped id range is reported."""
    import sqlite3

    source = _finished(tmp_path / "src", messages, storage="sqlite3")
    db = source / "src_0.db3"
    conn = sqlite3.connect(db)
    page_size = conn.execute("PRAGMA page_size").fetchone()[0]
    leaves = [p for (p,) in conn.execute(
        "SELECT pageno FROM dbstat WHERE name = 'messages' AND pagetype = 'leaf' "
        "ORDER BY pageno")]
    assert len(leaves) > 10
    victim = leaves[len(leaves) // 2]
    conn.close()
    data = bytearray(db.read_bytes())
    start = (victim - 1) * page_size
    data[start:start + page_size] = bytes([0xA5]) * page_size
    db.write_bytes(bytes(data))
    report = recover_bag(source, tmp_path / "out")
    (skip,) = report.files[0].skipped
    assert skip.unit == "rows" and 1 < skip.start < skip.end <= len(messages)
    assert skip.messages == skip.end - skip.start
    assert report.message_count == len(messages) - skip.messages
    kept = messages[:skip.start - 1] + messages[skip.end - 1:]
    assert sorted(_read(tmp_path / "out")) == sorted(tuple(m) for m in kept)
    from seesaw_ros.cli.bag import recovery_notes

    assert recovery_notes(report)[-1] == (f"recover: skipped 1 damaged row range "
                                          f"({skip.messages} messages lost); all else was kept")
