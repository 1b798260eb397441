#!/usr/bin/python3
"""Writes sharded Zarr v3 arrays (sharding_indexed) straight from the Zarr v3
spec, with numpy and numcodecs (zstd) -- zarrita reads sharded arrays but
cannot write them, and Debian's zarr 2.13 predates the sharding codec. Each
case gets expected0.raw (x fastest, little endian) and case.json.

usage: write_sharded_fixture.py OUTDIR
"""
import json
import os
import shutil
import struct
import sys

import numpy as np
from numcodecs import Zstd


def crc32c(data):
    poly, crc = 0x82F63B78, 0xFFFFFFFF
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ poly if c & 1 else c >> 1
        table.append(c)
    for b in data:
        crc = table[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


def write(out, name, index_location, fill, drop_shard, empty_inner_value):
    shape, shard, inner = (20, 18, 22), (8, 8, 8), (4, 4, 4)
    root = os.path.join(out, name)
    shutil.rmtree(root, ignore_errors=True)
    os.makedirs(os.path.join(root, "0"))
    z, y, x = np.indices(shape)
    data = ((x * 131 + y * 977 + z * 3001) % 65000 + 7).astype("<u2")
    # A region of fill: its inner chunks are not stored (index entry = 2^64-1).
    data[0:4, 0:4, 4:8] = fill
    expected = data.copy()
    codec = Zstd(level=3)
    grid = [(s + c - 1) // c for s, c in zip(shape, shard)]
    per = [s // i for s, i in zip(shard, inner)]
    for sz in range(grid[0]):
        for sy in range(grid[1]):
            for sx in range(grid[2]):
                if (sz, sy, sx) == drop_shard:
                    lo = [sz * shard[0], sy * shard[1], sx * shard[2]]
                    expected[lo[0]:lo[0] + shard[0], lo[1]:lo[1] + shard[1], lo[2]:lo[2] + shard[2]] = fill
                    continue
                chunks, index = [], []
                offset = 16 * per[0] * per[1] * per[2] + 4 if index_location == "start" else 0
                for iz in range(per[0]):
                    for iy in range(per[1]):
                        for ix in range(per[2]):
                            lo = [sz * shard[0] + iz * inner[0], sy * shard[1] + iy * inner[1],
                                  sx * shard[2] + ix * inner[2]]
                            block = np.full(inner, fill, dtype="<u2")
                            part = data[lo[0]:lo[0] + inner[0], lo[1]:lo[1] + inner[1], lo[2]:lo[2] + inner[2]]
                            block[:part.shape[0], :part.shape[1], :part.shape[2]] = part
                            if part.size == 0 or np.all(block == empty_inner_value):
                                index.append((2**64 - 1, 2**64 - 1))
                                continue
                            enc = codec.encode(block.tobytes())
                            index.append((offset, len(enc)))
                            chunks.append(enc)
                            offset += len(enc)
                idx = b"".join(struct.pack("<QQ", o, n) for o, n in index)
                idx += struct.pack("<I", crc32c(idx))
                body = b"".join(chunks)
                blob = idx + body if index_location == "start" else body + idx
                path = os.path.join(root, "0", "c", str(sz), str(sy))
                os.makedirs(path, exist_ok=True)
                with open(os.path.join(path, str(sx)), "wb") as f:
                    f.write(blob)
    meta = {
        "zarr_format": 3, "node_type": "array", "shape": list(shape), "data_type": "uint16",
        "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": list(shard)}},
        "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}},
        "fill_value": fill,
        "codecs": [{"name": "sharding_indexed", "configuration": {
            "chunk_shape": list(inner),
            "codecs": [{"name": "bytes", "configuration": {"endian": "little"}},
                       {"name": "zstd", "configuration": {"level": 3, "checksum": False}}],
            "index_codecs": [{"name": "bytes", "configuration": {"endian": "little"}}, {"name": "crc32c"}],
            "index_location": index_location}}],
        "dimension_names": ["z", "y", "x"], "attributes": {},
    }
    with open(os.path.join(root, "0", "zarr.json"), "w") as f:
        json.dump(meta, f)
    group = {"zarr_format": 3, "node_type": "group", "attributes": {"ome": {"version": "0.5", "multiscales": [{
        "axes": [{"name": a, "type": "space", "unit": "millimeter"} for a in "zyx"],
        "datasets": [{"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [0.5, 0.5, 0.5]}]}]}]}}}
    with open(os.path.join(root, "zarr.json"), "w") as f:
        json.dump(group, f)
    expected.tofile(os.path.join(root, "expected0.raw"))
    with open(os.path.join(root, "case.json"), "w") as f:
        json.dump({"path": root, "type": "uint16", "levels": 1, "spacing": [0.5, 0.5, 0.5],
                   "origin": [0, 0, 0], "fill": fill}, f)


def write_transposed(out, name):
    """An unsharded v3 float32 array with the transpose codec, order [2, 0, 1]:
    each stored chunk is np.transpose(chunk, order) in C order (spec)."""
    shape, chunk, order = (9, 10, 11), (4, 5, 6), (2, 0, 1)
    root = os.path.join(out, name)
    shutil.rmtree(root, ignore_errors=True)
    z, y, x = np.indices(shape)
    data = (x * 1.25 - y * 100.5 + z * 10000.0).astype("<f4")
    codec = Zstd(level=1)
    for cz in range(0, shape[0], chunk[0]):
        for cy in range(0, shape[1], chunk[1]):
            for cx in range(0, shape[2], chunk[2]):
                block = np.zeros(chunk, dtype="<f4")
                part = data[cz:cz + chunk[0], cy:cy + chunk[1], cx:cx + chunk[2]]
                block[:part.shape[0], :part.shape[1], :part.shape[2]] = part
                enc = codec.encode(np.ascontiguousarray(np.transpose(block, order)).tobytes())
                path = os.path.join(root, "c", str(cz // chunk[0]), str(cy // chunk[1]))
                os.makedirs(path, exist_ok=True)
                with open(os.path.join(path, str(cx // chunk[2])), "wb") as f:
                    f.write(enc)
    meta = {
        "zarr_format": 3, "node_type": "array", "shape": list(shape), "data_type": "float32",
        "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": list(chunk)}},
        "chunk_key_encoding": {"name": "default"}, "fill_value": "NaN",
        "codecs": [{"name": "transpose", "configuration": {"order": list(order)}},
                   {"name": "bytes", "configuration": {"endian": "little"}},
                   {"name": "zstd", "configuration": {"level": 1, "checksum": False}}],
        "attributes": {},
    }
    with open(os.path.join(root, "zarr.json"), "w") as f:
        json.dump(meta, f)
    data.tofile(os.path.join(root, "expected0.raw"))
    with open(os.path.join(root, "case.json"), "w") as f:
        json.dump({"path": root, "type": "float32", "levels": 1, "spacing": [1, 1, 1], "origin": [0, 0, 0]}, f)


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    write(out, "v3_sharded_end", "end", 3, drop_shard=(1, 1, 1), empty_inner_value=3)
    write(out, "v3_sharded_start", "start", 0, drop_shard=(2, 0, 2), empty_inner_value=0)
    write_transposed(out, "v3_transpose_by_spec")


if __name__ == "__main__":
    main()
