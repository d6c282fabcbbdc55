"""rosbag2 ``metadata.yaml`` contents, QoS serialization and custom metadata checks.

Field presence follows rosbag2's own decoder (``rosbag2_storage/yaml.hpp``):
``custom_data`` exists since metadata version 6 and ``ros_distro`` since 8, so
both version 8 (Iron) and version 9 (Jazzy and later) bags keep them. Version 9
only changes ``offered_qos_profiles`` from a YAML string with integer enums to a
YAML list with lowercase enum names. rosbag2 before metadata version 6 (Humble
writes 5) ignores ``custom_data``; the rig's recorder therefore also records the
same facts on a ``std_msgs/String`` topic.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2.errors import ReaderError
from rosbags.rosbag2.metadata import dump_qos_v8, dump_qos_v9, parse_qos

from seesaw_ros.bag.typestore import MessageDefinition
from seesaw_ros.errors import BagError

VERSIONS = (8, 9)
METADATA_FILE = "metadata.yaml"

QosInput = None | str | Sequence[Qos | Mapping[str, Any]]


class TopicRecord(NamedTuple):
    """One topic of a bag: id as stored, name, type, definition and offered QoS."""

    id: int
    name: str
    msgtype: str
    definition: MessageDefinition
    qos: tuple[Qos, ...]


class FileRecord(NamedTuple):
    """One storage file of a bag, as listed under ``files`` in metadata.yaml."""

    name: str
    start_ns: int
    duration_ns: int
    message_count: int


def check_version(version: int) -> None:
    """Raise BagError unless `version` is a writable rosbag2 metadata version."""
    if version not in VERSIONS:
        msg = f"rosbag2 metadata version {version!r} is not supported; use 8 or 9"
        raise BagError(msg)


def check_custom_data(custom: Mapping[str, str] | None) -> dict[str, str]:
    """A copy of `custom` after checking that keys and values are strings.

    Raises:
        BagError: A key is empty or not a string, or a value is not a string.

    """
    if custom is None:
        return {}
    if not isinstance(custom, Mapping):
        msg = f"custom_metadata must be a mapping of str to str, got {type(custom).__name__}"
        raise BagError(msg)
    out: dict[str, str] = {}
    for key, value in custom.items():
        if not isinstance(key, str) or not key:
            msg = f"custom_metadata key {key!r} must be a non-empty string"
            raise BagError(msg)
        if not isinstance(value, str):
            msg = f"custom_metadata[{key!r}] = {value!r} must be a string"
            raise BagError(msg)
        out[key] = value
    return out


def normalize_qos(qos: QosInput, *, topic: str) -> tuple[Qos, ...]:
    """Offered QoS profiles from rosbags ``Qos`` records, rosbag2 YAML dicts or a YAML string.

    Raises:
        BagError: The profiles cannot be parsed; the message names `topic`.

    """
    if qos is None or (isinstance(qos, (str, Sequence)) and not qos):
        return ()
    if isinstance(qos, str):
        items: list[Any] = [qos]
    elif isinstance(qos, Sequence):
        items = list(qos)
    else:
        msg = f"offered QoS of topic {topic!r} must be a list or YAML string, got {qos!r}"
        raise BagError(msg)
    if all(isinstance(x, Qos) for x in items):
        return tuple(items)
    try:
        dicts: list[Any] = [] if isinstance(qos, str) else [dict(x) for x in items]
        return tuple(parse_qos(qos if isinstance(qos, str) else dicts))
    except (ReaderError, KeyError, TypeError, ValueError) as exc:
        msg = f"offered QoS of topic {topic!r} is not a rosbag2 QoS profile list: {exc!r}"
        raise BagError(msg) from None


def qos_yaml_field(qos: Sequence[Qos], version: int) -> str | list[dict[str, Any]]:
    """``offered_qos_profiles`` as it appears in metadata.yaml for `version`."""
    if version >= 9:
        return [dict(x) for x in dump_qos_v9(list(qos))]
    return dump_qos_v8(list(qos))


def qos_storage_string(qos: Sequence[Qos], version: int) -> str:
    """``offered_qos_profiles`` as stored in MCAP channel metadata or the sqlite3 topics table."""
    field = qos_yaml_field(qos, version)
    if isinstance(field, str):
        return field
    return yaml.safe_dump(field, sort_keys=False, default_flow_style=False).strip()


def build_metadata(
    *,
    version: int,
    storage: str,
    files: Sequence[FileRecord],
    topics: Sequence[TopicRecord],
    counts: Mapping[int, int],
    compression_format: str,
    compression_mode: str,
    custom_data: Mapping[str, str],
    ros_distro: str,
) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of a bag made of `files`."""
    nonempty = [f for f in files if f.message_count]
    start = min((f.start_ns for f in nonempty), default=0)
    end = max((f.start_ns + f.duration_ns for f in nonempty), default=0)
    return {
        "version": version,
        "storage_identifier": storage,
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(f.message_count for f in files),
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.msgtype,
                    "serialization_format": "cdr",
                    "offered_qos_profiles": qos_yaml_field(t.qos, version),
                    "type_description_hash": t.definition.type_hash,
                },
                "message_count": counts.get(t.id, 0),
            }
            for t in topics
        ],
        "compression_format": compression_format,
        "compression_mode": compression_mode,
        "relative_file_paths": [f.name for f in files],
        "files": [
            {
                "path": f.name,
                "starting_time": {"nanoseconds_since_epoch": f.start_ns},
                "duration": {"nanoseconds": f.duration_ns},
                "message_count": f.message_count,
            }
            for f in files
        ],
        "custom_data": dict(custom_data),
        "ros_distro": ros_distro,
    }


def dump_info(info: Mapping[str, Any]) -> str:
    """YAML text of an information mapping (as embedded in storage files)."""
    return yaml.safe_dump(dict(info), sort_keys=False, default_flow_style=False)


def write_metadata_yaml(bagdir: Path, info: Mapping[str, Any], *, fsync: bool) -> Path:
    """Write ``metadata.yaml`` atomically (temporary file, then rename)."""
    path = bagdir / METADATA_FILE
    tmp = bagdir / f".{METADATA_FILE}.tmp"
    text = yaml.safe_dump(
        {"rosbag2_bagfile_information": dict(info)}, sort_keys=False, default_flow_style=False
    )
    with tmp.open("w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        if fsync:
            os.fsync(fh.fileno())
    tmp.replace(path)
    if fsync:
        fd = os.open(bagdir, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    return path


def read_metadata_yaml(bagdir: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of a bag directory.

    Raises:
        BagError: The file is missing, is not YAML, or lacks the rosbag2 mapping.

    """
    path = bagdir / METADATA_FILE
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        msg = f"{bagdir}: no {METADATA_FILE}"
        raise BagError(msg) from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        msg = f"{path}: cannot read bag metadata: {exc}"
        raise BagError(msg) from None
    info = doc.get("rosbag2_bagfile_information") if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        msg = f"{path}: no rosbag2_bagfile_information mapping"
        raise BagError(msg)
    return info
