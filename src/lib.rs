//! # sphflume
//!
//! A 2D weakly-compressible SPH (WCSPH) numerical wave flume and a Lagrangian-to-Eulerian
//! analysis pipeline, after De Padova et al. (2018), *Water* 10, 387.
//!
//! The modules follow the pipeline:
//!
//! ```text
//! scene (TOML) ─▶ particles, kernel, neighbours ─▶ physics, boundary, integrator ─▶ solver
//!      ─▶ snapshot (HDF5) / output (VTK, diagnostics) ─▶ analysis ─▶ verify (on top)
//! ```
//!
//! Features: `hdf5` (particle snapshots), `vtk` (ParaView output); both on by default.
#![warn(missing_docs)]
#![deny(bare_trait_objects)]

pub mod analysis;
pub mod boundary;
pub mod dispersion;
pub mod durable;
pub mod grid;
pub mod integrator;
pub mod job;
pub mod kernel;
pub mod neighbours;
pub mod output;
pub mod particles;
pub mod physics;
pub mod real;
pub mod scene;
pub mod snapshot;
pub mod solver;
pub mod verify;

/// Crate version and git revision (set by build.rs), e.g. `0.1.0 (abc1234)`.
pub const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (",
    env!("SPHFLUME_GIT_REV"),
    ")"
);
