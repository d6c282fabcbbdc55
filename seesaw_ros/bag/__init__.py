"""Bag I/O on rosbags: crash-safe recording, recovery, reading, export and info.

The crash-safety bound of `BagWriter` is stated in `seesaw_ros.bag.writer`.
"""

from seesaw_ros.bag.export import ExportResult, export_state, export_topic
from seesaw_ros.bag.info import BagInfo, TopicStats, bag_info
from seesaw_ros.bag.reader import Bag, BagMessage, BagTopic, open_bag
from seesaw_ros.bag.recovery import FileRecovery, RecoveryReport, recover_bag
from seesaw_ros.bag.typestore import MessageDefinition, deserialize, message_definition, serialize
from seesaw_ros.bag.writer import BagWriter, TopicHandle, WrittenBag

__all__ = [
    "Bag",
    "BagInfo",
    "BagMessage",
    "BagTopic",
    "BagWriter",
    "ExportResult",
    "FileRecovery",
    "MessageDefinition",
    "RecoveryReport",
    "TopicHandle",
    "TopicStats",
    "WrittenBag",
    "bag_info",
    "deserialize",
    "export_state",
    "export_topic",
    "message_definition",
    "open_bag",
    "recover_bag",
    "serialize",
]
