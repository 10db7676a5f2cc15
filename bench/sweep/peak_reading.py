#!/usr/bin/python3
"""The peak campaign's reading from its results directory (bench/sweep/peak.sh collect):
per filling step, each case's DEM wall force / M g (mean, SE, sd, n) and Welch's t of
reference - low pour with its degrees of freedom; then each realization's own peak, the two
cases' peaks (mean, SE), their difference with a Welch 95 % interval, and their ratio with a
bootstrap 95 % interval over the realizations.

    bench/sweep/peak_reading.py bench/sweep/results/peak_2026-12-23 [--partial]

--partial also takes the completed steps of jobs under way (partial/pNN_rK_steps.csv); a job
under way gives its peak only over the steps it has, marked "so far".
"""
import argparse
import csv
import glob
import math
import os
import statistics

from scipy import stats


def read_steps(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {int(r["step"]): (float(r["dem_wall_force_kg"]) / float(r["loaded_mass_kg"]), float(r["h_over_d"])) for r in rows}


def runs_of(results, point, partial):
    runs = {}
    for p in sorted(glob.glob(os.path.join(results, "points", point, "r*", "steps.csv"))):
        runs[os.path.basename(os.path.dirname(p))] = (read_steps(p), True)
    if partial:
        for p in sorted(glob.glob(os.path.join(results, "partial", f"{point}_r*_steps.csv"))):
            r = os.path.basename(p).split("_")[1]
            if r not in runs:
                runs[r] = (read_steps(p), False)
    return runs


def mean_sd(v):
    return statistics.mean(v), statistics.stdev(v) if len(v) > 1 else float("nan")


# The difference of means, its standard error and Welch's degrees of freedom
# (this SciPy's ttest_ind does not report the degrees of freedom).
def welch(a, b):
    (ma, sa), (mb, sb) = mean_sd(a), mean_sd(b)
    va, vb = sa * sa / len(a), sb * sb / len(b)
    se = math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va * va / (len(a) - 1) + vb * vb / (len(b) - 1))
    return ma - mb, se, df


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--partial", action="store_true")
    ap.add_argument("--bootstrap", type=int, default=20000)
    a = ap.parse_args()
    with open(os.path.join(a.results, "points.csv")) as f:
        cases = {f"p{int(r['point']):02d}": r["case"] for r in csv.DictReader(f)}
    ref = next(p for p, c in cases.items() if c == "reference")
    low = next(p for p, c in cases.items() if "3.5" in c)
    runs = {p: runs_of(a.results, p, a.partial) for p in (ref, low)}
    steps = sorted({s for p in runs for r in runs[p].values() for s in r[0]})
    print("| step | h/d | reference: mean (SE; sd, n) | 3.5 cm pour: mean (SE; sd, n) | Welch t (df) |")
    print("|---:|---:|---:|---:|---:|")
    for s in steps:
        v = {p: [r[0][s][0] for r in runs[p].values() if s in r[0]] for p in (ref, low)}
        hd = [r[0][s][1] for r in runs[ref].values() if s in r[0]]
        cells = []
        for p in (ref, low):
            m, sd = mean_sd(v[p])
            cells.append(f"{m:+.4f} ({sd / math.sqrt(len(v[p])):.4f}; {sd:.4f}, {len(v[p])})")
        t = ""
        if len(v[ref]) > 1 and len(v[low]) > 1:
            d, se, df = welch(v[ref], v[low])
            t = f"{d / se:+.2f} ({df:.1f})"
        print(f"| {s} | {sum(hd) / len(hd):.1f} | {cells[0]} | {cells[1]} | {t} |")
    peaks = {}
    for p in (ref, low):
        peaks[p] = []
        for name, (st, done) in sorted(runs[p].items()):
            k = max(st, key=lambda s: st[s][0])
            peaks[p].append(st[k][0])
            print(f"{cases[p]} {name}: peak {st[k][0]:+.4f} at step {k} (h/d {st[k][1]:.1f})" + ("" if done else f", so far (steps 1-{max(st)})"))
    (mr, sr), (ml, sl) = mean_sd(peaks[ref]), mean_sd(peaks[low])
    print(f"peaks: reference {mr:+.4f} (SE {sr / math.sqrt(len(peaks[ref])):.4f}, n {len(peaks[ref])}), "
          f"3.5 cm pour {ml:+.4f} (SE {sl / math.sqrt(len(peaks[low])):.4f}, n {len(peaks[low])})")
    d, se, df = welch(peaks[ref], peaks[low])
    q = stats.t.ppf(0.975, df)
    print(f"difference {d:+.4f} +- {se:.4f}, Welch df {df:.1f}, 95 % interval {d - q * se:+.3f} to {d + q * se:+.3f}")
    # The realizations of each case resampled apart (percentile interval).
    boot = stats.bootstrap((peaks[ref], peaks[low]), lambda r, l: statistics.mean(r) / statistics.mean(l), vectorized=False,
                           n_resamples=a.bootstrap, method="percentile", random_state=1)
    lo, hi = boot.confidence_interval
    print(f"ratio {mr / ml:.2f}, bootstrap 95 % interval {lo:.2f} to {hi:.2f} ({a.bootstrap} resamples of the realizations; "
          f"with {len(peaks[ref])} and {len(peaks[low])} realizations it cannot be wider than their range)")


if __name__ == "__main__":
    main()
