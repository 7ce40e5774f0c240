#!/bin/sh
# `mpirun -np 2 skymbd sweep` (loopback, oversubscribed, as root too) writes the table of the
# serial sweep, byte for byte; and -np 3 with --jobs 2 the same; the HDF5 table (-o *.h5) of -np 2
# the serial one's bytes too. Exit 77 (skipped) without mpirun.
# usage: sweep_mpi_test.sh SKYMBD SOURCE_DIR WORK_DIR
set -eu
cli=$1 src=$2 work=$3
command -v mpirun >/dev/null 2>&1 || { echo "mpirun not installed: skipped"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
cat >"$work/study.yaml" <<EOS
model: $src/examples/fourbar.yaml
design: grid
parameters:
  - {path: bodies.coupler.mass, from: 2.5, to: 3.5, count: 4}
  - {path: "joints.B.point_i[0]", values: [0.45, 0.5, 0.55]}
outputs:
  - {column: crank.phi, at: [0.25, 0.5]}
  - {column: crank.w, max: true}
  - final: [crank.phi, follower.phi]
simulation: {t_end: 0.5}
EOS
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader OMPI_MCA_rmaps_base_oversubscribe=1
# no network beyond loopback (a container may have none): the shared-memory transport, no ssh
export OMPI_MCA_plm=isolated OMPI_MCA_btl_vader_single_copy_mechanism=none
# under the sanitizers (make sanitize) the serial sweep keeps its leak check; the ranks under
# mpirun do not: OpenMPI leaves allocations at exit in components it has unloaded by then, whose
# stacks LeakSanitizer cannot name, so no suppression can match them (measured: 13 KB in 20
# objects, every frame "<unknown module>"). AddressSanitizer's other checks stay on in the ranks
"$cli" sweep "$work/study.yaml" -o "$work/serial.csv" -q
"$cli" sweep "$work/study.yaml" -o "$work/serial.h5" -q
ranks_asan="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"  # last: a later option wins
for np in 2 3; do
  ASAN_OPTIONS=$ranks_asan timeout 300 mpirun --oversubscribe -x ASAN_OPTIONS -np $np "$cli" sweep "$work/study.yaml" \
    -o "$work/mpi$np.csv" --jobs 2 -q
  if ! cmp "$work/serial.csv" "$work/mpi$np.csv"; then
    echo "mpirun -np $np: the table differs from the serial one"
    diff "$work/serial.csv" "$work/mpi$np.csv" | head -20
    exit 1
  fi
done
ASAN_OPTIONS=$ranks_asan timeout 300 mpirun --oversubscribe -x ASAN_OPTIONS -np 2 "$cli" sweep "$work/study.yaml" \
  -o "$work/mpi2.h5" -q
cmp "$work/serial.h5" "$work/mpi2.h5" || { echo "mpirun -np 2: the HDF5 table differs from the serial one"; exit 1; }
rows=$(wc -l <"$work/serial.csv")
[ "$rows" -eq 13 ] || { echo "expected 12 runs and the header, got $rows lines"; exit 1; }
echo "mpirun -np 2 and -np 3: the serial table ($rows lines), and -np 2 the serial HDF5 table"
