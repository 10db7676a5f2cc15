#!/usr/bin/python3
"""The demo's documented numbers and pictures, made from the binary: runs each
preset as the page holds it (`rig run PRESET -j1`, seed 1), rewrites the table
between the `<!-- presets table -->` marks of docs/demo.md, and, with
--pictures, the screenshots of docs/demo/ (the README's among them) through
web/tests/screenshots.mjs. The test DemoDocs.TheTableIsWhatTheBinaryPrints
fails when the table drifts from what the binary gives.

usage: bench/demo/regenerate.py [--rig build/app/rig] [--pictures]
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DOC = os.path.join(ROOT, "docs", "demo.md")
MARK = "<!-- presets table -->"
PRESETS = [
    ("high_pour", "from the tube's top, 20 cm above the base"),
    ("low_pour", "2 cm above the free surface (the hopper follows it), over a 12 mm disc"),
    ("radial_release", "from the top with a random radial velocity of 0.1 m/s"),
]


def preset_row(rig, name, pour, work):
    out = os.path.join(work, name)
    t0 = time.monotonic()
    subprocess.run([rig, "run", os.path.join(ROOT, "examples", "demo", name + ".yaml"), "-j1", "-q", "--force", "--out", out],
                   check=True, capture_output=True)
    seconds = time.monotonic() - t0
    rows = list(csv.DictReader(open(os.path.join(out, "steps.csv"))))
    hd = ", ".join(f"{float(r['h_over_d']):.1f}" for r in rows)
    walls = ", ".join(f"{float(r['dem_wall_force_kg']) / float(r['loaded_mass_kg']):+.3f} ({float(r['wall_force_norm']):+.3f})"
                      for r in rows)
    grains = ", ".join(r["grains"] for r in rows)
    return f"| `{name}` | {pour} | {seconds:.1f} s | {grains} | {hd} | {walls} |"


def table(rig, work):
    lines = [MARK,
             "| preset | pour | run time, one core | grains per step | h/d | F_w,z / (M g), DEM (gauges), seed 1 |",
             "|---|---|---:|---|---|---|"]
    lines += [preset_row(rig, n, p, work) for n, p in PRESETS]
    lines.append(MARK)
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rig", default=os.path.join(ROOT, "build", "app", "rig"))
    ap.add_argument("--pictures", action="store_true")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="rig_demo_docs_")
    text = open(DOC).read()
    first, last = text.find(MARK), text.rfind(MARK)
    if first < 0 or last == first:
        sys.exit(f"{DOC}: no pair of '{MARK}' marks around the presets table")
    new = text[:first] + table(a.rig, work) + text[last + len(MARK):]
    open(DOC, "w").write(new)
    print(f"wrote the presets table of {DOC}")
    if a.pictures:
        pages = {}
        for name, _ in PRESETS:
            d = os.path.join(work, "page_" + name)
            subprocess.run([a.rig, "demo", name, "--out", d, "-q"], check=True)
            pages[name] = os.path.join(d, "demo.html")
        both = os.path.join(work, "page_both")
        subprocess.run([a.rig, "demo", "high_pour", "low_pour", "--out", both, "-q"], check=True)
        shots = [os.path.join(ROOT, "docs", "demo", "high_vs_low.png"), os.path.join(both, "demo.html")]
        for name, page in pages.items():
            shots += [os.path.join(ROOT, "docs", "demo", name + ".png"), page]
        subprocess.run(["node", os.path.join(ROOT, "web", "tests", "screenshots.mjs"), "2.4"] + shots, check=True,
                       cwd=os.path.join(ROOT, "web"))


if __name__ == "__main__":
    main()
