#!/usr/bin/python3
"""Figures of a `rig sweep FILE --out DIR` campaign, as PNG in DIR/figures/:
one per axis, the normalised wall force F_w,z / (M g) against h/d, a curve per
value of the axis (the other axes at point 1's values), the mean over the
realizations with standard-error bars; gauges as markers, the DEM's force as a
dashed line. Axes combined with zip share one figure.

usage: plot_sweep.py DIR      (Debian: python3-matplotlib)
"""
import csv
import math
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(s):
    return float(s) if s not in ("", None) else math.nan


def short(text, n=40):
    return text if len(text) <= n else text[: n - 3] + "..."


def figure(out, title, keys, points, summary, name):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, p in enumerate(points):
        rows = sorted((r for r in summary if r["point"] == p["point"]), key=lambda r: int(r["step"]))
        if not rows:
            continue
        x = [number(r["h_over_d_mean"]) for r in rows]
        y = [number(r["wall_force_norm_mean"]) for r in rows]
        e = [number(r["wall_force_norm_se"]) for r in rows]
        dem = [number(r["dem_wall_norm_mean"]) for r in rows]
        n = min(int(r["realizations"]) for r in rows)
        label = ", ".join(short(p[k]) for k in keys) + " (n = %d)" % n
        color = "C%d" % (i % 10)
        ax.errorbar(x, y, yerr=[0 if math.isnan(v) else v for v in e], fmt="o-", ms=4, lw=1.2, capsize=3,
                    color=color, label=label)
        ax.plot(x, dem, "--", lw=0.9, color=color)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("h / d")
    ax.set_ylabel(r"$F_{w,z}\,/\,(M g)$")
    ax.set_title(title, fontsize=10)
    ax.plot([], [], "k--", lw=0.9, label="DEM force (dashed)")
    ax.legend(fontsize=8, title=" = ".join(keys) if len(keys) == 1 else ", ".join(keys), title_fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    path = os.path.join(out, "figures", name)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def main(out):
    summary = read_csv(os.path.join(out, "summary.csv"))
    points = read_csv(os.path.join(out, "points.csv"))
    keys = [k for k in points[0].keys() if k != "point"] if points else []
    with open(os.path.join(out, "sweep.yaml")) as f:
        zipped = re.search(r"^\s*combine:\s*zip\b", f.read(), re.M) is not None
    wrote = []
    safe = lambda k: re.sub(r"[^A-Za-z0-9_.-]", "_", k)
    if not keys:
        wrote.append(figure(out, "wall force (no axes)", [], points, summary, "wall_force.png"))
    elif zipped or len(keys) == 1:
        wrote.append(figure(out, "wall force against h/d: " + ", ".join(keys), keys, points, summary,
                            "wall_force_" + "+".join(safe(k) for k in keys) + ".png"))
    else:
        first = points[0]
        for k in keys:
            along = [p for p in points if all(p[o] == first[o] for o in keys if o != k)]
            rest = ", ".join("%s = %s" % (o, short(first[o], 20)) for o in keys if o != k)
            wrote.append(figure(out, "wall force against h/d along %s\n(%s)" % (k, rest), [k], along, summary,
                                "wall_force_" + safe(k) + ".png"))
    print("wrote " + ", ".join(wrote))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
