#!/usr/bin/env python3
"""How fast a filling step runs on a deep bed (the late steps of a 10-step run).

    bench/filling/deep_bed_rate.py --out DIR [--mass 0.35] [--lead 420] [--seconds 60] [--pairs 2]

The reference experiment's steps 5 to 10 hold most of its grain-seconds, but
reaching step 8 the honest way takes hours. This script builds a bed of the
same size quickly and then pours one reference step onto it:

1. One step of MASS kg (0.35 kg: 4178 grains, the bed before step 8) at
   0.08 kg/s from a wide release (0.022 m), 2 threads. The bed's history is
   not the reference's, so its wall force means nothing; its size and packing
   are what the rate depends on.
2. The finished run is turned into a 2-step run whose step 2 is a reference
   step (0.05 kg at 0.01 kg/s from the outlet). Step 1's period is kept (the
   waiting time is shortened to match), the checkpoint's experiment text and
   its per-step acquisition arrays get the second step, and the record files
   (removed at the end of a complete run) are put back as zeros. This is a
   benchmark's shortcut, not something `rig run --resume` offers.
3. The run resumes on 2 threads for LEAD seconds of run time, into step 2's
   pour, and stops with a checkpoint (DIR/deep_mid).
4. `resume_rate.sh` then measures 2 and 1 threads alternately, PAIRS times,
   for SECONDS each, and prints run time per grain-second.

Takes about 25 minutes with the defaults. Needs python3 with h5py and numpy.
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BUILD_FLUX, BUILD_RELEASE, BUILD_WAIT = 0.08, 0.022, 2.5


def run(cmd, timeout=None):
    """Runs cmd; with a timeout, stops it with SIGTERM (rig writes a checkpoint)."""
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGTERM)
        _, err = p.communicate()
        if p.returncode not in (0, 130):
            sys.exit("deep_bed_rate: %s stopped with %d: %s" % (cmd[0], p.returncode, err[-1500:]))
        return
    if p.returncode != 0:
        sys.exit("deep_bed_rate: %s failed (%d): %s" % (" ".join(cmd), p.returncode, err[-1500:]))


def probe(d):
    """Simulated time, DEM steps and grains in a run's checkpoint."""
    with h5py.File(os.path.join(d, "realization_1", "checkpoint.h5"), "r") as f:
        return (float(f["state/dem/scalars"][()][4]), int(f["state/dem/steps"][()][0]),
                len(f["state/dem/grains/x"][()]))


def resolved_text(rig, yaml_path, work):
    """The experiment as `rig run` resolves it (with its derived comments)."""
    out = os.path.join(work, "resolve")
    shutil.rmtree(out, ignore_errors=True)
    run([rig, "run", yaml_path, "--out", out, "-q", "-j", "1"], timeout=3)
    with open(os.path.join(out, "experiment.yaml")) as f:
        text = f.read()
    shutil.rmtree(out, ignore_errors=True)
    return text


