//! Run outputs beside the snapshots: VTK particle frames with a `.pvd` collection for
//! ParaView, the per-frame diagnostics table, and the analysis stage's NetCDF, VTK image
//! data and figures.

pub mod cf;
mod diagnostics;
pub mod figures;
#[cfg(feature = "vtk")]
pub mod grid_vtk;
pub mod lock;
#[cfg(feature = "netcdf")]
pub mod netcdf;
#[cfg(feature = "vtk")]
pub mod vtk;

pub use diagnostics::DiagnosticsCsv;
#[cfg(feature = "vtk")]
pub use vtk::VtuSeries;
