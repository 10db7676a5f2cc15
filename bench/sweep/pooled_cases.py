#!/usr/bin/python3
"""Cases of one or more campaigns against one reference, with the seed scatter
pooled over every case (all of them share the flow's chaos, so one spread with
more degrees of freedom is firmer than each case's own 2-seed spread): per step,
a one-way ANOVA over all cases and each case minus the reference in pooled
standard errors with Student's p. Cases of later directories whose axis value
is `reference` are dropped (the same jobs as the first directory's).

usage: pooled_cases.py DIR [DIR...]      (needs scipy: /usr/bin/python3)
"""
import csv
import glob
import math
import os
import sys

from scipy import stats


def cases(d, first):
    names = {r["point"]: r[list(r)[1]] for r in csv.DictReader(open(os.path.join(d, "points.csv")))}
    out = {}
    for f in sorted(glob.glob(os.path.join(d, "points", "p*", "r*", "steps.csv"))):
        name = names[str(int(f.split(os.sep)[-3][1:]))]
        if name == "reference" and not first:
            continue
        for r in csv.DictReader(open(f)):
            out.setdefault(name, {}).setdefault(int(r["step"]), []).append(
                float(r["dem_wall_force_kg"]) / float(r["loaded_mass_kg"]))
    return out


def main(dirs):
    groups = {}
    for i, d in enumerate(dirs):
        groups.update(cases(d, i == 0))
    steps = sorted(set.intersection(*(set(g) for g in groups.values())))
    print("case,step,n,mean,difference,pooled_se,t,dof,p,anova_p")
    for s in steps:
        values = [groups[c][s] for c in groups]
        ss = sum(sum((x - sum(v) / len(v)) ** 2 for x in v) for v in values)
        dof = sum(len(v) - 1 for v in values)
        sd = math.sqrt(ss / dof)
        anova = stats.f_oneway(*values).pvalue
        ref = groups["reference"][s]
        for c in groups:
            v = groups[c][s]
            diff = sum(v) / len(v) - sum(ref) / len(ref)
            se = sd * math.sqrt(1 / len(v) + 1 / len(ref))
            t = diff / se
            p = 2 * stats.t.sf(abs(t), dof)
            print(f"{c},{s},{len(v)},{sum(v) / len(v):+.4f},{diff:+.4f},{se:.4f},{t:+.2f},{dof},{p:.3f},{anova:.3f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
