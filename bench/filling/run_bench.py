#!/usr/bin/python3
"""Run time against error for the shortcuts, on the paper's reference case.

Runs `rig run examples/simulation/reference.yaml` with every shortcut off (brute force, two
seeds: the second seed's difference is the natural scale of "noise"), with each
shortcut alone, with all of them, and with swept time steps and thresholds. For
each setting it prints wall time, speed-up and the error of every step's mean
DEM wall and base force (normalised by the loaded weight) against the brute-force
run, and writes the table as CSV and the error-versus-run-time plot as PNG.

  bench/filling/run_bench.py [--steps 4] [--waiting 5] [--averaging 2]
                             [--parallel 2] [--only NAME,NAME] [--out DIR] [--resume]

Each run is single-threaded; --parallel runs that many at once (one per core),
so all variants share the machine alike. The full-length windows (60 s) are
affordable only with the fast-forward; the brute-force reference is
integrated over the given waiting time, and the fast-forward's error over a
full window is what its check mode reports (variant `ff_check`).

A table of several hours can be run in pieces: with --resume a variant whose
directory holds all its steps is taken as it is, and one that was stopped is
continued from its last checkpoint (`rig run --resume`, checkpoints every
300 s of run time). Run time is then the sum of the steps' run times in
steps.csv (DEM, rig and sensor models, without the files written after each
step), which leaves out the work lost after the last checkpoint.
"""
import argparse
import concurrent.futures as cf
import csv
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
# RIG=path/to/rig runs another build (e.g. a copy, while the tree is rebuilt).
RIG = os.environ.get("RIG", os.path.join(ROOT, "build", "app", "rig"))
EXPERIMENT = os.path.join(ROOT, "examples", "reference.yaml")

OFF = ["shortcuts.quiet_fast_forward=false", "shortcuts.sleeping=false", "shortcuts.ballistic=false",
       "shortcuts.adaptive_timestep=false"]


def only(*on):
    """Every shortcut off except those named."""
    return [s for s in OFF if not any(s.startswith("shortcuts." + o + "=") for o in on)]


VARIANTS = [
    # name, --set overrides, seed
    ("brute", OFF, 1),
    ("brute_seed2", OFF, 2),
    ("all", [], 1),
    ("fast_forward", only("quiet_fast_forward"), 1),
    ("sleeping", only("sleeping"), 1),
    ("ballistic", only("ballistic"), 1),
    ("adaptive_dt", only("adaptive_timestep"), 1),
    ("all_cap_2e-6", ["shortcuts.max_timestep=2e-6"], 1),  # the adaptive step above the Rayleigh cap
    ("ff_check", ["shortcuts.check_fast_forward=true"], 1),
    ("all_quiet_loose", ["shortcuts.quiet_speed=0.02", "shortcuts.quiet_force_change=0.005"], 1),
    ("all_sleep_loose", ["shortcuts.sleep_speed=0.005", "shortcuts.sleep_acceleration=0.2"], 1),
    ("brute_dt_2.5e-7", OFF + ["numerics.timestep=2.5e-7"], 1),
    ("brute_dt_1e-6", OFF + ["numerics.timestep=1e-6"], 1),
]


def steps_rows(out):
    try:
        with open(os.path.join(out, "steps.csv")) as f:
            return list(csv.DictReader(f))
    except FileNotFoundError:
        return []


def run(name, sets, seed, args):
    out = os.path.join(args.out, name)
    rows = steps_rows(out)
    if args.resume and len(rows) >= args.steps:
        return finished(name, out, None, float("nan"))
    if args.resume and os.path.exists(os.path.join(out, "experiment.yaml")):
        cmd = ["/usr/bin/time", "-v", RIG, "run", "--resume", out, "-j", "1", "--quiet", "--checkpoint-every", "300"]
    else:
        cmd = ["/usr/bin/time", "-v", RIG, "run", EXPERIMENT, "--out", out, "--force", "-j", "1", "--quiet",
               "--checkpoint-every", "300",
               "--set", "protocol.steps=%d" % args.steps, "--set", "protocol.waiting_time=%g" % args.waiting,
               "--set", "protocol.averaging_window=%g" % args.averaging, "--set", "seed=%d" % seed]
        for s in sets:
            cmd += ["--set", s]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (name, p.returncode, p.stderr[-2000:]))
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    return finished(name, out, wall, int(rss.group(1)) / 1024 if rss else float("nan"))


def finished(name, out, wall, rss_mb):
    rows = steps_rows(out)
    step_s = sum(float(r["wall_seconds"]) for r in rows)
    return {"name": name, "wall_s": wall if wall is not None else step_s, "step_s": step_s, "rss_mb": rss_mb,
            "rows": rows}


