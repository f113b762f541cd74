//! Dam break (n² = 2: column a wide, 2a high, tank 4a) against Martin & Moyce (1952) and
//! Koshizuka & Oka (1996). Criteria: VERIFICATION-NOTES §1 and §7 (DB-1 … DB-3).
use super::reference::{interp, parse_xy, KO_FRONT, MM_FRONT, MM_HEIGHT};
use super::Metric;
use crate::real::Real;
use crate::solver::{FrameSink, Simulation};

/// Records front and back-wall height after every step.
#[derive(Debug, Default, Clone)]
pub struct DamBreakTracker {
    /// Column width a (m).
    pub a: Real,
    /// (t, front z/a, height η/(2a)).
    pub history: Vec<(Real, Real, Real)>,
    /// Largest |v|/c seen, and the largest before the front reaches Z = 3.9.
    pub max_mach: [Real; 2],
}

impl DamBreakTracker {
    /// Tracker for a column of width `a`.
    pub fn new(a: Real) -> Self {
        Self {
            a,
            history: Vec::new(),
            max_mach: [0.0; 2],
        }
    }

    fn record(&mut self, sim: &Simulation) {
        let s = sim.resolved.scene.fluid.spacing;
        let (mut front, mut height) = (Real::MIN, 0.0);
        for p in &sim.fluid.pos {
            front = front.max(p[0]);
            if p[0] < s {
                height = Real::max(height, p[1]);
            }
        }
        // A particle stands for a cell of side Σ: the fluid edge is Σ/2 beyond its centre.
        let z = (front + 0.5 * s) / self.a;
        self.history
            .push((sim.t, z, (height + 0.5 * s) / (2.0 * self.a)));
        let mach = sim.diagnostics().max_mach;
        self.max_mach[0] = self.max_mach[0].max(mach);
        if z <= 3.9 {
            self.max_mach[1] = self.max_mach[1].max(mach);
        }
    }
}

impl FrameSink for DamBreakTracker {
    fn name(&self) -> &'static str {
        "dam_break_tracker"
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        if sim.step == 0 {
            self.record(sim);
        }
        Ok(())
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        self.record(sim);
        Ok(())
    }
}

/// Front and height errors of one run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DamBreakErrors {
    /// Best time shift ΔT (simulation later by ΔT) for the MM front.
    pub shift: Real,
    /// rms relative front error after the shift.
    pub front_rms: Real,
    /// max relative front error after the shift.
    pub front_max: Real,
    /// Raw (unshifted) relative front error range [min, max].
    pub front_raw: [Real; 2],
    /// max relative residual-height error, τ ∈ [0.5, 2.5].
    pub height_max: Real,
    /// K&O front rms after its own best shift (reported, not gated).
    pub ko_rms: Real,
    /// K&O best shift.
    pub ko_shift: Real,
    /// Largest Mach number over the run and before the front reaches Z = 3.9.
    pub max_mach: [Real; 2],
}

/// Table points compared: T ∈ [0.8, 3.3] (DB-1/DB-2) and, because the tank is 4a long,
/// only fronts that have not reached the far wall (Z ≤ 3.9).
fn front_points(table: &[(Real, Real)]) -> Vec<(Real, Real)> {
    table
        .iter()
        .copied()
        .filter(|&(t, z)| (0.8..=3.3).contains(&t) && z <= 3.9)
        .collect()
}

fn shifted_errors(
    sim_tz: &[(Real, Real)],
    pts: &[(Real, Real)],
    shift: Real,
) -> Option<(Real, Real)> {
    let mut sq = 0.0;
    let mut mx: Real = 0.0;
    for &(t, z) in pts {
        let zs = interp(sim_tz, t - shift)?;
        let e = (zs - z) / z;
        sq += e * e;
        mx = mx.max(e.abs());
    }
    Some(((sq / pts.len() as Real).sqrt(), mx))
}

