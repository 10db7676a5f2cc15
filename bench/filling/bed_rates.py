#!/usr/bin/python3
"""The cost of a filling step by bed depth: one reference pour onto beds the
reference itself has poured (make_beds.sh), for one or two builds, interleaved.

    bench/filling/bed_rates.py --beds DIR --rig A [--rig B] [--threads 1,2]
                               [--seconds 40] [--repeats 3] [--perf]

For each DIR/bed_after_step_K.h5 (a checkpoint after step K), the same
realization --into seconds into the next pour is made once with the first build
(bed_after_step_K_pour.h5: during the pour the impacts keep the whole bed
awake, which is where a filling step spends its time). Each build and thread
count resumes a copy of that for --seconds of wall time (SIGTERM then makes rig
write its checkpoint), and the two checkpoints give the DEM steps, simulated
time, grains awake, list builds and contacts covered. The printed cost is
nanoseconds of wall time per awake grain-step (grains neither asleep nor in
ballistic flight, averaged over the start and the end), the median of the
repeats; the ratio column is against the first build. The start-up (reading
the checkpoint, the first list build) is inside the wall time: keep --seconds
at 30 or more.

--perf adds, for the first build at one thread, the share of each function in
a `perf record` of one more resume (the time split by pass).

The acquisition's record of the earlier steps is not in the checkpoint (it
lives in files beside it); the copy gets zero-filled files of the size the
checkpoint expects. The gauges of the resumed step are then wrong, its DEM is
not: the rate is what this measures.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np


def probe(path):
    with h5py.File(path, "r") as f:
        d = f["state/dem"]
        state = d["grain_state"][()]
        diag = np.frombuffer(d["diagnostics"][()].tobytes(), dtype=np.int64)
        return {
            "time": float(d["scalars"][()][4]),
            "steps": int(d["steps"][()][0]),
            "grains": int(len(state)),
            "awake": int(np.sum((state == 1) | (state == 2))),
            "rebuilds": int(diag[1]),
            "contacts": int(np.sum(d["neighbors/touching"][()] != 0)),
        }


def record_sizes(path):
    sizes = {}
    with h5py.File(path, "r") as f:
        acq = f["state/acquisition"]
        for name in acq:
            g = acq[name]
            if "record_rows_on_file" in g:
                sizes[name] = int(g["record_rows_on_file"][()][0]) * int(g["record_width"][()][0]) * 8
    return sizes


def prepare(beds, bed, work):
    run = os.path.join(work, "run")
    os.makedirs(os.path.join(run, "realization_1"))
    shutil.copy(os.path.join(beds, "experiment.yaml"), os.path.join(run, "experiment.yaml"))
    ck = os.path.join(run, "realization_1", "checkpoint.h5")
    shutil.copy(os.path.join(beds, bed), ck)
    for name, size in record_sizes(ck).items():
        with open(os.path.join(run, "realization_1", f".record_{name}.f8"), "wb") as f:
            f.truncate(size)
    return run


def run_for(rig, run, threads, seconds, prefix=()):
    """Resumes RUN for at most SECONDS of wall time (SIGTERM then makes rig write its
    checkpoint); returns what rig wrote on stderr."""
    p = subprocess.Popen([*prefix, rig, "run", "--resume", run, "-j", str(threads), "-q"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        p.wait(timeout=seconds)
    except subprocess.TimeoutExpired:
        p.terminate()
    return p.communicate()[1].decode()


def no_progress(rig, bed, err):
    # A build that cannot read the bed's experiment file, or a bed after the
    # experiment's last step, ends at once: say so instead of measuring nothing.
    sys.exit(f"bed_rates: {rig} made no progress on {bed} (is it before the experiment's last step, "
             f"and made by a build that reads its experiment file?):\n{err}")


def resume(rig, beds, bed, threads, seconds, prefix=()):
    with tempfile.TemporaryDirectory() as work:
        run = prepare(beds, bed, work)
        ck = os.path.join(run, "realization_1", "checkpoint.h5")
        a = probe(ck)
        t0 = time.monotonic()
        err = run_for(rig, run, threads, seconds, prefix)
        wall = time.monotonic() - t0
        b = probe(ck)
        if b["steps"] <= a["steps"]:
            no_progress(rig, bed, err)
        steps = b["steps"] - a["steps"]
        awake = 0.5 * (a["awake"] + b["awake"])
        return {"wall": wall, "steps": steps, "sim": b["time"] - a["time"], "grains": b["grains"], "awake": awake,
                "rebuilds": b["rebuilds"] - a["rebuilds"], "contacts": 2.0 * b["contacts"] / max(1, b["grains"]),
                "ns": 1e9 * wall / (steps * awake), "us_per_step": 1e6 * wall / steps}


def make_pour_beds(rig, beds, into):
    """For each bed_after_step_K.h5, the same realization INTO seconds into step K + 1's pour
    (bed_after_step_K_pour.h5): the cost of a filling step is that of its pour, when the impacts
    keep the whole bed awake, and a resume right after a step measures the bed still asleep."""
    for bed in sorted(f for f in os.listdir(beds) if f.startswith("bed_after_step_") and f.endswith(".h5")
                      and "_pour" not in f):
        out = os.path.join(beds, bed[:-3] + "_pour.h5")
        if os.path.exists(out):
            continue
        with tempfile.TemporaryDirectory() as work:
            run = prepare(beds, bed, work)
            ck = os.path.join(run, "realization_1", "checkpoint.h5")
            target = probe(ck)["time"] + into
            while (before := probe(ck)["time"]) < target:
                err = run_for(rig, run, 1, 20)
                if probe(ck)["time"] <= before:
                    no_progress(rig, bed, err)
            shutil.copy(ck, out + ".part")
            os.replace(out + ".part", out)
            print(f"# made {out} ({probe(out)['grains']} grains, t = {probe(out)['time']:.3f} s)", flush=True)


def perf_split(rig, beds, bed, seconds, out):
    data = os.path.join(out, f"perf_{bed}.data")
    resume(rig, beds, bed, 1, seconds, prefix=("perf", "record", "-F", "499", "-g", "-q", "-o", data, "--"))
    rep = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "symbol", "--stdio"],
                         capture_output=True, text=True).stdout
    lines = [l for l in rep.splitlines() if "%" in l and not l.lstrip().startswith("#")]
    return [l.strip() for l in lines if l.strip()[0].isdigit()][:10]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--beds", required=True)
    ap.add_argument("--rig", action="append", required=True)
    ap.add_argument("--threads", default="1")
    ap.add_argument("--seconds", type=float, default=40.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--only", default="", help="comma-separated step numbers K of bed_after_step_K.h5")
    ap.add_argument("--perf", action="store_true")
    ap.add_argument("--at-step-start", action="store_true",
                    help="resume right after step K (the bed still asleep) instead of INTO s into the next pour")
    ap.add_argument("--into", type=float, default=2.5, help="seconds into the pour of the measured beds")
    a = ap.parse_args()
    if not a.at_step_start:
        make_pour_beds(a.rig[0], a.beds, a.into)
    suffix = ".h5" if a.at_step_start else "_pour.h5"
    step_of = lambda f: int(f[len("bed_after_step_"):-len(suffix)])
    beds = sorted((f for f in os.listdir(a.beds) if f.startswith("bed_after_step_") and f.endswith(suffix)
                   and (a.at_step_start == ("_pour" not in f))), key=step_of)
    if a.only:
        keep = {int(k) for k in a.only.split(",")}
        beds = [b for b in beds if step_of(b) in keep]
    threads = [int(t) for t in a.threads.split(",")]
    cpu = [l.split(":", 1)[1].strip() for l in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines()
           if l.startswith(("Model name:", "CPU family:", "Model:"))]
    print(f"# CPU: {', '.join(cpu)}")
    print(f"# builds: {a.rig}; {a.seconds} s per resume, median of {a.repeats}")
    print("bed,build,threads,grains,awake,dem_steps,sim_s,us_per_step,ns_per_awake_grain_step,list_builds,"
          "contacts_per_grain,ratio_to_first")
    for bed in beds:
        runs = {}
        for _ in range(a.repeats):  # interleaved: a load change hits every variant alike
            for rig in a.rig:
                for t in threads:
                    runs.setdefault((rig, t), []).append(resume(rig, a.beds, bed, t, a.seconds))
        base = {t: statistics.median(r["ns"] for r in runs[(a.rig[0], t)]) for t in threads}
        for (rig, t), rs in runs.items():
            ns = statistics.median(r["ns"] for r in rs)
            m = rs[len(rs) // 2]
            print(f"{bed},{rig},{t},{m['grains']},{m['awake']:.0f},{m['steps']},{m['sim']:.4f},"
                  f"{statistics.median(r['us_per_step'] for r in rs):.2f},{ns:.2f},{m['rebuilds']},"
                  f"{m['contacts']:.2f},{base[t] / ns:.3f}", flush=True)
        if a.perf:
            out = tempfile.mkdtemp()
            for line in perf_split(a.rig[0], a.beds, bed, a.seconds, out):
                print(f"#   {line}")
            shutil.rmtree(out)


if __name__ == "__main__":
    main()
