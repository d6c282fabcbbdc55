"""Shared plot style for report figures: headless (Agg) matplotlib, no pyplot state.

Figures are built on :class:`matplotlib.figure.Figure` with an Agg canvas attached, so
plotting never opens a window, never needs a display and leaves no global figure behind.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from matplotlib.typing import RcKeyType

from seesaw_ros.report import FIGURE_FORMATS

#: Line colours in drawing order (colour-blind safe, Okabe-Ito).
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")

_STYLE: dict[RcKeyType, Any] = {
    "font.size": 10.0,
    "axes.titlesize": 11.0,
    "axes.labelsize": 10.0,
    "legend.fontsize": 8.5,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.6,
}


@contextmanager
def style() -> Iterator[None]:
    """Apply the report style to every artist created inside the block."""
    with matplotlib.rc_context(_STYLE):
        yield


def sequential(i: int, n: int) -> tuple[float, float, float, float]:
    """Colour ``i`` of ``n`` ordered curves (viridis, dark to light)."""
    return matplotlib.colormaps["viridis"](0.9 * i / max(n - 1, 1))


def figure(nrows: int = 1, ncols: int = 1, *, width: float = 7.5, height: float = 4.8,
           sharex: bool = False, height_ratios: tuple[float, ...] | None = None
           ) -> tuple[Figure, list]:
    """A new figure and its axes, as a flat list; draw on it inside :func:`style`.

    Args:
        nrows: rows of axes.
        ncols: columns of axes.
        width: figure width in inches (at the 150 dpi of :func:`save`).
        height: figure height in inches.
        sharex: share the x axis between all axes.
        height_ratios: relative heights of the rows.
    """
    with style():
        fig = Figure(figsize=(width, height), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False,
                            gridspec_kw=None if height_ratios is None
                            else {"height_ratios": list(height_ratios)})
    return fig, list(axes.flat)


#: Figure formats :func:`save_all` writes (vector PDF and SVG for papers).
FORMATS = FIGURE_FORMATS
#: No creation date in PDF and SVG files, so the same figure gives the same bytes.
_METADATA = {"pdf": {"CreationDate": None}, "svg": {"Date": None}, "png": {}}


def save_all(fig: Figure, path: str | Path, formats: Sequence[str] = ("png",), *,
             dpi: int = 150) -> list[Path]:
    """Write ``fig`` once per format, as ``path`` with that suffix; return the paths.

    Raises:
        ValueError: a format other than :data:`FORMATS`.
    """
    out = Path(path)
    paths = []
    for fmt in formats:
        if fmt not in FORMATS:
            msg = f"figure format {fmt!r} is not supported; use {', '.join(FORMATS)}"
            raise ValueError(msg)
        target = out.with_suffix(f".{fmt}")
        # A fixed salt for the SVG element ids: the same figure gives the same file.
        with matplotlib.rc_context({"svg.hashsalt": "seesaw_ros"}):
            fig.savefig(target, dpi=dpi, format=fmt, metadata=_METADATA[fmt])
        paths.append(target)
    return paths


def save(fig: Figure, path: str | Path, *, dpi: int = 150,
         formats: Sequence[str] = ("png",)) -> Path:
    """Write ``fig`` to ``path`` (a PNG, and the other ``formats`` beside it; parent
    directories must exist); return the path of the first format."""
    with style():
        return save_all(fig, path, formats, dpi=dpi)[0]
