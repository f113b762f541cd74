//! Start-up Poiseuille flow (PF-1): the velocity profile against
//! the Morris, Fox & Zhu (1997) series at every frame, and the density spread at every step
//! (Project Chrono's FSI unit test criteria).
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::real::Real;
use crate::solver::{FrameSink, Simulation};
use std::f64::consts::PI;

const SCENE: &str = case_file!("poiseuille", "scene.toml");

/// The case: resolution = particles across the channel.
pub const CASE: CaseDef = CaseDef {
    name: "poiseuille",
    spec: case_file!("poiseuille", "case.toml"),
    scenes: &[("verification/poiseuille/scene.toml", SCENE)],
    run,
};

/// u(z, t) of the start-up flow between walls at z = 0 and L under force F, viscosity ν.
pub fn series(z: Real, t: Real, f: Real, nu: Real, l: Real) -> Real {
    let mut u = f / (2.0 * nu) * z * (l - z);
    for n in 0..200 {
        let m = (2 * n + 1) as Real;
        let decay = (-m * m * PI * PI * nu * t / (l * l)).exp();
        if decay < 1e-17 {
            break;
        }
        u -= 4.0 * f * l * l / (nu * PI.powi(3) * m.powi(3)) * (m * PI * z / l).sin() * decay;
    }
    u
}

/// The rms of u − series(t) over the particles (z, u), relative to the steady centreline
/// speed F/(8ν) of the unit-width channel, for walls a distance `l` apart, the lower at
/// z = −`shift`. No particle, or a NaN, gives NaN.
fn profile_error(
    particles: impl Iterator<Item = (Real, Real)>,
    t: Real,
    f: Real,
    nu: Real,
    (l, shift): (Real, Real),
) -> Real {
    let (mut sq, mut n) = (0.0, 0.0);
    for (z, u) in particles {
        let e = u - series(z + shift, t, f, nu, l);
        sq += e * e;
        n += 1.0;
    }
    (sq / n).sqrt() / (f / (8.0 * nu))
}

#[derive(Debug, Default)]
struct Tracker {
    force: Real,
    nu: Real,
    /// Particle spacing Σ (m).
    spacing: Real,
    /// (t, rms error / u_max).
    errors: Vec<(Real, Real)>,
    /// The same with the walls at the first ghost layer, Σ/2 outside the mirror lines.
    errors_ghost: Vec<Real>,
    /// Largest (ρmax − ρmin)/ρ0 over the steps.
    spread: Real,
    profiles: Vec<(Real, Vec<(Real, Real)>)>,
}

impl FrameSink for Tracker {
    fn name(&self) -> &'static str {
        "poiseuille_tracker"
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        let f = &sim.fluid;
        let pts = f.pos.iter().zip(&f.vel).map(|(p, v)| (p[1], v[0]));
        if sim.t > 0.0 {
            let (t, w) = (sim.t, self.spacing);
            let mirror = profile_error(pts.clone(), t, self.force, self.nu, (1.0, 0.0));
            self.errors.push((t, mirror));
            let ghost = (1.0 + w, 0.5 * w);
            self.errors_ghost
                .push(profile_error(pts, t, self.force, self.nu, ghost));
        }
        if [1.0, 2.0, 5.0]
            .iter()
            .any(|&t| (sim.t - t).abs() < 0.5 * sim.dt.max(1e-9))
            || sim.t == 0.0
        {
            self.profiles.push((
                sim.t,
                f.pos
                    .iter()
                    .zip(&f.vel)
                    .map(|(p, v)| (p[1], v[0]))
                    .collect(),
            ));
        }
        Ok(())
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        let d = sim.diagnostics();
        self.spread = super::worst(self.spread, d.rho_range[1] - d.rho_range[0]);
        Ok(())
    }
}

