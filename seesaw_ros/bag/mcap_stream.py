"""MCAP files written chunk by chunk, and a sequential reader that survives truncation.

Layout of a file written here (MCAP spec v0, ``ros2`` profile)::

    magic, Header, Metadata('seesaw_ros.recording'),
    Schema/Channel records (outside chunks, written when a topic is added),
    Chunk, MessageIndex..., Chunk, MessageIndex..., ...
    Metadata('rosbag2'), DataEnd, summary (Schemas, Channels, ChunkIndexes,
    MetadataIndexes, Statistics, SummaryOffsets), Footer, magic

Each flush turns the pending messages into one complete Chunk record plus its
MessageIndex records and hands them to the OS in one write. A process killed
at any instant therefore leaves a file whose prefix is a run of complete records
followed by at most one partial record; `McapScanner` walks that prefix and
skips a record that is incomplete, fails its CRC, or is not MCAP, and goes on at the
next sound one.
"""

from __future__ import annotations

import mmap
import os
import re
import struct
import zlib
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import BinaryIO, NamedTuple

from seesaw_ros.bag.codec import zstd_compressor, zstd_decompress
from seesaw_ros.errors import BagError

MAGIC = b"\x89MCAP0\r\n"
PROFILE = "ros2"
LIBRARY = "seesaw_ros"
RECORDING_METADATA = "seesaw_ros.recording"
ROSBAG2_METADATA = "rosbag2"

OP_HEADER = 0x01
OP_FOOTER = 0x02
OP_SCHEMA = 0x03
OP_CHANNEL = 0x04
OP_MESSAGE = 0x05
OP_CHUNK = 0x06
OP_MESSAGE_INDEX = 0x07
OP_CHUNK_INDEX = 0x08
OP_ATTACHMENT = 0x09
OP_ATTACHMENT_INDEX = 0x0A
OP_STATISTICS = 0x0B
OP_METADATA = 0x0C
OP_METADATA_INDEX = 0x0D
OP_SUMMARY_OFFSET = 0x0E
OP_DATA_END = 0x0F

_SKIPPED = {
    OP_MESSAGE_INDEX,
    OP_CHUNK_INDEX,
    OP_ATTACHMENT,
    OP_ATTACHMENT_INDEX,
    OP_STATISTICS,
    OP_METADATA_INDEX,
    OP_SUMMARY_OFFSET,
}

_REC = struct.Struct("<BQ")
_MSG = struct.Struct("<BQHIQQ")
_MSG_BODY = struct.Struct("<HIQQ")
_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_CHUNK_HEAD = struct.Struct("<QQQI")
_INDEX_ENTRY = struct.Struct("<QQ")


def _string(value: str) -> bytes:
    data = value.encode()
    return _U32.pack(len(data)) + data


def _map(items: Mapping[str, str]) -> bytes:
    body = b"".join(_string(k) + _string(v) for k, v in items.items())
    return _U32.pack(len(body)) + body


def _record(opcode: int, body: bytes) -> bytes:
    return _REC.pack(opcode, len(body)) + body


