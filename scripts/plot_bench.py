#!/usr/bin/python3
"""Draws error against time from a `thinvol bench` JSON file: one PNG per
phantom, RMSE (vs the CPU reference at 1/16 voxel) against GPU time on log
axes, one series per mode x pre-integration x empty-space skipping, with the
Pareto front (no other configuration is both faster and more accurate).

    /usr/bin/python3 scripts/plot_bench.py bench.json docs/images

Writes <out>/bench_<scene>.png. Uses Debian's python3-matplotlib.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def pareto(points):
    """The points no other point beats in both time and error, by time."""
    front = []
    best = float("inf")
    for t, e, label in sorted(points):
        if e < best:
            front.append((t, e, label))
            best = e
    return front


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        data = json.load(f)
    out_dir = argv[2]
    os.makedirs(out_dir, exist_ok=True)
    rows = [r for r in data.get("sweeps", []) if r["gpu_ms"] > 0 and r["rmse"] > 0]
    scenes = sorted({r["scene"] for r in rows})
    device = data.get("device", "?")
    for scene in scenes:
        fig, ax = plt.subplots(figsize=(7, 5), dpi=110)
        series = {}
        for r in rows:
            if r["scene"] != scene:
                continue
            key = r["mode"] + (" pre" if r["preintegrated"] else "") + (
                " ess" if r["ess"] else "")
            series.setdefault(key, []).append(r)
        points = []
        for key, rs in sorted(series.items()):
            rs.sort(key=lambda r: r["step_voxels"])
            ax.plot([r["gpu_ms"] for r in rs], [r["rmse"] for r in rs], "o-", ms=3,
                    lw=1, label=key, alpha=0.8)
            for r in rs:
                points.append((r["gpu_ms"], r["rmse"], "%s %g" % (key, r["step_voxels"])))
        front = pareto(points)
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1.5,
                label="Pareto front")
        for t, e, label in front:
            ax.annotate(label, (t, e), fontsize=6, xytext=(3, 3), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("GPU time per frame (ms, median of timestamps)")
        ax.set_ylabel("RMSE vs CPU reference at 1/16 voxel (8-bit units)")
        ax.set_title("%s: error against time (%s)" % (scene, device), fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
        fig.tight_layout()
        path = os.path.join(out_dir, "bench_%s.png" % scene)
        fig.savefig(path)
        plt.close(fig)
        print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