fn run(n: Real, ctx: &Ctx) -> CaseRun {
    // F and ν of the scene as run (the user may `--set` either), for the theory.
    let sets: Vec<String> = ctx
        .sets
        .iter()
        .cloned()
        .chain([format!("fluid.spacing={}", 1.0 / n)])
        .collect();
    let scene = crate::scene::from_str("verification/poiseuille/scene.toml", SCENE, &sets)
        .expect("embedded scenes are valid and overrides were checked by the caller")
        .scene;
    let (force, nu) = (scene.fluid.gravity[0], scene.fluid.kinematic_viscosity);
    let mut tr = Tracker {
        force,
        nu,
        spacing: 1.0 / n,
        spread: super::EMPTY,
        ..Default::default()
    };
    let s = ctx.simulate(
        "verification/poiseuille/scene.toml",
        SCENE,
        &[format!("fluid.spacing={}", 1.0 / n)],
        &mut [&mut tr],
    );
    let mut out = CaseRun::new(n, format!("L/Σ = {n}")).with_sim(&s);
    let worst = tr
        .errors
        .iter()
        .map(|e| e.1)
        .fold(super::EMPTY, super::worst);
    out.push(
        "PF-1 rms velocity error / u_max (worst frame)",
        worst,
        "relative",
    );
    out.push(
        "walls at the first ghost layer (L + Σ): rms velocity error / u_max (worst frame)",
        tr.errors_ghost
            .iter()
            .copied()
            .fold(super::EMPTY, super::worst),
        "relative",
    );
    if let Some(last) = tr.errors.last() {
        out.push("rms velocity error / u_max at the end", last.1, "relative");
    }
    out.push(
        "PF-1 density spread (ρmax − ρmin)/ρ0 (worst step)",
        tr.spread,
        "relative",
    );
    let mut series_fig = Vec::new();
    for (t, prof) in &tr.profiles {
        if *t == 0.0 {
            continue;
        }
        series_fig.push((format!("sphflume t = {t:.0} s"), prof.clone(), true));
        series_fig.push((
            format!("series t = {t:.0} s"),
            (0..=50)
                .map(|i| {
                    let z = i as Real / 50.0;
                    (z, series(z, *t, force, nu, 1.0))
                })
                .collect(),
            false,
        ));
    }
    out.figures.push(Figure {
        stem: "profiles".into(),
        title: "Poiseuille start-up: u(z)".into(),
        axes: ["z (m)".into(), "u (m/s)".into()],
        series: series_fig,
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn test_series_starts_at_rest_and_ends_parabolic() {
        // At t = 0 the series cancels the parabola (to the truncation of 200 terms); late it is the parabola.
        let (f, nu) = (0.8, 0.1);
        for z in [0.1, 0.5, 0.9] {
            assert!(
                series(z, 0.0, f, nu, 1.0).abs() < 1e-5,
                "{}",
                series(z, 0.0, f, nu, 1.0)
            );
            let steady = f / (2.0 * nu) * z * (1.0 - z);
            assert!((series(z, 100.0, f, nu, 1.0) - steady).abs() < 1e-12);
        }
    }

    /// PF-1's profile check reads the series back as 0 and fails a profile 2 % fast or slow
    /// at the scene's end (F = 0.8 m/s², ν = 0.1 m²/s, t = 5 s, nearly the parabola, whose
    /// rms is √(8/15) u_max: 1.5 % of u_max against the bound of 1 %), a NaN velocity and no
    /// particles.
    #[test]
    fn profile_check_fails_a_wrong_profile() {
        let (f, nu, t) = (0.8, 0.1, 5.0);
        let metric = "PF-1 rms velocity error / u_max (worst frame)";
        let err = |scale: Real, nan: bool| {
            let pts = (0..40).map(move |i| {
                let z = (i as Real + 0.5) / 40.0;
                let u = scale * series(z, t, f, nu, 1.0);
                (z, if nan && i == 7 { Real::NAN } else { u })
            });
            profile_error(pts, t, f, nu, (1.0, 0.0))
        };
        assert!(err(1.0, false) < 1e-12);
        assert!(crate::verify::case_passes(
            "poiseuille",
            metric,
            err(1.0, false)
        ));
        for scale in [1.02, 0.98] {
            assert!(!crate::verify::case_passes(
                "poiseuille",
                metric,
                err(scale, false)
            ));
        }
        assert!(!crate::verify::case_passes(
            "poiseuille",
            metric,
            err(1.0, true)
        ));
        assert!(profile_error(std::iter::empty(), t, f, nu, (1.0, 0.0)).is_nan());
    }
}
