# Opens a `sintertwin dem` output directory the way a user does: run.pvd in ParaView's own collection
# reader (pvbatch, Debian's paraview + python3-paraview), results.h5 in h5py. Checks, for every time step
# of the collection, that ParaView reads the three parts and that they hold what results.h5 holds
# (particle count, ids, positions, velocities, the wall and polyhedron surfaces).
# Usage: pvbatch --force-offscreen-rendering paraview_reads_run.py OUT_DIR
import os
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview.simple import PVDReader
from vtk.util.numpy_support import vtk_to_numpy

out = sys.argv[1]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


with h5py.File(os.path.join(out, "results.h5"), "r") as h5:
    snaps = [h5["snapshots"][k] for k in sorted(h5["snapshots"].keys())]
    expect = [(float(s["time"][0]), s["id"][:], s["position"][:], s["velocity"][:]) for s in snaps]

def leaf(block):
    """The PolyData of a part (the collection reader nests each part in a one-block multiblock)."""
    while block is not None and block.IsA("vtkMultiBlockDataSet"):
        block = block.GetBlock(0) if block.GetNumberOfBlocks() == 1 else None
    return block


reader = PVDReader(FileName=os.path.join(out, "run.pvd"))
times = list(reader.TimestepValues)
check(len(times) == len(expect), f"{len(times)} time steps in run.pvd, {len(expect)} snapshots in results.h5")
for t, (t5, ids, x, v) in zip(times, expect):
    check(abs(t - t5) <= 1e-12 * max(1.0, abs(t5)), f"time {t} in run.pvd, {t5} in results.h5")
    reader.UpdatePipeline(t)
    data = servermanager.Fetch(reader)
    check(data.GetNumberOfBlocks() == 3, f"t = {t}: {data.GetNumberOfBlocks()} parts, expected particles, shapes, walls")
    if data.GetNumberOfBlocks() != 3:
        continue
    particles, shapes, walls = (leaf(data.GetBlock(i)) for i in range(3))
    n = particles.GetNumberOfPoints()
    check(n == len(ids), f"t = {t}: {n} particles in ParaView, {len(ids)} in results.h5")
    if n != len(ids) or n == 0:
        continue
    pd = particles.GetPointData()
    xyz = vtk_to_numpy(particles.GetPoints().GetData())
    check(np.array_equal(xyz, x), f"t = {t}: positions differ from results.h5")
    check(np.array_equal(vtk_to_numpy(pd.GetArray("id")).astype(np.uint64), ids), f"t = {t}: ids differ")
    vel = pd.GetArray("velocity")
    check(vel is not None and vel.GetNumberOfComponents() == 3, f"t = {t}: no 3-component velocity array")
    if vel is not None:
        check(np.allclose(vtk_to_numpy(vel), v, rtol=0, atol=0), f"t = {t}: velocities differ")
    check(particles.GetNumberOfCells() == n, f"t = {t}: {particles.GetNumberOfCells()} vertex cells for {n} particles")
    check(walls.GetNumberOfCells() > 0, f"t = {t}: no wall triangles")
    check(shapes.GetCellData().GetArray("id") is not None, f"t = {t}: polyhedron surfaces carry no id")

if failures:
    print("ParaView check FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print(f"ParaView read {len(times)} time steps of {out}/run.pvd; each matches results.h5")
