//! The analysis stage: particles to Eulerian fields.
//!
//! ```text
//! cloud (HDF5 / CSV / VTU / running solver) ─▶ interp (cell gather or kiddo tree)
//!   ─▶ fields on named grids, gauges, profiles ─▶ derived (vorticity) ─▶ surface (Uₛ, breaking)
//!   ─▶ average (time, phase; Welford) ─▶ output (NetCDF CF-1.10, VTK .vti/.vtp, figures)
//! ```
//! The same [`pipeline::Analyzer`] runs online inside `sphflume run` and offline in
//! `sphflume analyze`, so both give the same fields.
pub mod average;
pub mod bench_field;
pub mod cloud;
pub mod derived;
pub mod driver;
pub mod elevation;
pub mod flume_report;
pub use crate::grid;
pub mod interp;
#[cfg(feature = "netcdf")]
pub mod layouts;
pub mod pipeline;
#[cfg(feature = "netcdf")]
pub mod plots;
pub mod series;
pub use crate::scene::analysis as spec;
pub mod surface;
pub mod tree;
pub mod waves;
pub mod willmott;
