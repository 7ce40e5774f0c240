#!/usr/bin/env bash
# Runs the paper's chain7 and fourbar with the paper's settings, then chain6 split into two
# subsystems (the partitioned solver) against the independent reference, then the examples of the
# element set (springs, drivers, gears, slots) with reactions and energy columns, the quick-return
# mechanism checked, animated and plotted, and prints a summary.
set -euo pipefail
build=${1:-build}
out=$build/demo
mkdir -p "$out"
for m in chain7 fourbar; do
  echo "== $m (examples/$m.yaml, RKF45 tol 1e-4, NR tol 1e-3) =="
  for s in proposed conventional; do
    echo "-- solver $s"
    "$build/bin/skymbd" run "examples/$m.yaml" -o "$out/$m-$s.csv" --solver "$s"
  done
done
echo "== chain6-split (examples/chain6-split.yaml: subsystems S1, S2, interface joint J4; tol 1e-10) =="
"$build/bin/skymbd" run examples/chain6-split.yaml -o "$out/chain6-split.csv" --tol 1e-10 --nr-tol 1e-10
ref=tests/reference/data  # the independent reference trajectories, in the repository (see its README.md)
echo "-- against $ref/chain6.csv"
/usr/bin/python3 scripts/compare_reference.py "$out/chain6-split.csv" "$ref/chain6.csv" --tol 1e-7 --tol-acc 1e-5 || true
echo "== the element set: springs, drivers, gears, slots (examples/*.yaml, --reactions --energy) =="
for m in slider_crank_spring crank_rocker_driven gear_train quick_return suspension; do
  echo "-- $m"
  "$build/bin/skymbd" run "examples/$m.yaml" -o "$out/$m.csv" --reactions --energy
done
echo "-- statics of the suspension (examples/suspension.yaml)"
"$build/bin/skymbd" statics examples/suspension.yaml -o "$out/suspension-statics.csv"
echo "== what a user looks at: the quick-return mechanism animated (HTML) and plotted (PNG) =="
"$build/bin/skymbd" check examples/quick_return.yaml
"$build/bin/skymbd" animate examples/quick_return.yaml "$out/quick_return.csv" -o "$out/quick_return.html" \
  --plot ram.x,ram.vx --trace link@0.1,0
"$build/bin/skymbd" plot "$out/quick_return.csv" --y ram.x,ram.vx -o "$out/quick_return.png"
echo "results in $out/ (open $out/quick_return.html in a web browser)"
