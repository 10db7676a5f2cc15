#!/usr/bin/env bash
# How much simulated time a build covers in a fixed wall time, resuming a copy
# of a filling-step checkpoint (the A/B of two builds on the same state):
#   bench/filling/resume_rate.sh RIG THREADS SECONDS RESULT_DIR
# RESULT_DIR is an interrupted `rig run` output (with realization_1/checkpoint.h5);
# it is copied, never changed. Prints the simulated seconds and DEM steps
# covered and the grain count at the stop. Needs python3 with h5py (scripts/setup
# installs python3-h5py; PYTHON=... picks another interpreter).
set -euo pipefail
rig=$1; threads=$2; seconds=$3; result=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$result" "$work/run"
probe() {
  "${PYTHON:-/usr/bin/python3}" -c "import h5py; f = h5py.File('$work/run/realization_1/checkpoint.h5', 'r'); \
print(f['state/dem/scalars'][()][4], f['state/dem/steps'][()][0], len(f['state/dem/grains/x'][()]))"
}
read -r t0 s0 _ < <(probe)
# A terminal for the progress lines; SIGTERM makes rig write its checkpoint and stop.
timeout -s TERM "$seconds" script -q -c "$rig run --resume $work/run -j $threads" "$work/tty" >/dev/null 2>&1 || true
read -r t1 s1 n1 < <(probe)
awk -v a="$t0" -v b="$t1" -v c="$s0" -v d="$s1" -v n="$n1" -v r="$rig" -v j="$threads" -v s="$seconds" \
  'BEGIN {printf "%s -j%s %ss: simulated %.4f s, %d DEM steps, %d grains\n", r, j, s, b - a, d - c, n}'
