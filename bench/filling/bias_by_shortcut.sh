#!/usr/bin/env bash
# Which shortcut biases the step-1 wall force? The default shortcuts, each one
# turned off alone, and sleeping alone, SEEDS seeds each, against brute force
# at the same skin (bench/filling/results/1step_3s_brute_skin0.4_seed*_steps.csv
# and the brute-force seed 4 run here). Step 1 of the reference, 3 s windows,
# mean of the last 1 s, one thread per run, resumable; then the variant without
# sleeping to 2 steps. About 3 CPU-hours on the 2-core AMD EPYC, two at a time:
#   RIG=... bench/filling/bias_by_shortcut.sh DIR [SEEDS]        (default 1,2,3,4)
# Then: bench/filling/bias_table.py DIR (step 1), and for step 2 against the
# recorded brute-force seeds (0.1 mm skin):
#   bench/filling/bias_table.py DIR --brute bench/filling/results/4step_3s_brute_seed1_steps.csv,\
#       bench/filling/results/4step_3s_brute_seed2_steps.csv,bench/filling/results/3step_3s_brute_seed3_steps.csv
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dir=$1; seeds=${2:-1,2,3,4}
mkdir -p "$dir"
# run NAME SEEDS STEPS [--set ...]: one variant, logged beside its directory.
run() { local name=$1 s=$2 steps=$3; shift 3
  "$here/seed_means.py" --seeds "$s" --steps "$steps" --parallel 2 --out "$dir/$name" "$@" > "$dir/$name.log" 2>&1 \
    || echo "bias_by_shortcut: $name failed (see $dir/$name.log)" >&2; }
# all_on: every shortcut, as the default was until sleeping was found biased.
run all_on "$seeds" 1 --set shortcuts.sleeping=true
run no_sleeping "$seeds" 1
run no_adaptive "$seeds" 1 --set shortcuts.sleeping=true --set shortcuts.adaptive_timestep=false
run no_ballistic "$seeds" 1 --set shortcuts.sleeping=true --set shortcuts.ballistic=false
run sleeping_only "$seeds" 1 --set shortcuts.sleeping=true --set shortcuts.quiet_fast_forward=false \
    --set shortcuts.ballistic=false --set shortcuts.adaptive_timestep=false
run brute 4 1 --set shortcuts.quiet_fast_forward=false --set shortcuts.ballistic=false --set shortcuts.adaptive_timestep=false
run no_sleeping_2steps "$seeds" 2
