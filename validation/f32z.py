"""The committed collision datasets' file format, `.f32z`: float32 rows, stored compactly.

Layout: the magic bytes `F32Z`, the number of rows and of columns (each u32, little-endian),
then one zlib stream of the table's bits, column by column: each column's float32 bit patterns
as int32, as differences from the previous row's (the first from 0, wrapping), little-endian,
with the bytes shuffled (every value's lowest byte first, then every second byte, ...).
Smooth signals have small differences, whose high bytes are zero: a 26-column table of 1 kHz
simulation data shrinks about fivefold. Lossless: reading gives back the exact float32 values.
The Rust reader is `case-study/src/data.rs`; this is its independent twin.
"""

import pathlib
import struct
import zlib

import numpy as np

MAGIC = b"F32Z"


def write(path, rows):
    table = np.ascontiguousarray(np.asarray(rows, dtype="<f4"))
    if table.ndim != 2:
        raise ValueError("a table of rows is needed")
    n, m = table.shape
    bits = table.view("<u4").T.astype("<u4")  # column-major
    deltas = np.diff(bits, axis=1, prepend=np.zeros((m, 1), dtype="<u4"))  # wraps mod 2^32
    shuffled = deltas.reshape(-1).view(np.uint8).reshape(-1, 4).T.copy()
    payload = zlib.compress(shuffled.tobytes(), 9)
    pathlib.Path(path).write_bytes(MAGIC + struct.pack("<II", n, m) + payload)


def read(path):
    data = pathlib.Path(path).read_bytes()
    if data[:4] != MAGIC:
        raise ValueError(f"{path}: not an .f32z file")
    n, m = struct.unpack("<II", data[4:12])
    raw = np.frombuffer(zlib.decompress(data[12:]), dtype=np.uint8)
    if raw.size != 4 * n * m:
        raise ValueError(f"{path}: {raw.size} bytes for {n} rows of {m} columns")
    deltas = raw.reshape(4, -1).T.copy().view("<u4").reshape(m, n)
    bits = np.cumsum(deltas, axis=1, dtype="<u4")
    return bits.T.copy().view("<f4")
