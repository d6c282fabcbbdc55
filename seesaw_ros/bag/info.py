"""Summary of a bag: time span, per-topic counts, types and rates, custom metadata.

Record stamps are sim time as the recorder heard it: the simulator publishes ``/clock``
after each state block, so a bag's first stamp is the end of the first block (4096 s for
8192 samples at 2 per tau), not the start of the run. `bag_info` therefore also reads the
times of the first and last recorded state samples (`BagInfo.sim_start`, `sim_end`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from seesaw_ros.bag.export import STATE_MSGTYPE, sample_time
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
    size_bytes: int = 0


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
    #: Chunk compressions found in the MCAP files ('zstd'), which rosbag2's metadata does
    #: not list (its compression fields are for file or message compression).
    chunk_compression: tuple[str, ...] = ()
    #: tau of the first and last recorded state sample (None: no state samples).
    sim_start: float | None = None
    sim_end: float | None = None

    @property
    def duration_ns(self) -> int:
        """Last minus first message stamp (0 for fewer than two messages)."""
        if self.start_ns is None or self.end_ns is None:
            return 0
        return self.end_ns - self.start_ns

    def compression(self) -> str:
        """``zstd message``, ``zstd (MCAP chunks)`` or ``-``."""
        if self.compression_format:
            return f"{self.compression_format} {self.compression_mode}".rstrip()
        if any(self.chunk_compression):
            return f"{', '.join(c for c in self.chunk_compression if c)} (MCAP chunks)"
        return "-"

    def topic_names(self) -> str:
        """The topic names, one a line (``bag info -t``)."""
        return "\n".join(t.name for t in self.topics)

    def format(self, *, verbose: bool = False) -> str:
        """Multi-line text in the spirit of ``ros2 bag info``; ``verbose`` adds each topic's
        first and last stamp and its serialized bytes."""

        def stamp(ns: int | None) -> str:
            return "-" if ns is None else f"{ns / 1e9:.9f} s ({ns} ns)"

        sim = ("-" if self.sim_start is None or self.sim_end is None else
               f"tau {self.sim_start:.9g} .. {self.sim_end:.9g} (first and last state sample;"
               " stamps are sim time at receipt)")
        lines = [
            f"Bag:          {self.path}",
            f"Storage:      {self.storage} (rosbag2 metadata version {self.version or '-'})",
            f"Files:        {', '.join(self.files)}",
            f"Size:         {self.size_bytes} bytes",
            f"Compression:  {self.compression()}",
            f"ROS distro:   {self.ros_distro or '-'}",
            f"Messages:     {self.message_count}",
            f"Start:        {stamp(self.start_ns)}",
            f"End:          {stamp(self.end_ns)}",
            f"Duration:     {self.duration_ns / 1e9:.9f} s",
            f"Sim time:     {sim}",
            "Topics:",
        ]
        width = max((len(t.name) for t in self.topics), default=0)
        for t in self.topics:
            rate = "-" if t.rate_hz is None else f"{t.rate_hz:.6g} Hz"
            line = f"  {t.name:<{width}}  {t.msgtype}  count={t.message_count}  rate={rate}"
            if verbose:
                line += (f"  first={stamp(t.first_ns)}  last={stamp(t.last_ns)}"
                         f"  bytes={t.size_bytes}")
            lines.append(line)
        if self.custom_metadata:
            lines.append("Custom metadata:")
            lines.extend(f"  {k}: {v}" for k, v in sorted(self.custom_metadata.items()))
        return "\n".join(lines)


def mcap_chunk_compressions(files: Iterable[Path]) -> tuple[str, ...]:
    """The distinct chunk compressions in the summaries of these MCAP files, sorted."""
    try:
        from mcap.reader import make_reader
    except ImportError:  # the mcap package is optional here: no chunk report without it
        return ()
    found: set[str] = set()
    for path in files:
        if path.suffix != ".mcap":
            continue
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
        if summary is not None:
            found.update(c.compression for c in summary.chunk_indexes)
    return tuple(sorted(found))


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
        sizes: dict[str, int] = {}
        state_topics = {t.name for t in bag.topics.values() if t.msgtype == STATE_MSGTYPE
                        and t.name.rsplit("/", 1)[-1] == "state"}
        sim: list[float] = []
        for msg in bag:
            first.setdefault(msg.topic, msg.timestamp_ns)
            last[msg.topic] = msg.timestamp_ns
            counts[msg.topic] = counts.get(msg.topic, 0) + 1
            sizes[msg.topic] = sizes.get(msg.topic, 0) + len(msg.data)
            if msg.topic in state_topics:
                t0, t1 = sample_time(msg.data, last=False), sample_time(msg.data, last=True)
                sim.extend(t for t in (t0, t1) if t is not None)
        topics = []
        for topic in bag.topics.values():
            n = counts.get(topic.name, 0)
            lo, hi = first.get(topic.name), last.get(topic.name)
            rate = (
                (n - 1) / ((hi - lo) / 1e9)
                if lo is not None and hi is not None and hi > lo
                else None
            )
            topics.append(TopicStats(topic.name, topic.msgtype, n, lo, hi, rate,
                                     sizes.get(topic.name, 0)))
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
            chunk_compression=mcap_chunk_compressions(bag.files),
            sim_start=min(sim, default=None),
            sim_end=max(sim, default=None),
        )
