"""Crash-safe rosbag2 writer for already-serialized (CDR) messages.

Bags are rosbag2 directories (``metadata.yaml`` plus ``<name>_<i>.mcap`` or
``<name>_<i>.db3`` files) laid out as rosbag2 writes them for ``ros2 bag``;
the tests read them back with rosbags and the ``mcap`` package. Every storage
file embeds the ros2msg definition and RIHS01 hash of each type, so bags are
self-describing.

Crash-safety bound. Messages are buffered and *flushed* (MCAP: one complete
chunk handed to the OS; sqlite3: one committed transaction) whenever the
pending messages

- reach ``flush_every_bytes`` of pending data (default 4 MiB; MCAP counts
  31 bytes of record header per message on top of the payload), or
- span ``flush_every_ns`` of message time or more (default 1 s of sim time),

and on every split, on `BagWriter.flush` and on `BagWriter.close`.

After the process is killed (SIGKILL, a crash), `recover_bag` restores every
message whose `write` returned before the last flush began. Only the pending
batch can be lost: less than ``flush_every_bytes`` of data and, for
non-decreasing timestamps, only messages stamped less than ``flush_every_ns``
before the last message written, plus the one message whose `write` was in
progress. With the defaults: at most the last 1 s of sim time or 4 MiB,
whichever is less. The time trigger runs on message timestamps, so a paused
simulation holds its last batch until the next message, `flush` or `close`; a
recorder that wants a wall-clock bound as well calls `flush` from a timer.

A flush hands data to the OS, which is enough when only the process dies.
Against an OS crash or power loss the files are also fsynced: at `flush`,
`close` and each split, and at an automatic flush once ``fsync_every_s`` of
wall-clock time have passed since the last fsync (None: never). Runs faster
than real time flush many times per wall second, and an fsync at each would
cost more than the writing.

``metadata.yaml`` is written by `close`, and each file's summary and footer
when the file is closed (at `close` or a split), so SIGINT/SIGTERM handlers
should call `close`.
"""

from __future__ import annotations

import operator
import shutil
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from types import TracebackType
from typing import NamedTuple, Protocol

from seesaw_ros.bag.mcap_stream import McapFileWriter
from seesaw_ros.bag.metadata import (
    METADATA_FILE,
    FileRecord,
    QosInput,
    TopicRecord,
    build_metadata,
    check_custom_data,
    check_version,
    dump_info,
    normalize_qos,
    qos_storage_string,
    write_metadata_yaml,
)
from seesaw_ros.bag.storage_sqlite3 import Sqlite3FileWriter
from seesaw_ros.bag.typestore import (
    ROS_DISTRO,
    MessageDefinition,
    check_msgtype,
    message_definition,
)
from seesaw_ros.errors import BagError

COMPRESSIONS = (None, "zstd")
DEFAULT_FLUSH_EVERY_NS = 1_000_000_000
DEFAULT_FLUSH_EVERY_BYTES = 4 * 2**20
DEFAULT_FSYNC_EVERY_S = 1.0
_BAG_FILE_SUFFIXES = (".mcap", ".db3", ".db3-wal", ".db3-shm", ".db3-journal")
_MAX_TIME = 2**63 - 1


class TopicHandle(NamedTuple):
    """What `BagWriter.add_topic` returns and `BagWriter.write` takes."""

    id: int
    topic: str
    msgtype: str


class WrittenBag(NamedTuple):
    """What a closed bag holds."""

    path: Path
    files: tuple[str, ...]
    message_count: int
    counts: dict[str, int]


class _StorageFile(Protocol):
    path: Path

    @property
    def pending_bytes(self) -> int: ...

    @property
    def size_bytes(self) -> int: ...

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
    ) -> None: ...

    def write(
        self, channel_id: int, timestamp: int, data: bytes | bytearray | memoryview
    ) -> None: ...

    def flush(self, *, fsync: bool) -> None: ...

    def update_recording_info(self, recording_info: str) -> None: ...

    def close(self, serialized_metadata: str, *, fsync: bool) -> None: ...

    def abort(self) -> None: ...


class FileOptions(NamedTuple):
    """What a storage file is opened with."""

    compression: str | None
    recording_info: str
    version: int
    ros_distro: str


