#!/usr/bin/python3
"""Writes the seed corpora of tests/fuzz/corpus/<target>/ (small files).

Usage: make_seeds.py ZARR_FIXTURES_DIR
ZARR_FIXTURES_DIR: the stores tests/scene/zarr/*.py and *.mjs write (the
scene tests' fixture folder under build/*/test-output/zarr-fixtures-*). Needs
Debian's python3-numcodecs and python3-tifffile (/usr/bin/python3).
"""
import io
import os
import struct
import sys
from pathlib import Path

import numcodecs
import numpy as np
import tifffile

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "corpus"


def put(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def zarr_seeds(fixtures):
    seen = set()
    for store in sorted(p for p in fixtures.iterdir() if p.is_dir()):
        files = sorted(
            f for f in store.rglob("*")
            if f.is_file() and f.name != "case.json" and not f.name.startswith("expected"))
        meta = [f for f in files if f.name in (".zarray", ".zattrs", ".zgroup", "zarr.json")]
        for f in meta:
            text = f.read_bytes()
            if f.name != ".zgroup" and text not in seen:
                seen.add(text)
                put("fuzz_zarr_metadata", f"{store.name}-{f.relative_to(store)}".replace("/", "_"),
                    text)
        # The store: its metadata and the smallest chunks, at most 12 KiB.
        chunks = sorted((f for f in files if f not in meta), key=lambda f: f.stat().st_size)
        out, size = [], 0
        for f in meta + chunks:
            data = f.read_bytes()
            if f in chunks and (size + len(data) > 12 << 10 or len(out) >= 16):
                continue
            out.append(b"--- " + str(f.relative_to(store)).encode() + b"\n" + data)
            size += len(data)
        put("fuzz_zarr_store", store.name, b"\n".join(out))


def crc32c(data):
    """data + its CRC-32C (Castagnoli), little endian: Zarr v3's crc32c codec."""
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return bytes(data) + struct.pack("<I", crc ^ 0xFFFFFFFF)


def chunk_seeds():
    rng = np.random.default_rng(7)
    raw = (np.arange(512, dtype=np.uint16) % 61).astype(np.uint16).tobytes()
    noisy = rng.integers(0, 255, 300, dtype=np.uint8).tobytes()

    def seed(name, chain, data, decoded):
        n = len(decoded)
        put("fuzz_zarr_chunk", name, bytes([chain, n & 255, (n >> 8) & 255, n >> 16]) + data)

    seed("raw", 0, raw, raw)
    seed("blosc_lz4_byte", 1, numcodecs.Blosc("lz4", 5, numcodecs.Blosc.SHUFFLE).encode(raw), raw)
    seed("blosc_zstd_bit", 2,
         numcodecs.Blosc("zstd", 5, numcodecs.Blosc.BITSHUFFLE).encode(np.frombuffer(raw, "<u2")),
         raw)
    seed("blosc_zlib_none", 3, numcodecs.Blosc("zlib", 5, numcodecs.Blosc.NOSHUFFLE).encode(raw),
         raw)
    seed("blosc_blosclz", 1, numcodecs.Blosc("blosclz", 9).encode(noisy), noisy)
    seed("zstd", 4, numcodecs.Zstd(3).encode(raw), raw)
    seed("gzip", 5, numcodecs.GZip(5).encode(raw), raw)
    seed("zlib", 6, numcodecs.Zlib(5).encode(raw), raw)
    seed("crc32c", 7, crc32c(noisy), noisy)
    seed("zstd_crc32c", 8, crc32c(numcodecs.Zstd(3).encode(raw)), raw)
    blosc2 = numcodecs.Blosc("lz4", 5, numcodecs.Blosc.SHUFFLE).encode(np.frombuffer(raw, "<u2"))
    seed("blosc_crc32c", 9, crc32c(blosc2), raw)
    seed("gzip_zstd", 10, numcodecs.Zstd(3).encode(numcodecs.GZip(5).encode(raw)), raw)
    seed("empty_zstd", 4, numcodecs.Zstd(3).encode(b""), b"")


def raw_seeds():
    vox = bytes(range(24))  # 4 x 3 x 2 uint8
    u16 = np.arange(24, dtype=">u2").tobytes()
    nrrd = ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n"
            "space: left-posterior-superior\nspace directions: (1,0,0) (0,2,0) (0,0,3)\n"
            "space origin: (1,2,3)\n\n")
    put("fuzz_mapped_raw", "attached_nrrd", b"\x00" + nrrd.encode() + vox)
    put("fuzz_mapped_raw", "detached_nhdr", b"\x01" + (
        "NRRD0005\ntype: unsigned short\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n"
        "endian: big\nspacings: 0.5 0.5 2\nbyte skip: -1\nline skip: 0\n"
        "data file: v.raw\n\n").encode())
    put("fuzz_mapped_raw", "ras_2d_nrrd", b"\x00" + (
        "NRRD0004\ntype: float\ndimension: 2\nsizes: 3 2\nencoding: raw\nendian: little\n"
        "space: right-anterior-superior\nspace dimension: 2\nspace directions: (0,2) (3,0)\n"
        "space origin: (7,8)\n\n").encode() + np.arange(6, dtype="<f4").tobytes())
    put("fuzz_mapped_raw", "local_mha", b"\x02" + (
        "ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementSpacing = 0.5 2 1.5\n"
        "Offset = 1 2 -3\nTransformMatrix = 0 1 0 0 0 1 1 0 0\nElementType = MET_USHORT\n"
        "BinaryData = True\nBinaryDataByteOrderMSB = True\nCompressedData = False\n"
        "ElementNumberOfChannels = 1\nElementDataFile = LOCAL\n").encode() + u16)
    put("fuzz_mapped_raw", "detached_mhd", b"\x03" + (
        "NDims = 3\nDimSize = 16 16 16\nElementSize = 3 2 1\nPosition = 4 5 6\n"
        "ElementType = MET_UCHAR\nHeaderSize = -1\nElementDataFile = data.raw\n").encode())


def tiff_seeds():
    img = (np.arange(12 * 10, dtype=np.uint16) % 97).reshape(10, 12).astype(np.uint16)
    cases = {
        "u16_strips": dict(data=img),
        "u8_tiles_deflate": dict(data=img.astype(np.uint8), tile=(16, 16), compression="zlib"),
        "f32_uncompressed": dict(data=img.astype(np.float32) / 7),
        "i16_be": dict(data=img.astype(np.int16) - 50, byteorder=">"),
        "u8_rows": dict(data=img.astype(np.uint8),
                                 rowsperstrip=3),
    }
    for i, (name, kw) in enumerate(cases.items()):
        buf = io.BytesIO()
        tifffile.imwrite(buf, resolution=(2.0, 2.0), **kw)
        put("fuzz_tiff_stack", name, bytes([2 * (i % 2)]) + buf.getvalue())
    buf = io.BytesIO()
    tifffile.imwrite(buf, np.stack([img, img + 1, img + 2]))
    put("fuzz_tiff_stack", "multipage", b"\x00" + buf.getvalue())
    buf = io.BytesIO()
    tifffile.imwrite(buf, img.astype(np.uint8))
    put("fuzz_tiff_stack", "slices", b"\x01" + buf.getvalue())


if __name__ == "__main__":
    zarr_seeds(Path(sys.argv[1]))
    chunk_seeds()
    raw_seeds()
    tiff_seeds()
