"""Minimal PNG reading and writing for 8-bit RGBA images (numpy arrays H×W×4).

Enough for golden images and thumbnails without another dependency; reads every
standard filter type so a golden re-saved by another tool still loads.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def write_png(path: Path, rgba: np.ndarray) -> None:
    height, width, channels = rgba.shape
    assert channels == 4 and rgba.dtype == np.uint8
    raw = b"".join(b"\x00" + rgba[row].tobytes() for row in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(SIGNATURE + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def read_png(path: Path) -> np.ndarray:
    data = Path(path).read_bytes()
    if not data.startswith(SIGNATURE):
        raise ValueError(f"{path} is not a PNG")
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
    if (depth, colour, interlace) != (8, 6, 0):
        raise ValueError(f"{path}: only 8-bit RGBA non-interlaced PNGs are supported")
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(height, 1 + width * 4)
    return _unfilter(raw, width, height).reshape(height, width, 4)


def _unfilter(raw: np.ndarray, width: int, height: int) -> np.ndarray:
    stride, bpp = width * 4, 4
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