def extend(rig, bed, mass, work):
    """The finished 1-step bed run becomes a 2-step run whose step 2 is a reference step."""
    period = mass / BUILD_FLUX + BUILD_WAIT
    wait = period - 0.05 / 0.01  # step 1 keeps its period
    if wait < 0.5:  # the averaging window
        sys.exit("deep_bed_rate: --mass %g is too small for this recipe (use 0.24 kg or more)" % mass)
    y = os.path.join(bed, "experiment.yaml")
    with open(y) as f:
        t = f.read()
    subs = [(r"release_radius: %g" % BUILD_RELEASE, "release_radius: 0"),
            (r"(?m)^  steps: 1$", "  steps: 2"),
            (r"(?m)^  step_mass: .*$", "  step_mass: 0.05"),
            (r"(?m)^  flux: .*$", "  flux: 0.01"),
            (r"(?m)^  waiting_time: .*$", "  waiting_time: %.10g" % wait)]
    for pat, rep in subs:
        t, n = re.subn(pat, rep, t)
        if n != 1:
            sys.exit("deep_bed_rate: %s: no single match for %r" % (y, pat))
    with open(y, "w") as f:
        f.write(t)
    text = resolved_text(rig, y, work)
    with open(y, "w") as f:
        f.write(text)
    real = os.path.join(bed, "realization_1")
    with h5py.File(os.path.join(real, "checkpoint.h5"), "r+") as f:
        f.attrs["experiment"] = text
        a = f["state/acquisition"]
        layers = len(a["layer_z"][()]) // len(a["layer_time"][()])

        def append(name, extra):  # a future step's entries, as a 2-step run holds them
            v = a[name][()]
            attrs = dict(a[name].attrs)
            del a[name]
            d = a.create_dataset(name, data=np.concatenate([v, np.array(extra, dtype=v.dtype)]))
            for k, x in attrs.items():
                d.attrs[k] = x

        append("step_end_samples", [-1])
        append("layer_time", [0.0])
        append("layer_z", [0.0] * layers)
        append("layer_normal", [0.0] * layers)
        samples = int(a["step_end_samples"][()][0])
    for path in ("wall", "base"):  # rig/load_path.hpp: three columns (truth, mount, filtered) per sample
        with open(os.path.join(real, ".record_%s.f8" % path), "wb") as f:
            f.write(bytes(samples * 3 * 8))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--rig", default=os.path.join(ROOT, "build", "app", "rig"))
    ap.add_argument("--mass", type=float, default=0.35, help="kg in the bed before the reference step")
    ap.add_argument("--lead", type=float, default=420, help="s of run time into the reference step's pour")
    ap.add_argument("--seconds", type=int, default=60)
    ap.add_argument("--pairs", type=int, default=2)
    args = ap.parse_args()
    rig = os.path.abspath(args.rig)
    os.makedirs(args.out, exist_ok=True)
    bed = os.path.join(args.out, "bed")
    mid = os.path.join(args.out, "deep_mid")
    if not os.path.exists(mid):
        if not os.path.exists(os.path.join(bed, "steps.csv")):
            run([rig, "run", "-j", "2", "-q", "--out", bed, "--force", "--set", "protocol.steps=1",
                 "--set", "protocol.step_mass=%g" % args.mass, "--set", "protocol.flux=%g" % BUILD_FLUX,
                 "--set", "hopper.release_radius=%g" % BUILD_RELEASE, "--set", "protocol.waiting_time=%g" % BUILD_WAIT,
                 "--set", "protocol.averaging_window=0.5"])
        t0, _, n0 = probe(bed)
        print("bed: %d grains, step 1 ends at %.3f s" % (n0, t0), flush=True)
        work = os.path.join(args.out, "work")
        shutil.rmtree(work, ignore_errors=True)
        shutil.copytree(bed, work + "_bed")
        os.makedirs(work)
        extend(rig, work + "_bed", args.mass, work)
        run([rig, "run", "--resume", work + "_bed", "-j", "2", "-q"], timeout=args.lead)
        os.rename(work + "_bed", mid)
        shutil.rmtree(work)
    t, _, n = probe(mid)
    print("into the reference step: t = %.3f s, %d grains (checkpoint %s)" % (t, n, mid), flush=True)
    for _ in range(args.pairs):
        for threads in (2, 1):
            p = subprocess.run([os.path.join(HERE, "resume_rate.sh"), rig, str(threads), str(args.seconds), mid],
                               check=True, capture_output=True, text=True)
            m = re.search(r"simulated ([0-9.]+) s, (\d+) DEM steps, (\d+) grains", p.stdout)
            sim, steps, grains = float(m.group(1)), int(m.group(2)), int(m.group(3))
            print("%d thread(s): %.4f s simulated in %d s, %d DEM steps, %d grains: %.4f s per grain-second, "
                  "%.0f ns per particle-step" % (threads, sim, args.seconds, steps, grains,
                                                 args.seconds / (sim * grains), 1e9 * args.seconds / (steps * grains)),
                  flush=True)


if __name__ == "__main__":
    main()
