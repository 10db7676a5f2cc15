#!/usr/bin/python3
"""Each case of a sweep against its reference case, per step, from summary.csv:
the difference of the mean normalised wall force (DEM and gauges), its
standard error sqrt(se_case^2 + se_ref^2), and the ratio, with the direction
the paper reports for the case.

usage: compare_cases.py DIR [REFERENCE_CASE]     (DIR of rig sweep --out; default reference)
"""
import csv
import math
import sys

# The paper's direction for the cases of bench/sweep/trends.yaml (rig.md, findings 3, 6, 7, 10).
PAPER = {
    "rough_P40": ("stronger", "finding 3: rough walls about double the peak"),
    "pour_3.5cm": ("weaker", "finding 6: H = 3.5 cm an order of magnitude weaker"),
    "radial_0.1": ("weaker", "finding 7: a radial velocity of 0.1 m/s strongly weakens it"),
    "restitution_0.5": ("weaker", "finding 10: e = 0.5 weakens it"),
    # bench/sweep/as_built.yaml: the paper finds the experiment's effect weaker than the simulation's (finding 4).
    "lab_60cm": ("?", "the lab's 60 cm fall: twice the kinetic energy at the base"),
    "conical": ("?", "the lab's hopper: an exit velocity and a spreading stream"),
    "hanging": ("?", "the tube moving on its 40 Hz wall mount instead of rigid"),
}


def f(x):
    return float(x) if x not in ("", None) else math.nan


def main(out, ref):
    rows = list(csv.DictReader(open(out + "/summary.csv", newline="")))
    by = {(r["case"], int(r["step"])): r for r in rows}
    cases = []
    for r in rows:
        if r["case"] not in cases:
            cases.append(r["case"])
    print("| case | step | n | DEM wall/Mg case | reference | difference | SE | in SE | gauges difference | SE | in SE | paper |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for c in cases:
        if c == ref:
            continue
        for (cc, step), r in sorted(by.items()):
            if cc != c or (ref, step) not in by:
                continue
            q = by[(ref, step)]
            cells = []
            for k in ("dem_wall_norm", "wall_force_norm"):
                d = f(r[k + "_mean"]) - f(q[k + "_mean"])
                se = math.hypot(f(r[k + "_se"]), f(q[k + "_se"]))
                cells.append((d, se, f(r[k + "_mean"]), f(q[k + "_mean"])))
            (d, se, a, b), (gd, gse, _, _) = cells
            n = "%s/%s" % (r["realizations"], q["realizations"])
            paper = PAPER.get(c, ("", ""))[0]
            print("| %s | %d | %s | %+.4f | %+.4f | %+.4f | %.4f | %+.1f | %+.4f | %.4f | %+.1f | %s |" %
                  (c, step, n, a, b, d, se, d / se if se > 0 else math.nan, gd, gse, gd / gse if gse > 0 else math.nan, paper))


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2] if len(sys.argv) == 3 else "reference")
