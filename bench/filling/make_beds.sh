#!/usr/bin/env bash
# The beds of the filling benchmark, made honestly: the reference experiment
# (the embedded default, all shortcuts, one thread) run to step LAST, and the
# realization's checkpoint kept after each of the steps listed, so that a bed
# is what the reference has poured by then and the next pour is its own.
#   bench/filling/make_beds.sh RIG DIR [LAST [STEPS...]]
# Defaults: LAST = 10, STEPS = 1 3 5 9 (the beds before steps 2, 4, 6 and 10:
# about 600, 1800, 3000 and 5400 grains). DIR/bed_after_step_K.h5 is a
# checkpoint that `rig run --resume` continues with step K + 1 (see
# bed_rates.py), so every K must be below LAST; the run stops once every bed
# is kept. The run resumes when rerun with the same DIR.
set -euo pipefail
rig=$1; dir=$2; last=${3:-10}
shift $(( $# < 3 ? $# : 3 ))
steps=("$@"); [ ${#steps[@]} -gt 0 ] || steps=(1 3 5 9)
for k in "${steps[@]}"; do
  # bed_rates.py pours step K + 1 onto bed K, so that step must be in the experiment.
  [ "$k" -lt "$last" ] || { echo "make_beds: step $k is not before LAST = $last: nothing would follow its bed" >&2; exit 2; }
done
mkdir -p "$dir"
run="$dir/run"
cmd=("$rig" run --set protocol.steps="$last" -j1 --checkpoint-every 0 -q)
if [ -f "$run/realization_1/checkpoint.h5" ]; then cmd+=(--resume "$run"); else cmd+=(--out "$run" --force); fi
"${cmd[@]}" > "$dir/run.log" 2>&1 &
pid=$!
# Checkpoints only at step ends (written beside and renamed over): the
# checkpoint's own attribute says how many steps it holds.
done_steps() {
  "${PYTHON:-/usr/bin/python3}" -c "import h5py, sys; a = h5py.File(sys.argv[1], 'r').attrs; \
print(0 if 'inside_step' in a else int(a['steps_completed']))" "$run/realization_1/checkpoint.h5" 2>/dev/null || echo 0
}
keep() {
  local have; have=$(done_steps)
  for k in "${steps[@]}"; do
    [ -f "$dir/bed_after_step_$k.h5" ] && continue
    if [ "$have" -eq "$k" ]; then
      cp "$run/realization_1/checkpoint.h5" "$dir/bed_after_step_$k.h5.part" && mv "$dir/bed_after_step_$k.h5.part" "$dir/bed_after_step_$k.h5"
      cp "$run/experiment.yaml" "$dir/experiment.yaml"
      echo "make_beds: kept the bed after step $k" >&2
    fi
  done
}
all_kept() {
  for k in "${steps[@]}"; do [ -f "$dir/bed_after_step_$k.h5" ] || return 1; done
}
while kill -0 "$pid" 2>/dev/null; do
  keep
  if all_kept; then kill "$pid"; break; fi
  sleep 5
done
wait "$pid" || true
keep
