"""MCAP storage files written with the ``mcap`` package, and a sequential reader that
survives truncation and damage.

Layout of a file written here (MCAP spec v0, ``ros2`` profile)::

    magic, Header, Metadata('seesaw_ros.recording'),
    Schema/Channel records (outside chunks, written when a topic is added),
    Chunk, MessageIndex..., Chunk, MessageIndex..., ...
    Metadata('rosbag2'), DataEnd, summary (Schemas, Channels, Statistics, ChunkIndexes,
    MetadataIndexes, SummaryOffsets), Footer, magic

`McapFileWriter` puts ``mcap.writer.Writer`` behind the bag writer's storage-file
protocol. Chunks end on the bag writer's schedule, not the library's size rule: each
flush turns the pending messages into one complete Chunk record plus its MessageIndex
records and hands them to the OS. A process killed at any instant therefore leaves a
file whose prefix is a run of complete records followed by at most one partial record.

`McapScanner` reads that prefix record by record with ``mcap.stream_reader.StreamReader``
(and the library's chunk decoder, CRC checked); a record that is incomplete, fails its
CRC, or is not MCAP is skipped, and the scan resynchronizes at the next sound record
(which no library here does).
"""

from __future__ import annotations

import io
import mmap
import os
import re
import struct
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, BinaryIO, NamedTuple

from mcap.data_stream import RecordBuilder
from mcap.exceptions import McapError, UnsupportedCompressionError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, McapRecord, Message, Metadata, Schema
from mcap.stream_reader import (
    CRCValidationError,
    StreamReader,
    breakup_chunk,
    get_chunk_data_stream,
)
from mcap.writer import MCAP0_MAGIC, CompressionType, IndexType, Writer

from seesaw_ros.errors import BagError

MAGIC = MCAP0_MAGIC
PROFILE = "ros2"
LIBRARY = "seesaw_ros"
RECORDING_METADATA = "seesaw_ros.recording"
ROSBAG2_METADATA = "rosbag2"

OP_HEADER = int(Opcode.HEADER)
OP_FOOTER = int(Opcode.FOOTER)
OP_SCHEMA = int(Opcode.SCHEMA)
OP_CHANNEL = int(Opcode.CHANNEL)
OP_MESSAGE = int(Opcode.MESSAGE)
OP_CHUNK = int(Opcode.CHUNK)
OP_MESSAGE_INDEX = int(Opcode.MESSAGE_INDEX)
OP_METADATA = int(Opcode.METADATA)
OP_DATA_END = int(Opcode.DATA_END)

_REC = struct.Struct("<BQ")
_U32 = struct.Struct("<I")
_CHUNK_HEAD = struct.Struct("<QQQI")
_INDEX_ENTRY = struct.Struct("<QQ")
#: Bytes of a Message record around its payload (opcode, length, channel, sequence, times).
MESSAGE_OVERHEAD = 31
_COMPRESSION = {"": CompressionType.NONE, "zstd": CompressionType.ZSTD}
#: Larger than any chunk: chunks end only at `McapFileWriter.flush`.
_NEVER = 2**62


def _encoded(record: McapRecord) -> bytes:
    """A record as the library serializes it."""
    builder = RecordBuilder()
    record.write(builder)
    data: bytes = builder.end()  # type: ignore[no-untyped-call]
    return data


