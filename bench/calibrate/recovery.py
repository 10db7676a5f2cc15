#!/usr/bin/python3
"""Does `rig calibrate` recover what made a log, within what it claims?
Emulates logs through the project's own chain (the demo's high pour, its
sensors varied: mount frequencies 20-120 Hz, damping 0.01-0.2, mains on and
off, 2-8 pours, quiet pre-records of 0.5-30 s), calibrates each, and reports
per value how often it was determined, and for the mount's frequency and
damping the coverage: the RMS of (found - true) / stated SE (1 for honest
errors; the bar is within 1/1.5 to 1.5) and the share within 1 SE.

usage: bench/calibrate/recovery.py [--rig build/app/rig] [--seeds 2] [--out DIR] [--reuse]
(needs PyYAML: /usr/bin/python3)
"""
import argparse
import itertools
import math
import os
import re
import subprocess
import sys
import tempfile

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# (wall f, wall zeta, base f, base zeta)
MOUNTS = [(40, 0.05, 80, 0.05), (20, 0.01, 120, 0.2), (120, 0.02, 20, 0.1), (60, 0.2, 40, 0.01)]
POURS = [2, 8]
QUIET = [0.5, 30.0]
MAINS = [True, False]


def experiment(rig, mount, pours, quiet, mains, seed):
    text = subprocess.run([rig, "validate", os.path.join(ROOT, "examples/demo/high_pour.yaml")], capture_output=True,
                          text=True, check=True).stdout
    e = yaml.safe_load(text.rsplit("\nok", 1)[0])
    e["protocol"]["steps"] = pours
    e["seed"] = seed
    s = e["sensors"]
    s["pre_record"] = quiet
    s["tare"] = min(0.25, quiet / 2)
    for p, (f, z) in zip(s["paths"], [(mount[0], mount[1]), (mount[2], mount[3])]):
        p["natural_frequency"] = f
        p["damping_ratio"] = z
        p["noise"]["hum_share"] = 0.05 if mains else 0.0
        p["noise"]["white_share"] = 0.8 if mains else 0.85
        if not mains:
            p["noise"]["harmonics"] = 0
    return e


def calibrate(rig, log, pours, step_s):
    out = subprocess.run([rig, "calibrate", log, "--step-mass", "0.024", "--step-seconds", str(step_s), "--out",
                          log + ".yaml"], capture_output=True, text=True)
    return out.stdout + out.stderr, yaml.safe_load(open(log + ".yaml"))


def parse(text):
    """path -> {key: (value, se) or 'not determined'}"""
    found, path = {}, None
    for line in text.splitlines():
        m = re.match(r"\s+(wall|base) path: resolution ([0-9.e+-]+) kg", line)
        if m:
            path = m.group(1)
            found[path] = {"resolution": (float(m.group(2)), None)}
            continue
        if path is None:
            continue
        m = re.search(r"mount ring-down ([0-9.]+) \+- ([0-9.e+-]+) Hz, damping ratio ([0-9.]+) \+- ([0-9.e+-]+) ", line)
        if m:
            found[path]["natural_frequency"] = (float(m.group(1)), float(m.group(2)))
            found[path]["damping_ratio"] = (float(m.group(3)), float(m.group(4)))
        m = re.match(r"\s+(\w+): not determined \((.*)\)", line)
        if m:
            found[path][m.group(1)] = "not determined: " + m.group(2)
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rig", default=os.path.join(ROOT, "build/app/rig"))
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--out", default="")
    ap.add_argument("--reuse", action="store_true", help="calibrate the logs already in --out again (no new runs)")
    a = ap.parse_args()
    work = a.out or tempfile.mkdtemp(prefix="rig_recovery_")
    os.makedirs(work, exist_ok=True)
    z = {"natural_frequency": [], "damping_ratio": []}
    determined = {}
    rows = []
    for mount, pours, quiet, mains in itertools.product(MOUNTS, POURS, QUIET, MAINS):
        for seed in range(1, a.seeds + 1):
            e = experiment(a.rig, mount, pours, quiet, mains, seed)
            name = f"m{MOUNTS.index(mount)}_p{pours}_q{quiet:g}_{'mains' if mains else 'nomains'}_s{seed}"
            d = os.path.join(work, name)
            with open(d + ".yaml", "w") as f:
                yaml.safe_dump(e, f)
            if not (a.reuse and os.path.exists(os.path.join(d, "realization_1", "acquisition.lvm"))):
                subprocess.run([a.rig, "run", d + ".yaml", "-q", "--force", "--out", d], check=True, capture_output=True)
            step_s = e["protocol"]["step_mass"] / e["protocol"]["flux"] + e["protocol"]["waiting_time"]
            text, fragment = calibrate(a.rig, os.path.join(d, "realization_1", "acquisition.lvm"), pours, step_s)
            found = parse(text)
            # The noise values determined: those the fragment carries.
            for p in fragment["sensors"]["paths"]:
                for key, v in (p.get("noise") or {}).items():
                    found[p["name"]][key] = (v, None)
            truth = {"wall": (mount[0], mount[1]), "base": (mount[2], mount[3])}
            for path, vals in found.items():
                for key in ("natural_frequency", "damping_ratio", "white_share", "pink_share", "hum_share", "drift_per_second"):
                    v = vals.get(key)
                    ok = v is not None and not isinstance(v, str)
                    determined.setdefault(key, [0, 0, []])
                    determined[key][0] += ok
                    determined[key][1] += 1
                    true = {"white_share": 0.8 if mains else 0.85, "pink_share": 0.15, "hum_share": 0.05 if mains else 0.0,
                            "drift_per_second": 0.0}.get(key)
                    if ok and true is not None:
                        determined[key][2].append(v[0] - true)
                for key, true in (("natural_frequency", truth[path][0]), ("damping_ratio", truth[path][1])):
                    v = vals.get(key)
                    if v is not None and not isinstance(v, str):
                        z[key].append((v[0] - true) / v[1])
                        rows.append(f"{name},{path},{key},{true},{v[0]},{v[1]},{(v[0] - true) / v[1]:+.2f}")
                    else:
                        rows.append(f"{name},{path},{key},{true},,,{v if v else 'missing'}")
            print(f"{name}: done", file=sys.stderr)
    with open(os.path.join(work, "recovery.csv"), "w") as f:
        f.write("case,path,key,true,found,se,z_or_reason\n" + "\n".join(rows) + "\n")
    print(f"# {len(rows) // 4} logs ({a.seeds} seeds per case), demo scale; per-log table in {work}/recovery.csv")
    print("| value | determined (path logs) | RMS (found - true) / SE | within 1 SE | RMS found - true |")
    print("|---|---:|---:|---:|---:|")
    for key in ("natural_frequency", "damping_ratio", "white_share", "pink_share", "hum_share", "drift_per_second"):
        k, n, err = determined.get(key, [0, 0, []])
        rms_err = f"{math.sqrt(sum(x * x for x in err) / len(err)):.3g}" if err else ""
        if key in z and z[key]:
            rms = math.sqrt(sum(x * x for x in z[key]) / len(z[key]))
            within = sum(abs(x) < 1 for x in z[key]) / len(z[key])
            print(f"| {key} | {k} of {n} | {rms:.2f} | {100 * within:.0f} % | |")
        else:
            print(f"| {key} | {k} of {n} | (no SE stated) | | {rms_err} |")


if __name__ == "__main__":
    main()
