#!/usr/bin/python3
"""The peak campaign's figure (bench/sweep/peak.sh): F_w,z / (M g) against h/d
for the reference and the 3.5 cm pour, the mean over the realizations with
standard-error bars, the DEM's force (lines) and the gauges' (markers), with
the paper's experimental peak marked. Writes DIR/figures/peak.png.

usage: plot_peak.py RESULTS_DIR      (Debian: python3-matplotlib)
"""
import csv
import glob
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PAPER_EXPERIMENT_PEAK = 0.10  # of M g, the reference experiment (rig.md finding 1)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    return float(s) if s not in ("", None) else math.nan


def partial_jobs(out):
    """{point: [[(h/d, DEM wall / M g, gauges wall / M g) per step] per job under way]}"""
    jobs = {}
    for f in sorted(glob.glob(os.path.join(out, "partial", "p*_r*_steps.csv"))):
        point = str(int(os.path.basename(f)[1:3]))
        steps = [(num(r["h_over_d"]), num(r["dem_wall_force_kg"]) / num(r["loaded_mass_kg"]), num(r["wall_force_norm"]))
                 for r in rows(f)]
        if steps:
            jobs.setdefault(point, []).append(steps)
    return jobs


def main(out):
    cases = {r["point"]: r["case"] for r in rows(os.path.join(out, "points.csv"))}
    summary = rows(os.path.join(out, "summary.csv")) if os.path.exists(os.path.join(out, "summary.csv")) else []
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    colours = {"reference": "tab:red"}
    for point, steps in partial_jobs(out).items():
        case = cases.get(point, point)
        c = colours.get(case, "tab:blue")
        for k, job in enumerate(steps):
            ax.plot([s[0] for s in job], [s[1] for s in job], color=c, ls=":", marker=".", lw=1,
                    label=f"{case}: a realization under way (DEM)" if k == 0 else None)
    for point, case in cases.items():
        rs = sorted((r for r in summary if r["point"] == point), key=lambda r: int(r["step"]))
        if not rs:
            continue
        n = min(int(r["realizations"]) for r in rs)
        x = [num(r["h_over_d_mean"]) for r in rs]
        label = "reference (release at 30 cm)" if case == "reference" else "poured from 3.5 cm above the surface"
        c = colours.get(case, "tab:blue")
        se = [0 if math.isnan(num(r["dem_wall_norm_se"])) else num(r["dem_wall_norm_se"]) for r in rs]
        ax.errorbar(x, [num(r["dem_wall_norm_mean"]) for r in rs], yerr=se, color=c, capsize=3,
                    label=f"{label}: DEM, n = {n}")
        se = [0 if math.isnan(num(r["wall_force_norm_se"])) else num(r["wall_force_norm_se"]) for r in rs]
        ax.errorbar(x, [num(r["wall_force_norm_mean"]) for r in rs], yerr=se, color=c, fmt="o", mfc="none",
                    capsize=2, label=f"{label}: gauges")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.axhline(PAPER_EXPERIMENT_PEAK, color="k", ls=":", lw=1.2)
    ax.text(ax.get_xlim()[0], PAPER_EXPERIMENT_PEAK, "  the paper's experimental peak, about 0.1 (Fig. 1c)",
            ha="left", va="bottom", fontsize=8)
    ax.set_xlabel("fill height $h/d$")
    ax.set_ylabel(r"wall force $F_{w,z}\,/\,(M g)$")
    ax.set_title("Reverse Janssen effect, D = 52 mm, d = 4 mm, 30 cm column\nmeans over realizations, bars: standard error",
                 fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    fig.savefig(os.path.join(out, "figures", "peak.png"), dpi=150)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
