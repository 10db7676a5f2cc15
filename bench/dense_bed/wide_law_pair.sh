#!/usr/bin/env bash
# The pair law through Highway's widest target (scene key wide_law) against
# the four-wide AVX2 law, on the dense bed of run_bench.sh, interleaved runs:
#   bench/dense_bed/wide_law_pair.sh [RUNS] [THREADS]     (default 5, 1)
# Prints each variant's loop time (the "ran ... in" line: the steps alone),
# their medians and four-wide / wide. RIG=path picks another build.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
runs=${1:-5}; threads=${2:-1}
rig=${RIG:-$root/build/app/rig}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$here/make_bed.py" --settled "$here/settled_state.yaml" --outdir "$work" >/dev/null
for v in false true; do
  sed "s/^scene:/scene:\n  wide_law: $v/" "$work/bed_scene.yaml" >"$work/bed_$v.yaml"
done
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
loop() { "$rig" run "$work/bed_$1.yaml" --out "$work/o" --force -q -j "$threads" | sed -n 's/^ran .* in \([0-9.]*\) s .*/\1/p'; }
four=""; wide=""
for k in $(seq "$runs"); do
  four+="$(loop false) "; wide+="$(loop true) "
done
mf=$(echo $four | tr ' ' '\n' | median); mw=$(echo $wide | tr ' ' '\n' | median)
echo "dense bed, $threads thread(s), $runs interleaved runs; wide law on $("$rig" --version 2>/dev/null | head -1 || true)"
echo "four-wide: $four  median $mf s"
echo "wide:      $wide  median $mw s"
awk -v a="$mf" -v b="$mw" 'BEGIN {printf "four-wide / wide = %.3f\n", a / b}'
