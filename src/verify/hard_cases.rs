//! Hard cases for numerical stability: each run ends either stable or stopped by the guard
//! with a diagnosis, and says which; a stable run is checked for containment (by position,
//! from the scene's walls), energy (closed tanks), its density spread against its speed, the
//! end time reached and a bounded surf-zone ν_T (k-ε flume). The XSPH coefficient sweep, a very
//! coarse dam break, the dam break through its second impact, a 100-period standing wave
//! and the plunging breaker with k-ε at Σ = 0.04 m.
use super::{case_file, CaseDef, CaseRun, Ctx};
use crate::real::Real;
use crate::solver::Simulation;

const COLUMN: &str = include_str!("../../pipelines/dam_break.toml");
const FLUME: &str = include_str!("../../pipelines/quickstart.toml");
const STANDING: &str = case_file!("standing_wave", "scene.toml");

/// The case: resolution = the run's number in the list below.
pub const CASE: CaseDef = CaseDef {
    name: "hard_cases",
    spec: case_file!("hard_cases", "case.toml"),
    scenes: &[
        ("pipelines/dam_break.toml", COLUMN),
        ("pipelines/quickstart.toml", FLUME),
        ("verification/standing_wave/scene.toml", STANDING),
    ],
    run,
};

/// (label, scene name, scene text, overrides, stability required).
fn runs() -> Vec<(String, &'static str, &'static str, Vec<String>, bool)> {
    let db = |phi: Real| {
        (
            format!("dam break a/Σ = 20, XSPH φ = {phi}"),
            "pipelines/dam_break.toml",
            COLUMN,
            vec![
                "fluid.spacing=0.05".to_string(),
                format!("physics.xsph.phi={phi}"),
            ],
            phi >= 0.01,
        )
    };
    vec![
        db(0.005),
        db(0.0075),
        db(0.01),
        db(0.02),
        (
            "very coarse dam break a/Σ = 10".into(),
            "pipelines/dam_break.toml",
            COLUMN,
            vec!["fluid.spacing=0.1".into()],
            false,
        ),
        (
            "dam break a/Σ = 20 through the second impact (τ = 8)".into(),
            "pipelines/dam_break.toml",
            COLUMN,
            vec!["fluid.spacing=0.05".into(), "time.end=2.55".into()],
            true,
        ),
        (
            "standing wave, 100 periods, 50 particles per wavelength, ν = 1e-6".into(),
            "verification/standing_wave/scene.toml",
            STANDING,
            vec![
                "fluid.kinematic_viscosity=1e-6".into(),
                "time.end=118.3".into(),
            ],
            true,
        ),
        (
            "plunging breaker with k-ε, Σ = 0.04 m, 30 s".into(),
            "pipelines/quickstart.toml",
            FLUME,
            vec![],
            true,
        ),
        (
            "plunging breaker with k-ε, Σ = 0.04 m, XSPH φ = 0.005, 30 s".into(),
            "pipelines/quickstart.toml",
            FLUME,
            vec!["physics.xsph.phi=0.005".into()],
            false,
        ),
    ]
}

/// What a hard case measures over its run, every step (cheap: one pass over the fluid).
struct Watch {
    /// Wall polylines of the scene (its own copy: the containment test does not use the
    /// solver's wall code).
    walls: Vec<Vec<[Real; 2]>>,
    /// Half the particle spacing: a particle centre may sit that close to a wall.
    tol: Real,
    /// x range of the walls' points.
    x_range: [Real; 2],
    /// Mechanical energy (kinetic + potential) at t = 0 and the elastic energy then.
    e0: Option<[Real; 2]>,
    /// Largest rise of the mechanical energy over its start (J/m).
    gain: Real,
    /// Most particles outside the walls in any step.
    outside: usize,
    /// Largest |ρ/ρ0 − 1| at t = 0 (the hydrostatic compression of the start).
    spread0: Option<Real>,
    /// Largest |ρ/ρ0 − 1| and largest Mach number over the steps.
    spread: Real,
    mach: Real,
}

