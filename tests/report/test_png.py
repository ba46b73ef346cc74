"""The report's PNG writer: files any reader decodes to the same pixels, with the resolution."""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from flexarm.report.png import SIGNATURE, png_bytes


def _chunks(b: bytes) -> list:
    assert b[:8] == SIGNATURE
    out, i = [], 8
    while i < len(b):
        n, tag = struct.unpack(">I4s", b[i:i + 8])
        data, crc = b[i + 8:i + 8 + n], struct.unpack(">I", b[i + 8 + n:i + 12 + n])[0]
        assert crc == zlib.crc32(tag + data)  # each chunk's CRC, as the specification defines it
        out.append((tag, data))
        i += 12 + n
    return out


@pytest.mark.parametrize("shape", [(1, 1), (3, 5), (37, 61), (600, 840)])
def test_pixels_decode_to_themselves(shape):
    rng = np.random.default_rng(shape[0])
    a = rng.integers(0, 256, size=(*shape, 4), dtype=np.uint8)
    a[: shape[0] // 2, :, 3] = 255
    for level in (0, 3, 9):
        im = Image.open(io.BytesIO(png_bytes(a, dpi=120, level=level)))
        assert im.mode == "RGBA" and im.size == (shape[1], shape[0])
        assert np.array_equal(np.asarray(im), a)


def test_chunks_and_resolution_as_pillow_writes_them():
    a = np.full((4, 6, 4), 255, dtype=np.uint8)
    a[1, 2] = (10, 20, 30, 255)
    ours = png_bytes(a, dpi=120)
    assert [t for t, _ in _chunks(ours)] == [b"IHDR", b"pHYs", b"IDAT", b"IEND"]
    buf = io.BytesIO()
    Image.fromarray(a).save(buf, format="png", dpi=(120, 120))
    theirs = dict(_chunks(buf.getvalue()))
    mine = dict(_chunks(ours))
    assert mine[b"IHDR"] == theirs[b"IHDR"] and mine[b"pHYs"] == theirs[b"pHYs"]
    assert Image.open(io.BytesIO(ours)).info["dpi"] == Image.open(buf).info["dpi"]
    assert [t for t, _ in _chunks(png_bytes(a))] == [b"IHDR", b"IDAT", b"IEND"]  # no dpi: no pHYs


def test_refuses_what_is_not_an_rgba_image():
    with pytest.raises(ValueError, match="rgba must be"):
        png_bytes(np.zeros((3, 3, 3), np.uint8))
    with pytest.raises(ValueError, match="rgba must be"):
        png_bytes(np.zeros((3, 3, 4), np.float64))
    with pytest.raises(ValueError, match="rgba must be"):
        png_bytes(np.zeros((0, 3, 4), np.uint8))
    with pytest.raises(ValueError, match="level"):
        png_bytes(np.zeros((2, 2, 4), np.uint8), level=10)
    with pytest.raises(ValueError, match="dpi"):
        png_bytes(np.zeros((2, 2, 4), np.uint8), dpi=0)
