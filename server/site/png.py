"""Minimal PNG reading and writing for 8-bit images (numpy arrays H×W×4, RGBA).

Enough for golden images, thumbnails and the server's ray-traced references without
another dependency; reads every standard filter type so a golden re-saved by another
tool still loads.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def encode_png(rgba: np.ndarray) -> bytes:
    height, width, channels = rgba.shape
    assert channels == 4 and rgba.dtype == np.uint8
    raw = b"".join(b"\x00" + rgba[row].tobytes() for row in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return SIGNATURE + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")


def write_png(path: Path, rgba: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(encode_png(rgba))


def read_png(path: Path) -> np.ndarray:
    return decode_png(Path(path).read_bytes(), str(path))


def decode_png(data: bytes, name: str = "image") -> np.ndarray:
    """8-bit RGB or RGBA, non-interlaced (what we write and what Chromium writes)."""
    if not data.startswith(SIGNATURE):
        raise ValueError(f"{name} is not a PNG")
    position, idat, header = len(SIGNATURE), b"", None
    while position < len(data):
        (length,) = struct.unpack(">I", data[position : position + 4])
        kind = data[position + 4 : position + 8]
        body = data[position + 8 : position + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        position += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        raise ValueError(f"{name}: only 8-bit RGB or RGBA non-interlaced PNGs are supported")
    channels = 4 if colour == 6 else 3
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(height, 1 + width * channels)
    pixels = _unfilter(raw, width * channels, height, channels).reshape(height, width, channels)
    if channels == 3:
        pixels = np.concatenate([pixels, np.full((height, width, 1), 255, np.uint8)], axis=2)
    return pixels


def _unfilter(raw: np.ndarray, stride: int, height: int, bpp: int) -> np.ndarray:
    out = np.zeros((height, stride), dtype=np.uint8)
    for y in range(height):
        kind, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        above = out[y - 1].astype(np.int32) if y else np.zeros(stride, dtype=np.int32)
        if kind in (0, 2):
            out[y] = (line + (above if kind == 2 else 0)) & 0xFF
            continue
        row = np.zeros(stride, dtype=np.int32)
        for x in range(stride):  # Sub, Average and Paeth depend on the bytes just decoded
            left = row[x - bpp] if x >= bpp else 0
            corner = above[x - bpp] if x >= bpp else 0
            if kind == 1:
                predictor = left
            elif kind == 3:
                predictor = (left + above[x]) // 2
            else:
                p = left + above[x] - corner
                pa, pb, pc = abs(p - left), abs(p - above[x]), abs(p - corner)
                predictor = left if pa <= pb and pa <= pc else above[x] if pb <= pc else corner
            row[x] = (line[x] + predictor) & 0xFF
        out[y] = row
    return out
