#!/bin/sh
# The spatial Simbody references: builds simbody_ref (standalone), writes every spatial case's skymbd
# model file and compares it with examples/spatial/, runs each case over [0, 5] s (report step
# 0.01 s) at accuracy 1e-10 and 1e-12, prints Simbody's own checks (energy drift, loop closure,
# heavy-top invariants and nutation bounds), checks the t = 0 row against an independent
# Newton-Euler solution from the model file (spatial_t0.py), compares the two accuracies
# (spatial_check.py agree) and checks the columns against each other on a fine run
# (spatial_check.py consistency). Outputs in OUTDIR (default validation/out/spatial).
#     sh validation/run_spatial.sh [OUTDIR]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
examples=$(cd "$here/../examples/spatial" && pwd)
out=${1:-$here/out/spatial}
cmake -S "$here" -B "$here/build" >/dev/null
cmake --build "$here/build" >/dev/null
bin="$here/build/simbody_ref"
mkdir -p "$out"
status=0
for case in double_pendulum rssr heavy_top spatial_chain7_revolute spatial_chain7_spherical; do
  case $case in
    double_pendulum) mech=spatial-double-pendulum ;;
    rssr) mech=spatial-fourbar ;;
    heavy_top) mech=heavy-top ;;
    spatial_chain7_revolute) mech="spatial-chain 7" ;;
    spatial_chain7_spherical) mech="spatial-chain 7 --spherical" ;;
  esac
  echo "== $case ($mech)"
  # shellcheck disable=SC2086
  "$bin" $mech --t-end 5 --dt 0.01 --model "$out/$case.yaml" 2>/dev/null
  if cmp -s "$out/$case.yaml" "$examples/$case.yaml"; then
    echo "model file: the same as examples/spatial/$case.yaml"
  else
    echo "model file: DIFFERS from examples/spatial/$case.yaml"
    status=1
  fi
  for acc in 1e-10 1e-12; do
    echo "-- accuracy $acc"
    # shellcheck disable=SC2086
    "$bin" $mech -o "$out/${case}_$acc.csv" --accuracy "$acc" --t-end 5 --dt 0.01 \
      >"$out/${case}_$acc.out" 2>"$out/${case}_$acc.log" || status=1
    grep -E '^(cpu_s|steps|projections)=' "$out/${case}_$acc.out" | tr '\n' ' '
    echo
    sed 's/^/  /' "$out/${case}_$acc.log"
  done
  /usr/bin/python3 "$here/spatial_t0.py" "$out/$case.yaml" "$out/${case}_1e-12.csv" || status=1
  /usr/bin/python3 "$here/spatial_check.py" agree "$out/${case}_1e-10.csv" "$out/${case}_1e-12.csv" || status=1
  # shellcheck disable=SC2086
  "$bin" $mech -o "$out/${case}_fine.csv" --accuracy 1e-12 --t-end 1 --dt 0.001 >/dev/null 2>&1 || status=1
  /usr/bin/python3 "$here/spatial_check.py" consistency "$out/${case}_fine.csv" || status=1
done
exit $status