def norm(row, key):
    return float(row[key]) / float(row["loaded_mass_kg"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=4)
    ap.add_argument("--waiting", type=float, default=5.0)
    ap.add_argument("--averaging", type=float, default=2.0)
    ap.add_argument("--parallel", type=int, default=2)
    ap.add_argument("--only", default="", help="comma-separated variant names (brute is always run)")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench_filling"))
    ap.add_argument("--plot-only", action="store_true", help="redraw the plot from DIR/time_vs_error.csv")
    ap.add_argument("--resume", action="store_true",
                    help="take finished variants from DIR as they are and continue stopped ones from their checkpoints")
    args = ap.parse_args()
    if args.plot_only:
        with open(os.path.join(args.out, "time_vs_error.csv")) as f:
            table = [dict(r, wall_s=float(r["wall_s"]), step_s=float(r.get("step_s") or r["wall_s"]),
                          max_wall_err=float(r["max_wall_err"])) for r in csv.DictReader(f)]
        plot(table, args.out)
        return
    if not os.access(RIG, os.X_OK):
        sys.exit("build first: scripts/setup")
    os.makedirs(args.out, exist_ok=True)
    wanted = set(args.only.split(",")) | {"brute"} if args.only else None
    variants = [v for v in VARIANTS if wanted is None or v[0] in wanted]
    if args.only:  # in the order given, so the first ones start first
        order = ["brute"] + args.only.split(",")
        variants.sort(key=lambda v: order.index(v[0]))
    results = {}
    with cf.ThreadPoolExecutor(max_workers=args.parallel) as ex:
        futures = {ex.submit(run, n, s, seed, args): n for n, s, seed in variants}
        for fu in cf.as_completed(futures):
            r = fu.result()
            results[r["name"]] = r
            print("  finished %-18s %8.1f s (steps %.1f s)" % (r["name"], r["wall_s"], r["step_s"]), flush=True)
    ref = results["brute"]
    table = []
    for name, _, _ in variants:
        r = results[name]
        n = min(len(r["rows"]), len(ref["rows"]))
        ew = [abs(norm(r["rows"][k], "dem_wall_force_kg") - norm(ref["rows"][k], "dem_wall_force_kg")) for k in range(n)]
        eb = [abs(norm(r["rows"][k], "dem_base_force_kg") - norm(ref["rows"][k], "dem_base_force_kg")) for k in range(n)]
        check = [abs(float(x["check_wall_norm"])) for x in r["rows"]] if name == "ff_check" else []
        table.append({
            "variant": name, "wall_s": round(r["wall_s"], 1), "step_s": round(r["step_s"], 1), "speedup": round(ref["step_s"] / r["step_s"], 2),
            "per_step_s": " ".join("%.0f" % float(x["wall_seconds"]) for x in r["rows"]),
            "max_wall_err": max(ew), "rms_wall_err": (sum(e * e for e in ew) / n) ** 0.5, "max_base_err": max(eb),
            "peak_rss_mb": round(r["rss_mb"], 1),
            "wall_norm_per_step": " ".join("%+.4f" % norm(x, "dem_wall_force_kg") for x in r["rows"]),
            "check_frozen_minus_integrated": " ".join("%.2e" % c for c in check),
        })
    path = os.path.join(args.out, "time_vs_error.csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        w.writeheader()
        w.writerows(table)
    print("\nreference case, %d steps, %g s waiting (mean of the last %g s), 1 thread per run, %d runs at once"
          % (args.steps, args.waiting, args.averaging, args.parallel))
    print("%-18s %9s %9s %8s %13s %13s %13s %8s  %s" % ("variant", "wall s", "steps s", "speedup", "max |dW|/Mg", "rms |dW|/Mg",
                                                    "max |dB|/Mg", "RSS MB", "wall force / Mg per step"))
    for t in table:
        print("%-18s %9.1f %9.1f %8.2f %13.4f %13.4f %13.4f %8.1f  %s" % (t["variant"], t["wall_s"], t["step_s"], t["speedup"], t["max_wall_err"],
                                                                  t["rms_wall_err"], t["max_base_err"], t["peak_rss_mb"],
                                                                  t["wall_norm_per_step"]))
    print("wrote", path)
    plot(table, args.out)


def plot(table, out):
    ref_s = next(t["step_s"] for t in table if t["variant"] == "brute")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        noise = next((t["max_wall_err"] for t in table if t["variant"] == "brute_seed2"), None)
        for t in table:
            if t["variant"] == "brute":
                continue
            ax.scatter(t["step_s"], max(t["max_wall_err"], 1e-6), label=t["variant"])
        ax.axvline(ref_s, color="k", ls=":", label="brute force run time")
        if noise:
            ax.axhline(noise, color="grey", ls="--", label="seed-to-seed difference")
        ax.axhline(0.005, color="r", ls="-.", label="target 0.005")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("run time of the steps (s)")
        ax.set_ylabel("max |wall force error| / (M g)")
        ax.set_title("Shortcuts: run time against error (reference case)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "time_vs_error.png"), dpi=120)
        print("wrote", os.path.join(out, "time_vs_error.png"))
    except ImportError:
        print("matplotlib missing: no plot (scripts/setup installs it)")


if __name__ == "__main__":
    main()
