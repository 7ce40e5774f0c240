#!/usr/bin/env bash
# Runs the paper's chain7 and fourbar with the paper's settings and prints a summary.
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
echo "results in $out/"
