#!/usr/bin/python3
"""Pictures of a `rig compare` result, as PNG in DIR:

  compare_trace.png       wall and base force of the first lab log and the first
                          simulated realization against time (Fig. 1b style)
  compare_wall_force.png  normalised wall force per step against h/d, lab and
                          simulation with their standard deviations (Fig. 1c style)

usage: plot_compare.py DIR      (Debian: python3-matplotlib)
"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import read_csv  # noqa: E402  (the same reader as the run's pictures)


def main(out):
    rows = read_csv(os.path.join(out, "compare.csv"))
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for name, style in (("lab", "-"), ("sim", "--")):
        t = read_csv(os.path.join(out, "trace_%s.csv" % name))
        time = [float(r["time_s"]) for r in t]
        axes[0].plot(time, [float(r["wall_kg"]) for r in t], style, lw=0.8, label=name)
        axes[1].plot(time, [float(r["base_kg"]) for r in t], style, lw=0.8, label=name)
    axes[0].set_ylabel("wall force (kg)")
    axes[1].set_ylabel("base force (kg)")
    axes[1].set_xlabel("time (s)")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_trace.png"), dpi=120)

    fig, ax = plt.subplots(figsize=(6, 4))
    # Bars: the standard error compare.csv uses (the spread over realizations,
    # or with one realization the sensor noise on a step value).
    for side, label, marker in (("lab", "lab", "o"), ("sim", "simulation", "s")):
        pts = [(float(r["h_over_d"]), float(r[side + "_wall_norm_mean"]), float(r[side + "_wall_norm_se"]))
               for r in rows if int(r[side + "_n"]) > 0]
        if pts:
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts], marker=marker, capsize=3,
                        label=label + " (bars: standard error)")
    ax.axhline(0.0, color="grey", lw=0.5)
    ax.set_xlabel("h/d")
    ax.set_ylabel("wall force / (M g)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compare_wall_force.png"), dpi=120)
    print("wrote %s/compare_trace.png, compare_wall_force.png" % out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
