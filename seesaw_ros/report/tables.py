"""Tables of the report figures: numpy columns under headers that name quantity and unit.

Every data function of :mod:`seesaw_ros.report.figure_data` returns :class:`Table`
records; ``figures`` writes each as one CSV file.
"""


from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

U = "U (dimensionless wind)"
Q = "Q (absorber tuning)"
BETA2 = "beta2 (absorber damping)"
OMEGA = "Omega (rad per tau)"
OMEGA_SQ = "Omega^2 (rad^2 per tau^2)"
DIRECTION = "direction (+1 destabilizing, -1 restabilizing)"
SIGMA = "max Re lambda (per tau)"


class Table(NamedTuple):
    """Equal-length columns, each under a header naming the quantity and its unit."""

    headers: tuple[str, ...]
    columns: tuple[np.ndarray, ...]

    def column(self, header: str) -> np.ndarray:
        """The column under ``header``.

        Raises:
            KeyError: if no column has that header.
        """
        try:
            return self.columns[self.headers.index(header)]
        except ValueError:
            msg = f"no column {header!r} (columns: {', '.join(self.headers)})"
            raise KeyError(msg) from None

    def write_csv(self, path: str | Path) -> Path:
        """Write a header row and one row per entry; floats with 12 significant digits."""
        out = Path(path)
        with out.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(self.headers)
            for row in zip(*self.columns):
                w.writerow([_cell(v) for v in row])
        return out


def _cell(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return "nan" if math.isnan(v) else f"{float(v):.12g}"
    return str(v)


def _table(pairs: Sequence[tuple[str, Sequence[Any] | np.ndarray]]) -> Table:
    return Table(tuple(h for h, _ in pairs), tuple(np.asarray(c) for _, c in pairs))


def _json_number(v: float | None) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)

