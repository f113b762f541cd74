//! Still water: a tank at rest must stay at rest (issue criteria: bottom pressure within 2 %
//! of hydrostatic, |v| below 1 % of √(g d), no particle lost or pushed through a wall).
use super::{case_file, CaseDef, CaseRun, Ctx};
use crate::real::{norm, Real};
use crate::solver::{FrameSink, Simulation};

/// Tracks the worst state over a run.
#[derive(Debug, Clone, Default)]
pub struct StillWaterTracker {
    /// Water depth d (m).
    pub depth: Real,
    /// Largest |v| seen (m/s).
    pub max_speed: Real,
    /// Largest |mean bottom-row p / hydrostatic − 1| seen.
    pub max_bottom_dev: Real,
    /// Final mean bottom-row pressure / hydrostatic − 1.
    pub final_bottom_dev: Real,
    /// Wall penetrations.
    pub penetrations: u64,
    /// Particles at the end (to compare with the start).
    pub n_end: usize,
    /// Particles at the start.
    pub n_start: usize,
}

impl StillWaterTracker {
    /// Tracker for depth `d`.
    pub fn new(depth: Real) -> Self {
        Self {
            depth,
            ..Default::default()
        }
    }

    fn record(&mut self, sim: &Simulation) {
        let f = &sim.fluid;
        let s = sim.resolved.scene.fluid.spacing;
        let rho0 = sim.set.eos.rho0;
        let g = norm(sim.set.gravity);
        let (mut sum_p, mut sum_ref) = (0.0, 0.0);
        for i in 0..f.len() {
            self.max_speed = self.max_speed.max(norm(f.vel[i]));
            if f.pos[i][1] < s {
                sum_p += f.p[i] - sim.set.eos.p0;
                // Exact hydrostatic pressure at the particle's own height.
                sum_ref += rho0 * g * (self.depth - f.pos[i][1]);
            }
        }
        let dev = sum_p / sum_ref - 1.0;
        if sim.step > 0 {
            self.max_bottom_dev = self.max_bottom_dev.max(dev.abs());
        }
        self.final_bottom_dev = dev;
        self.penetrations = sim.penetrations;
        if sim.step == 0 {
            self.n_start = f.len();
        }
        self.n_end = f.len();
    }

    /// Measured values (checks in `verification/still_water/case.toml`), each metric name
    /// behind `prefix`.
    pub fn values(&self, out: &mut CaseRun, prefix: &str) {
        let scale = (9.81 * self.depth).sqrt();
        let values = [
            (
                "bottom pressure deviation (worst frame)",
                self.max_bottom_dev,
                "relative",
            ),
            ("max |v| / sqrt(g d)", self.max_speed / scale, "relative"),
            ("wall penetrations", self.penetrations as Real, "count"),
            (
                "particles lost",
                (self.n_start - self.n_end) as Real,
                "count",
            ),
        ];
        for (name, v, unit) in values {
            out.push(&format!("{prefix}{name}"), v, unit);
        }
    }
}

impl FrameSink for StillWaterTracker {
    fn name(&self) -> &'static str {
        "still_water_tracker"
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        self.record(sim);
        Ok(())
    }
}

const SCENE: &str = include_str!("../../pipelines/still_water.toml");

/// The case: resolution = 1/Σ (particles per metre) in the 1 m × 0.5 m tank, at h/Σ = 2
/// (docs/notes.md: the paper's h/Σ = 1.5 has a lattice limit at rest).
pub const CASE: CaseDef = CaseDef {
    name: "still_water",
    spec: case_file!("still_water", "case.toml"),
    scenes: &[("pipelines/still_water.toml", SCENE)],
    run,
};

/// The tank at rest with `extra` settings; the tracker and the simulation's record.
fn run_one(spacing: Real, extra: &[&str], ctx: &Ctx) -> (StillWaterTracker, super::Sim) {
    let mut sets = vec![
        format!("fluid.spacing={spacing}"),
        "physics.hdx=2.0".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let resolved =
        crate::scene::from_str("pipelines/still_water.toml", SCENE, &sets).expect("embedded scene");
    let b = &resolved.scene.fluid.blocks[0];
    let mut tracker = StillWaterTracker::new(b.max[1] - b.min[1]);
    let s = ctx.simulate(
        "pipelines/still_water.toml",
        SCENE,
        &sets,
        &mut [&mut tracker],
    );
    (tracker, s)
}

fn run(spacing_inv: Real, ctx: &Ctx) -> CaseRun {
    let spacing = 1.0 / spacing_inv;
    let (tracker, s) = run_one(spacing, &[], ctx);
    let mut out = CaseRun::new(spacing_inv, format!("Σ = {spacing} m, h/Σ = 2")).with_sim(&s);
    tracker.values(&mut out, "");
    // δ-SPH instead of pressure smoothing: without its hydrostatic correction the diffusion
    // would act on the hydrostatic density gradient and the tank would creep.
    let (tracker, s) = run_one(
        spacing,
        &[
            "physics.pressure_smoothing=false",
            "physics.density_diffusion.delta=0.1",
        ],
        ctx,
    );
    out.add_run(&s);
    tracker.values(&mut out, "δ-SPH: ");
    out
}
