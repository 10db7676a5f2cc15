#!/usr/bin/env bash
# Which shortcut biases the step-1 wall force? Each default shortcut turned off
# alone (and the default itself), SEEDS seeds each, against brute force at the
# same skin (bench/filling/results/1step_3s_brute_skin0.4_seed*_steps.csv and
# any further brute-force seeds run here). Step 1 of the reference, 3 s windows,
# mean of the last 1 s, one thread per run, one run at a time, resumable:
#   RIG=... bench/filling/bias_by_shortcut.sh DIR [SEEDS]        (default 1,2,3,4)
# Then: bench/filling/bias_table.py DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dir=$1; seeds=${2:-1,2,3,4}
mkdir -p "$dir"
brute=(--set shortcuts.quiet_fast_forward=false --set shortcuts.sleeping=false --set shortcuts.ballistic=false
       --set shortcuts.adaptive_timestep=false)
run() { local name=$1; shift; "$here/seed_means.py" --seeds "$seeds" --steps 1 --parallel 1 --out "$dir/$name" "$@" \
          > "$dir/$name.log" 2>&1 || echo "bias_by_shortcut: $name failed (see $dir/$name.log)" >&2; }
run default
run no_sleeping --set shortcuts.sleeping=false
run no_adaptive --set shortcuts.adaptive_timestep=false
run no_ballistic --set shortcuts.ballistic=false
# Brute force's seed 4 (seeds 1-3 are recorded in results/).
run brute --seeds 4 "${brute[@]}"
