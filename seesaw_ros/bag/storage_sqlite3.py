"""rosbag2 sqlite3 storage files: committed in batches while recording, snapshotted for recovery.

The tables are rosbag2's schema version 4 (as rosbags and rosbag2 Jazzy write
them). While recording, the database runs in WAL mode with
``synchronous=NORMAL`` and every flush is one committed transaction, so a
killed process leaves every flushed batch in the database or its WAL file; an
fsync of both files on request extends that to an OS crash. Closing
checkpoints the WAL and returns to a single self-contained ``.db3`` file.
"""

from __future__ import annotations

import os
import shutil
import sqlite3
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

from seesaw_ros.bag.codec import zstd_compressor
from seesaw_ros.bag.mcap_stream import SkippedRange
from seesaw_ros.errors import BagError

SCHEMA_VERSION = 4

_SCHEMA = """
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);
CREATE TABLE metadata(
  id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);
CREATE TABLE topics(
  id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,
  serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL,
  type_description_hash TEXT NOT NULL);
CREATE TABLE message_definitions(
  id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, encoding TEXT NOT NULL,
  encoded_message_definition TEXT NOT NULL, type_description_hash TEXT NOT NULL);
CREATE TABLE messages(
  id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,
  data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
"""


def _db_error(path: Path, exc: Exception) -> BagError:
    return BagError(f"{path}: sqlite3 error: {exc}")


class Sqlite3FileWriter:
    """One sqlite3 storage file; messages are buffered until `flush` commits them.

    Not thread-safe: the bag writer locks.
    """

    def __init__(
        self,
        path: Path,
        *,
        compress: bool,
        recording_info: str,
        version: int,
        ros_distro: str,
    ) -> None:
        """Create `path` (which must not exist) with rosbag2's tables.

        Raises:
            BagError: The file exists or the database cannot be created.

        """
        if path.exists():
            msg = f"{path}: exists already, not overwriting"
            raise BagError(msg)
        self.path = path
        self._compress = zstd_compressor() if compress else None
        self._rows: list[tuple[int, int, bytes]] = []
        self._pending = 0
        self._message_count = 0
        self._types: set[str] = set()
        try:
            self._conn = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
            self._conn.execute("PRAGMA journal_mode=WAL")
            # commits reach the OS at once (safe against a killed process); fsync is ours
            self._conn.execute("PRAGMA synchronous=NORMAL")
            self._conn.executescript(_SCHEMA)
        except sqlite3.Error as exc:
            raise _db_error(path, exc) from None
        try:
            self._conn.execute("BEGIN")
            self._conn.execute(
                "INSERT INTO schema(schema_version, ros_distro) VALUES (?, ?)",
                (SCHEMA_VERSION, ros_distro),
            )
            self._conn.execute(
                "INSERT INTO metadata(id, metadata_version, metadata) VALUES (1, ?, ?)",
                (version, recording_info),
            )
            self._conn.execute("COMMIT")
            self._page_size = self._conn.execute("PRAGMA page_size").fetchone()[0]
        except sqlite3.Error as exc:
            raise _db_error(path, exc) from None
        self._size = self._db_size()

    def _db_size(self) -> int:
        return int(self._conn.execute("PRAGMA page_count").fetchone()[0]) * int(self._page_size)

    @property
    def pending_bytes(self) -> int:
        """Payload bytes of messages not yet committed."""
        return self._pending

    @property
    def size_bytes(self) -> int:
        """Database pages in use after the last commit plus pending payload."""
        return self._size + self._pending

    @property
    def message_count(self) -> int:
        """Messages written, committed or not."""
        return self._message_count + len(self._rows)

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
        """Insert the topic (and its type's definition, once) and commit."""
        try:
            self._conn.execute("BEGIN")
            if msgtype not in self._types:
                self._conn.execute(
                    "INSERT INTO message_definitions(topic_type, encoding, "
                    "encoded_message_definition, type_description_hash) VALUES (?, ?, ?, ?)",
                    (msgtype, schema_encoding, schema_text, type_hash),
                )
                self._types.add(msgtype)
            self._conn.execute(
                "INSERT INTO topics VALUES (?, ?, ?, ?, ?, ?)",
                (channel_id, topic, msgtype, "cdr", qos, type_hash),
            )
            self._conn.execute("COMMIT")
        except sqlite3.Error as exc:
            raise _db_error(self.path, exc) from None

    def write(self, channel_id: int, timestamp: int, data: bytes | bytearray | memoryview) -> None:
        """Queue one message row for the next commit."""
        self._rows.append((channel_id, timestamp, data if type(data) is bytes else bytes(data)))
        self._pending += len(data)

    def _fsync(self) -> None:
        for file in (self.path, self.path.with_name(self.path.name + "-wal")):
            if file.exists():
                fd = os.open(file, os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)

    def flush(self, *, fsync: bool) -> None:
        """Insert the queued rows in one transaction, commit it, maybe fsync the files."""
        if not self._rows:
            if fsync:
                self._fsync()
            return
        rows = self._rows
        if self._compress:
            compress = self._compress
            rows = [(cid, ts, compress(data)) for cid, ts, data in rows]
        try:
            self._conn.execute("BEGIN")
            self._conn.executemany(
                "INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", rows
            )
            self._conn.execute("COMMIT")
        except sqlite3.Error as exc:
            raise _db_error(self.path, exc) from None
        self._message_count += len(rows)
        self._rows = []
        self._pending = 0
        self._size = self._db_size()
        if fsync:
            self._fsync()

    def update_recording_info(self, recording_info: str) -> None:
        """Replace the stored recording metadata now (committed at once, as rows are)."""
        try:
            self._conn.execute("UPDATE metadata SET metadata = ? WHERE id = 1", (recording_info,))
        except sqlite3.Error as exc:
            raise _db_error(self.path, exc) from None

    def close(self, serialized_metadata: str, *, fsync: bool) -> None:
        """Commit, store the final metadata, leave WAL mode and close."""
        self.flush(fsync=False)
        try:
            self._conn.execute(
                "UPDATE metadata SET metadata = ? WHERE id = 1", (serialized_metadata,)
            )
            self._conn.execute("PRAGMA journal_mode=DELETE")
            self._conn.close()
        except sqlite3.Error as exc:
            raise _db_error(self.path, exc) from None
        if fsync:
            self._fsync()

    def abort(self) -> None:
        """Close without committing pending rows."""
        try:
            self._conn.close()
        except sqlite3.Error:
            pass


