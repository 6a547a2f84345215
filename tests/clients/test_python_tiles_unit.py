"""The tile client's parts without a server: tile_regions covers every pixel
once; png_codec decodes each of the five PNG row filters (rows filtered here
by the PNG specification's definitions) and round-trips its own encoding;
with Pillow present, decoding agrees with Pillow's."""

from __future__ import annotations

import io
import random
import struct
import zlib

import pytest

from photonmap_client import png_codec, tile_regions


@pytest.mark.parametrize("w,h,tile", [(1, 1, 1), (37, 29, 16), (64, 64, 32), (100, 7, 256)])
def test_tile_regions_cover_every_pixel_once(w, h, tile):
    seen = [[0] * w for _ in range(h)]
    for x0, y0, x1, y1 in tile_regions(w, h, tile):
        assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h and x1 - x0 <= tile and y1 - y0 <= tile
        for y in range(y0, y1):
            for x in range(x0, x1):
                seen[y][x] += 1
    assert all(v == 1 for row in seen for v in row)


def test_tile_regions_reject_empty_frames():
    with pytest.raises(ValueError):
        tile_regions(0, 4, 2)


def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def _filter_row(ftype, row, prev, bpp):
    out = bytearray()
    for i, x in enumerate(row):
        a = row[i - bpp] if i >= bpp else 0
        b = prev[i]
        c = prev[i - bpp] if i >= bpp else 0
        pred = [0, a, b, (a + b) // 2, _paeth(a, b, c)][ftype]
        out.append((x - pred) & 255)
    return bytes(out)


def _png(w, h, channels, pixels, filters):
    stride = w * channels
    raw = b""
    prev = bytes(stride)
    for y in range(h):
        row = pixels[y * stride:(y + 1) * stride]
        f = filters[y % len(filters)]
        raw += bytes([f]) + _filter_row(f, row, prev, channels)
        prev = row

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2 if channels == 3 else 6, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


@pytest.mark.parametrize("channels", [3, 4])
@pytest.mark.parametrize("filters", [[0], [1], [2], [3], [4], [0, 1, 2, 3, 4]])
def test_decode_undoes_every_filter(channels, filters):
    rng = random.Random(7)
    w, h = 13, 11
    pixels = bytes(rng.randrange(256) for _ in range(w * h * channels))
    assert png_codec.decode(_png(w, h, channels, pixels, filters)) == (w, h, channels, pixels)


def test_encode_round_trips():
    rng = random.Random(3)
    pixels = bytes(rng.randrange(256) for _ in range(9 * 5 * 3))
    assert png_codec.decode(png_codec.encode(9, 5, 3, pixels)) == (9, 5, 3, pixels)


def test_decode_refuses_what_it_cannot_read():
    with pytest.raises(ValueError):
        png_codec.decode(b"GIF89a")
    bad = bytearray(_png(2, 2, 3, bytes(12), [0]))
    bad[24] = 16  # IHDR bit depth 16
    with pytest.raises(ValueError):
        png_codec.decode(bytes(bad))


def test_decode_agrees_with_pillow():
    Image = pytest.importorskip("PIL.Image")
    rng = random.Random(11)
    w, h = 31, 17
    # A gradient with noise: encoders pick different filters row by row.
    pixels = bytes((x * 8 + y * 3 + rng.randrange(4) + c * 40) & 255
                   for y in range(h) for x in range(w) for c in range(3))
    buf = io.BytesIO()
    Image.frombytes("RGB", (w, h), pixels).save(buf, format="PNG", optimize=True)
    assert png_codec.decode(buf.getvalue())[3] == pixels
