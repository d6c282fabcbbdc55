"""Export recorded topics to CSV or NPZ.

The rig's state topic is a ``std_msgs/msg/Float64MultiArray`` whose layout is
``dim = [{label: 'samples', size: n, stride: n*k}, {label: 't,psi,dpsi,w,dw,u',
size: k, stride: k}]``: a row-major block of n samples by k named columns.
`export_state` checks that layout on every message and concatenates the
blocks into one column per label. `export_topic` writes any topic as
``timestamp_ns`` plus its message fields flattened to dotted names.
"""

from __future__ import annotations

import csv
import dataclasses
import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from seesaw_ros.bag.reader import Bag, BagMessage, open_bag
from seesaw_ros.errors import BagError
from seesaw_ros.progress import Report, silent

STATE_MSGTYPE = "std_msgs/msg/Float64MultiArray"
STATE_COLUMNS = ("t", "psi", "dpsi", "w", "dw", "u")
SAMPLES_LABEL = "samples"
FORMATS = ("csv", "npz")


class ExportResult(NamedTuple):
    """What an export wrote."""

    path: Path
    columns: tuple[str, ...]
    rows: int
    messages: int


def _check_format(fmt: str) -> None:
    if fmt not in FORMATS:
        msg = f"export format {fmt!r} is not supported; use one of {FORMATS}"
        raise BagError(msg)


def _topic_messages(bag: Bag, topic: str, msgtype: str | None) -> Iterator[BagMessage]:
    known = bag.topics.get(topic)
    if known is None:
        msg = f"{bag.path}: no topic {topic!r} (topics: {sorted(bag.topics)})"
        raise BagError(msg)
    if msgtype is not None and known.msgtype != msgtype:
        msg = f"{bag.path}: topic {topic!r} is {known.msgtype}, not {msgtype}"
        raise BagError(msg)
    if known.message_count == 0:
        msg = f"{bag.path}: topic {topic!r} has no messages"
        raise BagError(msg)
    return bag.messages(topics=[topic])


def state_block(message: Any, *, where: str) -> tuple[tuple[str, ...], np.ndarray]:
    """Column names and the (n, k) sample block of one decoded state message.

    Raises:
        BagError: The layout is not the rig's state layout; `where` names the message.

    """
    dims = message.layout.dim
    if len(dims) != 2:
        msg = f"{where}: layout has {len(dims)} dims, expected 2 (samples, columns)"
        raise BagError(msg)
    rows, cols = dims
    names = tuple(str(cols.label).split(","))
    n, k = int(rows.size), int(cols.size)
    if rows.label != SAMPLES_LABEL:
        msg = f"{where}: dim[0].label is {rows.label!r}, expected {SAMPLES_LABEL!r}"
        raise BagError(msg)
    if len(names) != k or len(set(names)) != k or not all(names):
        msg = f"{where}: dim[1].label {cols.label!r} does not name {k} distinct columns"
        raise BagError(msg)
    if int(cols.stride) != k or int(rows.stride) != n * k:
        msg = (
            f"{where}: strides ({rows.stride}, {cols.stride}) are not row-major "
            f"({n * k}, {k}) for {n} x {k}"
        )
        raise BagError(msg)
    data = np.asarray(message.data, dtype=np.float64)
    offset = int(message.layout.data_offset)
    if data.size < offset + n * k:
        msg = f"{where}: {data.size} values cannot hold offset {offset} + {n} x {k}"
        raise BagError(msg)
    return names, data[offset : offset + n * k].reshape(n, k)


def last_sample_time(cdr: bytes | bytearray | memoryview) -> float | None:
    """t of the last sample of a serialized state block, read without deserializing it.

    Parses the little-endian CDR of ``std_msgs/msg/Float64MultiArray`` only as far as the
    layout (dims, ``data_offset``) and the data length, then reads the one double: the
    recorder stamps every block this way (deserializing a 393 KB block took 0.3 ms).

    Returns:
        The time of row n - 1 (column 0), or None for an empty block, one that is not
        little-endian CDR, or one whose layout or length does not fit its data.
    """
    return sample_time(cdr, last=True)


def sample_time(cdr: bytes | bytearray | memoryview, *, last: bool) -> float | None:
    """t of the first (or ``last``) sample of a serialized state block; see
    :func:`last_sample_time`."""
    buf = memoryview(cdr)
    if len(buf) < 8 or buf[0] != 0 or buf[1] != 1:  # CDR_LE encapsulation
        return None
    pos = 4

    def u32() -> int:
        nonlocal pos
        pos += -(pos - 4) % 4
        (value,) = struct.unpack_from("<I", buf, pos)
        pos += 4
        return int(value)

    try:
        sizes = []
        for _ in range(u32()):
            label = u32()  # label: length (with NUL), then its bytes
            pos += label
            sizes.append(u32())
            u32()  # stride
        offset, count = u32(), u32()
        pos += -(pos - 4) % 8
        n, k = (sizes[0], sizes[1]) if len(sizes) == 2 else (0, 0)
        if n == 0 or k == 0 or offset + n * k > count or pos + 8 * count > len(buf):
            return None
        row = n - 1 if last else 0
        (t,) = struct.unpack_from("<d", buf, pos + 8 * (offset + row * k))
    except struct.error:
        return None
    return float(t)


