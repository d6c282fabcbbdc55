"""recover_bag on a real recorded bag with one damaged byte: exactly the intact messages survive.

The bag is the repository's example recording (tens of zstd chunks). Ground truth
(which messages each chunk holds, where the records lie) comes from the ``mcap`` package.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import NamedTuple

import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Footer, Message, MessageIndex
from mcap.stream_reader import StreamReader, breakup_chunk

from seesaw_ros.bag import open_bag, recover_bag
from seesaw_ros.cli.bag import recovery_notes

REPO = Path(__file__).resolve().parents[3]
SOURCE = REPO / "bags" / "no-absorber"


class Layout(NamedTuple):
    chunks: list[tuple[int, int]]  # (start, length) of every chunk record
    messages: list[list[tuple[int, int, bytes]]]  # per chunk: (channel, log_time, data)
    topics: dict[int, str]
    index_offsets: list[list[int]]  # per chunk: MessageIndex record offsets
    footer: int
    size: int


@pytest.fixture(scope="module")
def layout() -> Layout:
    file = next(SOURCE.glob("*.mcap"))
    with file.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    chunks = [r for r in StreamReader(str(file), emit_chunks=True).records
              if isinstance(r, Chunk)]
    messages = [[(m.channel_id, m.log_time, bytes(m.data)) for m in breakup_chunk(c)
                 if isinstance(m, Message)] for c in chunks]
    size = file.stat().st_size
    return Layout(
        [(c.chunk_start_offset, c.chunk_length) for c in summary.chunk_indexes], messages,
        {i: c.topic for i, c in summary.channels.items()},
        [sorted(c.message_index_offsets.values()) for c in summary.chunk_indexes],
        size - 8 - 29, size)


def _damaged(tmp_path: Path, offset: int, mask: int = 0xFF) -> Path:
    bag = tmp_path / "src"
    shutil.copytree(SOURCE, bag)
    (bag / "metadata.yaml").unlink()  # as left by a killed recorder
    file = next(bag.glob("*.mcap"))
    data = bytearray(file.read_bytes())
    data[offset] ^= mask
    file.write_bytes(bytes(data))
    return bag


def _recovered(path: Path) -> list[tuple[str, int, bytes]]:
    with open_bag(path) as bag:
        return sorted((m.topic, m.timestamp_ns, m.data) for m in bag)


def _expected(layout: Layout, lost_chunk: int | None) -> list[tuple[str, int, bytes]]:
    return sorted((layout.topics[c], t, d) for k, chunk in enumerate(layout.messages)
                  if k != lost_chunk for c, t, d in chunk)


def _flip(name: str, layout: Layout) -> tuple[int, int | None, list[tuple[int, int, int | None]]]:
    """(offset to flip, chunk lost, expected skips (start, end, messages))."""
    k = 2
    start, length = layout.chunks[k]
    next_chunk = layout.chunks[k + 1][0]
    count = len(layout.messages[k])
    if name == "chunk length":  # record length of chunk k: 2**40 bytes too long
        return start + 6, k, [(start, next_chunk, None)]
    if name == "chunk crc":  # the uncompressed CRC in the chunk header
        return start + 9 + 24, k, [(start, next_chunk, count)]
    if name == "chunk data":  # inside the compressed records
        return start + length // 2, k, [(start, next_chunk, count)]
    first_index = layout.index_offsets[k][0]
    if name == "index length":  # between chunks: length of chunk k's first MessageIndex
        return first_index + 3, None, [(first_index, next_chunk, None)]
    if name == "index entry":  # a timestamp inside a MessageIndex (indexes are not needed)
        return layout.index_offsets[k][-1] + 9 + 6 + 3, None, []
    if name == "footer":  # summary start offset in the Footer
        return layout.footer + 9 + 2, None, []
    raise AssertionError(name)


@pytest.mark.parametrize("where", ["chunk length", "chunk crc", "chunk data", "index length",
                                   "index entry", "footer"])
def test_one_flipped_byte_loses_at_most_its_chunk(tmp_path: Path, layout: Layout,
                                                  where: str) -> None:
    """Every message outside the damaged chunk is recovered, and the skip is reported exactly."""
    offset, lost, skips = _flip(where, layout)
    bag = _damaged(tmp_path, offset)
    report = recover_bag(bag, tmp_path / "out")
    assert _recovered(tmp_path / "out") == _expected(layout, lost)
    (file,) = report.files
    assert [(s.start, s.end, s.messages) for s in file.skipped] == skips
    lost_count = len(layout.messages[lost]) if lost is not None else 0
    assert report.message_count == sum(map(len, layout.messages)) - lost_count
    if skips:
        assert file.valid_bytes == skips[0][0]
        notes = recovery_notes(report)
        assert notes[0].startswith(f"recover: {file.name}: skipped bytes {skips[0][0]}.."
                                   f"{skips[0][1]} ")
        lost_text = f"{skips[0][2]} messages lost per their indexes" if skips[0][2] else (
            "0 messages lost per their indexes and 1 range of unknown content")
        assert notes[-1] == f"recover: skipped 1 damaged byte range ({lost_text}); all else " \
            "was kept"
    else:
        assert file.problem is None and file.complete
        assert recovery_notes(report) == []


def test_several_damaged_chunks_and_a_zeroed_region(tmp_path: Path, layout: Layout) -> None:
    """Chunks 2, 9 and 30 damaged and 5000 bytes zeroed in chunk 20: only those four are lost."""
    bag = _damaged(tmp_path, layout.chunks[2][0] + 40)
    file = next(bag.glob("*.mcap"))
    data = bytearray(file.read_bytes())
    for k in (9, 30):
        data[layout.chunks[k][0] + layout.chunks[k][1] // 3] ^= 0x55
    z = layout.chunks[20][0] + 100
    data[z:z + 5000] = bytes(5000)
    file.write_bytes(bytes(data))
    report = recover_bag(bag, tmp_path / "out")
    lost = {2, 9, 20, 30}
    want = sorted((layout.topics[c], t, d) for k, chunk in enumerate(layout.messages)
                  if k not in lost for c, t, d in chunk)
    assert _recovered(tmp_path / "out") == want
    skips = report.files[0].skipped
    assert [s.start for s in skips] == [layout.chunks[k][0] for k in sorted(lost)]
    assert [s.messages for s in skips] == [len(layout.messages[k]) for k in sorted(lost)]
    assert recovery_notes(report)[-1] == (
        f"recover: skipped 4 damaged byte ranges ({sum(s.messages for s in skips)} messages "
        "lost per their indexes); all else was kept")


def test_footer_check_of_the_mcap_package_agrees(layout: Layout) -> None:
    """The layout the tests rely on: the Footer sits 37 bytes before the end."""
    file = next(SOURCE.glob("*.mcap"))
    records = list(StreamReader(str(file)).records)
    assert isinstance(records[-1], Footer)
    assert sum(isinstance(r, MessageIndex) for r in records) == sum(
        len(x) for x in layout.index_offsets)