class StoragePlugin(NamedTuple):
    """One storage format: how its files are named, opened and compressed."""

    extension: str
    #: rosbag2's own minimum split size (an empty sqlite3 bag is already 84 KiB).
    min_split_bytes: int
    #: ``compression_mode`` in metadata.yaml when compressed ('' when the format compresses
    #: inside the file, as MCAP chunks do).
    compression_mode: str
    open: Callable[[Path, FileOptions], _StorageFile]


def _open_mcap(path: Path, options: FileOptions) -> _StorageFile:
    return McapFileWriter(path, compression=options.compression or "",
                          recording_info=options.recording_info)


def _open_sqlite3(path: Path, options: FileOptions) -> _StorageFile:
    return Sqlite3FileWriter(path, compress=options.compression == "zstd",
                             recording_info=options.recording_info, version=options.version,
                             ros_distro=options.ros_distro)


#: Storage id -> plug-in. A new storage format is one more entry here.
STORAGE_PLUGINS: dict[str, StoragePlugin] = {
    "mcap": StoragePlugin(".mcap", 1024, "", _open_mcap),
    "sqlite3": StoragePlugin(".db3", 86016, "message", _open_sqlite3),
}
STORAGES = tuple(STORAGE_PLUGINS)
EXTENSIONS = {name: p.extension for name, p in STORAGE_PLUGINS.items()}
MIN_SPLIT_BYTES = {name: p.min_split_bytes for name, p in STORAGE_PLUGINS.items()}


def _check_limit(name: str, value: int | None, *, optional: bool) -> int | None:
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
        msg = f"{name} must be a positive integer{' or None' if optional else ''}, got {value!r}"
        raise BagError(msg)
    return value


def _looks_like_bag(path: Path) -> bool:
    return all(
        p.is_file()
        and (
            p.name in {METADATA_FILE, f".{METADATA_FILE}.tmp"}
            or p.name.endswith(_BAG_FILE_SUFFIXES)
        )
        for p in path.iterdir()
    )


def _prepare_directory(path: Path, *, overwrite: bool) -> None:
    if path.exists() or path.is_symlink():
        if not overwrite:
            msg = f"{path}: exists already; replace it with --overwrite (overwrite=True)"
            raise BagError(msg)
        if not path.is_dir() or path.is_symlink():
            msg = f"{path}: exists and is not a bag directory; refusing to replace it"
            raise BagError(msg)
        if not _looks_like_bag(path):
            msg = (
                f"{path}: holds files other than metadata.yaml and storage files; "
                "refusing to delete it"
            )
            raise BagError(msg)
        shutil.rmtree(path)
    try:
        path.mkdir(parents=True)
    except OSError as exc:
        msg = f"{path}: cannot create bag directory: {exc.strerror}"
        raise BagError(msg) from None


