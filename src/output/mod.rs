//! Run outputs beside the snapshots: VTK particle frames with a `.pvd` collection for
//! ParaView, the per-frame diagnostics table, and the analysis stage's NetCDF, VTK image
//! data and figures.

mod diagnostics;
pub mod figures;
#[cfg(feature = "vtk")]
pub mod grid_vtk;
#[cfg(feature = "netcdf")]
pub mod netcdf;
#[cfg(feature = "vtk")]
pub mod vtk;

pub use diagnostics::DiagnosticsCsv;
#[cfg(feature = "vtk")]
pub use vtk::VtuSeries;

use std::io::Write;
use std::path::Path;

/// Write `contents` to `path` through a temporary file and a rename, so that readers never
/// see a half-written file under the final name.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let tmp = crate::snapshot::part_path(path);
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_data()?;
    }
    std::fs::rename(&tmp, path)
}
