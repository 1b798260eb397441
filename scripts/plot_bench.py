#!/usr/bin/python3
"""Draws error against time from a `thinvol bench` JSON file: one PNG per
phantom, RMSE (vs the CPU reference at 1/16 voxel) against GPU time on log
axes, one series per mode x pre-integration x empty-space skipping, with the
Pareto front (no other configuration is both faster and more accurate).

    /usr/bin/python3 scripts/plot_bench.py bench.json docs/images [--tables]

Writes <out>/bench_<scene>.png. With --tables, also prints the Markdown
tables of docs/performance.md (sweeps, ratios, stability, scaling, Table 1)
to stdout. Uses Debian's python3-matplotlib.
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


def fmt(v, digits=3):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "%.*g" % (digits, v)
    return str(v)


def tables(data):
    out = []
    rows = data.get("sweeps", [])
    steps = sorted({r["step_voxels"] for r in rows}, reverse=True)
    if rows:
        out.append("Sweeps (GPU ms / RMSE in 8-bit units / IoU), ESS off, per step in voxels:\n")
        out.append("| scene | mode | pre | " + " | ".join("%g" % s for s in steps) + " |")
        out.append("|---|---|---|" + "---|" * len(steps))
        keys = []
        for r in rows:
            k = (r["scene"], r["mode"], r["preintegrated"])
            if k not in keys:
                keys.append(k)
        for k in keys:
            cells = []
            for s in steps:
                m = [r for r in rows if (r["scene"], r["mode"], r["preintegrated"]) == k
                     and r["step_voxels"] == s and not r["ess"]]
                cells.append("%s / %s / %s" % (fmt(m[0]["gpu_ms"]), fmt(m[0]["rmse"]),
                                               fmt(m[0]["iou"], 2)) if m else "")
            out.append("| %s | %s | %s | %s |" % (k[0], k[1], fmt(k[2]), " | ".join(cells)))
        ess = [r for r in rows if r["ess"]]
        ratios = []
        for r in ess:
            m = [o for o in rows if not o["ess"] and all(
                o[x] == r[x] for x in ("scene", "mode", "preintegrated", "step_voxels"))]
            if m and r["gpu_ms"] > 0:
                ratios.append(m[0]["gpu_ms"] / r["gpu_ms"])
        if ratios:
            ratios.sort()
            out.append("\nESS off / on GPU time over the %d sweep pairs: median %.2f, "
                       "range %.2f to %.2f.\n" % (len(ratios), ratios[len(ratios) // 2],
                                                  ratios[0], ratios[-1]))
    out.append("\nRatios:\n")
    out.append("| ratio | value |")
    out.append("|---|---|")
    for k, v in data.get("ratios", {}).items():
        out.append("| `%s` | %s |" % (k, fmt(v)))
    st = data.get("stability")
    if st:
        out.append("\nStability:\n")
        out.append("| key | value |")
        out.append("|---|---|")
        for k in ("cases", "nonfinite", "max_dir_err_rad", "max_dir_err_rad_regular",
                  "dir_err_rad_p50", "dir_err_rad_p999", "probe_samples", "cpu_renders",
                  "gpu_renders", "gpu_cpu_rmse_median", "gpu_cpu_rmse_max", "seconds"):
            if k in st:
                out.append("| %s | %s |" % (k, fmt(st[k])))
        for k, v in st.get("fallbacks", {}).items():
            out.append("| fallbacks.%s | %s (+ %s at probe points) |" % (
                k, v, st.get("probe_fallbacks", {}).get(k, 0)))
    sc = data.get("scaling", [])
    if sc:
        out.append("\nScaling (thin pass, dvr):\n")
        out.append("| axis | value | image | volume | faces | samples/ray | GPU ms | frame ms |")
        out.append("|---|---|---|---|---|---|---|---|")
        for r in sc:
            out.append("| %s | %s | %dx%d | %s | %d | %g | %s | %s |" % (
                r["axis"], fmt(r["value"], 7), r["width"], r["height"],
                "x".join(str(x) for x in r["volume"]), r["faces"], r["samples_per_ray"],
                fmt(r["gpu_ms"]), fmt(r["frame_ms"])))
    t1 = data.get("table1", [])
    if t1:
        out.append("\nThe paper's Table 1 as synthetic scenes:\n")
        out.append("| dataset | mode | volume | faces | samples | paper fps (ms) | our GPU ms | image |")
        out.append("|---|---|---|---|---|---|---|---|")
        for r in t1:
            ours = fmt(r["gpu_ms"]) if "gpu_ms" in r else "skipped: " + r.get("skipped", "")
            img = "%dx%d" % (r["width"], r["height"]) if "width" in r else "-"
            out.append("| %s | %s | %s | %d | %d | %g (%.1f) | %s | %s |" % (
                r["dataset"], r["mode"], "x".join(str(x) for x in r["volume"]), r["faces"],
                r["samples_per_ray"], r["paper_fps"], r["paper_ms"], ours, img))
    return "\n".join(out)


def main(argv):
    want_tables = "--tables" in argv
    argv = [a for a in argv if a != "--tables"]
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
    colours = {"dvr": "tab:blue", "iso": "tab:green", "iso-distance": "tab:orange",
               "mip": "tab:purple"}
    for scene in scenes:
        fig, ax = plt.subplots(figsize=(7, 5), dpi=110)
        mine = [r for r in rows if r["scene"] == scene]
        for mode in sorted({r["mode"] for r in mine}):
            c = colours.get(mode, "gray")
            of_mode = [r for r in mine if r["mode"] == mode]
            for pre in (False, True):
                for ess in (False, True):
                    rs = sorted([r for r in of_mode if r["preintegrated"] == pre
                                 and r["ess"] == ess], key=lambda r: r["step_voxels"])
                    if not rs:
                        continue
                    label = mode + (" pre-integrated" if pre else "") + (" ESS" if ess else "")
                    ax.plot([r["gpu_ms"] for r in rs], [r["rmse"] for r in rs],
                            ":" if pre else "-", marker="s" if ess else "o", ms=3, lw=1,
                            color=c, alpha=0.5 if ess else 0.9, label=label)
            # The Pareto front of this mode (errors of different modes are
            # different quantities, so each mode has its own).
            front = pareto([(r["gpu_ms"], r["rmse"], "%g%s" % (
                r["step_voxels"], "p" if r["preintegrated"] else "")) for r in of_mode])
            ax.plot([p[0] for p in front], [p[1] for p in front], "--", color="k", lw=0.8)
            for t, e, label in front:
                ax.annotate(label, (t, e), fontsize=6, xytext=(3, 3),
                            textcoords="offset points", color=c)
        ax.plot([], [], "--", color="k", lw=0.8, label="Pareto front (per mode)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("GPU time per frame (ms, median of timestamps)")
        ax.set_ylabel("RMSE vs CPU reference at 1/16 voxel (8-bit units)")
        ax.set_title("%s: error against time (%s)\nlabels: step in voxels, p = pre-integrated"
                     % (scene, device), fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
        fig.tight_layout()
        path = os.path.join(out_dir, "bench_%s.png" % scene)
        fig.savefig(path)
        plt.close(fig)
        print("wrote", path, file=sys.stderr)
    if want_tables:
        print(tables(data))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
