#!/usr/bin/env bash
# Two builds on the same beds, one thread, interleaved runs:
#   bench/dense_bed/two_builds.sh RIG_A RIG_B [RUNS] [THREADS]    (default 5, 1)
# Beds: the dense bed of run_bench.sh (5000 grains kicked, 20000 steps) and the
# settled bed itself at rest (settled_state.yaml, 10000 steps: every grain in
# its resting contacts, like the deep bed under a pour). Prints each build's
# loop times (the "ran ... in" line: the steps alone), medians and A / B.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
a=$1; b=$2; runs=${3:-5}; threads=${4:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$here/make_bed.py" --settled "$here/settled_state.yaml" --outdir "$work" >/dev/null
sed 's/^  duration: .*/  duration: 0.005/' "$here/settled_state.yaml" >"$work/settled.yaml"
median() { sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
loop() { "$1" run "$2" --out "$work/o" --force -q -j "$threads" | sed -n 's/^ran .* in \([0-9.]*\) s .*/\1/p'; }
declare -A t
for k in $(seq "$runs"); do
  for bed in dense settled; do
    scene=$work/bed_scene.yaml; [ $bed = settled ] && scene=$work/settled.yaml
    t[A$bed]+="$(loop "$a" "$scene") "; t[B$bed]+="$(loop "$b" "$scene") "
  done
done
echo "A = $a, B = $b; $threads thread(s), $runs interleaved runs"
for bed in dense settled; do
  ma=$(echo ${t[A$bed]} | tr ' ' '\n' | median); mb=$(echo ${t[B$bed]} | tr ' ' '\n' | median)
  echo "$bed bed: A ${t[A$bed]} median $ma s; B ${t[B$bed]} median $mb s"
  awk -v x="$ma" -v y="$mb" -v bed="$bed" 'BEGIN {printf "%s bed: A / B = %.3f\n", bed, x / y}'
done