impl Watch {
    fn new(r: &crate::scene::Resolved) -> Self {
        // Fixed walls only: a moving wall's position is the solver's (see `floor`).
        let walls: Vec<Vec<[Real; 2]>> = r
            .scene
            .walls
            .iter()
            .filter(|w| w.motion.is_none())
            .map(|w| w.points.clone())
            .collect();
        let xs = walls.iter().flatten().map(|p| p[0]);
        let (x0, x1) = xs.fold((Real::MAX, Real::MIN), |(a, b), x| (a.min(x), b.max(x)));
        Self {
            walls,
            x_range: [x0, x1],
            tol: 0.5 * r.scene.fluid.spacing,
            e0: None,
            gain: super::EMPTY,
            outside: 0,
            spread0: None,
            spread: super::EMPTY,
            mach: super::EMPTY,
        }
    }

    /// The floor under x: the highest non-vertical wall segment spanning x, lowered by the
    /// tolerance (None where no segment spans x). Walls that move are skipped (their
    /// position is the solver's), and so are vertical ones (the x range handles those).
    fn floor(&self, x: Real) -> Option<Real> {
        self.walls
            .iter()
            .flat_map(|w| w.windows(2))
            .filter(|s| (s[1][0] - s[0][0]).abs() > 1e-12)
            .filter(|s| (s[0][0].min(s[1][0])..=s[0][0].max(s[1][0])).contains(&x))
            .map(|s| s[0][1] + (x - s[0][0]) * (s[1][1] - s[0][1]) / (s[1][0] - s[0][0]))
            .reduce(Real::max)
            .map(|z| z - self.tol)
    }

    /// The largest density deviation over the run against what a weakly compressible flow
    /// of the run's largest Mach number M can add to the start's hydrostatic compression:
    /// an impact at speed u compresses by at most ρ0 u/c (the water-hammer relation
    /// δp = ρ0 c u of linear acoustics), so |ρ/ρ0 − 1| ≤ (start's) + M.
    fn density_ratio(&self) -> Real {
        self.spread / (self.spread0.unwrap_or(Real::NAN) + self.mach)
    }

    fn record(&mut self, sim: &Simulation) {
        let d = sim.diagnostics();
        let e = d.kinetic + d.potential;
        let eos = &sim.set.eos;
        let e0 = *self.e0.get_or_insert_with(|| {
            // Elastic energy of the linear state equation, Σ m (p − p0)² / (2 ρ0² c²).
            let el: Real = (0..sim.fluid.len())
                .map(|i| {
                    let dp = sim.fluid.p[i] - eos.p0;
                    sim.fluid.mass[i] * dp * dp / (2.0 * eos.rho0 * eos.rho0 * eos.c * eos.c)
                })
                .sum();
            [e, el]
        });
        self.gain = super::worst(self.gain, e - e0[0]);
        let spread = super::worst(-d.rho_range[0], d.rho_range[1]);
        self.spread0.get_or_insert(spread);
        self.spread = super::worst(self.spread, spread);
        self.mach = super::worst(self.mach, d.max_mach);
        let [x0, x1] = self.x_range;
        let outside = sim
            .fluid
            .pos
            .iter()
            .filter(|p| {
                !(p[0] >= x0 - self.tol && p[0] <= x1 + self.tol)
                    || self.floor(p[0]).is_some_and(|z| p[1] < z)
            })
            .count();
        self.outside = self.outside.max(outside);
    }
}

super::every_step_sink!(Watch, "hard_case_watch");

/// The stop is the stability guard's, with its diagnosis (the guard's message names step,
/// particle, field, value and the allowed range; any other stop, e.g. a failed write, is not).
fn guard_diagnosed(error: &str) -> bool {
    error.starts_with("unstable at step")
}

/// Mean ν_T of the fluid particles with x in `band` (NaN without k-ε or particles there).
fn band_nut(sim: &Simulation, band: [Real; 2]) -> Real {
    let Some(t) = &sim.fluid.turb else {
        return Real::NAN;
    };
    let v: Vec<Real> = (0..sim.fluid.len())
        .filter(|&i| (band[0]..band[1]).contains(&sim.fluid.pos[i][0]))
        .map(|i| t.nut[i])
        .collect();
    v.iter().sum::<Real>() / v.len() as Real
}

