"""Message definitions and (de)serialization of the rig's standard messages.

rosbags' Kilted store carries the same std_msgs, sensor_msgs, rosgraph_msgs,
diagnostic_msgs, geometry_msgs and builtin_interfaces definitions, with the same RIHS01
type hashes, as its Jazzy store and the installed ``share/<pkg>/msg/<Type>.json`` files
of either distribution, so one store serves both. A bag records the distribution that
recorded it (the recorder detects it, :func:`seesaw_ros.distro.running_distro`);
:data:`ROS_DISTRO` is only the default of a writer that is not told.
"""

from __future__ import annotations

import re
from functools import cache
from typing import NamedTuple

from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from seesaw_ros.errors import BagError

#: The store's distribution; what a BagWriter records when its caller gives none.
ROS_DISTRO = "kilted"
STORE = Stores.ROS2_KILTED

_MSGTYPE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*/msg/[A-Za-z][A-Za-z0-9_]*$")


class MessageDefinition(NamedTuple):
    """Self-description of one message type as stored in a bag."""

    msgtype: str
    encoding: str
    text: str
    type_hash: str


@cache
def typestore() -> Typestore:
    """The shared typestore (rosbags' ROS 2 Kilted store)."""
    return get_typestore(STORE)


def check_msgtype(msgtype: str) -> None:
    """Check the shape ``pkg/msg/Type`` of a message type name.

    Raises:
        BagError: `msgtype` is not of that shape.

    """
    if not isinstance(msgtype, str) or not _MSGTYPE.match(msgtype):
        msg = f"message type {msgtype!r} is not of the form 'pkg/msg/Type'"
        raise BagError(msg)


@cache
def message_definition(msgtype: str) -> MessageDefinition:
    """The ros2msg definition text (with dependencies) and RIHS01 hash of `msgtype`.

    Raises:
        BagError: `msgtype` is malformed or not in the typestore.

    """
    check_msgtype(msgtype)
    store = typestore()
    if msgtype not in store.fielddefs:
        msg = (
            f"message type {msgtype!r} is not in the {STORE.name} typestore; "
            "pass its definition explicitly"
        )
        raise BagError(msg)
    text, _ = store.generate_msgdef(msgtype, ros_version=2)
    return MessageDefinition(msgtype, "ros2msg", text, store.hash_rihs01(msgtype))


def serialize(message: object, msgtype: str) -> bytes:
    """CDR bytes of a rosbags message object (for tests, tools and benchmarks)."""
    return bytes(typestore().serialize_cdr(message, msgtype))


def deserialize(data: bytes | memoryview, msgtype: str) -> object:
    """Decode CDR bytes of `msgtype` into a rosbags message object.

    Raises:
        BagError: The bytes do not decode as `msgtype`.

    """
    try:
        return typestore().deserialize_cdr(data, msgtype)
    except KeyError:
        msg = f"message type {msgtype!r} is not in the {STORE.name} typestore"
        raise BagError(msg) from None
    except Exception as exc:  # noqa: BLE001 - generated decoders raise many kinds
        msg = f"cannot decode {len(data)} bytes as {msgtype!r}: {type(exc).__name__}: {exc}"
        raise BagError(msg) from None