class _ChunkWriter(Writer):
    """``mcap.writer.Writer`` with the two things its public API lacks, in one place (its
    private members, so pin the package's major version): end the pending chunk now, and
    write Schema and Channel records outside chunks, at once. Both go through the library's
    own record builder, so offsets, indexes, statistics and the data-section CRC stay its
    own. Outside chunks, a damaged chunk cannot take the channel definitions with it."""

    def end_chunk(self) -> None:
        """Write the pending chunk and its message indexes (nothing if it is empty)."""
        self._Writer__finalize_chunk()  # type: ignore[attr-defined]

    def _outside_chunks(self, register: Callable[..., int], *args: Any) -> int:
        builder = self._Writer__chunk_builder  # type: ignore[has-type]
        self._Writer__chunk_builder = None  # unchunked: the record goes to the stream
        try:
            return register(*args)
        finally:
            self._Writer__chunk_builder = builder
            self._Writer__flush()  # type: ignore[attr-defined]

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Register a schema and write its record now, outside chunks."""
        return self._outside_chunks(super().register_schema, name, encoding, data)

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: dict[str, str] | None = None) -> int:
        """Register a channel and write its record now, outside chunks."""
        return self._outside_chunks(super().register_channel, topic, message_encoding,
                                    schema_id, metadata or {})


class McapFileWriter:
    """One MCAP storage file written by ``mcap.writer.Writer``; messages are buffered into
    one chunk until `flush`.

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
            BagError: The compression is unknown, or the file exists or cannot be created.

        """
        if compression not in _COMPRESSION:
            msg = f"MCAP chunk compression {compression!r} is not supported; use None or zstd"
            raise BagError(msg)
        try:
            self._fh: BinaryIO = path.open("xb")
        except OSError as exc:
            msg = f"{path}: cannot create MCAP file: {exc.strerror}"
            raise BagError(msg) from None
        self.path = path
        self._writer = _ChunkWriter(self._fh, chunk_size=_NEVER,
                                    compression=_COMPRESSION[compression],
                                    index_types=IndexType.ALL, enable_data_crcs=True)
        self._schemas: dict[str, int] = {}
        self._sequence: dict[int, int] = {}
        self._pending = 0
        self._count = 0
        self._writer.start(profile=PROFILE, library=LIBRARY)
        self._writer.add_metadata(RECORDING_METADATA, {"serialized_metadata": recording_info})
        self._fh.flush()

    @property
    def pending_bytes(self) -> int:
        """Uncompressed bytes of the Message records not yet flushed."""
        return self._pending

    @property
    def size_bytes(self) -> int:
        """Bytes written so far plus the pending chunk (uncompressed)."""
        return self._fh.tell() + self._pending

    @property
    def message_count(self) -> int:
        """Messages written, flushed or not."""
        return self._count

    def _sync(self, fsync: bool) -> None:
        self._fh.flush()
        if fsync:
            os.fsync(self._fh.fileno())

    def update_recording_info(self, recording_info: str) -> None:
        """Write a newer recording Metadata record (recovery takes the last one) to the OS."""
        self._writer.add_metadata(RECORDING_METADATA, {"serialized_metadata": recording_info})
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
            schema_id = self._writer.register_schema(msgtype, schema_encoding,
                                                     schema_text.encode())
            self._schemas[msgtype] = schema_id
        metadata = {"offered_qos_profiles": qos, "topic_type_hash": type_hash}
        got = self._writer.register_channel(topic, "cdr", schema_id, metadata)
        if got != channel_id:
            msg = f"{self.path}: channel of {topic!r} got id {got}, not the topic id {channel_id}"
            raise BagError(msg)
        self._sequence[channel_id] = 0
        self._fh.flush()

    def write(self, channel_id: int, timestamp: int, data: bytes | bytearray | memoryview) -> None:
        """Append one Message record to the pending chunk."""
        seq = self._sequence[channel_id]
        self._sequence[channel_id] = (seq + 1) & 0xFFFFFFFF
        self._writer.add_message(channel_id, timestamp, data, timestamp, seq)  # type: ignore[arg-type]
        self._pending += MESSAGE_OVERHEAD + len(data)
        self._count += 1

    def flush(self, *, fsync: bool) -> None:
        """Write the pending chunk with its message indexes, hand it to the OS, maybe fsync."""
        if self._pending:
            # The library ends a chunk only by size; the bag writer's schedule ends it here.
            self._writer.end_chunk()
            self._pending = 0
        self._sync(fsync)

    def close(self, serialized_metadata: str, *, fsync: bool) -> None:
        """Flush, write the rosbag2 metadata record, summary and footer, and close the file."""
        self.flush(fsync=False)
        self._writer.add_metadata(ROSBAG2_METADATA, {"serialized_metadata": serialized_metadata})
        self._writer.finish()  # type: ignore[no-untyped-call]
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
    """A record does not parse."""


def _item(record: McapRecord) -> McapItem | None:
    """The scanner's form of a library record (None for kinds recovery does not need)."""
    if isinstance(record, Message):
        return McapMessage(record.channel_id, record.sequence, record.log_time,
                           record.publish_time, bytes(record.data))
    if isinstance(record, Channel):
        return McapChannel(record.id, record.schema_id, record.topic, record.message_encoding,
                           dict(record.metadata))
    if isinstance(record, Schema):
        return McapSchema(record.id, record.name, record.encoding, bytes(record.data))
    if isinstance(record, Metadata):
        return McapMetadata(record.name, dict(record.metadata))
    return None


