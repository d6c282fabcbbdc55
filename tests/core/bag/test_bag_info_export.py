"""bag_info (span, counts, rates, custom metadata) and the CSV/NPZ exporters."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from seesaw_ros.bag import BagWriter, bag_info, export_state, export_topic, serialize
from seesaw_ros.bag.typestore import typestore
from seesaw_ros.errors import BagError
from tests.core.bag.samples import STATE, TOPICS, Written, state_message, stream, write_stream


@pytest.fixture(scope="module")
def messages() -> list[Written]:
    return list(stream(120))


@pytest.fixture
def bag(tmp_path: Path, messages: list[Written]) -> Path:
    path = tmp_path / "bag"
    with BagWriter(path, custom_metadata={"q": "1.022"}, split_max_duration_ns=50_000_000) as w:
        write_stream(w, messages)
    return path


def test_bag_info_counts_span_and_rates(bag: Path, messages: list[Written]) -> None:
    """Counts, first/last stamps and rates equal those computed from the written stream."""
    info = bag_info(bag)
    assert info.storage == "mcap" and info.version == 9 and info.ros_distro == "kilted"
    assert info.files == ("bag_0.mcap", "bag_1.mcap", "bag_2.mcap")
    assert info.size_bytes == sum((bag / f).stat().st_size for f in info.files)
    assert info.message_count == len(messages)
    assert (info.start_ns, info.end_ns) == (0, messages[-1].timestamp_ns)
    assert info.duration_ns == messages[-1].timestamp_ns
    assert info.custom_metadata == {"q": "1.022"}
    for topic in info.topics:
        stamps = [m.timestamp_ns for m in messages if m.topic == topic.name]
        assert topic.msgtype == TOPICS[topic.name]
        assert topic.message_count == len(stamps)
        assert (topic.first_ns, topic.last_ns) == (stamps[0], stamps[-1])
        expected = (len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-9)
        assert topic.rate_hz == pytest.approx(expected, rel=1e-12)
    state = next(t for t in info.topics if t.name == "/rig/state")
    assert state.rate_hz == pytest.approx(500.0, rel=1e-12)  # every 2 ms of sim time
    text = info.format()
    assert "/rig/state" in text and "rate=500 Hz" in text and "q: 1.022" in text


def _state_bag(path: Path, blocks: list[object]) -> None:
    with BagWriter(path) as writer:
        handle = writer.add_topic("/rig/state", STATE)
        for i, block in enumerate(blocks):
            writer.write(handle, i * 1000, serialize(block, STATE))


def test_export_state_csv_and_npz_concatenate_blocks(tmp_path: Path) -> None:
    """Blocks are stacked in order into named columns; CSV and NPZ hold the same exact floats."""
    blocks = [state_message(i) for i in range(5)]
    _state_bag(tmp_path / "b", blocks)
    expected = np.concatenate([np.asarray(b.data).reshape(-1, 6) for b in blocks])
    result = export_state(tmp_path / "b", "/rig/state", out=tmp_path / "s.csv")
    assert result.columns == ("t", "psi", "dpsi", "w", "dw", "u")
    assert (result.rows, result.messages) == (40, 5)
    with (tmp_path / "s.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["t", "psi", "dpsi", "w", "dw", "u"]
    np.testing.assert_array_equal(np.array(rows[1:], dtype=float), expected)  # exact: %.17g
    export_state(tmp_path / "b", "/rig/state", out=tmp_path / "s.npz", fmt="npz")
    with np.load(tmp_path / "s.npz") as npz:
        assert sorted(npz.files) == sorted(result.columns)
        for k, name in enumerate(result.columns):
            np.testing.assert_array_equal(npz[name], expected[:, k])
    # t is the first column and increases across block boundaries
    assert np.all(np.diff(expected[:, 0]) > 0)


def _with_layout(dims: list[tuple[str, int, int]], data: np.ndarray, offset: int = 0) -> object:
    t = typestore().types
    layout = t["std_msgs/msg/MultiArrayLayout"](
        dim=[t["std_msgs/msg/MultiArrayDimension"](label=a, size=b, stride=c) for a, b, c in dims],
        data_offset=offset,
    )
    return t[STATE](layout=layout, data=data)


@pytest.mark.parametrize(
    ("dims", "size", "match"),
    [
        ([("samples", 4, 24)], 24, "layout has 1 dims, expected 2"),
        ([("rows", 4, 24), ("t,psi,dpsi,w,dw,u", 6, 6)], 24, "dim\\[0\\].label is 'rows'"),
        (
            [("samples", 4, 24), ("t,psi,dpsi,w,dw", 6, 6)],
            24,
            "dim\\[1\\].label 't,psi,dpsi,w,dw' does not name 6 distinct columns",
        ),
        ([("samples", 4, 24), ("t,psi,dpsi,w,dw,u", 6, 4)], 24, r"strides \(24, 4\) are not"),
        ([("samples", 4, 24), ("t,psi,dpsi,w,dw,u", 6, 6)], 20, "20 values cannot hold"),
    ],
)
def test_export_state_rejects_bad_layouts(
    tmp_path: Path, dims: list[tuple[str, int, int]], size: int, match: str
) -> None:
    """A block whose layout is not the state layout is named with its index and stamp."""
    good = state_message(0)
    bad = _with_layout(dims, np.zeros(size))
    _state_bag(tmp_path / "b", [good, bad])
    with pytest.raises(BagError, match=rf"/rig/state message 1 at 1000 ns: {match}"):
        export_state(tmp_path / "b", "/rig/state", out=tmp_path / "s.csv")


def test_export_state_honours_data_offset(tmp_path: Path) -> None:
    """Values before data_offset are skipped."""
    block = np.arange(12, dtype=float).reshape(2, 6)
    msg = _with_layout(
        [("samples", 2, 12), ("t,psi,dpsi,w,dw,u", 6, 6)], np.r_[-1.0, -2.0, block.ravel()], 2
    )
    _state_bag(tmp_path / "b", [msg])
    export_state(tmp_path / "b", "/rig/state", out=tmp_path / "s.npz", fmt="npz")
    with np.load(tmp_path / "s.npz") as npz:
        np.testing.assert_array_equal(npz["psi"], block[:, 1])


def test_export_state_errors(bag: Path, tmp_path: Path) -> None:
    """Unknown format, missing topic and wrongly typed topic raise BagError."""
    with pytest.raises(BagError, match="export format 'xlsx' is not supported"):
        export_state(bag, "/rig/state", out=tmp_path / "x", fmt="xlsx")
    with pytest.raises(BagError, match="no topic '/rig/nope'"):
        export_state(bag, "/rig/nope", out=tmp_path / "x.csv")
    with pytest.raises(BagError, match="'/clock' is rosgraph_msgs/msg/Clock, not std_msgs"):
        export_state(bag, "/clock", out=tmp_path / "x.csv")


def test_export_topic_flattens_joint_states(
    bag: Path, tmp_path: Path, messages: list[Written]
) -> None:
    """JointState rows carry the stamp and every leaf field under dotted names."""
    result = export_topic(bag, "/rig/joint_states", out=tmp_path / "j.csv")
    written = [m for m in messages if m.topic == "/rig/joint_states"]
    assert result.rows == len(written)
    with (tmp_path / "j.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == list(result.columns)
    assert "header.stamp.sec" in result.columns and "position.1" in result.columns
    for row, m in zip(rows, written):
        decoded = typestore().deserialize_cdr(m.data, m.msgtype)
        assert int(row["timestamp_ns"]) == m.timestamp_ns
        assert row["name.0"] == "psi" and row["name.1"] == "w"
        assert float(row["position.0"]) == decoded.position[0]
        assert float(row["velocity.1"]) == decoded.velocity[1]
        assert int(row["header.stamp.nanosec"]) == decoded.header.stamp.nanosec


def test_export_topic_npz_numeric_and_string_refusal(bag: Path, tmp_path: Path) -> None:
    """Numeric topics export to NPZ; a topic with strings asks for CSV."""
    export_topic(bag, "/rig/wind", out=tmp_path / "w.npz", fmt="npz")
    with np.load(tmp_path / "w.npz") as npz:
        assert npz["timestamp_ns"].dtype == np.int64
        assert npz["data"].shape == npz["timestamp_ns"].shape
        assert npz["data"][0] == pytest.approx(1.0 + (npz["timestamp_ns"][0] // 10**6) / 7)
    with pytest.raises(BagError, match="field 'data' holds strings; use --format csv"):
        export_topic(bag, "/rig/metadata", out=tmp_path / "m.npz", fmt="npz")


def _cdr_block(rows: np.ndarray, *, label: str = "samples", cols_label: str = "t,psi,dpsi,w,dw,u",
               offset: int = 0, pad: int = 0) -> bytes:
    t_ = typestore().types
    n, k = rows.shape
    data = np.concatenate([np.full(offset, -1.0), rows.ravel(), np.full(pad, -2.0)])
    msg = t_["std_msgs/msg/Float64MultiArray"](
        layout=t_["std_msgs/msg/MultiArrayLayout"](dim=[
            t_["std_msgs/msg/MultiArrayDimension"](label=label, size=n, stride=n * k),
            t_["std_msgs/msg/MultiArrayDimension"](label=cols_label, size=k, stride=k),
        ], data_offset=offset),
        data=data)
    return serialize(msg, msg.__msgtype__)


@pytest.mark.parametrize(("label", "offset", "pad", "k"), [
    ("samples", 0, 0, 6), ("s", 0, 0, 6), ("samples!", 3, 0, 6), ("abc", 1, 5, 3),
])
def test_last_sample_time_reads_the_cdr_without_deserializing(label, offset, pad, k):
    from seesaw_ros.bag.export import last_sample_time

    rows = np.random.default_rng(1).standard_normal((7, k))
    cdr = _cdr_block(rows, label=label, cols_label=",".join("abcdef"[:k]), offset=offset,
                     pad=pad)
    assert last_sample_time(cdr) == rows[-1, 0]


def test_last_sample_time_of_empty_or_foreign_bytes_is_none():
    from seesaw_ros.bag.export import last_sample_time

    assert last_sample_time(_cdr_block(np.empty((0, 6)))) is None
    assert last_sample_time(b"") is None
    assert last_sample_time(b"\x00\x01\x00\x00\xff\xff") is None  # truncated
    assert last_sample_time(b"\x00\x00\x00\x00" + bytes(40)) is None  # big-endian CDR
    # Cut short: the data length says more doubles than the bytes hold.
    good = _cdr_block(np.ones((4, 6)))
    assert last_sample_time(good) == 1.0
    assert last_sample_time(good[:-8]) is None
