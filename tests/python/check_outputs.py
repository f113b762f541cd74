"""Real clients read sphflume's outputs: VTK's own XML reader (what ParaView uses) opens every
.vtu frame listed in particles.pvd, and h5py reads particles.h5 with the documented layout.

usage: python tests/python/check_outputs.py OUT_DIR  (OUT_DIR from `sphflume run --out OUT_DIR`)
Prints 'N passed, M failed' and exits non-zero on any failure."""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
from checks import Checks
import vtk

out = Path(sys.argv[1])
check = Checks()


pvd = ET.parse(out / "particles.pvd").getroot()
entries = [(float(d.get("timestep")), d.get("file")) for d in pvd.iter("DataSet")]
check("pvd lists frames", len(entries) >= 2)
check("pvd times increase", all(a[0] < b[0] for a, b in zip(entries, entries[1:])))
with h5py.File(out / "particles.h5", "r") as f:
    check("format attribute", f.attrs["format"] == "sphflume-particles")
    check("scene attribute holds the resolved scene", "[derived]" in f.attrs["scene"])
    names = sorted(f["frames"])
    check("same frame count in h5 and pvd", len(names) == len(entries))
    for (t, file), name in zip(entries, names):
        g = f["frames"][name]
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(str(out / file))
        r.Update()
        grid = r.GetOutput()
        n = grid.GetNumberOfPoints()
        check(f"{file} has the h5 particle count", n == g["x"].shape[0])
        check(f"{file} time matches", abs(g.attrs["time"] - t) < 1e-8)
        pd = grid.GetPointData()
        arrays = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]
        check(f"{file} arrays", arrays == ["velocity", "rho", "p", "mass", "id"])
        pts = np.array([grid.GetPoint(i)[:2] for i in range(n)])
        check(f"{file} positions equal the h5 frame", np.allclose(pts[:, 0], g["x"][:]) and np.allclose(pts[:, 1], g["z"][:]))
        check(f"{name} lengths agree", all(g[k].shape == g["x"].shape for k in ["z", "u", "w", "rho", "p", "mass", "id"]))
check.finish()
