#!/usr/bin/env python3
"""Where the fines lie in a settled bunker pile, and where each tenth of its discharge came from.

Reads a `*.pile.vtp` that the `dem` segregation source writes beside its profile (the spheres' centres with
their diameter and the discharged fraction at their turn) and prints, by mass (a sphere's mass ~ d^3):
  - the fines (spheres of `--fine` and finer, default 16 mm) by zone: thirds of the distance |x| from the
    outlet's axis or the slot's plane to the wall, halves by the median height;
  - the fines by thirds of the model's width along the belt (x from against the conveying direction to with it);
  - per tenth of the discharge: its fines and where its particles lay (mean x, |x| and z).
Usage: python3 scripts/pile_zones.py FILE.pile.vtp [--fine 0.016]   (needs the vtk module: python3-vtk9 or
ParaView's pvpython)
"""
import argparse

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("pile")
ap.add_argument("--fine", type=float, default=0.016, help="largest fine sphere diameter [m]")
a = ap.parse_args()
r = vtk.vtkXMLPolyDataReader()
r.SetFileName(a.pile)
r.Update()
pd = r.GetOutput()
x = vtk_to_numpy(pd.GetPoints().GetData())
d = vtk_to_numpy(pd.GetPointData().GetArray("diameter"))
f = vtk_to_numpy(pd.GetPointData().GetArray("discharged_fraction"))
fine = d <= a.fine + 1e-4
m = d ** 3


def pct(sel):
    return 100.0 * m[sel & fine].sum() / m[sel].sum()


ax, z = np.abs(x[:, 0]), x[:, 2]
zmid, wmax = np.median(z), ax.max()
halves = (("upper", z >= zmid), ("lower", z < zmid))
print("fines by zone (thirds from the axis to the wall):",
      " / ".join(h + " " + ", ".join(f"{pct(s & (ax >= wmax * k / 3) & (ax <= wmax * (k + 1) / 3)):.0f}" for k in range(3)) + " %"
                 for h, s in halves))
lo, hi = x[:, 0].min(), x[:, 0].max()
print("fines by thirds along the belt (upstream, centre, downstream):",
      " / ".join(h + " " + ", ".join(f"{pct(s & (x[:, 0] >= lo + (hi - lo) * k / 3) & (x[:, 0] <= lo + (hi - lo) * (k + 1) / 3)):.0f}" for k in range(3)) + " %"
                 for h, s in (("all", np.ones(len(d), bool)),) + halves))
for t in range(10):
    s = (f >= t / 10) & (f < (t + 1) / 10)
    w = m[s] / m[s].sum()
    print(f"tenth {t + 1}: fines {pct(s):.0f} %, x {100 * (w * x[s, 0]).sum():+.0f} cm, |x| {100 * (w * ax[s]).sum():.0f} cm, z {100 * (w * z[s]).sum():+.0f} cm")
