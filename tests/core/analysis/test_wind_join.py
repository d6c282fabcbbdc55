"""State blocks paired with their wind blocks, whatever the order they arrive in."""

from __future__ import annotations

import numpy as np

from seesaw_ros.analysis.wind_join import WindJoin


def _block(t0: int, n: int = 4) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(t0, t0 + n, dtype=float)
    state = np.column_stack((t, np.zeros((n, 4)), np.full(n, 2.0)))
    return state, np.column_stack((t, 2.0 + 0.01 * t))


def test_blocks_pair_in_state_order_whichever_topic_comes_first():
    j = WindJoin()
    (s1, w1), (s2, w2), (s3, w3) = _block(0), _block(4), _block(8)
    assert j.state(s1) == []
    out = j.wind(w1)  # the wind after its state
    assert len(out) == 1 and out[0][0] is s1 and np.array_equal(out[0][1], w1[:, 1])
    assert j.wind(w3) == []  # early wind waits for its state
    assert j.wind(w2) == []
    assert [r[0, 0] for r, _ in j.state(s2)] == [4.0]
    out = j.state(s3)
    assert len(out) == 1 and np.array_equal(out[0][1], w3[:, 1])
    end = np.empty((0, 6))
    assert j.state(end)[0][0] is end and j.unmatched == 0


def test_a_source_without_wind_passes_its_blocks_on_without_it():
    j = WindJoin(patience=3)
    blocks = [_block(4 * k)[0] for k in range(5)]
    out = [p for b in blocks[:3] for p in j.state(b)]
    assert out == []  # it may still come
    out = j.state(blocks[3])
    assert [w for _, w in out] == [None] and out[0][0] is blocks[0]
    # The end marker releases everything at once.
    out = j.state(np.empty((0, 6)))
    assert [r.shape[0] for r, _ in out] == [4, 4, 4, 0]
    assert j.unmatched == 0


def test_a_missing_wind_block_is_counted_and_does_not_stall_the_rest():
    j = WindJoin(patience=2)
    pairs = [_block(4 * k) for k in range(5)]
    out = []
    for k, (s, w) in enumerate(pairs):
        if k != 1:  # block 1's wind was lost (rejected as malformed)
            out += j.wind(w)
        out += j.state(s)
    # Block 1 waited until more than 2 blocks stood behind it, then went on without wind.
    assert j.unmatched == 1
    assert [(r[0, 0], w is None) for r, w in out] == [(0.0, False), (4.0, True), (8.0, False),
                                                      (12.0, False), (16.0, False)]


def test_flush_hands_on_every_waiting_block_in_order():
    """At shutdown the waiting blocks go on, with their wind where it came."""
    j = WindJoin()
    (s1, _), (s2, _), (s3, w3) = _block(0), _block(4), _block(8)
    for s in (s1, s2, s3):
        assert j.state(s) == []
    j.wind(w3)  # s3's wind is there, s1's and s2's are not
    out = j.flush()
    assert [r[0, 0] for r, _ in out] == [0.0, 4.0, 8.0]
    assert out[0][1] is None and out[1][1] is None
    assert np.array_equal(out[2][1], w3[:, 1])
    assert j.flush() == []
