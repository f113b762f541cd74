"""PySPH's interpolator on the interpolation benchmark's input (as a PySPH user would call it):
pysph.tools.interpolator.Interpolator with method 'shepard' or 'order1' (first order), Wendland
C2 (WendlandQuintic in PySPH's 2-D naming is C2), h = 1.5 Σ, onto the grid at spacing Σ;
vorticity from the order1 gradients PySPH returns is not exposed, so ω is taken by np.gradient
of the interpolated u, w (as for sphflume's `omega`). Times the Interpolator construction and
interpolation of u and w.

usage: python interp_pysph.py PARTICLES.csv N METHOD
Prints one JSON line."""
import json
import sys
import time

import numpy as np
from pysph.base.kernels import WendlandQuintic
from pysph.base.utils import get_particle_array
from pysph.tools.interpolator import Interpolator

path, n, method = sys.argv[1], int(sys.argv[2]), sys.argv[3]
x, z, u, w, m, rho = np.loadtxt(path, delimiter=",", skiprows=1).T
dx = 1.0 / n
pa = get_particle_array(name="fluid", x=x, y=z, u=u, v=w, m=m, rho=rho, h=np.full_like(x, 1.5 * dx))
g = np.arange(0.0, 1.0 + 1e-9, dx)
X, Z = np.meshgrid(g, g)
t0 = time.perf_counter()
ip = Interpolator([pa], x=X.ravel(), y=Z.ravel(), kernel=WendlandQuintic(dim=2), method=method)
ui = ip.interpolate("u").reshape(X.shape)
wi = ip.interpolate("v").reshape(X.shape)
t1 = time.perf_counter()
om = np.gradient(ui, dx, axis=0) - np.gradient(wi, dx, axis=1)
k = 2 * np.pi
ue = np.sin(k * X) * np.cos(k * Z)
oe = -2 * k * np.sin(k * X) * np.sin(k * Z)
inner = (X >= 0.25) & (X <= 0.75) & (Z >= 0.25) & (Z <= 0.75)
print(json.dumps({
    "code": f"PySPH Interpolator ({method})",
    "particles": int(x.size),
    "nodes": int(X.size),
    "seconds": t1 - t0,
    "u_rms_error": float(np.sqrt(np.mean((ui - ue)[inner] ** 2))),
    "omega_rel_rms_error": float(np.sqrt(np.mean((om - oe)[inner] ** 2)) / (4 * np.pi)),
}))