class BagWriter:
    """Write a rosbag2 bag from serialized messages, flushing in bounded batches.

    Thread-safe: `write`, `flush`, `add_topic` and `close` may be called from
    different executor threads. Use as a context manager or call `close`.
    """

    def __init__(
        self,
        path: Path | str,
        *,
        storage: str = "mcap",
        version: int = 9,
        compression: str | None = None,
        split_max_bytes: int | None = None,
        split_max_duration_ns: int | None = None,
        overwrite: bool = False,
        custom_metadata: Mapping[str, str] | None = None,
        flush_every_ns: int | None = DEFAULT_FLUSH_EVERY_NS,
        flush_every_bytes: int = DEFAULT_FLUSH_EVERY_BYTES,
        fsync_every_s: float | None = DEFAULT_FSYNC_EVERY_S,
        ros_distro: str = ROS_DISTRO,
    ) -> None:
        """Create the bag directory and its first storage file.

        Args:
            path: Bag directory to create.
            storage: ``'mcap'`` or ``'sqlite3'``.
            version: rosbag2 metadata version, 9 (Jazzy and later) or 8 (Iron).
            compression: None or ``'zstd'`` (MCAP: chunk compression; sqlite3:
                per-message compression, ``compression_mode: message``).
            split_max_bytes: Start a new storage file before one would grow past this.
            split_max_duration_ns: Start a new storage file when a message is
                stamped this long after the file's first message.
            overwrite: Replace an existing bag directory at `path`.
            custom_metadata: ``custom_data`` for metadata.yaml (str to str).
            flush_every_ns: Flush when pending messages span this much message time.
            flush_every_bytes: Flush when pending payload reaches this many bytes.
            fsync_every_s: Least wall-clock time between fsyncs at automatic
                flushes (0: every flush); None never fsyncs.
            ros_distro: ``ros_distro`` recorded in the metadata.

        Raises:
            BagError: An option is invalid, or `path` exists and `overwrite` is
                False, or the directory cannot be created.

        """
        self.path = Path(path)
        if storage not in STORAGES:
            msg = f"storage {storage!r} is not supported; use one of {STORAGES}"
            raise BagError(msg)
        check_version(version)
        if compression not in COMPRESSIONS:
            msg = f"compression {compression!r} is not supported; use None or zstd"
            raise BagError(msg)
        self.storage = storage
        self.version = version
        self.compression = compression
        self._split_bytes = _check_limit("split_max_bytes", split_max_bytes, optional=True)
        if self._split_bytes is not None and self._split_bytes < MIN_SPLIT_BYTES[storage]:
            msg = (
                f"split_max_bytes {self._split_bytes} is below the {storage} minimum "
                f"of {MIN_SPLIT_BYTES[storage]} bytes"
            )
            raise BagError(msg)
        self._split_ns = _check_limit("split_max_duration_ns", split_max_duration_ns, optional=True)
        self._flush_ns = _check_limit("flush_every_ns", flush_every_ns, optional=True)
        flush_bytes = _check_limit("flush_every_bytes", flush_every_bytes, optional=False)
        assert flush_bytes is not None
        self._flush_bytes: int = flush_bytes
        self._custom = check_custom_data(custom_metadata)
        if fsync_every_s is not None and (
            isinstance(fsync_every_s, bool)
            or not isinstance(fsync_every_s, (int, float))
            or not fsync_every_s >= 0
        ):
            msg = f"fsync_every_s must be a number >= 0 or None, got {fsync_every_s!r}"
            raise BagError(msg)
        self._fsync_every = fsync_every_s
        self._fsync = fsync_every_s is not None
        self._last_fsync = time.monotonic()
        self._ros_distro = str(ros_distro)
        self._lock = threading.Lock()
        self._topics: list[TopicRecord] = []
        self._handles: dict[str, TopicHandle] = {}
        self._counts: dict[int, int] = {}
        self._files: list[FileRecord] = []
        self._message_count = 0
        self._flushed_count = 0
        self._closed = False
        self._plugin = STORAGE_PLUGINS[storage]
        self._compression_mode = self._plugin.compression_mode if compression else ""
        self._compression_format = (compression or "") if self._compression_mode else ""
        _prepare_directory(self.path, overwrite=overwrite)
        self._file = self._open_file()

    def __enter__(self) -> BagWriter:
        """Return the open writer."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the bag, also when the block raised, so written data is kept."""
        if exc_type is None:
            self.close()
            return
        try:
            self.close()
        except BagError:
            self._file.abort()

    def _info(self, files: list[FileRecord]) -> dict[str, object]:
        return build_metadata(
            version=self.version,
            storage=self.storage,
            files=files,
            topics=self._topics,
            counts=self._counts,
            compression_format=self._compression_format,
            compression_mode=self._compression_mode,
            custom_data=self._custom,
            ros_distro=self._ros_distro,
        )

    def _recording_info(self) -> str:
        """The recording record: settings and custom data, no files or topics yet."""
        return dump_info(
            build_metadata(
                version=self.version,
                storage=self.storage,
                files=[],
                topics=[],
                counts={},
                compression_format=self._compression_format,
                compression_mode=self._compression_mode,
                custom_data=self._custom,
                ros_distro=self._ros_distro,
            )
        )

    def _open_file(self) -> _StorageFile:
        name = f"{self.path.name}_{len(self._files)}{self._plugin.extension}"
        options = FileOptions(self.compression, self._recording_info(), self.version,
                              self._ros_distro)
        try:
            storage_file = self._plugin.open(self.path / name, options)
            for topic in self._topics:
                self._add_channel(storage_file, topic)
        except OSError as exc:
            msg = f"{self.path / name}: cannot write: {exc}"
            raise BagError(msg) from None
        self._file_start = _MAX_TIME
        self._file_end = 0
        self._file_count = 0
        self._pending_min = _MAX_TIME
        self._pending_max = 0
        return storage_file

    def _add_channel(self, storage_file: _StorageFile, topic: TopicRecord) -> None:
        storage_file.add_channel(
            topic.id,
            topic.name,
            msgtype=topic.msgtype,
            schema_encoding=topic.definition.encoding,
            schema_text=topic.definition.text,
            qos=qos_storage_string(topic.qos, self.version),
            type_hash=topic.definition.type_hash,
        )

    def _check_open(self) -> None:
        if self._closed:
            msg = f"{self.path}: bag writer is closed"
            raise BagError(msg)

    def add_topic(
        self,
        topic: str,
        msgtype: str,
        *,
        qos: QosInput = None,
        definition: MessageDefinition | None = None,
    ) -> TopicHandle:
        """Register a topic; adding the same topic with the same type again returns its handle.

        Args:
            topic: Fully qualified topic name (starts with '/').
            msgtype: Message type, e.g. ``'std_msgs/msg/Float64MultiArray'``.
            qos: Offered QoS profiles: rosbags ``Qos`` records, rosbag2 YAML
                dicts, or a rosbag2 YAML string; None records none.
            definition: Definition and hash for a type outside the typestore.

        Raises:
            BagError: The name or type is malformed or unknown, the topic was
                added with another type, or the writer is closed.

        """
        if not isinstance(topic, str) or not topic.startswith("/") or len(topic) < 2:
            msg = f"topic name {topic!r} must be a fully qualified name starting with '/'"
            raise BagError(msg)
        check_msgtype(msgtype)
        profiles = normalize_qos(qos, topic=topic)
        if definition is None:
            definition = message_definition(msgtype)
        elif definition.msgtype != msgtype:
            msg = f"definition is for {definition.msgtype!r}, not {msgtype!r} (topic {topic!r})"
            raise BagError(msg)
        with self._lock:
            self._check_open()
            if (known := self._handles.get(topic)) is not None:
                if known.msgtype != msgtype:
                    msg = (
                        f"topic {topic!r} was added as {known.msgtype!r}; "
                        f"cannot add it again as {msgtype!r}"
                    )
                    raise BagError(msg)
                return known
            record = TopicRecord(len(self._topics) + 1, topic, msgtype, definition, profiles)
            try:
                self._add_channel(self._file, record)
            except OSError as exc:
                msg = f"{self._file.path}: cannot write: {exc}"
                raise BagError(msg) from None
            self._topics.append(record)
            self._counts[record.id] = 0
            handle = TopicHandle(record.id, topic, msgtype)
            self._handles[topic] = handle
            return handle

    def write(
        self, handle: TopicHandle, timestamp_ns: int, data: bytes | bytearray | memoryview
    ) -> None:
        """Append one serialized message stamped `timestamp_ns` (sim time, ns).

        Raises:
            BagError: Unknown handle, timestamp not an integer in [0, 2**63),
                data not bytes-like, write failure, or the writer is closed.

        """
        if type(timestamp_ns) is not int:
            try:
                timestamp_ns = operator.index(timestamp_ns)
            except TypeError:
                msg = f"timestamp_ns must be an integer (ns), got {timestamp_ns!r}"
                raise BagError(msg) from None
        if not 0 <= timestamp_ns <= _MAX_TIME:
            msg = f"timestamp_ns {timestamp_ns} is outside [0, 2**63)"
            raise BagError(msg)
        if not isinstance(data, (bytes, bytearray, memoryview)):
            msg = f"data must be bytes-like (serialized CDR), got {type(data).__name__}"
            raise BagError(msg)
        with self._lock:
            self._check_open()
            if self._handles.get(str(getattr(handle, "topic", ""))) != handle:
                msg = f"{handle!r} was not returned by add_topic of this writer ({self.path})"
                raise BagError(msg)
            try:
                if self._file_count and (
                    (
                        self._split_bytes is not None
                        and self._file.size_bytes + len(data) > self._split_bytes
                    )
                    or (
                        self._split_ns is not None
                        and timestamp_ns - self._file_start >= self._split_ns
                    )
                ):
                    self._split()
                self._file.write(handle.id, timestamp_ns, data)
            except OSError as exc:
                msg = f"{self._file.path}: write failed: {exc}"
                raise BagError(msg) from None
            self._counts[handle.id] += 1
            self._message_count += 1
            self._file_count += 1
            self._file_start = min(self._file_start, timestamp_ns)
            self._file_end = max(self._file_end, timestamp_ns)
            self._pending_min = min(self._pending_min, timestamp_ns)
            self._pending_max = max(self._pending_max, timestamp_ns)
            if self._file.pending_bytes >= self._flush_bytes or (
                self._flush_ns is not None
                and self._pending_max - self._pending_min >= self._flush_ns
            ):
                self._flush(force_fsync=False)

    def _fsync_due(self, force: bool) -> bool:
        if self._fsync_every is None:
            return False
        now = time.monotonic()
        if force or now - self._last_fsync >= self._fsync_every:
            self._last_fsync = now
            return True
        return False

    def _flush(self, *, force_fsync: bool) -> None:
        try:
            self._file.flush(fsync=self._fsync_due(force_fsync))
        except OSError as exc:
            msg = f"{self._file.path}: flush failed: {exc}"
            raise BagError(msg) from None
        self._flushed_count = self._message_count
        self._pending_min = _MAX_TIME
        self._pending_max = 0

    def _file_record(self) -> FileRecord:
        count = self._file_count
        start = self._file_start if count else 0
        return FileRecord(
            self._file.path.name, start, self._file_end - start if count else 0, count
        )

    def _close_file(self) -> None:
        record = self._file_record()
        info = self._info([*self._files, record])
        try:
            self._file.close(dump_info(info), fsync=self._fsync_due(True))
        except OSError as exc:
            msg = f"{self._file.path}: close failed: {exc}"
            raise BagError(msg) from None
        self._files.append(record)
        self._flushed_count = self._message_count

    def _split(self) -> None:
        self._close_file()
        self._file = self._open_file()

    def flush(self) -> None:
        """Flush pending messages now and fsync (for example from a wall-clock timer).

        Raises:
            BagError: The flush failed or the writer is closed.

        """
        with self._lock:
            self._check_open()
            self._flush(force_fsync=True)

    def set_custom_metadata(self, key: str, value: str, *, durable: bool = False) -> None:
        """Set one ``custom_data`` entry of metadata.yaml (written at close).

        With `durable`, a changed value is also written at once into a new recording
        record of the current storage file, which `recover_bag` reads: the entry then
        survives a killed recorder. Keep durable entries small and seldom changed.
        Otherwise an entry set after opening is lost if the process is killed.

        Raises:
            BagError: Key or value is not a string, the write failed, or the writer
                is closed.

        """
        checked = check_custom_data({key: value})
        with self._lock:
            self._check_open()
            changed = self._custom.get(key) != checked[key]
            self._custom.update(checked)
            if durable and changed:
                try:
                    self._file.update_recording_info(self._recording_info())
                except OSError as exc:
                    msg = f"{self._file.path}: cannot write metadata: {exc}"
                    raise BagError(msg) from None

    def close(self) -> WrittenBag:
        """Flush, finish the current storage file and write metadata.yaml; idempotent.

        Raises:
            BagError: Finishing a file or writing metadata.yaml failed.

        """
        with self._lock:
            if not self._closed:
                self._close_file()
                self._closed = True
                try:
                    write_metadata_yaml(self.path, self._info(self._files), fsync=self._fsync)
                except OSError as exc:
                    msg = f"{self.path}: cannot write {METADATA_FILE}: {exc}"
                    raise BagError(msg) from None
            return WrittenBag(self.path, self.files, self._message_count, self.counts)

    @property
    def closed(self) -> bool:
        """Whether `close` has run."""
        return self._closed

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic."""
        return {t.name: self._counts[t.id] for t in self._topics}

    @property
    def message_count(self) -> int:
        """Messages written (flushed or pending)."""
        return self._message_count

    @property
    def flushed_message_count(self) -> int:
        """Messages covered by the crash-safety bound: written before the last flush."""
        return self._flushed_count

    @property
    def files(self) -> tuple[str, ...]:
        """Storage file names, including the one being written."""
        names = [f.name for f in self._files]
        if not self._closed:
            names.append(self._file.path.name)
        return tuple(names)
