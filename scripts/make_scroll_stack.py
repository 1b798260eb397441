#!/usr/bin/python3
"""A synthetic rolled scroll as a TIFF slice stack, with one winding's
segment as an OBJ mesh pair: the input of the streaming figures in
docs/performance.md ("Done when": a >= 8 GiB uint16 stack converted by
`thinvol convert`, rendered streamed).

    scripts/make_scroll_stack.py OUT_DIR [--size 2048] [--slices 1024]

OUT_DIR/slices/slice_0000.tif ... (uint16, x fastest; spacing 1 mm, so
voxel and mm coordinates agree), OUT_DIR/curved.obj and OUT_DIR/flat.obj
(the same vertices and faces: the segment on the sheet and its unrolled
copy, arc length x height). The sheet is an Archimedean spiral
r = r0 + pitch * theta / 2pi, 6 voxels thick, value 30000 with ink lines of
50000, in a cylinder of noisy papyrus-free air (about 1000 +- 300); outside
the cylinder 0 (what scanners store around the object).

Needs numpy and tifffile (Debian: python3-numpy, python3-tifffile).
"""
import argparse
import math
import os

import numpy as np
import tifffile


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--size", type=int, default=2048, help="slice width and height")
    ap.add_argument("--slices", type=int, default=1024)
    ap.add_argument("--seed", type=int, default=7)
    a = ap.parse_args()
    n, nz = a.size, a.slices
    os.makedirs(os.path.join(a.out, "slices"), exist_ok=True)
    c = (n - 1) / 2.0
    r0, pitch = 0.08 * n, 0.06 * n
    yy, xx = np.mgrid[0:n, 0:n].astype(np.float32)
    dx, dy = xx - c, yy - c
    r = np.sqrt(dx * dx + dy * dy)
    theta = np.mod(np.arctan2(dy, dx), 2 * math.pi)
    # Distance (voxels) to the nearest winding along r.
    w = (r - r0 - pitch * theta / (2 * math.pi)) / pitch
    dist = np.abs(w - np.round(w)) * pitch
    inside = r < 0.47 * n
    sheet = (dist < 3.0) & inside & (r > r0 - 1)
    arc = (theta * r).astype(np.float32)
    rng = np.random.default_rng(a.seed)
    for z in range(nz):
        noise = rng.normal(1000.0, 300.0, size=(n, n)).astype(np.float32)
        img = np.where(inside, noise, 0.0)
        ink = sheet & (np.mod(arc + 0.7 * z, 40.0) < 4.0) & (np.mod(z, 64) < 40)
        img = np.where(sheet, 30000.0, img)
        img = np.where(ink, 50000.0, img)
        tifffile.imwrite(os.path.join(a.out, "slices", "slice_%04d.tif" % z),
                         np.clip(img, 0, 65535).astype(np.uint16))
    # The segment: the third winding, a quarter turn, the middle half of the height.
    k, t0, t1 = 3, 0.25 * math.pi, 0.75 * math.pi
    nu, nv = 200, 100
    curved, flat = [], []
    for j in range(nv):
        z = nz * (0.25 + 0.5 * j / (nv - 1))
        for i in range(nu):
            t = t0 + (t1 - t0) * i / (nu - 1)
            rr = r0 + pitch * (k + t / (2 * math.pi))
            curved.append((c + rr * math.cos(t), c + rr * math.sin(t), z))
    # Unrolled: arc length along the spiral (numerically), height.
    s = [0.0]
    for i in range(1, nu):
        p, q = curved[i - 1], curved[i]
        s.append(s[-1] + math.hypot(q[0] - p[0], q[1] - p[1]))
    for j in range(nv):
        for i in range(nu):
            flat.append((s[i], curved[j * nu + i][2], 0.0))
    faces = []
    for j in range(nv - 1):
        for i in range(nu - 1):
            v = j * nu + i + 1
            faces.append((v, v + 1, v + nu + 1))
            faces.append((v, v + nu + 1, v + nu))
    for name, pts in (("curved.obj", curved), ("flat.obj", flat)):
        with open(os.path.join(a.out, name), "w") as f:
            for p in pts:
                f.write("v %.6f %.6f %.6f\n" % p)
            for t in faces:
                f.write("f %d %d %d\n" % t)


if __name__ == "__main__":
    main()