def _trim_to_pages(copy: Path) -> None:
    """Make a cut database file readable up to its last whole page.

    A partial last page would be read as zero-padded garbage, so it is dropped;
    the header's page count (offset 28) is zeroed, which makes sqlite size the
    database from the file, so pages past the cut raise an error instead.
    """
    with copy.open("r+b") as fh:
        header = fh.read(100)
        if len(header) < 100:
            return
        page = int.from_bytes(header[16:18], "big")
        page = 65536 if page == 1 else page
        size = os.fstat(fh.fileno()).st_size
        fh.truncate(size - size % page)
        fh.seek(28)
        fh.write(bytes(4))


class SqliteTopic(NamedTuple):
    """A row of the topics table joined with its message definition."""

    id: int
    name: str
    msgtype: str
    qos: str
    type_hash: str
    encoding: str
    definition: str


class Sqlite3Snapshot:
    """Read-only view of the committed contents of a (possibly unclosed) ``.db3`` file.

    The file and its ``-wal`` companion are copied into a temporary directory
    first, so the source is never modified. Use as a context manager.
    """

    def __init__(self, path: Path) -> None:
        """Prepare a snapshot of `path`."""
        self.path = path
        self._tmp: tempfile.TemporaryDirectory[str] | None = None
        self._conn: sqlite3.Connection | None = None
        self.problem: str | None = None
        self.skipped: list[SkippedRange] = []

    def __enter__(self) -> Sqlite3Snapshot:
        """Copy and open the database.

        Raises:
            BagError: The file is not an sqlite3 database or lacks rosbag2's tables.

        """
        self._tmp = tempfile.TemporaryDirectory(prefix="seesaw_recover_")
        copy = Path(self._tmp.name) / self.path.name
        try:
            shutil.copyfile(self.path, copy)
            wal = self.path.with_name(self.path.name + "-wal")
            if wal.exists():
                shutil.copyfile(wal, copy.with_name(copy.name + "-wal"))
            try:
                names = self._open(copy)
            except sqlite3.DatabaseError:
                self._conn.close()  # type: ignore[union-attr]
                _trim_to_pages(copy)
                names = self._open(copy)
                self.problem = f"{self.path}: file is shorter than its header says (truncated)"
        except (OSError, sqlite3.Error) as exc:
            self.__exit__(None, None, None)
            msg = f"{self.path}: not a readable sqlite3 database ({exc})"
            raise BagError(msg) from None
        if not {"topics", "messages"} <= names:
            self.__exit__(None, None, None)
            msg = f"{self.path}: sqlite3 database lacks the rosbag2 topics/messages tables"
            raise BagError(msg)
        self._has_defs = "message_definitions" in names
        self._has_meta = "metadata" in names
        return self

    def _open(self, copy: Path) -> set[str]:
        self._conn = sqlite3.connect(copy, isolation_level=None)
        return {str(r[0]) for r in self._conn.execute("SELECT name FROM sqlite_master")}

    def __exit__(self, *_: object) -> None:
        """Close and delete the copy."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    def _query(self, sql: str) -> list[tuple[object, ...]]:
        assert self._conn is not None
        try:
            return self._conn.execute(sql).fetchall()
        except sqlite3.Error as exc:
            raise _db_error(self.path, exc) from None

    def recording_info(self) -> str | None:
        """The serialized metadata the writer stored, if any."""
        if not self._has_meta:
            return None
        rows = self._query("SELECT metadata FROM metadata ORDER BY id DESC LIMIT 1")
        return str(rows[0][0]) if rows else None

    def topics(self) -> list[SqliteTopic]:
        """All topics with their type's stored definition ('' when absent)."""
        defs: dict[str, tuple[str, str, str]] = {}
        if self._has_defs:
            for msgtype, enc, text, thash in self._query(
                "SELECT topic_type, encoding, encoded_message_definition, "
                "type_description_hash FROM message_definitions"
            ):
                defs[str(msgtype)] = (str(enc), str(text), str(thash))
        out = []
        for tid, name, msgtype, qos, thash in self._query(
            "SELECT id, name, type, offered_qos_profiles, type_description_hash FROM topics"
        ):
            enc, text, dhash = defs.get(str(msgtype), ("", "", ""))
            out.append(
                SqliteTopic(
                    int(tid),  # type: ignore[call-overload]
                    str(name),
                    str(msgtype),
                    str(qos),
                    str(thash or dhash),
                    enc,
                    text,
                )
            )
        return out

    def messages(self) -> Iterator[tuple[int, int, bytes]]:
        """(topic id, timestamp, stored data) in row id order, skipping unreadable rows.

        sqlite3 keeps no checksums, so only damage that makes sqlite fail (a corrupt
        b-tree or overflow page) is seen: the rows it hides are skipped, reading goes on
        at the next readable row id, and each skipped id range is kept in `skipped`
        (and `problem`). A malformed row ends the iteration.
        """
        assert self._conn is not None
        last = 0
        while True:
            try:
                for row in self._conn.execute(
                    "SELECT id, topic_id, timestamp, data FROM messages WHERE id > ? ORDER BY id",
                    (last,),
                ):
                    if not self._sound(row):
                        return
                    last = row[0]
                    yield row[1], row[2], row[3]
                return
            except sqlite3.Error as exc:
                error = exc
            # The cursor reads one row ahead, so the rows just before the damage may still
            # read one at a time.
            while True:
                ok, row = self._row(last + 1)
                if not ok:
                    break
                if row is None or not self._sound(row):
                    return
                last = row[0]
                yield row[1], row[2], row[3]
            resume = self._next_readable(last)
            if resume is None:
                self._note(f"{self.path}: sqlite3 read stopped after row {last}: {error}")
                return
            skip = SkippedRange(last + 1, resume, str(error), resume - last - 1, unit="rows")
            self.skipped.append(skip)
            self._note(f"{self.path}: skipped {skip.describe()}")
            last = resume - 1

    def _sound(self, row: tuple[object, ...]) -> bool:
        _, tid, ts, data = row
        if isinstance(tid, int) and isinstance(ts, int) and isinstance(data, bytes):
            return True
        self._note(f"{self.path}: malformed message row ({tid!r}, {ts!r}); read stopped")
        return False

    def _row(self, rid: int) -> tuple[bool, tuple[int, Any, Any, Any] | None]:
        """(whether it reads, the row) of the first row with id >= `rid` (None: none)."""
        assert self._conn is not None
        try:
            row = self._conn.execute(
                "SELECT id, topic_id, timestamp, data FROM messages WHERE id >= ? "
                "ORDER BY id LIMIT 1", (rid,)).fetchone()
        except sqlite3.Error:
            return False, None
        return True, (None if row is None else (int(row[0]), row[1], row[2], row[3]))

    def _readable(self, rid: int) -> tuple[bool, int | None]:
        """(whether it reads, id) of the first row with id >= `rid` (id None: no such row)."""
        ok, row = self._row(rid)
        return ok, (None if row is None else row[0])

    def _next_readable(self, last: int) -> int | None:
        """The smallest readable row id after the damage that follows row `last`."""
        step, bad = 1, last
        while True:
            probe = last + step
            if probe > 2**62:
                return None
            ok, found = self._readable(probe)
            if ok:
                break
            bad, step = probe, step * 2
        if found is None:
            return None
        good = probe
        while good - bad > 1:  # ids in (bad, good]: the first one whose row reads
            mid = (bad + good) // 2
            if self._readable(mid)[0]:
                good = mid
            else:
                bad = mid
        return self._readable(good)[1]

    def _note(self, note: str) -> None:
        self.problem = f"{self.problem}; {note}" if self.problem else note
