#!/usr/bin/python3
"""Writes Zarr v2 / OME-NGFF 0.4 fixtures with Debian's python3-zarr (an
implementation independent of thinvol's reader), each with the voxels it
holds as expected.raw (C order of [z][y][x], i.e. x fastest, little endian)
and a case.json that says what the reader must report.

usage: write_v2_fixtures.py OUTDIR
"""
import json
import os
import shutil
import sys

import numpy as np
import zarr
from numcodecs import Blosc, GZip, Zlib, Zstd


def volume(shape, dtype, seed):
    rng = np.random.default_rng(seed)
    z, y, x = np.indices(shape)
    if np.dtype(dtype).kind == "f":
        v = np.sin(x * 0.3) * 100 + y * 1.5 - z * 2.25 + rng.normal(0, 1, shape)
    else:
        info = np.iinfo(dtype)
        v = (x * 37 + y * 101 + z * 1009 + rng.integers(0, 50, shape)) % (info.max - max(info.min, -300))
        v = v + max(info.min, -300)
    return v.astype(dtype)


def write_case(out, name, data, level_data, case, array_kwargs, ome=True, delete_chunks=(),
               axes=("z", "y", "x"), unit="millimeter", scale0=(1.0, 1.0, 1.0), translation0=(0, 0, 0)):
    root = os.path.join(out, name)
    shutil.rmtree(root, ignore_errors=True)
    store = zarr.DirectoryStore(root, dimension_separator=array_kwargs.pop("dimension_separator", "."))
    if ome:
        group = zarr.group(store=store, overwrite=True)
        datasets = []
        for level, arr in enumerate(level_data):
            a = group.create_dataset(str(level), data=arr, **array_kwargs)
            f = 2 ** level
            nspace = 3
            lead = [1.0] * (len(axes) - nspace)
            scale = lead + [s * f for s in scale0]
            trans = [0.0] * (len(axes) - nspace) + [t + (f - 1) / 2 * s for t, s in zip(translation0, scale0)]
            datasets.append({"path": str(level), "coordinateTransformations": [
                {"type": "scale", "scale": scale}, {"type": "translation", "translation": trans}]})
        axes_meta = []
        for ax in axes:
            kind = "space" if ax in "zyx" else ("time" if ax == "t" else "channel")
            entry = {"name": ax, "type": kind}
            if kind == "space":
                entry["unit"] = unit
            axes_meta.append(entry)
        group.attrs["multiscales"] = [{"version": "0.4", "name": name, "axes": axes_meta, "datasets": datasets}]
    else:
        zarr.array(level_data[0], store=store, overwrite=True, **array_kwargs)
    for key in delete_chunks:
        os.remove(os.path.join(root, key))
    case["path"] = root
    with open(os.path.join(root, "case.json"), "w") as f:
        json.dump(case, f)
    # What zarr itself reads back (after the deletions: missing chunks = fill).
    for level in range(len(level_data)):
        arr = zarr.open(store=zarr.DirectoryStore(os.path.join(root, str(level)) if ome else root,
                                                  dimension_separator=store._dimension_separator), mode="r")
        back = np.asarray(arr[...])
        while back.ndim > 3:
            back = back[0]
        back.astype(back.dtype.newbyteorder("<")).tofile(os.path.join(root, f"expected{level}.raw"))


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    shape = (13, 17, 19)
    u1 = volume(shape, np.uint8, 1)
    write_case(out, "u1_raw_ome", u1, [u1, u1[::2, ::2, ::2].copy()],
               {"type": "uint8", "levels": 2, "spacing": [0.004, 0.003, 0.002], "origin": [0.5, 0.25, 0.125]},
               dict(chunks=(5, 6, 7), compressor=None), unit="micrometer",
               scale0=(2.0, 3.0, 4.0), translation0=(125.0, 250.0, 500.0))
    u2 = volume(shape, np.uint16, 2)
    write_case(out, "u2_blosc_lz4_slash", u2, [u2],
               {"type": "uint16", "levels": 1, "spacing": [1, 1, 1], "origin": [0, 0, 0]},
               dict(chunks=(4, 8, 8), compressor=Blosc(cname="lz4", clevel=5, shuffle=Blosc.SHUFFLE),
                    dimension_separator="/"))
    u2be = volume(shape, ">u2", 3)
    write_case(out, "u2be_blosc_zstd_bitshuffle_F", u2be, [u2be],
               {"type": "uint16", "levels": 1, "spacing": [1, 1, 1], "origin": [0, 0, 0]},
               dict(chunks=(6, 5, 11), order="F",
                    compressor=Blosc(cname="zstd", clevel=3, shuffle=Blosc.BITSHUFFLE)))
    i2 = volume(shape, np.int16, 4)
    write_case(out, "i2_zstd_missing_fill", i2, [i2],
               {"type": "int16", "levels": 1, "spacing": [1, 1, 1], "origin": [0, 0, 0], "fill": -7},
               dict(chunks=(5, 5, 5), compressor=Zstd(level=3), fill_value=-7),
               delete_chunks=["0/0.0.0", "0/1.2.3", "0/2.3.0"])
    f4 = volume(shape, np.float32, 5)
    write_case(out, "f4_gzip", f4, [f4],
               {"type": "float32", "levels": 1, "spacing": [1, 1, 1], "origin": [0, 0, 0]},
               dict(chunks=(7, 7, 7), compressor=GZip(level=5)))
    f4be = volume(shape, ">f4", 6)
    write_case(out, "f4be_zlib_bare", f4be, [f4be],
               {"type": "float32", "levels": 1, "spacing": [1, 1, 1], "origin": [0, 0, 0]},
               dict(chunks=(13, 9, 10), compressor=Zlib(level=1)), ome=False)
    u1_5d = volume(shape, np.uint8, 7)
    five = np.stack([np.stack([u1_5d, 255 - u1_5d])])  # t=1, c=2
    write_case(out, "u1_tczyx_blosc_zlib", five, [five],
               {"type": "uint8", "levels": 1, "spacing": [1, 1, 1], "origin": [0, 0, 0]},
               dict(chunks=(1, 1, 8, 8, 8), compressor=Blosc(cname="zlib", clevel=5, shuffle=Blosc.NOSHUFFLE)),
               axes=("t", "c", "z", "y", "x"))


if __name__ == "__main__":
    main()
