//! Still water: a tank at rest must stay at rest (acceptance criteria: bottom pressure within 2 %
//! of hydrostatic, |v| below 1 % of √(g d), no particle lost or pushed through a wall).
use super::{case_file, CaseDef, CaseRun, Ctx};
use crate::real::{norm, Real};
use crate::solver::{FrameSink, Simulation};

/// Tracks the worst state over a run.
#[derive(Debug, Clone, Default)]
pub struct StillWaterTracker {
    /// Water depth d (m).
    pub depth: Real,
    /// |g| of the run (m/s²).
    pub g: Real,
    /// Largest |v| seen (m/s).
    pub max_speed: Real,
    /// Largest |mean bottom-row p / hydrostatic − 1| seen.
    pub max_bottom_dev: Real,
    /// Final mean bottom-row pressure / hydrostatic − 1.
    pub final_bottom_dev: Real,
    /// Wall penetrations.
    pub penetrations: u64,
    /// The tank: the bounding box of the scene's wall points, [x_min, x_max, z_min].
    pub tank: [Real; 3],
    /// Most particles outside the tank in any frame, by position alone (independent of the
    /// solver's penetration correction, which would fold them back unseen).
    pub outside: usize,
}

impl StillWaterTracker {
    /// Tracker for depth `d`.
    pub fn new(depth: Real, tank: [Real; 3]) -> Self {
        Self {
            depth,
            tank,
            max_speed: super::EMPTY,
            max_bottom_dev: super::EMPTY,
            ..Default::default()
        }
    }

    fn record(&mut self, sim: &Simulation) {
        let f = &sim.fluid;
        let s = sim.resolved.scene.fluid.spacing;
        let rho0 = sim.set.eos.rho0;
        let g = norm(sim.set.gravity);
        self.g = g;
        let (mut sum_p, mut sum_ref) = (0.0, 0.0);
        for i in 0..f.len() {
            self.max_speed = super::worst(self.max_speed, norm(f.vel[i]));
            if f.pos[i][1] < s {
                sum_p += f.p[i] - sim.set.eos.p0;
                // Exact hydrostatic pressure at the particle's own height.
                sum_ref += rho0 * g * (self.depth - f.pos[i][1]);
            }
        }
        let dev = sum_p / sum_ref - 1.0;
        if sim.step > 0 {
            self.max_bottom_dev = super::worst(self.max_bottom_dev, dev.abs());
        }
        self.final_bottom_dev = dev;
        self.penetrations = sim.penetrations;
        let [x0, x1, z0] = self.tank;
        let outside = f
            .pos
            .iter()
            .filter(|p| !(p[0] >= x0 && p[0] <= x1 && p[1] >= z0))
            .count();
        self.outside = self.outside.max(outside);
    }

    /// Measured values (checks in `verification/still_water/case.toml`), each metric name
    /// behind `prefix`.
    pub fn values(&self, out: &mut CaseRun, prefix: &str) {
        let scale = (self.g * self.depth).sqrt();
        let values = [
            (
                "bottom pressure deviation (worst frame)",
                self.max_bottom_dev,
                "relative",
            ),
            ("max |v| / sqrt(g d)", self.max_speed / scale, "relative"),
            ("wall penetrations", self.penetrations as Real, "count"),
            (
                "particles outside the tank (worst frame)",
                self.outside as Real,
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

/// The case: resolution = 1/Σ (particles per metre) in the 1 m × 0.5 m tank, with the flume's
/// scheme, and at h/Σ = 2 beside it (docs/notes.md: a square lattice at h/Σ = 1.5 has a
/// shear mode at rest).
pub const CASE: CaseDef = CaseDef {
    name: "still_water",
    spec: case_file!("still_water", "case.toml"),
    scenes: &[("pipelines/still_water.toml", SCENE)],
    run,
};

/// The tank at rest with `extra` settings; the tracker and the simulation's record.
fn run_one(spacing: Real, extra: &[&str], ctx: &Ctx) -> (StillWaterTracker, super::Sim) {
    let mut sets = vec![format!("fluid.spacing={spacing}")];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let resolved = ctx.resolve("pipelines/still_water.toml", SCENE, &sets);
    let b = &resolved.scene.fluid.blocks[0];
    let pts = resolved.scene.walls.iter().flat_map(|w| w.points.iter());
    let tank = pts.fold([Real::MAX, Real::MIN, Real::MAX], |t, p| {
        [t[0].min(p[0]), t[1].max(p[0]), t[2].min(p[1])]
    });
    let mut tracker = StillWaterTracker::new(b.max[1] - b.min[1], tank);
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
    let mut out = CaseRun::new(spacing_inv, format!("Σ = {spacing} m")).with_sim(&s);
    tracker.values(&mut out, "");
    // Reported beside it: h/Σ = 2, where the square lattice has shear stiffness.
    let (tracker, s) = run_one(spacing, &["physics.hdx=2.0"], ctx);
    if out.add_variant(&s) {
        tracker.values(&mut out, "h/Σ = 2: ");
    } else {
        // Reported only: a stopped variant shows as NaN.
        let mut nan = StillWaterTracker::new(Real::NAN, [Real::NAN; 3]);
        nan.max_speed = Real::NAN;
        nan.max_bottom_dev = Real::NAN;
        nan.values(&mut out, "h/Σ = 2: ");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verify::spec::CaseSpec;

    /// The Σ = 0.05 m tank at rest, its tracker after the first frame, and the case's checks
    /// applied to a run holding only the tracker's values.
    fn gated(break_it: impl Fn(&mut Simulation)) -> Vec<crate::verify::Metric> {
        let sets = ["fluid.spacing=0.05".to_string(), "physics.hdx=2.0".into()];
        let r = crate::scene::from_str("pipelines/still_water.toml", SCENE, &sets).unwrap();
        let mut sim = Simulation::new(&r);
        let mut tr = StillWaterTracker::new(0.5, [0.0, 1.0, 0.0]);
        tr.record(&sim);
        sim.step = 1;
        break_it(&mut sim);
        tr.record(&sim);
        let mut run = CaseRun::new(20.0, "test");
        tr.values(&mut run, "");
        let spec = CaseSpec::parse("still_water", CASE.spec);
        crate::verify::gate(&spec, &run, false, true)
    }

    /// The failed checks among those the run measured (the h/Σ = 2 variant's are reported only).
    fn failed(m: &[crate::verify::Metric]) -> Vec<String> {
        m.iter()
            .filter(|m| !m.pass && !m.basis.starts_with("not measured"))
            .map(|m| m.name.clone())
            .collect()
    }

    #[test]
    fn the_tank_at_rest_passes_and_each_fault_fails_its_check() {
        // At t = 0 the lattice is hydrostatic (within the first-row offset) and at rest.
        assert_eq!(failed(&gated(|_| {})), Vec::<String>::new());
        // A particle through the side wall: the position test sees it.
        let m = gated(|s| s.fluid.pos[0] = [-0.01, 0.2]);
        assert!(
            failed(&m).contains(&"particles outside the tank (worst frame)".to_string()),
            "{m:?}"
        );
        // A NaN velocity: the speed bound fails instead of reading the other particles' 0.
        let m = gated(|s| s.fluid.vel[3] = [Real::NAN, 0.0]);
        assert_eq!(failed(&m), vec!["max |v| / sqrt(g d)".to_string()]);
        // A stirred tank: 2 % of √(g d) in one particle.
        let m = gated(|s| s.fluid.vel[3] = [0.02 * (9.81f64 * 0.5).sqrt(), 0.0]);
        assert_eq!(failed(&m), vec!["max |v| / sqrt(g d)".to_string()]);
    }
}
