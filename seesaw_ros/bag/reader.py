"""Open finished rosbag2 bags (directories, split or not, or single storage files).

Reading goes through rosbags' AnyReader. Before it, each storage file is
checked so that a missing, empty, truncated, unfinished or foreign file gives a
`BagError` naming the file and what is wrong with it.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Iterator
from pathlib import Path
from types import TracebackType
from typing import Any, BinaryIO, NamedTuple

from rosbags.highlevel import AnyReader

from seesaw_ros.bag.mcap_stream import MAGIC, OP_FOOTER
from seesaw_ros.bag.metadata import METADATA_FILE, read_metadata_yaml
from seesaw_ros.bag.typestore import typestore
from seesaw_ros.bag.writer import EXTENSIONS
from seesaw_ros.errors import BagError

SQLITE_MAGIC = b"SQLite format 3\x00"
_FOOTER_SIZE = 1 + 8 + 20 + len(MAGIC)
_INDEX = re.compile(r"_(\d+)$")


class BagMessage(NamedTuple):
    """One stored message: topic, type, timestamp (ns) and serialized CDR bytes."""

    topic: str
    msgtype: str
    timestamp_ns: int
    data: bytes


class BagTopic(NamedTuple):
    """A topic of a bag with its type and message count."""

    name: str
    msgtype: str
    message_count: int


def storage_files(directory: Path) -> list[Path]:
    """The storage files in a bag directory, ordered by their ``_<i>`` split index."""

    def key(p: Path) -> tuple[int, str]:
        match = _INDEX.search(p.stem)
        return (int(match.group(1)) if match else -1, p.name)

    return sorted(
        (p for p in directory.iterdir() if p.suffix in STORAGE_SUFFIXES and p.is_file()), key=key
    )


def _check_mcap(path: Path, fh: BinaryIO, size: int) -> None:
    head = fh.read(len(MAGIC))
    if not head.startswith(MAGIC):
        msg = f"{path}: not an MCAP file (bad magic {head[:8]!r})"
        raise BagError(msg)
    tail = b""
    if size >= len(MAGIC) + _FOOTER_SIZE:
        fh.seek(size - _FOOTER_SIZE)
        tail = fh.read(_FOOTER_SIZE)
    if tail[-len(MAGIC) :] != MAGIC or tail[0] != OP_FOOTER:
        msg = (
            f"{path}: MCAP file is truncated or was not closed (no footer, {size} bytes); "
            "recover it with seesaw-rig bag recover"
        )
        raise BagError(msg)


def _check_sqlite3(path: Path, fh: BinaryIO, size: int) -> None:
    head = fh.read(len(SQLITE_MAGIC))
    if head != SQLITE_MAGIC:
        msg = f"{path}: not an sqlite3 database (bad header {head!r})"
        raise BagError(msg)
    wal = path.with_name(path.name + "-wal")
    if wal.exists() and wal.stat().st_size:
        msg = (
            f"{path}: sqlite3 recording was not closed ({wal.name} holds unmerged commits); "
            "recover it with seesaw-rig bag recover"
        )
        raise BagError(msg)


#: Storage file suffix -> the check that such a file is finished (raises BagError).
FINISHED_CHECKS: dict[str, Callable[[Path, BinaryIO, int], None]] = {
    EXTENSIONS["mcap"]: _check_mcap,
    EXTENSIONS["sqlite3"]: _check_sqlite3,
}
STORAGE_SUFFIXES = tuple(FINISHED_CHECKS)


def check_storage_file(path: Path) -> None:
    """Check that a storage file exists and is a finished MCAP or sqlite3 file.

    Raises:
        BagError: The file is missing, empty, foreign, truncated or unfinished.

    """
    try:
        size = path.stat().st_size
        with path.open("rb") as fh:
            if size == 0:
                msg = f"{path}: storage file is empty (0 bytes)"
                raise BagError(msg)
            check = FINISHED_CHECKS.get(path.suffix)
            if check is None:
                msg = f"{path}: not a storage file (expected {' or '.join(FINISHED_CHECKS)})"
                raise BagError(msg)
            check(path, fh, size)
    except FileNotFoundError:
        msg = f"{path}: storage file is missing"
        raise BagError(msg) from None
    except OSError as exc:
        msg = f"{path}: cannot read: {exc.strerror}"
        raise BagError(msg) from None


def _resolve(path: Path) -> tuple[list[Path], dict[str, Any] | None]:
    if not path.exists():
        msg = f"{path}: bag does not exist"
        raise BagError(msg)
    if path.is_file():
        check_storage_file(path)
        return [path], None
    if not path.is_dir():
        msg = f"{path}: not a bag (neither a directory nor a regular .mcap/.db3 file)"
        raise BagError(msg)
    if not (path / METADATA_FILE).exists():
        found = storage_files(path)
        if found:
            msg = (
                f"{path}: no {METADATA_FILE} beside {', '.join(p.name for p in found)}; "
                "the recording was not closed; recover it with seesaw-rig bag recover"
            )
        else:
            msg = f"{path}: not a rosbag2 bag (no {METADATA_FILE} and no .mcap/.db3 files)"
        raise BagError(msg)
    info = read_metadata_yaml(path)
    names = info.get("relative_file_paths")
    if not isinstance(names, list) or not names:
        msg = f"{path / METADATA_FILE}: relative_file_paths is missing or empty"
        raise BagError(msg)
    files = [path / Path(str(n)).name for n in names]
    for file in files:
        check_storage_file(file)
    return files, info


def _wrap(path: Path, exc: Exception) -> BagError:
    return BagError(f"{path}: cannot read bag: {type(exc).__name__}: {exc}")


class Bag:
    """An open bag: iterate for `BagMessage` records; `deserialize` decodes them."""

    def __init__(self, path: Path, *, allow_empty: bool) -> None:
        """Open `path` (use `open_bag`)."""
        self.path = path
        self.files, self.metadata = _resolve(path)
        self._reader = AnyReader([path], default_typestore=typestore())
        try:
            self._reader.open()
        # rosbags raises many exception types for damaged input; all are reported as BagError.
        except Exception as exc:
            raise _wrap(path, exc) from exc
        self._conns = list(self._reader.connections)
        for conn in self._conns:
            if isinstance(conn.msgcount, bool) or not isinstance(conn.msgcount, int) or (
                    conn.msgcount < 0):
                self.close()
                msg = (f"{path}: {METADATA_FILE} gives topic {conn.topic!r} a message_count of "
                       f"{conn.msgcount!r}, not a count; recover the bag with seesaw-rig bag "
                       "recover")
                raise BagError(msg)
        if not allow_empty and self.message_count == 0:
            self.close()
            msg = f"{path}: bag holds no messages"
            raise BagError(msg)

    def __enter__(self) -> Bag:
        """Return the open bag."""
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Close the bag."""
        self.close()

    def close(self) -> None:
        """Release the files; idempotent."""
        if self._reader.stack is not None:
            self._reader.close()

    @property
    def topics(self) -> dict[str, BagTopic]:
        """Topics by name."""
        out: dict[str, BagTopic] = {}
        for conn in self._conns:
            prev = out.get(conn.topic)
            count = conn.msgcount + (prev.message_count if prev else 0)
            out[conn.topic] = BagTopic(conn.topic, conn.msgtype, count)
        return out

    @property
    def message_count(self) -> int:
        """Number of messages."""
        return int(self._reader.message_count)

    @property
    def start_ns(self) -> int | None:
        """Timestamp of the earliest message, None for an empty bag."""
        return int(self._reader.start_time) if self.message_count else None

    @property
    def end_ns(self) -> int | None:
        """Timestamp of the latest message, None for an empty bag."""
        return int(self._reader.end_time) - 1 if self.message_count else None

    @property
    def custom_metadata(self) -> dict[str, str]:
        """``custom_data`` of metadata.yaml ({} for a single storage file)."""
        custom = (self.metadata or {}).get("custom_data") or {}
        return {str(k): str(v) for k, v in custom.items()}

    def messages(
        self,
        *,
        topics: Collection[str] | None = None,
        start_ns: int | None = None,
        stop_ns: int | None = None,
    ) -> Iterator[BagMessage]:
        """Messages in timestamp order, optionally only `topics` and stamps in [start, stop).

        Raises:
            BagError: A requested topic is not in the bag, or the data is damaged.

        """
        conns = self._conns
        if topics is not None:
            missing = sorted(set(topics) - {c.topic for c in conns})
            if missing:
                msg = f"{self.path}: no topic {missing} (topics: {sorted(self.topics)})"
                raise BagError(msg)
            conns = [c for c in conns if c.topic in topics]
            if not conns:
                return
        try:
            for conn, timestamp, data in self._reader.messages(
                connections=conns, start=start_ns, stop=stop_ns
            ):
                yield BagMessage(conn.topic, conn.msgtype, timestamp, data)
        except BagError:
            raise
        except Exception as exc:
            raise _wrap(self.path, exc) from exc

    def __iter__(self) -> Iterator[BagMessage]:
        """All messages in timestamp order."""
        return self.messages()

    def deserialize(self, message: BagMessage) -> Any:
        """Decode a message with the bag's embedded definitions (or the typestore).

        Raises:
            BagError: The bytes do not decode as the message's type.

        """
        try:
            return self._reader.deserialize(message.data, message.msgtype)
        except Exception as exc:
            msg = (
                f"{self.path}: cannot decode {message.topic} message at {message.timestamp_ns} ns "
                f"as {message.msgtype}: {type(exc).__name__}: {exc}"
            )
            raise BagError(msg) from exc


def open_bag(path: Path | str, *, allow_empty: bool = False) -> Bag:
    """Open a finished bag directory or single ``.mcap``/``.db3`` file for reading.

    Raises:
        BagError: The path is missing or not a bag, a storage file is missing,
            truncated, unfinished or corrupt, or the bag has no messages and
            `allow_empty` is False.

    """
    return Bag(Path(path), allow_empty=allow_empty)


def recorded_json(path: Path | str, topic: str) -> list[dict[str, Any]]:
    """Every JSON payload of a std_msgs/String rig topic in the bag (empty if absent).

    ``topic`` is relative to the rig's namespace (``seesaw/namespace`` in the metadata);
    a payload that is not JSON is skipped.
    """
    import json

    with open_bag(path, allow_empty=True) as bag:
        ns = bag.custom_metadata.get("seesaw/namespace", "/").rstrip("/")
        name = next((n for n in (f"{ns}/{topic}", topic) if n in bag.topics), None)
        if name is None:
            return []
        out = []
        for message in bag.messages(topics=[name]):
            try:
                out.append(json.loads(bag.deserialize(message).data))
            except ValueError:
                continue
        return out
