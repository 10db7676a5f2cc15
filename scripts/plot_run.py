#!/usr/bin/python3
"""Pictures of a `rig run EXPERIMENT.yaml --out DIR` result, as PNG in DIR:

  fig1b_trace.png       wall force of realization 1 against time, the step means
                        marked over their averaging windows (the paper's Fig. 1b)
  fig1c_wall_force.png  normalised wall force against h/d, mean and standard
                        deviation over realizations, gauges and DEM (Fig. 1c)
  fig6_layers.png       layer-resolved wall z-force against height, per step (Fig. 6)

usage: plot_run.py DIR      (Debian: python3-matplotlib, python3-h5py)
"""
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import h5py  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def envelope(t, y, bins=3000):
    """The trace as drawn: per bin of samples its lowest and highest value, in
    turn, so a long record plots as it looks at full resolution (the figure
    is about a thousand pixels wide) without a million-point line."""
    n = len(y)
    k = n // bins
    if k < 2:
        return t, y
    m = (n // k) * k
    lo = y[:m].reshape(-1, k).min(axis=1)
    hi = y[:m].reshape(-1, k).max(axis=1)
    tt = np.repeat(t[:m:k], 2)
    yy = np.empty(2 * len(lo))
    yy[0::2] = lo
    yy[1::2] = hi
    return np.concatenate([tt, t[m:]]), np.concatenate([yy, y[m:]])


def main(out):
    summary = read_csv(os.path.join(out, "summary.csv"))
    steps = read_csv(os.path.join(out, "steps.csv"))
    run = h5py.File(os.path.join(out, "realization_1", "run.h5"), "r")
    rate = float(run["parameters"].attrs["sample_rate"])
    pre = float(run["parameters"].attrs["pre_record"])

    # Fig. 1b: the lab's wall trace with the step means.
    lab = run["observables/wall/lab/value"][:]
    truth = run["observables/wall/truth/value"][:] / 9.81
    t = np.arange(len(lab)) / rate - pre
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(*envelope(t, lab * 1000), lw=0.5, color="0.4", label="gauges (wall path)")
    ax.plot(*envelope(t, truth * 1000), lw=0.8, color="tab:orange", label="DEM truth")
    st = run["observables/steps"]
    means = st["wall_lab_mean"][:]
    for a, b, m in zip(st["average_from"][:], st["end"][:], means):
        ax.plot([a, b], [m * 1000, m * 1000], color="tab:red", lw=2.5)
    ax.plot([], [], color="tab:red", lw=2.5, label="step means (averaging windows)")
    ax.set_xlabel("time since the first pour (s)")
    ax.set_ylabel("wall force F_w,z / g (g)")
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Wall force, realization 1")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig1b_trace.png"), dpi=130)
    plt.close(fig)

    # Fig. 1c: normalised wall force against h/d.
    hd = [float(r["h_over_d"]) for r in summary]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(hd, [float(r["wall_force_norm_mean"]) for r in summary],
                yerr=[float(r["wall_force_norm_sd"]) for r in summary], fmt="o-", capsize=3, label="gauges")
    ax.errorbar(hd, [float(r["dem_wall_force_norm_mean"]) for r in summary],
                yerr=[float(r["dem_wall_force_norm_sd"]) for r in summary], fmt="s--", capsize=3, label="DEM")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("h / d")
    ax.set_ylabel("F_w,z / (M g)")
    ax.set_title("Normalised wall force (%s realization%s)" % (summary[0]["realizations"],
                                                             "" if summary[0]["realizations"] == "1" else "s"))
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig1c_wall_force.png"), dpi=130)
    plt.close(fig)

    # Fig. 6: layer-resolved wall force.
    if "layer_z_force" in st:
        layers = st["layer_z_force"][:]
        dz = float(st["layer_z_force"].attrs["layer_thickness"])
        z = (np.arange(layers.shape[1]) + 0.5) * dz
        fig, ax = plt.subplots(figsize=(6, 4))
        for k, row in enumerate(layers):
            top = float(steps[k]["fill_height_m"]) if k < len(steps) else z[-1]
            keep = z <= top + dz
            ax.plot(row[keep] / 9.81 * 1000, z[keep] / dz, label="step %d" % (k + 1))
        ax.axvline(0, color="0.6", lw=0.8)
        ax.set_xlabel("layer wall z-force / g (g)")
        ax.set_ylabel("z / d")
        ax.set_title("Layer-resolved wall force, realization 1")
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "fig6_layers.png"), dpi=130)
        plt.close(fig)
    print("wrote %s/fig1b_trace.png, fig1c_wall_force.png, fig6_layers.png" % out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
