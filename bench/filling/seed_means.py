#!/usr/bin/python3
"""Is a variant biased? Several seeds of it against recorded brute-force seeds.

    bench/filling/seed_means.py --seeds 1,2,3 --steps 2 --out DIR [--set KEY=VALUE ...]
        [--against FILE,FILE,...] [--waiting 3] [--averaging 1] [--parallel 2]

Runs `rig run examples/simulation/reference.yaml` once per seed (one thread each,
--parallel at once, resuming a stopped run from its checkpoint), then, per
step, compares the mean DEM wall force / M g of those seeds with the mean of
the recorded realizations in --against (one steps.csv per realization;
default: the brute-force seeds 1, 2 and 3 of bench/filling/results, 3 s
windows, mean of the last 1 s). The difference of the means is given in units
of its standard error, sqrt(s_a^2 / n_a + s_b^2 / n_b); a variant counts as
unbiased when that is within 2 at every step. Writes DIR/seed_means.csv.

The flow is chaotic: a variant's realization differs from brute force's with
the same seed by as much as two seeds differ, so only means over seeds compare.
"""
import argparse
import concurrent.futures as cf
import csv
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
RIG = os.environ.get("RIG", os.path.join(ROOT, "build", "app", "rig"))
EXPERIMENT = os.path.join(ROOT, "examples", "simulation", "reference.yaml")
RESULTS = os.path.join(HERE, "results")
BRUTE = [os.path.join(RESULTS, f) for f in
         ("4step_3s_brute_seed1_steps.csv", "4step_3s_brute_seed2_steps.csv", "3step_3s_brute_seed3_steps.csv")]


def rows(path):
    try:
        with open(path) as f:
            return list(csv.DictReader(f))
    except FileNotFoundError:
        return []


def wall_norm(path):
    """Step number -> DEM wall force / M g, and step -> run time (s), of one steps.csv."""
    w, t = {}, {}
    for r in rows(path):
        s = int(r["step"])
        w[s] = float(r["dem_wall_force_kg"]) / float(r["loaded_mass_kg"])
        t[s] = float(r["wall_seconds"])
    return w, t


def run_seed(seed, args):
    out = os.path.join(args.out, "seed%d" % seed)
    if len(rows(os.path.join(out, "steps.csv"))) >= args.steps:
        return seed
    if os.path.exists(os.path.join(out, "experiment.yaml")):
        cmd = [RIG, "run", "--resume", out, "-j", "1", "--quiet", "--checkpoint-every", "300"]
    else:
        cmd = [RIG, "run", EXPERIMENT, "--out", out, "--force", "-j", "1", "--quiet", "--checkpoint-every", "300",
               "--set", "protocol.steps=%d" % args.steps, "--set", "protocol.waiting_time=%g" % args.waiting,
               "--set", "protocol.averaging_window=%g" % args.averaging, "--set", "seed=%d" % seed]
        for s in args.set:
            cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("seed %d failed (%d): %s" % (seed, p.returncode, p.stderr[-2000:]))
    return seed


def mean_sd(v):
    m = sum(v) / len(v)
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
    return m, sd


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--steps", type=int, default=2)
    ap.add_argument("--waiting", type=float, default=3.0)
    ap.add_argument("--averaging", type=float, default=1.0)
    ap.add_argument("--parallel", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], help="an override for every seed (repeatable)")
    ap.add_argument("--against", default=",".join(BRUTE), help="comma-separated steps.csv files")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    os.makedirs(args.out, exist_ok=True)
    with cf.ThreadPoolExecutor(max_workers=args.parallel) as pool:
        for done in pool.map(lambda s: run_seed(s, args), seeds):
            print("seed %d done" % done, flush=True)

    ours = [wall_norm(os.path.join(args.out, "seed%d" % s, "steps.csv")) for s in seeds]
    theirs = [wall_norm(f)[0] for f in args.against.split(",")]
    table = []
    print("step  variant mean (sd, n)          reference mean (sd, n)        difference  in SE  run time (median s)")
    for step in range(1, args.steps + 1):
        a = [w[step] for w, _ in ours if step in w]
        b = [w[step] for w in theirs if step in w]
        secs = sorted(t[step] for _, t in ours if step in t)
        if len(a) < 2 or len(b) < 2:
            print("step %d: fewer than two realizations on a side" % step)
            continue
        ma, sa = mean_sd(a)
        mb, sb = mean_sd(b)
        se = math.sqrt(sa * sa / len(a) + sb * sb / len(b))
        z = (ma - mb) / se if se > 0 else float("inf")
        med = secs[len(secs) // 2] if len(secs) % 2 else 0.5 * (secs[len(secs) // 2 - 1] + secs[len(secs) // 2])
        print("%4d  %+.4f (%.4f, %d)          %+.4f (%.4f, %d)          %+.4f     %+.2f   %.0f"
              % (step, ma, sa, len(a), mb, sb, len(b), ma - mb, z, med))
        table.append({"step": step, "variant_mean": ma, "variant_sd": sa, "variant_n": len(a), "reference_mean": mb,
                      "reference_sd": sb, "reference_n": len(b), "difference": ma - mb, "standard_errors": z,
                      "variant_values": " ".join("%+.4f" % x for x in a),
                      "reference_values": " ".join("%+.4f" % x for x in b), "median_step_seconds": med})
    with open(os.path.join(args.out, "seed_means.csv"), "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(table[0].keys()) if table else ["step"])
        wr.writeheader()
        wr.writerows(table)
    unbiased = all(abs(r["standard_errors"]) <= 2 for r in table)
    print("unbiased (within 2 SE at every step):", "yes" if unbiased else "no")
    return 0


if __name__ == "__main__":
    sys.exit(main())
