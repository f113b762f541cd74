"""How much of a bed boundary layer's vorticity the analysis stage sees at a given Σ.

Particles on a Σ lattice over a flat bed at z = 0 carry the mean profile of a smooth-wall log
layer, U = (u_τ/κ) ln(z/z0), W = 0, so that ω = ∂U/∂z = u_τ/(κ z) exactly. `sphflume
interpolate` puts them on a 5 mm grid with the flume's settings (first-order interpolation,
h/Σ = 1.5, coverage ≥ 1/2) and its grid-difference ω is compared with u_τ/(κ z) at the
heights of the flume report's near-bed band (1–4 cm above the bed). The ratio does not depend
on u_τ: the interpolation is linear in the velocity.

usage: python examples/log_law_vorticity.py [SPHFLUME] [Σ ...]
needs numpy and netCDF4.
"""
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import netCDF4
import numpy as np

KAPPA, U_TAU, Z0, DEPTH = 0.41, 0.02, 1e-4, 0.14


def lattice_csv(path: Path, spacing: float) -> None:
    nx, nz = int(round(1.0 / spacing)), int(round(DEPTH / spacing))
    with path.open("w") as f:
        f.write("x,z,u,w\n")
        for i in range(nx):
            for j in range(nz):
                x, z = (i + 0.5) * spacing, (j + 0.5) * spacing
                f.write(f"{x},{z},{U_TAU / KAPPA * math.log(z / Z0)},0\n")


def main() -> None:
    binary = sys.argv[1] if len(sys.argv) > 1 else "sphflume"
    spacings = [float(s) for s in sys.argv[2:]] or [0.02, 0.01, 0.005]
    with tempfile.TemporaryDirectory() as tmp:
        for s in spacings:
            csv, nc = Path(tmp) / f"bl_{s}.csv", Path(tmp) / f"bl_{s}.nc"
            lattice_csv(csv, s)
            subprocess.run(
                [binary, "-q", "interpolate", "--input", str(csv), "--grid",
                 f"0.3,0.7,0.005,0,{DEPTH},0.005", "--spacing", str(s), "--hdx", "1.5",
                 "--method", "first-order", "--coverage-min", "0.5", "--fields", "u,w,omega",
                 "--out", str(nc)],
                check=True,
            )
            d = netCDF4.Dataset(nc)
            z = np.asarray(d["z"][:])
            om = np.asarray(d["omega"][:]).squeeze()
            col = om[:, om.shape[1] // 2]
            band = (z >= 0.01 - 1e-9) & (z <= 0.04 + 1e-9)
            ratio = col[band] / (U_TAU / (KAPPA * z[band]))
            print(f"Σ = {s} m: ω / (u_τ/(κ z)) at z = 1–4 cm:",
                  " ".join(f"{r:.2f}" for r in ratio),
                  f"(mean {ratio.mean():.2f})")


if __name__ == "__main__":
    main()