def _read_record(data: bytes) -> McapRecord:
    """The one record in `data` (opcode, length and body), parsed by the library's
    StreamReader; _Corrupt if it does not parse or is not exactly that long."""
    stream = io.BytesIO(data)
    try:
        record = next(iter(StreamReader(stream, skip_magic=True, emit_chunks=True,
                                        record_size_limit=None).records), None)
    except (McapError, struct.error, UnicodeDecodeError, ValueError, MemoryError):
        raise _Corrupt from None
    if record is None or stream.tell() != len(data):
        raise _Corrupt
    return record


def _chunk_records(chunk: Chunk, where: str) -> list[McapRecord]:
    """The records of a chunk, decompressed and CRC-checked by the library (BagError)."""
    if chunk.compression not in _COMPRESSIONS:
        msg = f"{where}: unknown chunk compression {chunk.compression!r}"
        raise BagError(msg)
    try:
        if not chunk.uncompressed_crc:  # nothing to check the data against but its size
            size = get_chunk_data_stream(chunk)[1]
            if size != chunk.uncompressed_size:
                msg = f"chunk decompresses to {size} bytes, not {chunk.uncompressed_size}"
                raise BagError(msg)
        return breakup_chunk(chunk, validate_crc=True)
    except CRCValidationError:
        msg = "chunk CRC mismatch"
        raise BagError(msg) from None
    except UnsupportedCompressionError:
        msg = (f"{where}: {chunk.compression} chunk compression needs the "
               f"{chunk.compression} package")
        raise BagError(msg) from None
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - zstd/lz4 errors, records cut short
        msg = f"{where}: chunk data is corrupt ({type(exc).__name__}: {exc})"
        raise BagError(msg) from None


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
#: Record kinds the scan parses; the others (indexes, summary, attachments) it steps over.
_READ = {OP_HEADER, OP_SCHEMA, OP_CHANNEL, OP_METADATA, OP_MESSAGE, OP_CHUNK}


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
        if opcode not in _READ:  # indexes, summary, attachments: not needed
            return []
        try:
            record = _read_record(buf[pos : pos + _REC.size + length])
            if isinstance(record, Chunk):
                return self._chunk(record, pos)
        except _Corrupt:
            raise _Corrupt(f"corrupt record (opcode 0x{opcode:02x})") from None
        except BagError as exc:
            raise _Corrupt(f"corrupt chunk ({exc})") from None
        item = _item(record)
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
        if opcode == OP_CHUNK:  # cheap header checks before the library decodes it
            if length < _CHUNK_HEAD.size + 12:
                return False
            t0, t1, _, crc = _CHUNK_HEAD.unpack_from(buf, pos + _REC.size)
            if t0 > t1 or crc == 0:
                return False
        data = buf[pos:end]
        try:
            record = _read_record(data)
            if isinstance(record, Chunk):
                if record.compression not in _COMPRESSIONS:
                    return False
                _chunk_records(record, f"chunk at byte {pos}")
                return True
        except (_Corrupt, BagError):
            return False
        if _encoded(record) != data:  # no byte of the record is stray
            return False
        if isinstance(record, Schema):
            return record.id > 0 and bool(record.name) and record.encoding in _SCHEMA_ENCODINGS
        if isinstance(record, Channel):
            return record.topic.startswith("/") and record.message_encoding == "cdr"
        if isinstance(record, Metadata):
            return record.name in {RECORDING_METADATA, ROSBAG2_METADATA}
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

    def _chunk(self, chunk: Chunk, offset: int) -> list[McapItem]:
        records = _chunk_records(chunk, f"chunk at byte {offset}")
        self.chunk_compressions.add(chunk.compression)
        return [item for r in records if (item := _item(r)) is not None]
