#!/bin/sh
# The four cheapest trends of the paper against the reference (bench/sweep/trends.yaml:
# 5 cases x 2 seeds, 3 steps with full windows, about 12 CPU-hours on the 2-core Xeon;
# resumable: rerun the same command), then each case against the reference per step.
# usage: bench/sweep/trends.sh [OUT_DIR]      (default out/trends)
set -e
here=$(dirname "$0")
out=${1:-out/trends}
rig=${RIG:-$here/../../build/app/rig}
"$rig" sweep --estimate "$here/trends.yaml"
"$rig" sweep "$here/trends.yaml" --out "$out" -n 2 || true
/usr/bin/python3 "$here/compare_cases.py" "$out"
