#!/usr/bin/env bash
# Two builds on the same experiment at the same time, each on its own core
# (taskset), swapping cores every run, so that both see the same machine:
#   bench/filling/pair_builds.sh RIG_A RIG_B RUNS [rig run arguments...]
# e.g. bench/filling/pair_builds.sh /tmp/rig_old build/app/rig 2 --set protocol.steps=2
# Each run is `rig run ARGS -j 1 -q`; prints both run times per run, their
# medians, B / A, and per step of the last run of each: the DEM wall force /
# M g, DEM steps and run time (two builds of the same physics agree to the
# seed-to-seed scatter or better).
set -euo pipefail
a=$1; b=$2; runs=$3; shift 3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
median() { sort -g | awk '{v[NR]=$1} END {print (NR%2) ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'; }
seconds() { sed -n 's/^run time \([0-9.]*\) s.*/\1/p' "$1"; }
ta=""; tb=""
for k in $(seq "$runs"); do
  ca=$(( k % 2 )); cb=$(( 1 - ca ))
  taskset -c $ca "$a" run "$@" -j 1 -q --out "$work/a" --force >"$work/a.log" 2>&1 &
  pa=$!
  taskset -c $cb "$b" run "$@" -j 1 -q --out "$work/b" --force >"$work/b.log" 2>&1 &
  pb=$!
  wait $pa; wait $pb
  sa=$(seconds "$work/a.log"); sb=$(seconds "$work/b.log")
  echo "run $k: A $sa s (cpu $ca), B $sb s (cpu $cb)"
  ta+="$sa "; tb+="$sb "
done
ma=$(echo $ta | tr ' ' '\n' | median); mb=$(echo $tb | tr ' ' '\n' | median)
awk -v a="$ma" -v b="$mb" 'BEGIN {printf "median: A %.1f s, B %.1f s, B / A = %.3f\n", a, b, b / a}'
for s in a b; do
  echo "$s:"
  awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) c[$i] = i; next}
           {printf "  step %s: DEM wall / M g %+.4f, %d DEM steps, %s s\n", $c["step"],
                   $c["dem_wall_force_kg"] / $c["loaded_mass_kg"], $c["dem_steps"], $c["wall_seconds"]}' "$work/$s/steps.csv"
done
