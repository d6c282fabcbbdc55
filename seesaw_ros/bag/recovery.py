"""Rebuild a valid bag from one whose recorder was killed (or whose files were cut short).

MCAP files are walked record by record (`McapScanner`: the ``mcap`` package's StreamReader
parses each record and decodes each chunk, CRC checked); every message inside a
complete chunk that passes its CRC is kept, in file order. A corrupt or
incomplete record is skipped and the scan goes on at the next sound chunk, so
one bad byte loses one chunk, not the rest of the file; every skipped byte
range is reported (`FileRecovery.skipped`, with the lost message count when the
chunk's message indexes still say it). sqlite3 files are copied
(with their ``-wal`` file) and every committed row that reads is kept; rows
behind a page sqlite reports as malformed are skipped by row id range, and
reported the same way (sqlite3 has no checksums: damage it does not notice,
such as a flipped byte inside a message, cannot be seen). Together with the
writer's flush policy (see `seesaw_ros.bag.writer`) this restores every message
written before the recorder's last flush. Topics, QoS, message definitions,
metadata version, ``custom_data`` and ``ros_distro`` come from the bag's
``metadata.yaml`` when it exists, else from the last recording record of the
storage files (each carries one from its first bytes on, and a newer one whenever
the recorder sets durable custom data, such as the model parameters). The result
is a new single-file bag.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from seesaw_ros.bag.codec import zstd_decompress
from seesaw_ros.bag.mcap_stream import (
    RECORDING_METADATA,
    ROSBAG2_METADATA,
    McapChannel,
    McapMessage,
    McapMetadata,
    McapScanner,
    McapSchema,
    SkippedRange,
)
from seesaw_ros.bag.metadata import METADATA_FILE, VERSIONS, read_metadata_yaml
from seesaw_ros.bag.reader import storage_files
from seesaw_ros.bag.storage_sqlite3 import Sqlite3Snapshot
from seesaw_ros.bag.typestore import ROS_DISTRO, MessageDefinition, typestore
from seesaw_ros.bag.writer import DEFAULT_FSYNC_EVERY_S, EXTENSIONS, BagWriter, TopicHandle
from seesaw_ros.errors import BagError


class FileRecovery(NamedTuple):
    """What was recovered from one storage file."""

    name: str
    size_bytes: int
    valid_bytes: int | None
    messages: int
    complete: bool
    problem: str | None
    skipped: tuple[SkippedRange, ...] = ()


class RecoveryReport(NamedTuple):
    """Outcome of `recover_bag`."""

    source: Path
    out_path: Path
    storage: str
    version: int
    message_count: int
    counts: dict[str, int]
    start_ns: int | None
    end_ns: int | None
    files: tuple[FileRecovery, ...]


class _Settings(NamedTuple):
    version: int
    custom: dict[str, str]
    ros_distro: str
    message_compression: bool


_DEFAULT = _Settings(9, {}, ROS_DISTRO, message_compression=False)


def _settings(info: Mapping[str, Any]) -> _Settings:
    version = info.get("version")
    custom = info.get("custom_data") or {}
    return _Settings(
        version if version in VERSIONS else 9,
        {str(k): str(v) for k, v in custom.items()} if isinstance(custom, Mapping) else {},
        str(info.get("ros_distro") or ROS_DISTRO),
        message_compression=(
            info.get("compression_mode") == "message" and info.get("compression_format") == "zstd"
        ),
    )


def _settings_from_text(text: str | None) -> _Settings | None:
    if not text:
        return None
    try:
        info = yaml.safe_load(text)
    except yaml.YAMLError:
        return None
    if isinstance(info, Mapping) and "rosbag2_bagfile_information" in info:
        info = info["rosbag2_bagfile_information"]
    return _settings(info) if isinstance(info, Mapping) else None


def _definition(msgtype: str, encoding: str, text: str, type_hash: str) -> MessageDefinition:
    if not type_hash and msgtype in typestore().fielddefs:
        type_hash = typestore().hash_rihs01(msgtype)
    return MessageDefinition(msgtype, encoding or "ros2msg", text, type_hash)


class _Recovery:
    def __init__(self, source: Path, out: Path, *, overwrite: bool, fsync: bool) -> None:
        self.source = source
        self.out = out
        self.overwrite = overwrite
        self.fsync = fsync
        self.settings: _Settings | None = None
        self.final = False  # settings from metadata.yaml or a closing rosbag2 record
        self.writer: BagWriter | None = None
        self.storage = ""
        self.start: int | None = None
        self.end: int | None = None

    def writer_for(self, compression: str | None) -> BagWriter:
        if self.writer is None:
            settings = self.settings or _DEFAULT
            self.writer = BagWriter(
                self.out,
                storage=self.storage,
                version=settings.version,
                compression=compression,
                overwrite=self.overwrite,
                custom_metadata=settings.custom,
                fsync_every_s=DEFAULT_FSYNC_EVERY_S if self.fsync else None,
                ros_distro=settings.ros_distro,
            )
        return self.writer

    def update_settings(self, text: str | None, *, final: bool) -> None:
        """Take the settings of a recording record (the last one wins: the recorder writes
        a new one when durable custom data changes) unless final ones are known."""
        if self.final:
            return
        settings = _settings_from_text(text)
        if settings is None:
            return
        self.settings = settings
        self.final = final
        if self.writer is not None:
            for key, value in settings.custom.items():
                self.writer.set_custom_metadata(key, value)

    def write(self, writer: BagWriter, handle: TopicHandle, timestamp: int, data: bytes) -> None:
        writer.write(handle, timestamp, data)
        self.start = timestamp if self.start is None else min(self.start, timestamp)
        self.end = timestamp if self.end is None else max(self.end, timestamp)

    def mcap(self, path: Path) -> FileRecovery:
        scanner = McapScanner(path)
        schemas: dict[int, McapSchema] = {}
        channels: dict[int, McapChannel] = {}
        handles: dict[int, TopicHandle] = {}
        count = 0
        orphans = 0

        def add(writer: BagWriter, channel: McapChannel) -> None:
            schema = schemas.get(channel.schema_id)
            if schema is None:
                return
            definition = _definition(
                schema.name,
                schema.encoding,
                schema.data.decode(errors="replace"),
                channel.metadata.get("topic_type_hash", ""),
            )
            qos = channel.metadata.get("offered_qos_profiles", "")
            try:
                handles[channel.id] = writer.add_topic(
                    channel.topic, schema.name, qos=qos, definition=definition
                )
            except BagError:
                handles[channel.id] = writer.add_topic(
                    channel.topic, schema.name, definition=definition
                )

        for item in scanner:
            if isinstance(item, McapMessage):
                if self.writer is None:
                    compression = "zstd" if "zstd" in scanner.chunk_compressions else None
                    writer = self.writer_for(compression)
                    for channel in channels.values():
                        add(writer, channel)
                handle = handles.get(item.channel_id)
                if handle is None:
                    orphans += 1
                    continue
                assert self.writer is not None
                self.write(self.writer, handle, item.log_time, item.data)
                count += 1
            elif isinstance(item, McapChannel):
                channels[item.id] = item
                if self.writer is not None:
                    add(self.writer, item)
            elif isinstance(item, McapSchema):
                schemas[item.id] = item
            elif isinstance(item, McapMetadata) and item.name in {
                RECORDING_METADATA,
                ROSBAG2_METADATA,
            }:
                self.update_settings(
                    item.metadata.get("serialized_metadata"), final=item.name == ROSBAG2_METADATA
                )
        problem = scanner.problem
        if orphans:
            extra = f"{orphans} messages on channels without a Channel/Schema record were skipped"
            problem = f"{problem}; {extra}" if problem else f"{path}: {extra}"
        return FileRecovery(
            path.name,
            scanner.file_size,
            scanner.valid_bytes,
            count,
            scanner.complete,
            problem,
            tuple(scanner.skipped),
        )

    def sqlite3_file(self, path: Path) -> FileRecovery:
        """`sqlite3`, with a database that cannot be read at all as a file with no messages."""
        try:
            return self.sqlite3(path)
        except BagError as exc:
            return FileRecovery(path.name, path.stat().st_size, None, 0, False, str(exc))

    def sqlite3(self, path: Path) -> FileRecovery:
        count = 0
        problem: str | None = None
        with Sqlite3Snapshot(path) as snap:
            self.update_settings(snap.recording_info(), final=False)
            settings = self.settings or _DEFAULT
            topics = snap.topics()
            handles: dict[int, TopicHandle] = {}
            for tid, ts, data in snap.messages():
                if self.writer is None:
                    self.writer_for("zstd" if settings.message_compression else None)
                writer = self.writer
                assert writer is not None
                if not handles:
                    for topic in topics:
                        definition = _definition(
                            topic.msgtype, topic.encoding, topic.definition, topic.type_hash
                        )
                        try:
                            handle = writer.add_topic(
                                topic.name, topic.msgtype, qos=topic.qos, definition=definition
                            )
                        except BagError:
                            handle = writer.add_topic(
                                topic.name, topic.msgtype, definition=definition
                            )
                        handles[topic.id] = handle
                known = handles.get(tid)
                if known is None:
                    problem = f"{path}: messages of unknown topic id {tid} were skipped"
                    continue
                if settings.message_compression:
                    try:
                        data = zstd_decompress(data, what=f"{path} message at {ts} ns")
                    except BagError as exc:
                        problem = str(exc)
                        break
                self.write(writer, known, ts, data)
                count += 1
            problem = snap.problem or problem
        return FileRecovery(
            path.name,
            path.stat().st_size,
            None,
            count,
            problem is None,
            problem,
            tuple(snap.skipped),
        )


#: Storage file suffix -> (storage id, how `_Recovery` reads such a file).
_READERS: dict[str, tuple[str, Callable[[_Recovery, Path], FileRecovery]]] = {
    EXTENSIONS["mcap"]: ("mcap", _Recovery.mcap),
    EXTENSIONS["sqlite3"]: ("sqlite3", _Recovery.sqlite3_file),
}


def recover_bag(
    broken_path: Path | str,
    out_path: Path | str,
    *,
    overwrite: bool = False,
    fsync: bool = True,
) -> RecoveryReport:
    """Write a new valid bag at `out_path` from everything sound in `broken_path`.

    Args:
        broken_path: Bag directory (with or without metadata.yaml) or one storage file.
        out_path: New bag directory to create; never the source.
        overwrite: Replace an existing bag at `out_path`.
        fsync: fsync the recovered bag.

    Raises:
        BagError: The source is missing or holds no storage files, mixes
            storages, or yields no message at all; or `out_path` is the source
            or exists and `overwrite` is False.

    """
    source = Path(broken_path)
    out = Path(out_path)
    if not source.exists():
        msg = f"{source}: bag to recover does not exist"
        raise BagError(msg)
    if out.resolve() == source.resolve() or source.resolve() in out.resolve().parents:
        msg = f"{out}: recovery output must not be the source bag or inside it"
        raise BagError(msg)
    files = storage_files(source) if source.is_dir() else [source]
    if not files or files[0].suffix not in _READERS:
        msg = f"{source}: no {' or '.join(_READERS)} storage files to recover"
        raise BagError(msg)
    suffixes = {f.suffix for f in files}
    if len(suffixes) > 1:
        msg = f"{source}: mixes storage files {sorted(suffixes)}; recover them separately"
        raise BagError(msg)
    job = _Recovery(source, out, overwrite=overwrite, fsync=fsync)
    job.storage, read = _READERS[files[0].suffix]
    if source.is_dir() and (source / METADATA_FILE).exists():
        try:
            job.settings = _settings(read_metadata_yaml(source))
            job.final = True
        except BagError:
            job.settings = None
    results: list[FileRecovery] = []
    try:
        for file in files:
            results.append(read(job, file))
    except BaseException:
        if job.writer is not None:
            job.writer.close()
        raise
    if job.writer is None:
        problems = "; ".join(r.problem or f"{r.name}: no messages" for r in results)
        msg = f"{source}: nothing to recover ({problems})"
        raise BagError(msg)
    written = job.writer.close()
    settings = job.settings or _DEFAULT
    return RecoveryReport(
        source,
        out,
        job.storage,
        settings.version,
        written.message_count,
        written.counts,
        job.start,
        job.end,
        tuple(results),
    )
