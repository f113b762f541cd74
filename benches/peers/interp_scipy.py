"""The Python peer of `sphflume interpolate`: what a Python user would write with scipy and
numpy. Shepard-normalised SPH interpolation (Wendland C2, support 2h, h = 1.5 Σ) of u, w
onto a grid at spacing Σ with a cKDTree sparse distance matrix, vorticity by np.gradient.
Times the interpolation (tree builds, query, sums), not the CSV read. Also reads sphflume's
NetCDF of the same input and reports both errors against the analytic Taylor–Green cell.

usage: python interp_scipy.py PARTICLES.csv N [SPHFLUME.nc ...]
       python interp_scipy.py PARTICLES.csv N --write OUT.nc
Prints one JSON line per result. With --write the fields go to a NetCDF file (u, w, omega,
coverage, as `sphflume interpolate` writes them) and nothing is compared, so that the whole
process, timed from outside, is the peer of the whole `sphflume interpolate` command."""
import json
import sys
import time

import numpy as np
import scipy.sparse
from scipy.spatial import cKDTree

path, n = sys.argv[1], int(sys.argv[2])
others = sys.argv[3:]
write = None
if others[:1] == ["--write"]:
    write, others = others[1], []
data = np.loadtxt(path, delimiter=",", skiprows=1)
x, z, u, w, m, rho = data.T
dx = 1.0 / n
h = 1.5 * dx
vol = m / rho
gx = np.arange(0.0, 1.0 + 1e-9, dx)
gz = np.arange(0.0, 1.0 + 1e-9, dx)
X, Z = np.meshgrid(gx, gz)


def analytic():
    k = 2 * np.pi
    return (np.sin(k * X) * np.cos(k * Z), -2 * k * np.sin(k * X) * np.sin(k * Z))


def errors(ui, om):
    ue, oe = analytic()
    inner = (X >= 0.25) & (X <= 0.75) & (Z >= 0.25) & (Z <= 0.75)
    eu = np.sqrt(np.nanmean((ui - ue)[inner] ** 2))
    eo = np.sqrt(np.nanmean((om - oe)[inner] ** 2)) / (4 * np.pi)
    return eu, eo


t0 = time.perf_counter()
ptree = cKDTree(np.column_stack([x, z]))
gtree = cKDTree(np.column_stack([X.ravel(), Z.ravel()]))
D = gtree.sparse_distance_matrix(ptree, 2 * h, output_type="coo_matrix")
q = D.data / h
W = 7.0 / (4.0 * np.pi * h * h) * (1 - q / 2) ** 4 * (2 * q + 1)
Wm = scipy.sparse.csr_matrix((W * vol[D.col], (D.row, D.col)), shape=(X.size, x.size))
s0 = np.asarray(Wm.sum(axis=1)).ravel()
with np.errstate(invalid="ignore", divide="ignore"):
    ui = (Wm @ u) / s0
    wi = (Wm @ w) / s0
ui[s0 < 0.1] = np.nan
wi[s0 < 0.1] = np.nan
ui = ui.reshape(X.shape)
wi = wi.reshape(X.shape)
om = np.gradient(ui, dx, axis=0) - np.gradient(wi, dx, axis=1)
t1 = time.perf_counter()
if write:
    import netCDF4

    with netCDF4.Dataset(write, "w") as ds:
        ds.createDimension("x", gx.size)
        ds.createDimension("z", gz.size)
        ds.createVariable("x", "f8", ("x",))[:] = gx
        ds.createVariable("z", "f8", ("z",))[:] = gz
        for name, v in [("u", ui), ("w", wi), ("omega", om), ("coverage", s0.reshape(X.shape))]:
            ds.createVariable(name, "f8", ("z", "x"))[:] = v
    print(json.dumps({"code": "scipy cKDTree + numpy (Shepard), written", "particles": int(x.size), "nodes": int(X.size), "seconds": t1 - t0}))
    sys.exit(0)
eu, eo = errors(ui, om)
print(json.dumps({"code": "scipy cKDTree + numpy (Shepard)", "particles": int(x.size), "nodes": int(X.size), "seconds": t1 - t0, "u_rms_error": eu, "omega_rel_rms_error": eo}))

for nc in others:
    import xarray as xr

    with xr.open_dataset(nc) as ds:
        ui = ds["u"].values[0]
        for var in ["omega", "omega_kernel"]:
            eu, eo = errors(ui, ds[var].values[0])
            print(json.dumps({"code": "sphflume " + nc, "vorticity": var, "u_rms_error": eu, "omega_rel_rms_error": eo, "source": ds.attrs["scene"][:200]}))
