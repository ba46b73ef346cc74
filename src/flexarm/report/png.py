"""The report's PNG files: 8-bit RGBA pixels, unfiltered, in one zlib stream.

A general encoder (Pillow's, which matplotlib uses) tries four PNG filters on every row and keeps the one
whose bytes are smallest in sum; on a figure, mostly flat background with thin lines and text, no filter
compresses as well (the 17 figures of ``flexarm reproduce --quick``: 1.69 MB against Pillow's 1.73 MB at
the same zlib level 3) and the filters' trials are most of the encoding time (0.15 s against 0.47 s for
the 17). The file holds the chunks a reader needs: ``IHDR``, ``pHYs`` (the resolution), one ``IDAT`` and
``IEND`` (the PNG specification, ISO/IEC 15948).
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

__all__ = ["SIGNATURE", "png_bytes"]

#: the eight bytes every PNG file starts with
SIGNATURE = b"\x89PNG\r\n\x1a\n"
_INCH = 0.0254  # m


def _chunk(tag: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(data, zlib.crc32(tag)))


def png_bytes(rgba, *, dpi: float | None = None, level: int = 3) -> bytes:
    """The PNG file of an ``(height, width, 4)`` array of 8-bit RGBA pixels (row 0 at the top).

    ``dpi`` (> 0) is written as the image's resolution (pixels per metre, rounded, as Pillow writes it);
    ``level`` is the zlib level, 0-9.
    """
    a = np.asarray(rgba)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 4 or 0 in a.shape:
        raise ValueError(f"rgba must be a non-empty (height, width, 4) uint8 array, got {a.dtype} {a.shape}")
    if not (isinstance(level, int) and 0 <= level <= 9):
        raise ValueError(f"level must be an integer 0-9, got {level!r}")
    h, w, _ = a.shape
    rows = np.empty((h, 1 + 4 * w), dtype=np.uint8)
    rows[:, 0] = 0  # filter type 0 (None) on every row
    rows[:, 1:] = a.reshape(h, 4 * w)
    out = [SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))]  # 8-bit RGBA
    if dpi is not None:
        if not dpi > 0:
            raise ValueError(f"dpi must be > 0, got {dpi!r}")
        ppm = int(dpi / _INCH + 0.5)
        out.append(_chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)))  # unit 1: the metre
    out += [_chunk(b"IDAT", zlib.compress(rows, level)), _chunk(b"IEND", b"")]
    return b"".join(out)
