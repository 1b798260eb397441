#!/usr/bin/python3
"""Writes the seed corpora of the file-reader fuzz targets (fuzz_volume_file,
fuzz_mesh_file, fuzz_session, fuzz_toml) into tests/fuzz/corpus/<target>/.

Usage: make_file_seeds.py THINVOL_BINARY
The binary writes the session seed (`thinvol apply` on a small scene); the
other seeds are written here: valid files of each format and the damaged
headers the guards refuse (docs/reliability.md).
"""
import gzip
import json
import shutil
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
CORPUS = HERE / "corpus"
NAN = float("nan")


def put(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def nifti(srow=(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0), quat=(0,) * 6, magic=b"n+1\0", dims=(8, 8, 8)):
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, 2, 8)
    struct.pack_into("<8f", h, 76, -1, 1, 1, 2, 1, 1, 1, 1)
    struct.pack_into("<ff", h, 108, 352.0, 1.0)
    struct.pack_into("<hh", h, 252, 1, 1)
    struct.pack_into("<6f", h, 256, *quat)
    struct.pack_into("<12f", h, 280, *srow)
    h[344:348] = magic
    data = bytes(i % 251 for i in range(dims[0] * dims[1] * dims[2]))
    return bytes(h) + (b"\0" * 4 + data if magic == b"n+1\0" else b"")


def volume_seeds():
    t = "fuzz_volume_file"
    put(t, "nii", b"\x00" + nifti())
    put(t, "nii_sform_nan", b"\x00" + nifti(srow=(NAN,) + (0,) * 11))
    put(t, "nii_qform", b"\x00" + nifti(quat=(0.5, 0.5, 0.5, 10, 20, 30)))
    put(t, "hdr_img", b"\x01" + nifti(magic=b"ni1\0", dims=(16, 16, 16)))
    vox = bytes(range(64))
    head = "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementSpacing = 1 2 3\n"
    put(t, "mha", b"\x02" + (head + "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n").encode()
        + vox)
    put(t, "mha_gz", b"\x02" + (head + "ElementType = MET_UCHAR\nCompressedData = True\n"
                                "ElementDataFile = LOCAL\n").encode() + gzip.compress(vox))
    put(t, "mhd_raw", b"\x03" + ("ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\n"
                                 "ElementType = MET_UCHAR\nElementDataFile = v.raw\n").encode())
    put(t, "mhd_list", b"\x03" + ("ObjectType = Image\nNDims = 3\nDimSize = 64 64 1\n"
                                  "ElementType = MET_UCHAR\nElementDataFile = LIST\nv.raw\n").encode())
    put(t, "mhd_pattern", b"\x03" + ("ObjectType = Image\nNDims = 3\nDimSize = 8 8 2\n"
                                     "ElementType = MET_UCHAR\nElementDataFile = %s 1 2 1\n" %
                                     "v.r%dw").encode())
    put(t, "nrrd", b"\x04" + ("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\n"
                              "space: left-posterior-superior\n"
                              "space directions: (1,0,0) (0,1,0) (0,0,1)\nencoding: raw\n\n"
                              ).encode() + vox)
    put(t, "nrrd_gz", b"\x04" + ("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\n"
                                 "encoding: gzip\n\n").encode() + gzip.compress(vox))
    put(t, "nhdr", b"\x05" + ("NRRD0004\ntype: uint16\ndimension: 3\nsizes: 8 16 16\n"
                              "endian: big\nencoding: raw\ndata file: v.raw\n\n").encode())


def mesh_seeds():
    t = "fuzz_mesh_file"
    obj = "v 0 0 0\nv 3 0 0\nv 0 3 0\nv 3 3 1\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n" \
          "f 1/1 2/2 3/3\nf 2/2 4/4 3/3\n"
    put(t, "obj", b"\x00" + obj.encode())
    put(t, "obj_uv", b"\x04" + obj.encode())
    ply = ("ply\nformat ascii 1.0\ncomment seed\nelement vertex 4\nproperty float x\n"
           "property float y\nproperty float z\nproperty float u\nproperty float v\n"
           "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
           "0 0 0 0 0\n3 0 0 1 0\n0 3 0 0 1\n3 3 1 1 1\n3 0 1 2\n3 1 3 2\n")
    put(t, "ply_ascii", b"\x01" + ply.encode())
    put(t, "ply_uv", b"\x05" + ply.encode())
    body = struct.pack("<12f", 0, 0, 0, 3, 0, 0, 0, 3, 0, 3, 3, 1) + \
        struct.pack("<BiiiBiii", 3, 0, 1, 2, 3, 1, 3, 2)
    put(t, "ply_binary", b"\x01" + (
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
        "property float y\nproperty float z\nelement face 2\n"
        "property list uchar int vertex_indices\nend_header\n").encode() + body)
    put(t, "ply_damaged", b"\x01" + ply.replace("element vertex", "elemant vertex").encode())
    put(t, "off", b"\x02" + b"OFF\n4 2 0\n0 0 0\n3 0 0\n0 3 0\n3 3 1\n3 0 1 2\n3 1 3 2\n")
    put(t, "stl_ascii", b"\x03" + b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
        b"vertex 3 0 0\nvertex 0 3 0\nendloop\nendfacet\nendsolid s\n")
    put(t, "stl_binary", b"\x03" + b"\0" * 80 + struct.pack("<I", 1) +
        struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 3, 0, 0, 0, 3, 0, 0))


def session_seeds(binary):
    t = "fuzz_session"
    stroke = [{"tool": "front", "sign": 1, "strength": 2.0, "angle_deg": 10,
               "origin": [1.5, 1.5, 10], "direction": [0, 0, -1], "duration_s": 0.5},
              {"tool": "vertex", "sign": -1, "strength": 0.5, "radius": 3,
               "origin": [1, 1, 10], "direction": [0, 0, -1], "duration_s": 1}]
    put(t, "strokes", b"\x00" + json.dumps(stroke).encode())
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "v.nrrd").write_bytes(b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\n"
                                   b"encoding: raw\n\n" + bytes(512))
        mesh = "v 1 1 1\nv 5 1 1\nv 1 5 1\nv 5 5 2\nf 1 2 3\nf 2 4 3\n"
        (d / "c.obj").write_text(mesh)
        (d / "f.obj").write_text(mesh.replace(" 2\n", " 1\n"))
        (d / "s.json").write_text(json.dumps(stroke))
        subprocess.run([binary, "-q", "apply", "--volume", str(d / "v.nrrd"), "--curved",
                        str(d / "c.obj"), "--flat", str(d / "f.obj"), "--strokes",
                        str(d / "s.json"), "--out", str(d / "s")], check=True)
        s = d / "s"
        put(t, "session", b"\x80" + (s / "session.json").read_bytes() + b"\0" +
            (s / "ray_lengths.csv").read_bytes() + b"\0" + (s / "curved.ply").read_bytes())


def toml_seeds():
    t = "fuzz_toml"
    root = HERE.parent.parent / "config"
    put(t, "render", b"\x00" + (root / "render.toml").read_bytes())
    put(t, "bindings", b"\x01" + (root / "bindings.toml").read_bytes())


if __name__ == "__main__":
    for target in ("fuzz_volume_file", "fuzz_mesh_file", "fuzz_session", "fuzz_toml"):
        shutil.rmtree(CORPUS / target, ignore_errors=True)
    volume_seeds()
    mesh_seeds()
    session_seeds(sys.argv[1])
    toml_seeds()