class McapFileWriter:
    """One MCAP storage file; messages are buffered into a chunk until `flush`.

    Channel ids equal the bag's topic ids. Not thread-safe: the bag writer locks.
    """

    def __init__(
        self,
        path: Path,
        *,
        compression: str,
        recording_info: str,
    ) -> None:
        """Create `path` (which must not exist) and write header and recording metadata.

        Raises:
            BagError: The file exists or cannot be created.

        """
        if compression not in {"", "zstd"}:
            msg = f"MCAP chunk compression {compression!r} is not supported; use None or zstd"
            raise BagError(msg)
        try:
            self._fh: BinaryIO = path.open("xb")
        except OSError as exc:
            msg = f"{path}: cannot create MCAP file: {exc.strerror}"
            raise BagError(msg) from None
        self.path = path
        self._compression = compression
        self._compress = zstd_compressor() if compression else None
        self._pos = 0
        self._crc = 0
        self._schemas: dict[str, int] = {}
        self._schema_records: list[bytes] = []
        self._channel_records: list[bytes] = []
        self._chunk_index_records: list[bytes] = []
        self._metadata_index_records: list[bytes] = []
        self._channel_counts: dict[int, int] = {}
        self._sequence: dict[int, int] = {}
        self._start = 2**64 - 1
        self._end = 0
        self._metadata_count = 0
        self._new_chunk()
        self._emit(MAGIC + _record(OP_HEADER, _string(PROFILE) + _string(LIBRARY)))
        self.add_metadata(RECORDING_METADATA, {"serialized_metadata": recording_info})
        self._fh.flush()

    @property
    def pending_bytes(self) -> int:
        """Uncompressed bytes of messages not yet flushed."""
        return len(self._chunk)

    @property
    def size_bytes(self) -> int:
        """Bytes written so far plus the pending chunk (uncompressed)."""
        return self._pos + len(self._chunk)

    @property
    def message_count(self) -> int:
        """Messages written, flushed or not."""
        return sum(self._channel_counts.values())

    def _new_chunk(self) -> None:
        self._chunk = bytearray()
        self._chunk_index: dict[int, list[tuple[int, int]]] = {}
        self._chunk_start = 2**64 - 1
        self._chunk_end = 0

    def _emit(self, *parts: bytes | bytearray) -> None:
        # Parts are written one after the other, not joined: a chunk is megabytes.
        for data in parts:
            self._fh.write(data)
            self._crc = zlib.crc32(data, self._crc)
            self._pos += len(data)

    def _sync(self, fsync: bool) -> None:
        self._fh.flush()
        if fsync:
            os.fsync(self._fh.fileno())

    def add_metadata(self, name: str, items: Mapping[str, str]) -> None:
        """Write a Metadata record (outside chunks) and remember it for the summary index."""
        record = _record(OP_METADATA, _string(name) + _map(items))
        offset = self._pos
        self._emit(record)
        self._metadata_count += 1
        self._metadata_index_records.append(
            _record(OP_METADATA_INDEX, _U64.pack(offset) + _U64.pack(len(record)) + _string(name))
        )

    def update_recording_info(self, recording_info: str) -> None:
        """Write a newer recording Metadata record (recovery takes the last one) to the OS."""
        self.add_metadata(RECORDING_METADATA, {"serialized_metadata": recording_info})
        self._fh.flush()

    def add_channel(
        self,
        channel_id: int,
        topic: str,
        *,
        msgtype: str,
        schema_encoding: str,
        schema_text: str,
        qos: str,
        type_hash: str,
    ) -> None:
        """Write Schema (once per type) and Channel records and flush them to the OS."""
        schema_id = self._schemas.get(msgtype)
        if schema_id is None:
            schema_id = len(self._schemas) + 1
            self._schemas[msgtype] = schema_id
            data = schema_text.encode()
            body = (
                _U16.pack(schema_id)
                + _string(msgtype)
                + _string(schema_encoding)
                + _U32.pack(len(data))
                + data
            )
            record = _record(OP_SCHEMA, body)
            self._schema_records.append(record)
            self._emit(record)
        body = (
            _U16.pack(channel_id)
            + _U16.pack(schema_id)
            + _string(topic)
            + _string("cdr")
            + _map({"offered_qos_profiles": qos, "topic_type_hash": type_hash})
        )
        record = _record(OP_CHANNEL, body)
        self._channel_records.append(record)
        self._emit(record)
        self._channel_counts[channel_id] = 0
        self._sequence[channel_id] = 0
        self._fh.flush()

    def write(self, channel_id: int, timestamp: int, data: bytes | bytearray | memoryview) -> None:
        """Append one Message record to the pending chunk."""
        chunk = self._chunk
        seq = self._sequence[channel_id]
        self._sequence[channel_id] = (seq + 1) & 0xFFFFFFFF
        self._channel_counts[channel_id] += 1
        entries = self._chunk_index.get(channel_id)
        if entries is None:
            entries = self._chunk_index[channel_id] = []
        entries.append((timestamp, len(chunk)))
        chunk += _MSG.pack(OP_MESSAGE, 22 + len(data), channel_id, seq, timestamp, timestamp)
        chunk += data
        self._chunk_start = min(self._chunk_start, timestamp)
        self._chunk_end = max(self._chunk_end, timestamp)

    def flush(self, *, fsync: bool) -> None:
        """Write the pending chunk with its message indexes, hand it to the OS, maybe fsync."""
        if not self._chunk:
            if fsync:
                self._sync(fsync)
            return
        raw = self._chunk  # _new_chunk() below starts a fresh buffer: no copy needed
        data = self._compress(raw) if self._compress else raw
        head = _CHUNK_HEAD.pack(self._chunk_start, self._chunk_end, len(raw), zlib.crc32(raw))
        head += _string(self._compression) + _U64.pack(len(data))
        record_head = _REC.pack(OP_CHUNK, len(head) + len(data))
        chunk_size = len(record_head) + len(head) + len(data)
        chunk_offset = self._pos
        index_offset = chunk_offset + chunk_size
        indexes = []
        offsets = []
        for channel_id in sorted(self._chunk_index):
            entries = sorted(self._chunk_index[channel_id])
            body = b"".join(_INDEX_ENTRY.pack(ts, off) for ts, off in entries)
            record = _record(OP_MESSAGE_INDEX, _U16.pack(channel_id) + _U32.pack(len(body)) + body)
            offsets.append(_U16.pack(channel_id) + _U64.pack(index_offset))
            index_offset += len(record)
            indexes.append(record)
        index_blob = b"".join(indexes)
        offsets_blob = b"".join(offsets)
        self._chunk_index_records.append(
            _record(
                OP_CHUNK_INDEX,
                _U64.pack(self._chunk_start)
                + _U64.pack(self._chunk_end)
                + _U64.pack(chunk_offset)
                + _U64.pack(chunk_size)
                + _U32.pack(len(offsets_blob))
                + offsets_blob
                + _U64.pack(len(index_blob))
                + _string(self._compression)
                + _U64.pack(len(data))
                + _U64.pack(len(raw)),
            )
        )
        self._start = min(self._start, self._chunk_start)
        self._end = max(self._end, self._chunk_end)
        self._new_chunk()
        self._emit(record_head, head, data, index_blob)
        self._sync(fsync)

    def close(self, serialized_metadata: str, *, fsync: bool) -> None:
        """Flush, write the rosbag2 metadata record, summary and footer, and close the file."""
        self.flush(fsync=False)
        self.add_metadata(ROSBAG2_METADATA, {"serialized_metadata": serialized_metadata})
        self._emit(_record(OP_DATA_END, _U32.pack(self._crc)))
        summary_start = self._pos
        self._crc = 0
        offsets = []
        groups = (
            (OP_SCHEMA, self._schema_records),
            (OP_CHANNEL, self._channel_records),
            (OP_CHUNK_INDEX, self._chunk_index_records),
            (OP_METADATA_INDEX, self._metadata_index_records),
        )
        for opcode, records in groups:
            if records:
                start = self._pos
                self._emit(b"".join(records))
                offsets.append((opcode, start, self._pos - start))
        counts = b"".join(
            _U16.pack(cid) + _U64.pack(n) for cid, n in sorted(self._channel_counts.items())
        )
        message_count = sum(self._channel_counts.values())
        stats = struct.pack(
            "<QHIIIIQQ",
            message_count,
            len(self._schema_records),
            len(self._channel_records),
            0,
            self._metadata_count,
            len(self._chunk_index_records),
            self._start if message_count else 0,
            self._end if message_count else 0,
        )
        start = self._pos
        self._emit(_record(OP_STATISTICS, stats + _U32.pack(len(counts)) + counts))
        offsets.append((OP_STATISTICS, start, self._pos - start))
        summary_offset_start = self._pos
        self._emit(
            b"".join(
                _record(OP_SUMMARY_OFFSET, bytes([op]) + _U64.pack(s) + _U64.pack(n))
                for op, s, n in offsets
            )
        )
        footer_head = _REC.pack(OP_FOOTER, 20) + _U64.pack(summary_start)
        footer_head += _U64.pack(summary_offset_start)
        self._emit(footer_head)
        self._emit(_U32.pack(self._crc) + MAGIC)
        self._sync(fsync)
        self._fh.close()

    def abort(self) -> None:
        """Close without summary or footer; the file stays recoverable up to the last flush."""
        if not self._fh.closed:
            self._fh.close()


