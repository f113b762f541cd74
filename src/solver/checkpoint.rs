//! Checkpoints: the complete state of a run (solver, frame schedule, every sink's state) in
//! one file, so that `sphflume run --resume DIR` continues bitwise as if never stopped.
//!
//! The integrator has no random state; what carries over between steps is the particles,
//! t, step, the last Δt and |a|max (the next Δt depends on them), the penetration count,
//! and the leapfrog's stored half-drift rates. Ghosts, cells and neighbour lists are rebuilt
//! from positions at every stage, so they are not stored.
use super::Simulation;
use crate::particles::FluidParticles;
use crate::real::{Real, Vec2};
use serde::{Deserialize, Serialize};
use std::path::Path;

const MAGIC: &[u8; 16] = b"sphflume-ckpt-1\n";

/// The solver's state between two steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverState {
    /// Fluid particles in their current order.
    pub fluid: FluidParticles,
    /// Time (s).
    pub t: Real,
    /// Steps taken.
    pub step: u64,
    /// Last Δt (s).
    pub dt: Real,
    /// |a|max of the last force pass (m/s²).
    pub acc_max: Real,
    /// Wall penetrations corrected so far.
    pub penetrations: u64,
    /// Leapfrog: the last second-half-drift rates, when valid.
    pub rates: Option<(Vec<Vec2>, Vec<Real>)>,
}

/// Where the run loop is in its frame and checkpoint schedules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Schedule {
    /// Next frame time per sink (s).
    pub next: Vec<Real>,
    /// Step of the last output-schedule frame.
    pub last_frame_step: u64,
    /// Output-schedule frames so far.
    pub frames: u64,
    /// Next checkpoint time (s).
    pub next_checkpoint: Real,
}

/// Everything needed to continue a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Build that wrote it.
    pub version: String,
    /// The resolved scene (TOML).
    pub scene: String,
    /// Solver state.
    pub solver: SolverState,
    /// Run-loop schedule.
    pub schedule: Schedule,
    /// Each sink's state by sink name.
    pub sinks: Vec<(String, Vec<u8>)>,
}

impl Checkpoint {
    /// Write atomically (temporary name, then rename): a checkpoint on disk is always whole.
    pub fn write(&self, path: &Path) -> Result<(), String> {
        let mut bytes = MAGIC.to_vec();
        bytes.extend(postcard::to_stdvec(self).map_err(|e| format!("{}: {e}", path.display()))?);
        crate::output::write_atomic(path, &bytes).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Read and check the magic header.
    pub fn read(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(format!(
                "{}: not a sphflume checkpoint (expected the header {:?})",
                path.display(),
                String::from_utf8_lossy(MAGIC).trim()
            ));
        }
        postcard::from_bytes(&bytes[MAGIC.len()..])
            .map_err(|e| format!("{}: damaged checkpoint: {e}", path.display()))
    }

    /// The state stored for sink `name`.
    pub fn sink(&self, name: &str) -> Option<&[u8]> {
        self.sinks
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, b)| b.as_slice())
    }
}

impl Simulation {
    /// The state to store in a checkpoint.
    pub fn save_state(&self) -> SolverState {
        SolverState {
            fluid: self.fluid.clone(),
            t: self.t,
            step: self.step,
            dt: self.dt,
            acc_max: self.acc_max,
            penetrations: self.penetrations,
            rates: self
                .rates_valid
                .then(|| (self.ws.vx.clone(), self.ws.drho.clone())),
        }
    }

    /// Continue from `s` (the simulation must be built from the same scene).
    pub fn restore_state(&mut self, s: SolverState) -> Result<(), String> {
        let n = s.fluid.len();
        if n != self.fluid.len() {
            return Err(format!(
                "checkpoint holds {n} fluid particles, the scene makes {}",
                self.fluid.len()
            ));
        }
        let f = &s.fluid;
        for (what, len) in [
            ("vel", f.vel.len()),
            ("rho", f.rho.len()),
            ("p", f.p.len()),
            ("mass", f.mass.len()),
            ("id", f.id.len()),
        ] {
            if len != n {
                return Err(format!("checkpoint: {what} has {len} values, pos has {n}"));
            }
        }
        self.fluid = s.fluid;
        self.t = s.t;
        self.step = s.step;
        self.dt = s.dt;
        self.acc_max = s.acc_max;
        self.penetrations = s.penetrations;
        self.rates_valid = false;
        if let Some((vx, drho)) = s.rates {
            if vx.len() != n || drho.len() != n {
                return Err("checkpoint: stored rates do not match the particles".into());
            }
            self.ws.vx = vx;
            self.ws.drho = drho;
            self.rates_valid = true;
        }
        Ok(())
    }
}
