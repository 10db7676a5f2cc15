#!/usr/bin/env bash
# Throughput of the local pool on this machine: the same two jobs (two
# realizations of the reference's first step, bench/sweep/two_jobs.yaml) run
#   A: by rig sweep -n 2, side by side, one thread each;
#   B: one after the other, each with rig run's default threads (all cores,
#      one or all as measured).
#   bench/sweep/throughput.sh [RIG]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
rig=${1:-$here/../../build/app/rig}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
t0=$(date +%s.%N)
"$rig" sweep "$here/two_jobs.yaml" -n 2 -q --out "$work/a"
t1=$(date +%s.%N)
for seed in 1 2; do
  "$rig" run "$here/../../examples/simulation/reference.yaml" -q --out "$work/b$seed" --set protocol.steps=1 \
    --set protocol.waiting_time=3 --set protocol.averaging_window=1 --set realizations=1 --set seed=$seed >/dev/null
done
t2=$(date +%s.%N)
awk -v a="$(echo "$t1 - $t0" | bc)" -v b="$(echo "$t2 - $t1" | bc)" 'BEGIN {
  printf "A, rig sweep -n 2 (side by side, 1 thread each): %.1f s\nB, one after the other (default threads): %.1f s\nthroughput A / B = %.2f\n", a, b, b / a }'
cmp <(cut -d, -f2- "$work/a/points/p01/r1/steps.csv" | cut -d, -f1-17) <(cut -d, -f2- "$work/b1/steps.csv" | cut -d, -f1-17) \
  && echo "realization 1: the same step values either way" || echo "realization 1 differs (B chose a team of 2: another sum order)"
