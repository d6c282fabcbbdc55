"""Summary of a bag: time span, per-topic counts, types and rates, custom metadata."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from seesaw_ros.bag.reader import open_bag


@dataclass(frozen=True)
class TopicStats:
    """One topic: type, count, first and last stamp (ns) and mean rate over that span.

    `rate_hz` is (count - 1) / (last - first) in messages per second of
    message time (sim time for the rig), None with fewer than two distinct stamps.
    """

    name: str
    msgtype: str
    message_count: int
    first_ns: int | None
    last_ns: int | None
    rate_hz: float | None


@dataclass(frozen=True)
class BagInfo:
    """What `bag_info` reports."""

    path: Path
    storage: str
    version: int | None
    ros_distro: str | None
    compression_format: str
    compression_mode: str
    files: tuple[str, ...]
    size_bytes: int
    message_count: int
    start_ns: int | None
    end_ns: int | None
    topics: tuple[TopicStats, ...]
    custom_metadata: dict[str, str] = field(default_factory=dict)

    @property
    def duration_ns(self) -> int:
        """Last minus first message stamp (0 for fewer than two messages)."""
        if self.start_ns is None or self.end_ns is None:
            return 0
        return self.end_ns - self.start_ns

    def format(self) -> str:
        """Multi-line text in the spirit of ``ros2 bag info``."""

        def stamp(ns: int | None) -> str:
            return "-" if ns is None else f"{ns / 1e9:.9f} s ({ns} ns)"

        lines = [
            f"Bag:          {self.path}",
            f"Storage:      {self.storage} (rosbag2 metadata version {self.version or '-'})",
            f"Files:        {', '.join(self.files)}",
            f"Size:         {self.size_bytes} bytes",
            f"Compression:  {self.compression_format or '-'} {self.compression_mode}".rstrip(),
            f"ROS distro:   {self.ros_distro or '-'}",
            f"Messages:     {self.message_count}",
            f"Start:        {stamp(self.start_ns)}",
            f"End:          {stamp(self.end_ns)}",
            f"Duration:     {self.duration_ns / 1e9:.9f} s",
            "Topics:",
        ]
        width = max((len(t.name) for t in self.topics), default=0)
        for t in self.topics:
            rate = "-" if t.rate_hz is None else f"{t.rate_hz:.6g} Hz"
            lines.append(f"  {t.name:<{width}}  {t.msgtype}  count={t.message_count}  rate={rate}")
        if self.custom_metadata:
            lines.append("Custom metadata:")
            lines.extend(f"  {k}: {v}" for k, v in sorted(self.custom_metadata.items()))
        return "\n".join(lines)


def bag_info(path: Path | str) -> BagInfo:
    """Scan a finished bag (message stamps only) and summarize it.

    Empty bags are reported, not refused.

    Raises:
        BagError: The bag is missing, unfinished, truncated or corrupt.

    """
    path = Path(path)
    with open_bag(path, allow_empty=True) as bag:
        first: dict[str, int] = {}
        last: dict[str, int] = {}
        counts: dict[str, int] = {}
        for msg in bag:
            first.setdefault(msg.topic, msg.timestamp_ns)
            last[msg.topic] = msg.timestamp_ns
            counts[msg.topic] = counts.get(msg.topic, 0) + 1
        topics = []
        for topic in bag.topics.values():
            n = counts.get(topic.name, 0)
            lo, hi = first.get(topic.name), last.get(topic.name)
            rate = (
                (n - 1) / ((hi - lo) / 1e9)
                if lo is not None and hi is not None and hi > lo
                else None
            )
            topics.append(TopicStats(topic.name, topic.msgtype, n, lo, hi, rate))
        meta = bag.metadata or {}
        storage = meta.get("storage_identifier") or (
            "mcap" if path.suffix == ".mcap" else "sqlite3"
        )
        return BagInfo(
            path=path,
            storage=str(storage),
            version=meta.get("version"),
            ros_distro=meta.get("ros_distro"),
            compression_format=str(meta.get("compression_format") or ""),
            compression_mode=str(meta.get("compression_mode") or ""),
            files=tuple(f.name for f in bag.files),
            size_bytes=sum(f.stat().st_size for f in bag.files),
            message_count=sum(counts.values()),
            start_ns=min(first.values(), default=None),
            end_ns=max(last.values(), default=None),
            topics=tuple(topics),
            custom_metadata=bag.custom_metadata,
        )
