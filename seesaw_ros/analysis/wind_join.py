"""State blocks paired with the simulator's wind blocks, in order, for the modal tracker.

The simulator publishes, with every state block, a ``simulator/wind`` block of the same
sample times holding the wind it applied (the gust included). The two topics arrive
independently, so :class:`WindJoin` holds each state block until its wind block is there
(same first time and length, equal times) and hands them on in the state blocks' order.
A source that never publishes wind (a bag recorded before the topic existed, a foreign
simulator) is detected when ``patience`` state blocks wait and no wind block has come:
from then on the blocks pass without wind (the tracker then uses their mean U column).
Where wind does come but one block's partner is missing (it was rejected as malformed),
that block passes without wind once ``patience`` blocks wait behind it, and is counted
in ``unmatched``.
"""

from __future__ import annotations

from collections import OrderedDict, deque

import numpy as np

#: State blocks that may wait for their wind.
PATIENCE = 64


class WindJoin:
    """Pairs state rows (t, ...) with wind rows (t, U) of the same sample times."""

    def __init__(self, patience: int = PATIENCE) -> None:
        self.patience = int(patience)
        self.unmatched = 0
        self._pending: deque[np.ndarray] = deque()
        self._wind: OrderedDict[tuple[float, int], np.ndarray] = OrderedDict()
        self._seen_wind = False

    def state(self, rows: np.ndarray) -> list[tuple[np.ndarray, np.ndarray | None]]:
        """Take a state block; the (rows, wind or None) pairs now complete, in order."""
        self._pending.append(rows)
        return self._drain()

    def wind(self, rows: np.ndarray) -> list[tuple[np.ndarray, np.ndarray | None]]:
        """Take a wind block (rows of t, U); the pairs it completes, in order."""
        if len(rows):
            self._seen_wind = True
            self._wind[(float(rows[0, 0]), len(rows))] = rows
            while len(self._wind) > 2 * self.patience:
                self._wind.popitem(last=False)
        return self._drain()

    def flush(self) -> list[tuple[np.ndarray, np.ndarray | None]]:
        """Every waiting state block, with its wind where it came (at shutdown)."""
        out = self._drain()
        while self._pending:
            head = self._pending.popleft()
            w = self._wind.pop((float(head[0, 0]), len(head)), None) if len(head) else None
            out.append((head, w[:, 1].copy() if w is not None else None))
        return out

    def _drain(self) -> list[tuple[np.ndarray, np.ndarray | None]]:
        out: list[tuple[np.ndarray, np.ndarray | None]] = []
        while self._pending:
            head = self._pending[0]
            if not len(head):
                out.append((self._pending.popleft(), None))
                continue
            w = self._wind.pop((float(head[0, 0]), len(head)), None)
            if w is not None and np.array_equal(w[:, 0], head[:, 0]):
                out.append((self._pending.popleft(), w[:, 1].copy()))
                continue
            ended = any(not len(b) for b in self._pending)
            if not self._seen_wind and (ended or len(self._pending) > self.patience):
                out.append((self._pending.popleft(), None))
                continue
            if len(self._pending) > self.patience:
                self.unmatched += 1
                out.append((self._pending.popleft(), None))
                continue
            break
        return out
