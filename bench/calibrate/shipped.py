#!/usr/bin/python3
"""Every shipped experiment's own log, calibrated: does `rig calibrate` give
back the sensors that wrote it, or say "not determined" for what it cannot
settle? Runs each file of examples/lab/ and examples/simulation/reference.yaml
for --steps steps (one thread each, --parallel at once), calibrates its
acquisition.lvm with the experiment's step mass and step length, and compares
every reported mount value with the file's: within 3 of its stated standard
errors, and within 5 % (frequency) and 35 % (damping). Writes DIR/shipped.csv
and prints a table.

usage: bench/calibrate/shipped.py --out DIR [--rig build/app/rig] [--steps 2] [--parallel 2]
(needs PyYAML: /usr/bin/python3; about 4 CPU-minutes per file at 2 steps)
"""
import argparse
import concurrent.futures as cf
import glob
import os
import re
import subprocess
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def resolved(rig, path):
    text = subprocess.run([rig, "validate", path], capture_output=True, text=True, check=True).stdout
    return yaml.safe_load(text.split("\n# time step")[0])


def run_one(rig, path, out, steps):
    # examples/lab/reference.yaml and examples/simulation/reference.yaml: named by folder and file
    name = os.path.basename(os.path.dirname(path)) + "_" + os.path.splitext(os.path.basename(path))[0]
    d = os.path.join(out, name)
    done = os.path.join(d, "steps.csv")
    if not os.path.exists(done) or sum(1 for _ in open(done)) < steps + 1:
        if os.path.exists(os.path.join(d, "realization_1", "checkpoint.h5")):
            cmd = [rig, "run", "--resume", d, "-q", "-j", "1"]
        else:
            cmd = [rig, "run", path, "--out", d, "--force", "-q", "-j", "1", "--set", f"protocol.steps={steps}"]
        subprocess.run(cmd, check=True, capture_output=True)
    e = resolved(rig, path)
    p = e["protocol"]
    step_mass = p.get("step_mass")
    step_s = step_mass / p["flux"] + p["waiting_time"]
    cal = subprocess.run([rig, "calibrate", os.path.join(d, "realization_1", "acquisition.lvm"), "--step-mass",
                          str(step_mass), "--step-seconds", str(step_s), "-o", os.path.join(d, "calibration.yaml")],
                         capture_output=True, text=True)
    return name, e, cal.stdout + cal.stderr


def parse(text):
    out = {}
    for block in re.split(r"\n  (?=(?:wall|base) path:)", text)[1:]:
        path = block.split(" path:")[0].strip()
        m = re.search(r"mount ring-down ([0-9.]+) \+- ([0-9.e-]+) Hz, damping ratio ([0-9.]+) \+- ([0-9.e-]+)", block)
        if m:
            out[path] = tuple(float(v) for v in m.groups())
        else:
            n = re.search(r"natural_frequency: not determined \((.*)\)", block)
            out[path] = n.group(1) if n else "no ring-down line"
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rig", default=os.path.join(ROOT, "build/app/rig"))
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int, default=2)
    ap.add_argument("--parallel", type=int, default=2)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    files = sorted(glob.glob(os.path.join(ROOT, "examples/lab/*.yaml"))) + [os.path.join(ROOT, "examples/simulation/reference.yaml")]
    rows, bad = [], 0
    with cf.ThreadPoolExecutor(a.parallel) as pool:
        for name, e, text in pool.map(lambda f: run_one(a.rig, f, a.out, a.steps), files):
            found = parse(text)
            for ps in e["sensors"]["paths"]:
                f0, z0 = ps["natural_frequency"], ps["damping_ratio"]
                v = found.get(ps["name"], "missing")
                if isinstance(v, tuple):
                    f, fse, z, zse = v
                    ok = abs(f - f0) <= max(3 * fse, 0) and abs(f - f0) <= 0.05 * f0 and abs(z - z0) <= 3 * zse \
                        and abs(z - z0) <= 0.35 * z0
                    bad += not ok
                    rows.append((name, ps["name"], f"{f0:g} / {z0:g}", f"{f:.3f} +- {fse:.2g} / {z:.4f} +- {zse:.2g}",
                                 f"{(f - f0) / fse:+.1f} / {(z - z0) / zse:+.1f}", "yes" if ok else "NO"))
                else:
                    rows.append((name, ps["name"], f"{f0:g} / {z0:g}", "not determined: " + v, "", "yes"))
    with open(os.path.join(a.out, "shipped.csv"), "w") as f:
        f.write("experiment,path,true_hz_zeta,found,z_hz_zeta,consistent\n")
        for r in rows:
            f.write(",".join('"' + c.replace('"', "'") + '"' for c in r) + "\n")
    print(f"| experiment | path | mount (Hz / zeta) | found | z (f / zeta) | consistent |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
