#!/bin/sh
# The MPI farm (issue: `mpirun -np N sintertwin matrices`): 2 ranks give the matrix files of a serial run
# bit for bit (every dataset but the wall times), with the stop rule's rounds and replicates that do not
# divide evenly over the ranks; a failing node stops every rank with its located error and writes no matrix.
#   tests/mpi_farm.sh SINTERTWIN SOURCE_DIR WORK_DIR
set -eu
exe=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1   # CI runs as root
export OMPI_MCA_rmaps_base_oversubscribe=1                          # 2 ranks on any machine
matrix='tp.matrix={source: dem, particles: 12, replicates: 3, precision: 1 %, precision_floor: 0, max_particles: 36, calibration_impacts: 20}'
"$exe" matrices "$src/tests/data/coupling/free_drop.yaml" --cache "$work/serial" --set "$matrix" --quiet
mpirun -np 2 "$exe" matrices "$src/tests/data/coupling/free_drop.yaml" --cache "$work/mpi" --set "$matrix" > "$work/mpi.out"
grep -q "1 matrices in" "$work/mpi.out"
/usr/bin/python3 - "$work/serial" "$work/mpi" <<'PY'
import glob, os, sys
import h5py, numpy as np
a_dir, b_dir = sys.argv[1], sys.argv[2]
files = sorted(os.path.basename(f) for f in glob.glob(a_dir + "/tp-*.h5"))
assert files and files == sorted(os.path.basename(f) for f in glob.glob(b_dir + "/tp-*.h5")), (files, os.listdir(b_dir))
for name in files:
    a, b = h5py.File(os.path.join(a_dir, name)), h5py.File(os.path.join(b_dir, name))
    names = []
    a.visititems(lambda k, o: names.append(k) if isinstance(o, h5py.Dataset) else None)
    other = []
    b.visititems(lambda k, o: other.append(k) if isinstance(o, h5py.Dataset) else None)
    assert names == other, (names, other)
    assert "spectrum/counts" in names, names
    for k in names:
        x, y = a[k][()], b[k][()]
        if k == "run":  # breakages, replicates, wall time, time step, particle steps, set-up time
            assert np.array_equal(x[[0, 1, 3, 4]], y[[0, 1, 3, 4]]), (x, y)
        else:
            assert np.array_equal(x, y), (name, k)
    rounds = a["stop_rule"][()][0]
    assert rounds >= 2, rounds  # the stop rule ran several rounds of 3 replicates over 2 ranks
    print(name, "equal;", int(rounds), "rounds,", len(a["particle_class"]), "particles")
PY
# a node that blocks: every rank stops (exit 2, the located error), no matrix file
set +e
mpirun -np 2 "$exe" matrices "$src/tests/data/coupling/blocked_shelf.yaml" --cache "$work/blocked" > "$work/blocked.out" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "blocked: exit $rc, expected 2"; cat "$work/blocked.out"; exit 1; }
grep -q "blocked_shelf.yaml:8:5: 'units\[1\]': expected a device that passes its flow" "$work/blocked.out"
if ls "$work/blocked"/tp-*.h5 >/dev/null 2>&1; then echo "blocked: a matrix file was written"; exit 1; fi
# other commands refuse several ranks
set +e
mpirun -np 2 "$exe" run "$src/tests/data/coupling/free_drop.yaml" > "$work/run.out" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "only 'sintertwin matrices' runs on several MPI ranks" "$work/run.out"
echo "mpi farm: ok"
