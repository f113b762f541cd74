//! Particle snapshots: one HDF5 file per run, the only link from the solver to offline
//! analysis. Layout (documented in `docs/formats.md`):
//!
//! ```text
//! /                      attrs: format = "sphflume-particles", format_version = 1,
//!                               sphflume_version, scene (resolved TOML text)
//! /frames/000000         attrs: time (s), step
//!   x, z, u, w, rho, p, mass   f64 [n]
//!   id                         u32 [n]
//! ```
//! The file is written as `particles.h5.part` and renamed when the run ends (normally or by
//! the guard), so a file under the final name is always complete.

use crate::real::Real;
use std::path::PathBuf;

#[cfg(feature = "hdf5")]
mod hdf5_io;
#[cfg(feature = "hdf5")]
pub mod xdmf;
#[cfg(feature = "hdf5")]
pub use hdf5_io::{Hdf5Reader, Hdf5Writer};

/// Errors reading or writing snapshots.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// An HDF5 call failed.
    #[error("{path}: {what}: {message}")]
    Hdf5 {
        /// File.
        path: PathBuf,
        /// Dataset, group or attribute involved.
        what: String,
        /// Library message.
        message: String,
    },
    /// The file is not a sphflume snapshot or is inconsistent.
    #[error("{path}: {what}: expected {expected}, found {found}")]
    Format {
        /// File.
        path: PathBuf,
        /// Dataset or attribute.
        what: String,
        /// What was expected.
        expected: String,
        /// What was found.
        found: String,
    },
}

/// One particle frame, as stored.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Time (s).
    pub time: Real,
    /// Step number.
    pub step: u64,
    /// x (m).
    pub x: Vec<Real>,
    /// z (m).
    pub z: Vec<Real>,
    /// Horizontal velocity (m/s).
    pub u: Vec<Real>,
    /// Vertical velocity (m/s).
    pub w: Vec<Real>,
    /// Density (kg/m³).
    pub rho: Vec<Real>,
    /// Pressure (Pa).
    pub p: Vec<Real>,
    /// Mass (kg/m).
    pub mass: Vec<Real>,
    /// Particle ids.
    pub id: Vec<u32>,
    /// Turbulent kinetic energy k (m²/s²); empty without turbulence.
    pub k: Vec<Real>,
    /// Dissipation rate ε (m²/s³); empty without turbulence.
    pub eps: Vec<Real>,
    /// Eddy viscosity ν_T (m²/s); empty without turbulence. Stored because a limiter makes
    /// it depend on the velocity gradient, not on k and ε alone.
    pub nut: Vec<Real>,
}

impl Frame {
    /// Frame of a running simulation.
    pub fn from_sim(sim: &crate::solver::Simulation) -> Self {
        let f = &sim.fluid;
        Self {
            time: sim.t,
            step: sim.step,
            x: f.pos.iter().map(|p| p[0]).collect(),
            z: f.pos.iter().map(|p| p[1]).collect(),
            u: f.vel.iter().map(|v| v[0]).collect(),
            w: f.vel.iter().map(|v| v[1]).collect(),
            rho: f.rho.clone(),
            p: f.p.clone(),
            mass: f.mass.clone(),
            id: f.id.clone(),
            k: f.turb.as_ref().map_or_else(Vec::new, |t| t.k.clone()),
            eps: f.turb.as_ref().map_or_else(Vec::new, |t| t.eps.clone()),
            nut: f.turb.as_ref().map_or_else(Vec::new, |t| t.nut.clone()),
        }
    }

    /// The real-valued arrays by their dataset names, in file order.
    pub fn real_arrays(&self) -> [(&'static str, &[Real]); 10] {
        [
            ("x", &self.x),
            ("z", &self.z),
            ("u", &self.u),
            ("w", &self.w),
            ("rho", &self.rho),
            ("p", &self.p),
            ("mass", &self.mass),
            ("k", &self.k),
            ("eps", &self.eps),
            ("nut", &self.nut),
        ]
    }
}
