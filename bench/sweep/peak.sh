#!/usr/bin/env bash
# The peak campaign (bench/sweep/peak.yaml): 2 cases x 3 realizations x 10 full
# filling steps, many CPU-hours. Safe to stop and to rerun at any time:
#   - the sweep lives outside the work tree (SWEEP_DIR, default ../campaigns/peak
#     beside the repository), so a later run on this machine resumes its jobs
#     from their checkpoints;
#   - jobs whose steps.csv is committed under bench/sweep/results/peak_<date>/
#     count as done, so a fresh machine runs only the rest;
#   - it runs at idle priority (SCHED_IDLE, nice 19): builds and tests keep their cores.
#
# usage: bench/sweep/peak.sh [run|collect]     (default run)
#   run      take in the committed jobs, run the rest on 2 workers, then collect
#   collect  copy the finished jobs' steps.csv, points.csv and summary.csv into
#            the results directory (the completed steps of jobs under way into
#            its partial/), and draw its figure (seconds; while a run goes on too)
# env: RIG (default build/app/rig; copy it elsewhere first if you will rebuild
#      during the run), SWEEP_DIR, RESULTS (default: the newest results/peak_*,
#      else results/peak_<today>), WORKERS (default 2)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rig=${RIG:-$root/build/app/rig}
sweep_dir=${SWEEP_DIR:-$(dirname "$root")/campaigns/peak}
results=${RESULTS:-$(ls -d "$here"/results/peak_* 2>/dev/null | sort | tail -n 1 || true)}
results=${results:-$here/results/peak_$(date +%F)}
workers=${WORKERS:-2}
mode=${1:-run}

collect() {
  mkdir -p "$results/points"
  local n=0
  for done in "$sweep_dir"/points/p*/r*/job_done; do
    [ -e "$done" ] || continue
    local job=${done%/job_done}
    local rel=${job#"$sweep_dir"/}
    mkdir -p "$results/$rel"
    cp "$job/steps.csv" "$results/$rel/steps.csv"
    cp "$done" "$results/$rel/job_done"
    n=$((n + 1))
  done
  for f in points.csv summary.csv sweep.yaml; do
    [ -e "$sweep_dir/$f" ] && cp "$sweep_dir/$f" "$results/$f"
  done
  # Jobs under way: their completed steps, apart (never taken in as finished).
  rm -rf "$results/partial"
  local m=0
  for csv in "$sweep_dir"/points/p*/r*/steps.csv; do
    [ -e "$csv" ] || continue
    local job=${csv%/steps.csv}
    [ -e "$job/job_done" ] && continue
    local rel=${job#"$sweep_dir"/points/}
    mkdir -p "$results/partial"
    cp "$csv" "$results/partial/${rel/\//_}_steps.csv"
    m=$((m + 1))
  done
  /usr/bin/python3 "$here/plot_peak.py" "$results"
  echo "peak: $n finished jobs, $m under way, in $results"
}

take_in_committed() {
  mkdir -p "$sweep_dir/points"
  for csv in "$results"/points/p*/r*/steps.csv; do
    [ -e "$csv" ] || continue
    local rel=${csv#"$results"/}
    local job=$sweep_dir/${rel%/steps.csv}
    [ -e "$job/job_done" ] && continue
    # A committed job is finished: it replaces any half-run copy of itself.
    rm -rf "$job"
    mkdir -p "$job"
    cp "$csv" "$job/steps.csv"
    echo "taken from $csv (committed)" >"$job/job_done"
    echo "peak: ${rel%/steps.csv} taken from the committed results"
  done
}

case $mode in
  collect) collect ;;
  run)
    take_in_committed
    "$rig" sweep --estimate "$here/peak.yaml" -n "$workers"
    chrt -i 0 nice -n 19 "$rig" sweep "$here/peak.yaml" --out "$sweep_dir" -n "$workers" || true
    collect
    ;;
  *) echo "usage: $0 [run|collect]" >&2; exit 2 ;;
esac
