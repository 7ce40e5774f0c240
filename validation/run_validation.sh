#!/bin/sh
# Builds simbody_ref (standalone, never part of the main build), runs every reference case at
# accuracy 1e-10 and 1e-12, compares with tests/reference/data (scripts/compare_reference.py), and measures the
# chain7 agreement window of the two Simbody runs. Outputs in validation/out/.
#     sh validation/run_validation.sh          (from /work/main, or from anywhere)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
ref=$(cd "$here/../tests/reference/data" && pwd)
compare="$here/../scripts/compare_reference.py"
cmake -S "$here" -B "$here/build" >/dev/null
cmake --build "$here/build" >/dev/null
bin="$here/build/simbody_ref"
out="$here/out"
mkdir -p "$out"
status=0
for acc in 1e-10 1e-12; do
  for case in chain6 chain7 chain16 fourbar; do
    case $case in
      chain*) mech="chain ${case#chain}" ;;
      *) mech=$case ;;
    esac
    echo "== $case accuracy=$acc"
    # shellcheck disable=SC2086
    "$bin" $mech -o "$out/${case}_$acc.csv" --accuracy "$acc" 2>"$out/${case}_$acc.log" |
      grep -E '^(wall_s|cpu_s|steps)='
    grep -i closure "$out/${case}_$acc.log" || true
    r=$(/usr/bin/python3 "$compare" "$out/${case}_$acc.csv" "$ref/$case.csv" \
      --tol 1e-7 --tol-acc 1e-5) || status=1
    echo "$r" | tail -1
    /usr/bin/python3 "$compare" "$out/${case}_$acc.csv" "$ref/$case.csv" \
      --tol 1e-7 --tol-acc 1e-5 --T 5 | tail -1 | sed 's/^/  full [0,5] s: /' || true
  done
done
echo "== chain7: agreement of accuracy 1e-10 and 1e-12 over [0, 30] s"
"$bin" chain 7 -o "$out/chain7_T30_1e-10.csv" --accuracy 1e-10 --t-end 30 2>/dev/null | head -1
"$bin" chain 7 -o "$out/chain7_T30_1e-12.csv" --accuracy 1e-12 --t-end 30 2>/dev/null | head -1
/usr/bin/python3 "$here/agree_window.py" "$out/chain7_T30_1e-10.csv" "$out/chain7_T30_1e-12.csv" \
  --level 1e-6 --class ang
exit $status
