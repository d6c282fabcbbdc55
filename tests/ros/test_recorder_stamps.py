"""Record stamps of state blocks: sample time, and end markers after the block they close."""

import numpy as np
from rclpy.serialization import serialize_message

from seesaw_ros.nodes.common import state_message
from seesaw_ros.nodes.recorder import block_stamp_ns


def _cdr(rows: np.ndarray) -> bytes:
    return serialize_message(state_message(rows))


def test_a_block_is_stamped_with_its_last_sample_time_whatever_the_clock():
    rows = np.zeros((4, 6))
    rows[:, 0] = [10.0, 10.125, 10.25, 10.375]
    assert block_stamp_ns(_cdr(rows), clock_ns=3_000_000_000, last_ns=0) == 10_375_000_000


def test_an_end_marker_sorts_after_the_block_it_closes_when_the_clock_lags():
    # The /clock the recorder has seen (99.5) is behind the last block (t = 100).
    marker = _cdr(np.zeros((0, 6)))
    assert block_stamp_ns(marker, clock_ns=99_500_000_000, last_ns=100_000_000_000) \
        == 100_000_000_001
    # A clock ahead of the state keeps its own stamp.
    assert block_stamp_ns(marker, clock_ns=101_000_000_000, last_ns=100_000_000_000) \
        == 101_000_000_000
    # No block yet: the clock (0 before the first /clock, so the message is held).
    assert block_stamp_ns(marker, clock_ns=0, last_ns=0) == 0