class McapSchema(NamedTuple):
    """A Schema record."""

    id: int
    name: str
    encoding: str
    data: bytes


class McapChannel(NamedTuple):
    """A Channel record."""

    id: int
    schema_id: int
    topic: str
    message_encoding: str
    metadata: dict[str, str]


class McapMetadata(NamedTuple):
    """A Metadata record."""

    name: str
    metadata: dict[str, str]


class McapMessage(NamedTuple):
    """A Message record."""

    channel_id: int
    sequence: int
    log_time: int
    publish_time: int
    data: bytes


McapItem = McapSchema | McapChannel | McapMetadata | McapMessage


class _Corrupt(Exception):
    """A record body does not parse."""


class _Body:
    """Cursor over one record body."""

    __slots__ = ("data", "pos")

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.pos = 0

    def take(self, n: int) -> bytes:
        end = self.pos + n
        if n < 0 or end > len(self.data):
            raise _Corrupt
        out = self.data[self.pos : end]
        self.pos = end
        return out

    def u16(self) -> int:
        return int(_U16.unpack(self.take(2))[0])

    def u32(self) -> int:
        return int(_U32.unpack(self.take(4))[0])

    def u64(self) -> int:
        return int(_U64.unpack(self.take(8))[0])

    def string(self) -> str:
        try:
            return self.take(self.u32()).decode()
        except UnicodeDecodeError:
            raise _Corrupt from None

    def mapping(self) -> dict[str, str]:
        sub = _Body(self.take(self.u32()))
        out = {}
        while sub.pos < len(sub.data):
            key = sub.string()
            out[key] = sub.string()
        return out


