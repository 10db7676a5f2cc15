#!/usr/bin/env bash
# Throughput of the DEM core against LIGGGHTS 3.8 on the same dense bed:
# 5000 glass beads (d = 4 mm) settled in the D = 52 mm tube, then every bead
# kicked with a random velocity (|components| <= 0.3 m/s), 20000 steps of
# 5e-7 s under gravity. Prints particle-steps per second (median of RUNS runs)
# for 1 and 2 threads / MPI ranks and the ratios measured in this run.
#   bench/dense_bed/run_bench.sh [RUNS]     (default 3; needs `liggghts`, python3)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
runs=${1:-3}
rig="$root/build/app/rig"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
[ -x "$rig" ] || "$root/scripts/setup"

# 1. A settled bed (made once, cached beside the script).
if [ ! -f "$here/settled_state.yaml" ]; then
  echo "settling the bed (one-off, about a minute)..." >&2
  python3 "$here/make_bed.py" --outdir "$work/lattice" >/dev/null
  sed -e 's/^  duration: 0.01 .*/  duration: 0.35/' -e 's/^  wall_force_interval: .*/  wall_force_interval: 0.01\n  final_state: true/' \
    "$work/lattice/bed_scene.yaml" >"$work/settle.yaml"
  "$rig" run "$work/settle.yaml" --out "$work/settle" -q >/dev/null
  cp "$work/settle/final_state.yaml" "$here/settled_state.yaml"
fi
python3 "$here/make_bed.py" --settled "$here/settled_state.yaml" --outdir "$work" >/dev/null
n=$(grep -c "^  - {position" "$work/bed_scene.yaml")
steps=20000

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
ours() {  # threads -> loop seconds
  "$rig" run "$work/bed_scene.yaml" --out "$work/ours" --force -q -j "$1" | sed -n 's/^ran .* in \([0-9.]*\) s .*/\1/p'
}
peer() {  # ranks -> loop seconds
  local cmd=(liggghts -log none -echo none -in "$here/liggghts.in" -var data "$work/bed.data" -var nsteps $steps)
  if [ "$1" -gt 1 ]; then cmd=(mpirun --allow-run-as-root --oversubscribe -np "$1" "${cmd[@]}"); fi
  (cd "$work" && "${cmd[@]}" 2>&1) | sed -n 's/^Loop time of \([0-9.e+-]*\) on.*/\1/p'
}
declare -A t
for k in $(seq "$runs"); do  # interleaved, so load changes hit every variant alike
  for j in 1 2; do
    t[ours$j]+="$(ours $j) "
    if command -v liggghts >/dev/null; then t[peer$j]+="$(peer $j) "; fi
  done
done
printf "dense bed: %d beads, %d steps of 5e-7 s, median of %d runs\n" "$n" "$steps" "$runs"
printf "%-22s %10s %16s %18s\n" "code" "loop s" "particle-steps/s" "per core"
for key in ours1 ours2 peer1 peer2; do
  [ -n "${t[$key]:-}" ] || continue
  s=$(echo ${t[$key]} | tr ' ' '\n' | median)
  j=${key: -1}
  name=$([ "${key:0:4}" = ours ] && echo "rig, $j thread(s)" || echo "LIGGGHTS 3.8, $j rank(s)")
  printf "%-22s %10.3f %16.3e %18.3e\n" "$name" "$s" "$(awk "BEGIN{print $n*$steps/$s}")" "$(awk "BEGIN{print $n*$steps/$s/$j}")"
  eval "med_$key=$s"
done
if [ -n "${med_peer1:-}" ]; then
  printf "ratio rig/LIGGGHTS, serial: %.2f   2 threads vs 2 ranks: %.2f\n" \
    "$(awk "BEGIN{print $med_peer1/$med_ours1}")" "$(awk "BEGIN{print $med_peer2/$med_ours2}")"
fi
