"""Reading a user's text file (parameters, experiments, wind CSV) without hanging or overflowing.

A path a user or a wind command names may be a FIFO (``open`` blocks for ever), a device
such as ``/dev/zero`` (reads without end) or a binary file. :func:`read_text_file` opens it
without blocking, refuses anything that is not a regular file, reads at most ``limit`` bytes
and decodes UTF-8, raising the caller's error type with a one-line message.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from seesaw_ros.errors import SeesawError

#: Default upper bound on a text file the rig reads: parameter and experiment files are a few
#: kilobytes; 16 MiB leaves room for any honest one.
MAX_TEXT_BYTES = 16 * 1024 * 1024


def read_text_file(path: str | Path, *, what: str, error: type[SeesawError],
                   limit: int = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of the regular file ``path``, at most ``limit`` bytes.

    Args:
        path: the file.
        what: how messages name it, e.g. ``"parameter file"``.
        error: the exception type raised on any failure.
        limit: the largest size accepted, bytes.

    Raises:
        error: the file cannot be opened, is not a regular file (FIFO, device, directory),
            is larger than ``limit``, or is not UTF-8 text.
    """
    p = Path(path)
    try:
        # O_NONBLOCK: opening a FIFO with no writer would otherwise block for ever.
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        msg = f"{what} {str(p)!r} cannot be read: {exc.strerror}"
        raise error(msg) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            msg = f"{what} {str(p)!r} is not a regular file; give the path of a text file"
            raise error(msg)
        if info.st_size > limit:
            msg = f"{what} {str(p)!r} is {info.st_size} bytes; the limit is {limit} bytes"
            raise error(msg)
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=True) as fh:
            fd = -1
            data = fh.read(limit + 1)
    except OSError as exc:
        msg = f"{what} {str(p)!r} cannot be read: {exc.strerror}"
        raise error(msg) from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > limit:
        msg = f"{what} {str(p)!r} is larger than the limit of {limit} bytes"
        raise error(msg)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        msg = f"{what} {str(p)!r} is not UTF-8 text (byte {exc.start}); give a text file"
        raise error(msg) from None
