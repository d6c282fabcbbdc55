"""Zstandard frames, from whichever binding this Python has.

Frames always record their content size: rosbag2's zstd decompressor reads it
to size its output buffer and refuses frames without it.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

from seesaw_ros.errors import BagError

# zstd's fast level: 2x the speed of the default level 3 on float blocks, ~10 % larger
ZSTD_LEVEL = 1

Compressor = Callable[[bytes | bytearray], bytes]
_decompress: Callable[[bytes], bytes]
_errors: tuple[type[Exception], ...]

try:
    if sys.version_info >= (3, 14):
        from compression import zstd as _zstd
    else:
        from backports import zstd as _zstd
except ImportError:  # rosbags before 0.11 pulled in zstandard instead of backports.zstd
    import zstandard as _zstandard

    def zstd_compressor() -> Compressor:
        """A reusable compressor (one per writer; not thread-safe)."""
        return _zstandard.ZstdCompressor(level=ZSTD_LEVEL, write_content_size=True).compress

    _decompress = _zstandard.ZstdDecompressor().decompress
    _errors = (_zstandard.ZstdError,)
else:

    def zstd_compressor() -> Compressor:
        """A reusable compressor (one per writer; not thread-safe)."""
        ctx = _zstd.ZstdCompressor(level=ZSTD_LEVEL)
        flush = _zstd.ZstdCompressor.FLUSH_FRAME

        def compress(data: bytes | bytearray) -> bytes:
            # a reused context is 20x faster than one-shot compress() on small messages
            ctx.set_pledged_input_size(len(data))
            return bytes(ctx.compress(data, mode=flush))

        return compress

    _decompress = _zstd.decompress
    _errors = (_zstd.ZstdError,)


_corrupt: tuple[type[Exception], ...] = (*_errors, ValueError)


def zstd_decompress(data: bytes | memoryview, *, what: str) -> bytes:
    """Decompress zstd frames.

    Raises:
        BagError: The data is corrupt; the message names `what`.

    """
    try:
        return _decompress(bytes(data))
    except _corrupt as exc:
        msg = f"{what}: zstd data is corrupt ({exc})"
        raise BagError(msg) from None
