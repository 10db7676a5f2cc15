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
import matplotlib.ticker  # noqa: E402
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


SIGN = "F_w,z: the grains' force on the wall, positive upward"


def sign_note(fig):
    """The sign convention, under the axes."""
    fig.text(0.99, 0.01, SIGN, ha="right", va="bottom", fontsize=7, color="0.3")
    fig.tight_layout(rect=(0, 0.04, 1, 1))


def legend(ax, **kw):
    """A legend only when something is labelled (matplotlib warns otherwise)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def main(out):
    summary = read_csv(os.path.join(out, "summary.csv"))
    steps = read_csv(os.path.join(out, "steps.csv"))
    run = h5py.File(os.path.join(out, "realization_1", "run.h5"), "r")
    rate = float(run["parameters"].attrs["sample_rate"])
    pre = float(run["parameters"].attrs["pre_record"])

    # Fig. 1b: the lab's wall and base traces with the step means.
    st = run["observables/steps"]
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax, path, name in ((axes[0], "wall", "wall force F_w,z / g (kg)"), (axes[1], "base", "base force / g (kg)")):
        lab = run["observables/%s/lab/value" % path][:]
        truth = run["observables/%s/truth/value" % path][:] / 9.81
        t = np.arange(len(lab)) / rate - pre
        ax.plot(*envelope(t, lab), lw=0.5, color="0.4", label="gauges (%s path)" % path)
        ax.plot(*envelope(t, truth), lw=0.8, color="tab:orange", label="DEM truth")
        means = st["%s_lab_mean" % path][:]
        for a, b, m in zip(st["average_from"][:], st["end"][:], means):
            ax.plot([a, b], [m, m], color="tab:red", lw=2.5)
        ax.plot([], [], color="tab:red", lw=2.5, label="step means (averaging windows)")
        # The scale of the gauges' trace and the step means: the DEM's impact
        # peaks (tens of grams) would squash the means (tenths of a gram).
        lo = min(np.percentile(lab, 0.5), means.min()) if len(lab) else -1e-3
        hi = max(np.percentile(lab, 99.5), means.max()) if len(lab) else 1e-3
        pad = 0.15 * max(hi - lo, 1e-6)
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_ylabel(name)
        legend(ax, loc="best", fontsize=8)
    axes[1].set_xlabel("time since the first pour (s)")
    axes[0].set_title("Wall and base force, realization 1 (DEM impact peaks off scale)")
    fig.tight_layout()
    sign_note(fig)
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
    legend(ax, fontsize=8)
    sign_note(fig)
    fig.savefig(os.path.join(out, "fig1c_wall_force.png"), dpi=130)
    plt.close(fig)

    # Fig. 6: layer-resolved wall force.
    if "layer_z_force" in st:
        layers = st["layer_z_force"][:]
        dz = float(st["layer_z_force"].attrs["layer_thickness"])
        z = (np.arange(layers.shape[1]) + 0.5) * dz
        # The grain diameter: fill height over h/d.
        d = float(steps[0]["fill_height_m"]) / float(steps[0]["h_over_d"]) if steps and float(steps[0]["h_over_d"]) > 0 else dz
        fig, ax = plt.subplots(figsize=(6, 4))
        for k, row in enumerate(layers):
            top = float(steps[k]["fill_height_m"]) if k < len(steps) else z[-1]
            keep = z <= top + dz
            hd = float(steps[k]["h_over_d"]) if k < len(steps) else float("nan")
            ax.plot(1e3 * row[keep] / 9.81, z[keep] / d, marker="o", ms=3, label="step %d (h/d %.1f)" % (k + 1, hd))
        ax.axvline(0, color="0.6", lw=0.8)
        # Grams and a few ticks: kilograms' long decimals ran into each other.
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(6))
        ax.set_xlabel("layer wall force F_w,z / g (g)")
        ax.set_ylabel("z / d")
        ax.set_title("Layer-resolved wall force, realization 1")
        legend(ax, fontsize=7, ncol=2)
        sign_note(fig)
        fig.savefig(os.path.join(out, "fig6_layers.png"), dpi=130)
        plt.close(fig)
    print("wrote %s/fig1b_trace.png, fig1c_wall_force.png, fig6_layers.png" % out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
