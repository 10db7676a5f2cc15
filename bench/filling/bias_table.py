#!/usr/bin/python3
"""The table of bias_by_shortcut.sh: per variant and step, the DEM wall force / M g of each
seed, mean, sd, n, and the difference from brute force in units of its standard error, with
Welch's degrees of freedom and two-sided p.

    bench/filling/bias_table.py DIR [--brute FILE,FILE,...] [--csv OUT]

Brute force: the recorded seeds at the same skin (results/1step_3s_brute_skin0.4_seed*_steps.csv)
and any DIR/brute/seed*/steps.csv. A variant is DIR/NAME/seed*/steps.csv.
"""
import argparse
import csv
import glob
import math
import os

from scipy import stats

HERE = os.path.dirname(os.path.abspath(__file__))
BRUTE = sorted(glob.glob(os.path.join(HERE, "results", "1step_3s_brute_skin0.4_seed*_steps.csv")))


def walls(path):
    with open(path) as f:
        return {int(r["step"]): float(r["dem_wall_force_kg"]) / float(r["loaded_mass_kg"]) for r in csv.DictReader(f)}


def mean_sd(v):
    m = sum(v) / len(v)
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--brute", default=",".join(BRUTE))
    ap.add_argument("--csv")
    a = ap.parse_args()
    brute = [walls(f) for f in a.brute.split(",") if f]
    brute += [walls(f) for f in sorted(glob.glob(os.path.join(a.dir, "brute", "seed*", "steps.csv")))]
    variants = sorted(d for d in os.listdir(a.dir) if os.path.isdir(os.path.join(a.dir, d)) and d != "brute")
    rows = []
    print("| variant | step | seeds | mean (sd, n) | brute force mean (sd, n) | difference | SE | t | Welch df | p |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    for v in variants:
        runs = [walls(f) for f in sorted(glob.glob(os.path.join(a.dir, v, "seed*", "steps.csv")))]
        steps = sorted({s for r in runs for s in r})
        for s in steps:
            x = [r[s] for r in runs if s in r]
            y = [r[s] for r in brute if s in r]
            if len(x) < 2 or len(y) < 2:
                continue
            mx, sx = mean_sd(x)
            my, sy = mean_sd(y)
            vx, vy = sx * sx / len(x), sy * sy / len(y)
            se = math.sqrt(vx + vy)
            df = (vx + vy) ** 2 / (vx * vx / (len(x) - 1) + vy * vy / (len(y) - 1))
            t = (mx - my) / se
            p = 2 * stats.t.sf(abs(t), df)
            print(f"| {v} | {s} | {' '.join(f'{w:+.4f}' for w in x)} | {mx:+.4f} ({sx:.4f}, {len(x)}) | "
                  f"{my:+.4f} ({sy:.4f}, {len(y)}) | {mx - my:+.4f} | {se:.4f} | {t:+.2f} | {df:.1f} | {p:.3f} |")
            rows.append({"variant": v, "step": s, "values": " ".join(f"{w:+.4f}" for w in x), "mean": mx, "sd": sx,
                         "n": len(x), "brute_mean": my, "brute_sd": sy, "brute_n": len(y), "difference": mx - my,
                         "se": se, "t": t, "welch_df": df, "p": p})
    if a.csv and rows:
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