def _parse(opcode: int, body: bytes) -> McapItem | None:
    cur = _Body(body)
    if opcode == OP_SCHEMA:
        return McapSchema(cur.u16(), cur.string(), cur.string(), cur.take(cur.u32()))
    if opcode == OP_CHANNEL:
        return McapChannel(cur.u16(), cur.u16(), cur.string(), cur.string(), cur.mapping())
    if opcode == OP_METADATA:
        return McapMetadata(cur.string(), cur.mapping())
    if opcode == OP_MESSAGE:
        if len(body) < _MSG_BODY.size:
            raise _Corrupt
        cid, seq, log_time, pub_time = _MSG_BODY.unpack_from(body)
        return McapMessage(cid, seq, log_time, pub_time, body[_MSG_BODY.size :])
    return None


def _decompress(compression: str, data: bytes, size: int, where: str) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        return zstd_decompress(data, what=where)
    if compression == "lz4":
        try:
            import lz4.frame
        except ImportError:
            msg = f"{where}: lz4 chunk compression needs the lz4 package"
            raise BagError(msg) from None
        try:
            return bytes(lz4.frame.decompress(data))
        except RuntimeError as exc:
            msg = f"{where}: lz4 data is corrupt ({exc})"
            raise BagError(msg) from None
    msg = f"{where}: unknown chunk compression {compression!r} ({size} bytes)"
    raise BagError(msg)


class SkippedRange(NamedTuple):
    """A damaged range a recovery scan skipped: ``[start, end)`` in `unit`, why, what it held.

    For MCAP (`McapScanner`) the unit is bytes, and ``messages`` is the message count of a
    corrupt chunk as its MessageIndex records (which follow it) list them, None when they
    are unreadable or the range is no chunk. For sqlite3 the unit is message row ids.
    """

    start: int
    end: int
    reason: str
    messages: int | None
    unit: str = "bytes"

    def describe(self) -> str:
        """One line: ``bytes 123..456 (333 bytes): reason; N messages lost``."""
        lost = "" if self.messages is None else f"; {self.messages} messages lost"
        span = f"{self.unit} {self.start}..{self.end} ({self.end - self.start} {self.unit})"
        return f"{span}: {self.reason}{lost}"


#: Record kinds a scan resynchronizes on after a corrupt record (see `McapScanner`).
_RESYNC = re.compile(b"[%s]" % re.escape(bytes((OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_CHUNK,
                                                 OP_METADATA))))
Buffer = bytes | mmap.mmap
_SCHEMA_ENCODINGS = {"ros2msg", "ros2idl", "omgidl", ""}
_COMPRESSIONS = {"", "zstd", "lz4"}


