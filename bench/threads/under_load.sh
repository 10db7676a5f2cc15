#!/usr/bin/env bash
# Threads on a busy machine: the default thread choice (a team of all cores,
# run by one thread or all, whichever is measured faster) against the two
# fixed choices, with and without a CPU-bound process pinned on core 0.
# Two scenes, each run as `rig run SCENE -j J`: the demo pour (300 grains) cut
# to DEMO_S seconds, and the dense bed of bench/dense_bed (5000 grains) for
# BED_STEPS steps. Runs are interleaved (default, -j1, -j2) RUNS times; prints
# each variant's median wall time and default / best fixed. A run is stopped
# after LIMIT seconds (then its time reads as LIMIT, a lower bound, marked >).
#   bench/threads/under_load.sh [RUNS] [DEMO_S] [BED_STEPS] [LIMIT]   (default 3 0.3 20000 300)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
runs=${1:-3}; demo_s=${2:-0.3}; bed_steps=${3:-20000}; limit=${4:-300}
rig=${RIG:-$root/build/app/rig}
work=$(mktemp -d)
busy=""
cleanup() { [ -n "$busy" ] && kill "$busy" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
[ -x "$rig" ] || "$root/scripts/setup"

sed -e "s/^  duration: .*/  duration: $demo_s/" "$root/examples/demo_pour.yaml" >"$work/demo.yaml"
# The dense bed's scene (its settled bed is made once by bench/dense_bed/run_bench.sh).
[ -f "$root/bench/dense_bed/settled_state.yaml" ] || "$root/bench/dense_bed/run_bench.sh" 1 >/dev/null
python3 "$root/bench/dense_bed/make_bed.py" --settled "$root/bench/dense_bed/settled_state.yaml" --outdir "$work/bed" >/dev/null
dur=$(awk -v n="$bed_steps" 'BEGIN {printf "%.9g", n * 5e-7}')
sed -i -e "s/^  duration: .*/  duration: $dur/" "$work/bed/bed_scene.yaml"

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
seconds() {  # scene, -j argument or "" -> wall seconds of the whole command
  local t0 t1 j=()
  [ -n "$2" ] && j=(-j "$2")
  t0=$(date +%s.%N)
  timeout "$limit" "$rig" run "$1" --out "$work/out" --force -q "${j[@]}" >/dev/null || true
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.3f", b - a}'
}
measure() {  # label
  declare -A t
  for scene in demo bed; do
    file="$work/demo.yaml"; [ $scene = bed ] && file="$work/bed/bed_scene.yaml"
    for k in $(seq "$runs"); do
      for j in auto 1 2; do
        arg=$j; [ $j = auto ] && arg=""
        t[$scene$j]+="$(seconds "$file" "$arg") "
      done
    done
    a=$(echo ${t[${scene}auto]} | tr ' ' '\n' | median)
    o=$(echo ${t[${scene}1]} | tr ' ' '\n' | median)
    w=$(echo ${t[${scene}2]} | tr ' ' '\n' | median)
    awk -v l="$1" -v s="$scene" -v a="$a" -v o="$o" -v w="$w" -v lim="$limit" 'BEGIN {
      b = o < w ? o : w
      m = (w >= lim - 0.5) ? ">" : " "
      printf "%-18s %-5s default %8.2f s   -j1 %8.2f s   -j2 %s%7.2f s   default / best fixed %.2f\n", l, s, a, o, m, w, a / b }'
  done
}
echo "rig: $rig; $(nproc) cores; median of $runs runs; demo ${demo_s} s simulated, dense bed $bed_steps steps"
[ "${SKIP_QUIET:-0}" = 1 ] || measure "quiet machine"
taskset -c 0 sh -c 'while :; do :; done' &
busy=$!
measure "busy loop on cpu 0"
