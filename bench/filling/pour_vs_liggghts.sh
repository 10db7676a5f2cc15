#!/usr/bin/env bash
# Time to finish the same filling step in rig and in LIGGGHTS 3.8: step 1 of
# the reference experiment (597 beads poured at 0.01 kg/s for 5 s, then 1 s of
# settling: 6 s simulated), brute force at rig's fixed step (5.35287e-7 s) in
# both engines, and rig with all its shortcuts. LIGGGHTS runs on one core while
# rig's two runs follow each other on the other, so both see the same machine.
#   bench/filling/pour_vs_liggghts.sh [RESULT_FILE]     (needs `liggghts`)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rig=${RIG:-$root/build/app/rig}
out=${1:-/dev/stdout}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v liggghts >/dev/null || { echo "pour_vs_liggghts: needs liggghts (apt-get install liggghts)" >&2; exit 1; }
[ -x "$rig" ] || "$root/scripts/setup"
dt=5.35287e-7
steps=$(awk -v dt=$dt 'BEGIN {printf "%d", 6.0 / dt + 0.5}')
step=(--set protocol.steps=1 --set protocol.waiting_time=1 --set protocol.averaging_window=0.5)

(cd "$work" && liggghts -log none -echo none -in "$here/liggghts_pour.in" -var nsteps "$steps" -var dt "$dt" \
   > "$work/liggghts.log" 2>&1) &
peer=$!
t0=$(date +%s.%N)
"$rig" run --brute-force -j 1 -q "${step[@]}" --out "$work/brute" > /dev/null
t1=$(date +%s.%N)
"$rig" run -j 1 -q "${step[@]}" --out "$work/all" > /dev/null
t2=$(date +%s.%N)
wait $peer
loop=$(sed -n 's/^Loop time of \([0-9.e+-]*\) on.*/\1/p' "$work/liggghts.log")
atoms=$(sed -n 's/^Loop time of .* with \([0-9]*\) atoms.*/\1/p' "$work/liggghts.log")
grains() { awk -F, 'NR == 2 {print $12}' "$1/steps.csv"; }
wall() { awk -F, 'NR == 2 {printf "%+.4f", $10 / $3}' "$1/steps.csv"; }  # DEM wall force / M g
{
  printf "filling step 1 of the reference experiment: 6 s simulated (5 s pour, 1 s settling), 1 core each\n"
  printf "%-34s %10s %8s %12s\n" "run" "run time s" "grains" "DEM wall / M g"
  printf "%-34s %10.1f %8s %12s\n" "LIGGGHTS 3.8, dt $dt s" "$loop" "$atoms" ""
  printf "%-34s %10.1f %8s %12s\n" "rig --brute-force, dt $dt s" "$(awk "BEGIN{print $t1 - $t0}")" "$(grains "$work/brute")" "$(wall "$work/brute")"
  printf "%-34s %10.1f %8s %12s\n" "rig, all shortcuts" "$(awk "BEGIN{print $t2 - $t1}")" "$(grains "$work/all")" "$(wall "$work/all")"
  printf "LIGGGHTS / rig brute force: %.2f   LIGGGHTS / rig all shortcuts: %.2f\n" \
    "$(awk "BEGIN{print $loop / ($t1 - $t0)}")" "$(awk "BEGIN{print $loop / ($t2 - $t1)}")"
} > "$out"
