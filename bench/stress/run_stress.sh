#!/usr/bin/env bash
# The stress suite in full: the fast cases CI runs (time step 0.1x-8x the
# bound at 5 m/s on the 200 GPa base, E 1e7-1e11 Pa, restitution 0.05-1,
# friction 0-1.5, initial overlaps up to 12% of the radius, the wall-base
# corner in the 0.5 mm gap) and the long one CI does not: a resting bed for
# 10^7 steps (about 3 minutes). Prints the table: case, outcome, restitution,
# largest overlap, energy gain, and the guard's message where one stopped it.
#   bench/stress/run_stress.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
[ -x "$root/build/tests/test_stress" ] || "$root/scripts/setup" >/dev/null
"$root/build/tests/test_stress" --gtest_also_run_disabled_tests 2>&1 | grep -v "^\[" | grep -v "^Running main\|^Note:"