class McapScanner:
    """Sequential MCAP reader that yields every sound record, skipping corrupt ones.

    Messages are yielded only from chunks that are complete, decompress to
    their declared size and match their CRC, so every yielded message is
    exactly as written. A record that is corrupt, truncated or not MCAP is
    skipped: the scan resynchronizes on the next offset where a Chunk whose
    CRC checks (or a Schema, Channel or seesaw/rosbag2 Metadata record that
    parses exactly, or the Footer) begins, and records the skipped range in
    `skipped`. MessageIndex and summary records are not needed and not read,
    so damage there loses nothing. After iteration, `valid_bytes` is the length
    of the sound prefix before the first skip, `complete` tells whether the
    data section ended properly (DataEnd or Footer reached), `problem` says
    what was skipped or why scanning ended early, and `chunk_compressions`
    lists the chunk compressions seen.
    """

    def __init__(self, path: Path) -> None:
        """Prepare to scan `path`."""
        self.path = path
        self.valid_bytes = 0
        self.complete = False
        self.problem: str | None = None
        self.skipped: list[SkippedRange] = []
        self.chunk_compressions: set[str] = set()
        self.file_size = 0

    def _stop(self, problem: str, at: int | None = None) -> None:
        at = self.valid_bytes if at is None else at
        self._note(f"{self.path}: {problem} at byte {at} of {self.file_size}")

    def _note(self, text: str) -> None:
        self.problem = text if self.problem is None else f"{self.problem}; {text}"

    def __iter__(self) -> Iterator[McapItem]:
        """Yield Schema, Channel, Metadata and Message records in file order."""
        try:
            fh = self.path.open("rb")
        except OSError as exc:
            msg = f"{self.path}: cannot open: {exc.strerror}"
            raise BagError(msg) from None
        with fh:
            self.file_size = os.fstat(fh.fileno()).st_size
            if self.file_size == 0:
                yield from self._scan(b"")
                return
            with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as buf:
                yield from self._scan(buf)

    def _scan(self, buf: Buffer) -> Iterator[McapItem]:
        size = len(buf)
        magic = buf[: len(MAGIC)]
        if magic != MAGIC:
            if MAGIC.startswith(magic):
                self._stop("truncated inside the MCAP magic")
            else:
                self._stop("not an MCAP file (bad magic)")
            return
        self.valid_bytes = pos = len(MAGIC)
        first = sound = True
        while True:
            if pos + _REC.size > size:
                if pos < size or first:
                    self._fail(buf, pos, "truncated record header", sound)
                else:
                    self._stop("file ends without DataEnd or Footer", pos)
                return
            opcode, length = _REC.unpack_from(buf, pos)
            try:
                items = self._record(buf, pos, opcode, length, first=first)
            except _Corrupt as exc:
                resume = self._fail(buf, pos, str(exc), sound)
                sound = False
                if resume is None:
                    return
                pos, first = resume, False
                continue
            first = False
            pos += _REC.size + length
            if sound:
                self.valid_bytes = pos
            if items is None:
                self.complete = True
                return
            yield from items

    def _record(self, buf: Buffer, pos: int, opcode: int, length: int, *, first: bool
                ) -> list[McapItem] | None:
        """The items of the record at `pos`, None at DataEnd/Footer; _Corrupt if it is bad."""
        if first and opcode != OP_HEADER:
            raise _Corrupt(f"first record has opcode 0x{opcode:02x}, not Header")
        if opcode == 0 or (0x10 <= opcode < 0x80):
            raise _Corrupt(f"invalid opcode 0x{opcode:02x}")
        if pos + _REC.size + length > len(buf):
            raise _Corrupt(f"truncated record (opcode 0x{opcode:02x}, {length} bytes)")
        if opcode in {OP_FOOTER, OP_DATA_END}:
            return None
        body = buf[pos + _REC.size : pos + _REC.size + length]
        try:
            if opcode == OP_CHUNK:
                return self._chunk(body, pos)
            if opcode in _SKIPPED or opcode >= 0x80 or opcode == OP_HEADER:
                return []
            item = _parse(opcode, body)
        except _Corrupt:
            raise _Corrupt(f"corrupt record (opcode 0x{opcode:02x})") from None
        except BagError as exc:
            raise _Corrupt(f"corrupt chunk ({exc})") from None
        return [item] if item is not None else []

    def _fail(self, buf: Buffer, pos: int, reason: str, sound: bool) -> int | None:
        """Note the bad record at `pos`; the offset to go on from, None if nothing follows."""
        if sound:
            self.valid_bytes = pos
        resume = self._resync(buf, pos + 1)
        end = len(buf) if resume is None else resume
        skip = SkippedRange(pos, end, reason, self._indexed_messages(buf, pos))
        self.skipped.append(skip)
        self._note(f"{self.path}: skipped {skip.describe()}")
        return resume

    def _resync(self, buf: Buffer, start: int) -> int | None:
        """The first offset >= `start` where a sound record of a `_RESYNC` kind begins."""
        size = len(buf)
        pos = start
        while pos + _REC.size <= size:
            hit = _RESYNC.search(buf, pos)
            if hit is None or hit.start() + _REC.size > size:
                return None
            pos = hit.start()
            opcode, length = _REC.unpack_from(buf, pos)
            if self._plausible(buf, pos, opcode, length):
                return pos
            pos += 1
        return None

    def _plausible(self, buf: Buffer, pos: int, opcode: int, length: int) -> bool:
        size = len(buf)
        end = pos + _REC.size + length
        if end > size:
            return False
        if opcode == OP_FOOTER:
            return length == 20 and end + len(MAGIC) == size and buf[end:] == MAGIC
        body = buf[pos + _REC.size : end]
        try:
            if opcode == OP_CHUNK:
                if length < _CHUNK_HEAD.size + 12:
                    return False
                cur = _Body(body)
                t0, t1, _, crc = _CHUNK_HEAD.unpack(cur.take(_CHUNK_HEAD.size))
                compression = cur.string()
                records = cur.u64()
                if (t0 > t1 or crc == 0 or compression not in _COMPRESSIONS
                        or cur.pos + records != length):
                    return False
                seen = set(self.chunk_compressions)
                self._chunk(body, pos)
                self.chunk_compressions = seen
                return True
            item = _parse(opcode, body)
        except (_Corrupt, BagError):
            return False
        if isinstance(item, McapSchema):
            return item.id > 0 and bool(item.name) and item.encoding in _SCHEMA_ENCODINGS \
                and _exact(body, item)
        if isinstance(item, McapChannel):
            return item.topic.startswith("/") and item.message_encoding == "cdr" \
                and _exact(body, item)
        if isinstance(item, McapMetadata):
            return item.name in {RECORDING_METADATA, ROSBAG2_METADATA} and _exact(body, item)
        return False

    def _indexed_messages(self, buf: Buffer, pos: int) -> int | None:
        """Messages the MessageIndex records after a bad chunk at `pos` list, if readable."""
        if pos + _REC.size > len(buf):
            return None
        opcode, length = _REC.unpack_from(buf, pos)
        if opcode != OP_CHUNK:
            return None
        at = pos + _REC.size + length
        count = None
        while at + _REC.size <= len(buf):
            op, n = _REC.unpack_from(buf, at)
            if op != OP_MESSAGE_INDEX or n < 6 or at + _REC.size + n > len(buf):
                break
            entries = _U32.unpack_from(buf, at + _REC.size + 2)[0]
            if entries + 6 != n or entries % _INDEX_ENTRY.size:
                break
            count = (count or 0) + entries // _INDEX_ENTRY.size
            at += _REC.size + n
        return count

    def _chunk(self, body: bytes, offset: int) -> list[McapItem]:
        cur = _Body(body)
        _, _, size, crc = _CHUNK_HEAD.unpack(cur.take(_CHUNK_HEAD.size))
        compression = cur.string()
        data = cur.take(cur.u64())
        raw = _decompress(compression, data, size, f"chunk at byte {offset}")
        if len(raw) != size:
            msg = f"chunk decompresses to {len(raw)} bytes, not {size}"
            raise BagError(msg)
        if crc and zlib.crc32(raw) != crc:
            msg = "chunk CRC mismatch"
            raise BagError(msg)
        self.chunk_compressions.add(compression)
        items: list[McapItem] = []
        pos = 0
        while pos < size:
            if pos + _REC.size > size:
                raise _Corrupt
            opcode, length = _REC.unpack_from(raw, pos)
            pos += _REC.size
            if pos + length > size:
                raise _Corrupt
            item = _parse(opcode, raw[pos : pos + length])
            if item is not None:
                items.append(item)
            pos += length
        return items


def _exact(body: bytes, item: McapSchema | McapChannel | McapMetadata) -> bool:
    """Whether `item` re-encodes to exactly `body` (so no byte of the record is stray)."""
    if isinstance(item, McapSchema):
        again = (_U16.pack(item.id) + _string(item.name) + _string(item.encoding)
                 + _U32.pack(len(item.data)) + item.data)
    elif isinstance(item, McapChannel):
        again = (_U16.pack(item.id) + _U16.pack(item.schema_id) + _string(item.topic)
                 + _string(item.message_encoding) + _map(item.metadata))
    else:
        again = _string(item.name) + _map(item.metadata)
    return again == body