fn run(index: Real, ctx: &Ctx) -> CaseRun {
    let all = runs();
    let (label, name, text, sets, required) = all[(index as usize).clamp(1, all.len()) - 1].clone();
    let mut watch = {
        let r = crate::scene::from_str(name, text, &sets).expect("embedded scene");
        Watch::new(&r)
    };
    let s = ctx.simulate(name, text, &sets, &mut [&mut watch]);
    let d = s.sim.diagnostics();
    let mut out = CaseRun::new(index, label).with_sim(&s);
    let forced = s
        .sim
        .resolved
        .scene
        .walls
        .iter()
        .any(|w| w.motion.is_some());
    let note = match &s.result {
        Ok(_) => format!(
            "Stable to t = {:.3} s ({} steps): max Mach {:.4}, ρ/ρ0 − 1 in [{:.2e}, {:.2e}], {} wall penetrations corrected.",
            s.sim.t, s.sim.step, d.max_mach, d.rho_range[0], d.rho_range[1], d.penetrations
        ),
        Err(e) => format!("Unstable: stopped by the guard: {e}"),
    };
    // An expected instability is a result here, not a failure of the run.
    out.error = None;
    out.note = Some(note);
    let stable = s.result.is_ok();
    out.push(
        if required {
            "stable (required)"
        } else {
            "stable"
        },
        Real::from(u8::from(stable)),
        "1 = yes",
    );
    match &s.result {
        // The guard's own error names step, particle, field, value and the allowed range.
        Err(e) => out.push(
            "stopped by the guard with its diagnosis",
            Real::from(u8::from(guard_diagnosed(e))),
            "1 = yes",
        ),
        Ok(_) => {
            out.push(
                "particles outside the walls (worst step)",
                watch.outside as Real,
                "count",
            );
            // A closed, unforced tank: the mechanical energy can rise only by what the
            // compressed fluid stored elastically at the start.
            if !forced {
                let [_, el] = watch.e0.unwrap_or([Real::NAN; 2]);
                out.push(
                    "mechanical energy gain / initial elastic energy (worst step)",
                    watch.gain / el,
                    "ratio",
                );
            }
            out.push(
                "density deviation / (start's + largest Mach number) (worst step)",
                watch.density_ratio(),
                "ratio",
            );
            // A run the step limit cut short is not a stable run to its end.
            out.push(
                "simulated time reached / scene end",
                s.sim.t / s.sim.resolved.scene.time.end,
                "ratio",
            );
            if s.sim.fluid.turb.is_some() {
                out.push(
                    "mean ν_T over 13–15 m at the end",
                    band_nut(&s.sim, [13.0, 15.0]),
                    "m²/s",
                );
            }
        }
    }
    out.push("simulated time reached", s.sim.t, "s");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dam break at a/Σ = 10 and its watch after the first step's record.
    fn watched(fault: impl Fn(&mut Simulation)) -> Watch {
        let sets = ["fluid.spacing=0.1".to_string()];
        let r = crate::scene::from_str("pipelines/dam_break.toml", COLUMN, &sets).unwrap();
        let mut sim = Simulation::new(&r);
        let mut w = Watch::new(&r);
        w.record(&sim);
        fault(&mut sim);
        w.record(&sim);
        w
    }

    #[test]
    fn the_watch_sees_an_escaped_particle_and_energy_from_nowhere() {
        let w = watched(|_| {});
        let el = w.e0.unwrap()[1];
        assert!(el > 0.0, "the column starts compressed: {el}");
        assert_eq!((w.outside, w.gain), (0, 0.0));
        // Through the floor, and past the far wall.
        let w = watched(|s| s.fluid.pos[0][1] = -0.1);
        assert_eq!(w.outside, 1);
        let w = watched(|s| s.fluid.pos[1][0] = 1e3);
        assert_eq!(w.outside, 1);
        // Energy: the column lifted by 1 cm gains m g Δz, far more than its elastic energy.
        let w = watched(|s| s.fluid.pos.iter_mut().for_each(|p| p[1] += 0.01));
        assert!(w.gain / el > 1.0, "gain {} against elastic {el}", w.gain);
        // A NaN velocity makes the gain NaN (a failed check), not a pass.
        let w = watched(|s| s.fluid.vel[0] = [Real::NAN, 0.0]);
        assert!(w.gain.is_nan());
        // Density: at rest the ratio is the start's own (1 at most); one particle compressed
        // by 5 % with the fluid at rest is far beyond what Mach ≈ 0 allows, and a NaN
        // density reads NaN.
        let w = watched(|_| {});
        assert!(w.density_ratio() <= 1.0, "{}", w.density_ratio());
        let w = watched(|s| s.fluid.rho[0] *= 1.05);
        assert!(w.density_ratio() > 1.0, "{}", w.density_ratio());
        let w = watched(|s| s.fluid.rho[0] = Real::NAN);
        assert!(w.density_ratio().is_nan());
    }

    #[test]
    fn the_surf_zone_and_guard_checks_fail_what_they_must() {
        let spec = super::super::spec::CaseSpec::parse(CASE.name, CASE.spec);
        let gated = |run: &CaseRun, key: &str| {
            super::super::gate(&spec, run, false, true)
                .into_iter()
                .find(|m| m.name == key)
                .unwrap_or_else(|| panic!("{key} not gated"))
        };
        // The standard k-ε's runaway, ν_T = 0.3 m²/s over 13–15 m, on the quick start's
        // particles: the band mean reads it and the check fails; the shipped level passes.
        let r = crate::scene::from_str("pipelines/quickstart.toml", FLUME, &[]).unwrap();
        let mut sim = Simulation::new(&r);
        let key = "mean ν_T over 13–15 m at the end";
        for (level, pass) in [(0.3, false), (3e-5, true)] {
            let pos = sim.fluid.pos.clone();
            let t = sim.fluid.turb.as_mut().expect("k-ε on");
            for (nut, p) in t.nut.iter_mut().zip(&pos) {
                if (13.0..15.0).contains(&p[0]) {
                    *nut = level;
                }
            }
            let nut = band_nut(&sim, [13.0, 15.0]);
            assert!((nut - level).abs() <= 1e-12 * level, "{nut}");
            let mut run = CaseRun::new(8.0, "synthetic");
            run.push(key, nut, "m²/s");
            assert_eq!(gated(&run, key).pass, pass, "ν_T = {level}");
        }
        // Without k-ε there is nothing to average: NaN, which fails.
        let mut run = CaseRun::new(8.0, "synthetic");
        sim.fluid.turb = None;
        run.push(key, band_nut(&sim, [13.0, 15.0]), "m²/s");
        assert!(!gated(&run, key).pass);
        // A run cut short by the step limit fails; one that reached its end passes.
        let key = "simulated time reached / scene end";
        for (reached, pass) in [(1.0, true), (1.0 - 1e-3, false), (Real::NAN, false)] {
            let mut run = CaseRun::new(1.0, "synthetic");
            run.push(key, reached, "ratio");
            assert_eq!(gated(&run, key).pass, pass, "{reached}");
        }
        // A stop whose message is the guard's diagnosis passes; any other stop fails.
        let guard = crate::solver::SolverError::Unphysical {
            step: 7,
            t: 0.1,
            id: 3,
            x: 1.0,
            z: 0.5,
            field: "rho",
            value: 2e3,
            allowed: "(500, 1500)".into(),
        }
        .to_string();
        let key = "stopped by the guard with its diagnosis";
        for (message, pass) in [(guard.as_str(), true), ("output: disk full", false)] {
            let mut run = CaseRun::new(1.0, "synthetic");
            run.push(
                key,
                Real::from(u8::from(guard_diagnosed(message))),
                "1 = yes",
            );
            assert_eq!(gated(&run, key).pass, pass, "{message}");
        }
    }
}
