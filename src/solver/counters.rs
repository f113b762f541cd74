//! Per-pass wall-clock timing (printed as a table at the end of a run).
use std::time::{Duration, Instant};

/// The timed passes, in table order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Ghost generation, repositioning and state.
    Ghosts,
    /// The cell list.
    CellList,
    /// Neighbour search and kernel evaluation on the pairs.
    NeighbourList,
    /// Correction matrices, continuity, XSPH, density diffusion.
    Kinematics,
    /// Pressure and viscous forces, wall friction.
    Forces,
    /// k-ε: velocity gradient, its filter, production and diffusion of k and ε.
    Turbulence,
    /// Pressure smoothing.
    Smoothing,
    /// Kick, drift, damping, shifting and the k-ε update.
    Update,
    /// The stability guard.
    Guard,
    /// Frames, the online analysis and checkpoints.
    Output,
}

/// Names of the timed passes, in the order of [`Pass`].
pub const PASSES: [&str; 10] = [
    "ghosts",
    "cell list",
    "neighbour list",
    "correction+continuity",
    "forces",
    "turbulence",
    "smoothing",
    "update",
    "guard",
    "output",
];

/// Accumulated time per pass.
#[derive(Debug, Clone, Default)]
pub struct Counters {
    /// Seconds per entry of [`PASSES`].
    pub time: [Duration; PASSES.len()],
    /// Pair interactions visited by pair loops (for pairs/s).
    pub pair_visits: u64,
    /// Fluid-particle force evaluations (one per fluid particle per force pass).
    pub force_evals: u64,
    /// Steps taken.
    pub steps: u64,
}

impl Counters {
    /// Run `f`, adding its duration to `pass`.
    #[inline]
    pub fn timed<T>(&mut self, pass: Pass, f: impl FnOnce() -> T) -> T {
        let t0 = Instant::now();
        let r = f();
        self.add(pass, t0.elapsed());
        r
    }

    /// Add `d` to `pass`.
    #[inline]
    pub fn add(&mut self, pass: Pass, d: Duration) {
        self.time[pass as usize] += d;
    }

    /// Total timed seconds.
    pub fn total(&self) -> Duration {
        self.time.iter().sum()
    }

    /// A plain-text table of the passes.
    pub fn table(&self) -> String {
        let total = self.total().as_secs_f64().max(1e-12);
        let mut s = format!("{:<24}{:>12}{:>9}\n", "pass", "seconds", "share");
        for (name, t) in PASSES.iter().zip(&self.time) {
            let secs = t.as_secs_f64();
            s += &format!("{:<24}{:>12.3}{:>8.1}%\n", name, secs, 100.0 * secs / total);
        }
        s += &format!("{:<24}{:>12.3}\n", "total", total);
        s
    }
}