def _write_csv(out: Path, columns: tuple[str, ...], table: np.ndarray) -> None:
    with out.open("w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(columns) + "\n")
        np.savetxt(fh, table, fmt="%.17g", delimiter=",")


def export_state(
    path: Path | str,
    topic: str,
    *,
    out: Path | str,
    fmt: str = "csv",
    progress: Report = silent,
) -> ExportResult:
    """Concatenate the state blocks of `topic` into named columns in a CSV or NPZ file.

    CSV: a header line of column names, one row per sample, values written
    with 17 significant digits (exact float64 round trip). NPZ: one float64
    array per column.

    Raises:
        BagError: Bad format, missing/empty/wrong-typed topic, a message whose
            layout differs from the state layout or from the first message's
            columns, or an unreadable bag.

    """
    _check_format(fmt)
    out = Path(out)
    blocks: list[np.ndarray] = []
    columns: tuple[str, ...] | None = None
    with open_bag(path) as bag:
        total = bag.topics[topic].message_count if topic in bag.topics else 0
        for index, message in enumerate(_topic_messages(bag, topic, STATE_MSGTYPE)):
            progress(f"message {index + 1}/{total}")
            where = f"{bag.path}: {topic} message {index} at {message.timestamp_ns} ns"
            names, block = state_block(bag.deserialize(message), where=where)
            if columns is None:
                columns = names
            elif names != columns:
                msg = f"{where}: columns {names} differ from the first message columns {columns}"
                raise BagError(msg)
            blocks.append(block)
    assert columns is not None
    table = np.concatenate(blocks, axis=0) if blocks else np.empty((0, len(columns)))
    try:
        if fmt == "csv":
            _write_csv(out, columns, table)
        else:
            with out.open("wb") as fh:
                np.savez(
                    fh, allow_pickle=False,
                    **{c: np.ascontiguousarray(table[:, i]) for i, c in enumerate(columns)},
                )
    except BrokenPipeError:
        raise  # a closed pipe (--out /dev/stdout | head): the CLI ends quietly
    except OSError as exc:
        msg = f"{out}: cannot write export: {exc.strerror}"
        raise BagError(msg) from None
    return ExportResult(out, columns, int(table.shape[0]), len(blocks))


def flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    """Leaf values of a decoded message by dotted path (``position.0``, ``header.stamp.sec``)."""
    out: dict[str, Any] = {}

    def walk(item: Any, name: str) -> None:
        if dataclasses.is_dataclass(item) and not isinstance(item, type):
            for f in dataclasses.fields(item):
                if f.name == "__msgtype__":
                    continue
                walk(getattr(item, f.name), f"{name}.{f.name}" if name else f.name)
        elif isinstance(item, np.ndarray):
            for i, v in enumerate(item.ravel().tolist()):
                out[f"{name}.{i}"] = v
        elif isinstance(item, (list, tuple)):
            for i, v in enumerate(item):
                walk(v, f"{name}.{i}")
        else:
            out[name] = item

    walk(value, prefix)
    return out


def _cell(value: Any) -> Any:
    return repr(value) if isinstance(value, float) else value


def export_topic(
    path: Path | str,
    topic: str,
    *,
    out: Path | str,
    fmt: str = "csv",
    progress: Report = silent,
) -> ExportResult:
    """Write `topic` as ``timestamp_ns`` plus flattened fields, one row per message.

    Columns are the union over all messages in first-seen order; a message
    lacking a column (shorter sequence) leaves it empty in CSV and NaN in NPZ.
    NPZ needs numeric leaves; strings are CSV-only.

    Raises:
        BagError: Bad format, missing or empty topic, strings in NPZ, or an unreadable bag.

    """
    _check_format(fmt)
    out = Path(out)
    rows: list[dict[str, Any]] = []
    columns: dict[str, None] = {"timestamp_ns": None}
    with open_bag(path) as bag:
        total = bag.topics[topic].message_count if topic in bag.topics else 0
        for index, message in enumerate(_topic_messages(bag, topic, None)):
            progress(f"message {index + 1}/{total}")
            row = {"timestamp_ns": message.timestamp_ns, **flatten(bag.deserialize(message))}
            columns.update(dict.fromkeys(row))
            rows.append(row)
    names = tuple(columns)
    try:
        if fmt == "csv":
            with out.open("w", encoding="utf-8", newline="") as fh:
                writer = csv.writer(fh)
                writer.writerow(names)
                for row in rows:
                    writer.writerow([_cell(row.get(c, "")) for c in names])
        else:
            arrays: dict[str, np.ndarray] = {}
            for c in names:
                values = [row.get(c, np.nan) for row in rows]
                if any(isinstance(v, (str, bytes)) for v in values):
                    msg = (f'{bag.path}: topic {topic!r} field {c!r} holds strings; '
                           'use --format csv (fmt="csv")')
                    raise BagError(msg)
                dtype = np.int64 if c == "timestamp_ns" else np.float64
                arrays[c] = np.asarray(values, dtype=dtype)
            with out.open("wb") as fh:
                np.savez(fh, allow_pickle=False, **arrays)
    except BrokenPipeError:
        raise  # a closed pipe (--out /dev/stdout | head): the CLI ends quietly
    except OSError as exc:
        msg = f"{out}: cannot write export: {exc.strerror}"
        raise BagError(msg) from None
    return ExportResult(out, names, len(rows), len(rows))
