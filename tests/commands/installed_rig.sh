#!/usr/bin/env bash
# An installed rig (cmake --install into a temporary prefix) runs the quick
# start from a directory outside the checkout: it finds the shipped examples
# under PREFIX/share/rig and draws its figures with the scripts installed
# beside it.
# usage: installed_rig.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cd "$tmp"
rig=$tmp/prefix/bin/rig
# The installed plotting script leaves a mark, so the test sees that rig used
# the copy beside it and not the checkout's.
script=$tmp/prefix/share/rig/scripts/plot_run.py
[ -s "$script" ] || { echo "installed rig: $script was not installed"; exit 1; }
printf '\nimport pathlib\npathlib.Path(sys.argv[1], "drawn_by_the_installed_script").touch()\n' >> "$script"
fail() { echo "installed rig: $1"; cat run.log 2>/dev/null || true; exit 1; }
"$rig" run "$tmp/prefix/share/rig/examples/demo/high_pour.yaml" --out out -j 1 > run.log 2>&1 || fail "rig run failed"
for f in steps.csv summary.csv fig1b_trace.png fig1c_wall_force.png realization_1/acquisition.lvm realization_1/run.h5; do
  [ -s "out/$f" ] || fail "out/$f is missing or empty"
done
! grep -q "could not be drawn" run.log || fail "the figures were not drawn"
[ -e out/drawn_by_the_installed_script ] || fail "the figures were drawn by another copy of plot_run.py than the installed one"
[ "$(wc -l < out/steps.csv)" -ge 3 ] || fail "steps.csv has fewer than the demo's 2 steps"
"$rig" default > default.yaml || fail "rig default failed"
"$rig" validate default.yaml > /dev/null 2>&1 || fail "the embedded default does not validate"
echo "installed rig: the quick start ran in $tmp (outside $(cd "$build/.." && pwd))"
