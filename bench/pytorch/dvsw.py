"""Reader for dvs weight files (.dvsw, format version 1; see engine/WEIGHTS_FORMAT.md).

Standard library + numpy only, so it also serves tools that do not have torch.
"""
import struct

import numpy as np

MAGIC = b"DVSW"
VERSION = 1


def fnv1a64(data: bytes) -> int:
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


class WeightFileError(Exception):
    pass


def read(path: str, verify_checksum: bool = True):
    """Returns (header: dict[str, str], tensors: dict[str, np.ndarray float32])."""
    with open(path, "rb") as f:
        data = f.read()

    def fail(msg):
        raise WeightFileError(f"{path}: {msg}")

    if len(data) < 32 or data[:4] != MAGIC:
        fail("not a dvs weight file")
    version, size = struct.unpack_from("<IQ", data, 4)
    if version != VERSION:
        fail(f"unsupported version {version}")
    if size != len(data):
        fail(f"declares {size} bytes but has {len(data)}")
    (stored,) = struct.unpack_from("<Q", data, len(data) - 8)
    if verify_checksum and fnv1a64(data[:-8]) != stored:
        fail("checksum mismatch")
    pos = 16
    (hlen,) = struct.unpack_from("<I", data, pos)
    pos += 4
    header = {}
    for line in data[pos:pos + hlen].decode("utf-8").splitlines():
        key, _, value = line.partition("=")
        header[key] = value
    pos += hlen
    (count,) = struct.unpack_from("<I", data, pos)
    pos += 4
    tensors = {}
    for _ in range(count):
        (nlen,) = struct.unpack_from("<H", data, pos)
        pos += 2
        name = data[pos:pos + nlen].decode("ascii")
        pos += nlen
        dtype, rank = struct.unpack_from("<BB", data, pos)
        pos += 2
        if dtype != 1:
            fail(f"tensor '{name}': dtype {dtype}, expected 1 (float32)")
        dims = struct.unpack_from("<" + "Q" * rank, data, pos)
        pos += 8 * rank
        n = int(np.prod(dims))
        tensors[name] = np.frombuffer(data, dtype="<f4", count=n, offset=pos).reshape(dims).copy()
        pos += 4 * n
    if pos != len(data) - 8:
        fail("unexpected bytes after the last tensor")
    return header, tensors