/// Best shift over a window wider than the criterion, so that "shift ∈ [0, 0.35]" is a
/// real test: ΔT is searched in [−0.5, 1.0] by 0.001.
fn best_shift(sim_tz: &[(Real, Real)], pts: &[(Real, Real)]) -> (Real, Real, Real) {
    let mut best = (Real::NAN, Real::INFINITY, Real::INFINITY);
    for k in 0..=1500 {
        let s = -0.5 + k as Real * 0.001;
        if let Some((rms, mx)) = shifted_errors(sim_tz, pts, s) {
            if rms < best.1 {
                best = (s, rms, mx);
            }
        }
    }
    best
}

impl DamBreakTracker {
    /// Errors against the references.
    pub fn errors(&self) -> DamBreakErrors {
        let g = 9.81;
        let ts = (2.0 * g / self.a).sqrt();
        let tau_s = (g / self.a).sqrt();
        let front: Vec<(Real, Real)> = self.history.iter().map(|&(t, z, _)| (t * ts, z)).collect();
        let height: Vec<(Real, Real)> = self
            .history
            .iter()
            .map(|&(t, _, h)| (t * tau_s, h))
            .collect();
        let mm = front_points(&parse_xy(MM_FRONT));
        let (shift, front_rms, front_max) = best_shift(&front, &mm);
        let mut raw = [Real::INFINITY, Real::NEG_INFINITY];
        for &(t, z) in &mm {
            if let Some(zs) = interp(&front, t) {
                let e = (zs - z) / z;
                raw = [raw[0].min(e), raw[1].max(e)];
            }
        }
        let mut height_max: Real = 0.0;
        for (tau, h) in parse_xy(MM_HEIGHT) {
            if (0.5..=2.5).contains(&tau) {
                match interp(&height, tau) {
                    Some(hs) => height_max = height_max.max(((hs - h) / h).abs()),
                    None => height_max = Real::INFINITY,
                }
            }
        }
        let ko = front_points(&parse_xy(KO_FRONT));
        let (ko_shift, ko_rms, _) = best_shift(&front, &ko);
        DamBreakErrors {
            shift,
            front_rms,
            front_max,
            front_raw: raw,
            height_max,
            ko_rms,
            ko_shift,
            max_mach: self.max_mach,
        }
    }
}

impl DamBreakErrors {
    /// The gated metrics with their tolerances (VERIFICATION-NOTES §7).
    pub fn metrics(&self) -> Vec<Metric> {
        vec![
            Metric::range(
                "DB-2 best time shift ΔT",
                self.shift,
                0.0,
                0.35,
                "T units",
                "published SPH/MPS shifts 0.21–0.27",
            ),
            Metric::max(
                "DB-2 front rms after shift",
                self.front_rms,
                0.03,
                "relative",
                "published computations 1.6 %",
            ),
            Metric::max(
                "DB-2 front max after shift",
                self.front_max,
                0.05,
                "relative",
                "published computations 3.0 %",
            ),
            Metric::range(
                "DB-1 raw front error (min)",
                self.front_raw[0],
                -0.05,
                0.22,
                "relative",
                "inter-experiment scatter",
            ),
            Metric::range(
                "DB-1 raw front error (max)",
                self.front_raw[1],
                -0.05,
                0.22,
                "relative",
                "worst published +20 %",
            ),
            Metric::max(
                "DB-3 residual height max, τ∈[0.5,2.5]",
                self.height_max,
                0.05,
                "relative",
                "Violeau SPH 3 %",
            ),
            Metric::report("K&O front rms after shift", self.ko_rms, "relative"),
            Metric::report("K&O best shift", self.ko_shift, "T units"),
            Metric::max(
                "max Mach while the front is compared",
                self.max_mach[1],
                0.1,
                "|v|/c",
                "Monaghan's 1 % density bound",
            ),
            Metric::report("max Mach over the run", self.max_mach[0], "|v|/c"),
        ]
    }
}
