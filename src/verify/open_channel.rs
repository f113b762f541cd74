//! Uniform turbulent open-channel flow over a smooth bed (OC-1): the log-law wall function
//! and k-ε against the two things uniform flow fixes exactly: the bed shear stress
//! τ_b = ρ g S d (the momentum balance of the column) and, in the log layer, the mean
//! velocity u = (u_τ/κ) ln(y/y0), y0 = ν/(9 u_τ), with u_τ = √(g S d).
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::real::Real;
use crate::solver::{FrameSink, Simulation};

const SCENE: &str = case_file!("open_channel", "scene.toml");

/// The case: resolution = particles over the depth.
pub const CASE: CaseDef = CaseDef {
    name: "open_channel",
    spec: case_file!("open_channel", "case.toml"),
    scenes: &[("verification/open_channel/scene.toml", SCENE)],
    run,
};

/// Depth (m) and bed level (m) of the scene.
const DEPTH: Real = 0.2;
const BED: Real = -0.2;
/// The means start here (s): ten times the inner region's adjustment time y/(κ u_τ) ≈ 3 s
/// at y = 0.2 d.
const T_MEAN: Real = 30.0;

/// The smooth-wall log law u/u_τ = (1/κ) ln(y u_τ/ν) + B with Nezu & Rodi's (1986)
/// open-channel constants κ = 0.41, B = 5.29 (measured; the wall function's own
/// u⁺ = ln(9 y⁺)/κ has B = 5.36), at height `y` above the bed.
pub fn log_law(y: Real, u_tau: Real, nu: Real) -> Real {
    u_tau * ((y * u_tau / nu).ln() / 0.41 + 5.29)
}

#[derive(Debug, Default)]
struct Means {
    spacing: Real,
    /// Samples from this time on (T_MEAN; 0 in the one-step smoke run).
    t_from: Real,
    /// Per row bin of height Σ: (Σ u, count) over the frames after T_MEAN.
    rows: Vec<(Real, u64)>,
    /// Per row bin: Σ ν_T over the same samples.
    nut: Vec<Real>,
    /// Σ of the bed stress / ρ per step after T_MEAN, and the number of steps.
    stress: (Real, u64),
    /// Depth-mean u at the first and the last frame after T_MEAN.
    mean_u: Vec<(Real, Real)>,
}

impl FrameSink for Means {
    fn name(&self) -> &'static str {
        "open_channel_means"
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        if sim.t < self.t_from {
            return Ok(());
        }
        let f = &sim.fluid;
        let n_rows = (DEPTH / self.spacing).round() as usize;
        self.rows.resize(n_rows, (0.0, 0));
        self.nut.resize(n_rows, 0.0);
        let mut sum = 0.0;
        for i in 0..f.len() {
            let y = f.pos[i][1] - BED;
            let b = ((y / self.spacing).floor().max(0.0) as usize).min(n_rows - 1);
            self.rows[b].0 += f.vel[i][0];
            self.rows[b].1 += 1;
            self.nut[b] += f.turb.as_ref().map_or(0.0, |t| t.nut[i]);
            sum += f.vel[i][0];
        }
        self.mean_u.push((sim.t, sum / f.len() as Real));
        Ok(())
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        if sim.t < self.t_from {
            return Ok(());
        }
        // Σ over the first row of m u_τ² /(Σ ρ0 L): the wall force per unit area over ρ.
        let (ws, f) = (&sim.ws, &sim.fluid);
        let length = sim.resolved.scene.domain.max[0] - sim.resolved.scene.domain.min[0];
        let rho0 = sim.resolved.scene.fluid.rho0;
        let mut force = 0.0;
        for i in 0..f.len().min(ws.u_tau.len()) {
            let t = ws.u_tau[i];
            // −1 marks a particle off the first row; a NaN u_τ spoils the stress, as it must.
            if t >= 0.0 || t.is_nan() {
                force += f.mass[i] * t * t / self.spacing;
            }
        }
        self.stress.0 += force / (rho0 * length);
        self.stress.1 += 1;
        Ok(())
    }
}

fn run(n: Real, ctx: &Ctx) -> CaseRun {
    let spacing = DEPTH / n;
    let mut m = Means {
        spacing,
        t_from: if ctx.smoke { 0.0 } else { T_MEAN },
        ..Default::default()
    };
    let s = ctx.simulate_prepared(
        "verification/open_channel/scene.toml",
        SCENE,
        &[format!("fluid.spacing={spacing}")],
        &prepare,
        &mut [&mut m],
    );
    let sc = &s.sim.resolved.scene;
    let (g, nu) = (sc.fluid.gravity, sc.fluid.kinematic_viscosity);
    let u_tau = (g[0] * DEPTH).sqrt();
    let mut out = CaseRun::new(n, format!("d/Σ = {n}")).with_sim(&s);
    if m.stress.1 > 0 {
        let tau = m.stress.0 / m.stress.1 as Real;
        out.push(
            "OC-1 bed shear stress / (ρ g S d) − 1",
            tau / (u_tau * u_tau) - 1.0,
            "relative",
        );
    }
    let worst = log_layer_error(&m.rows, spacing, u_tau, nu);
    let mut prof = Vec::new();
    let mut theory = Vec::new();
    let mut nut_prof = Vec::new();
    for (b, &(su, c)) in m.rows.iter().enumerate() {
        if c == 0 {
            continue;
        }
        let y = (b as Real + 0.5) * spacing;
        prof.push((y, su / c as Real));
        nut_prof.push((y, m.nut[b] / c as Real));
    }
    if let Some(w) = worst {
        out.push(
            "OC-1 worst mean u / log law − 1, Σ < y ≤ 0.2 d",
            w,
            "relative",
        );
    }
    if let (Some(a), Some(b)) = (m.mean_u.first(), m.mean_u.last()) {
        if b.0 > a.0 {
            // Acceleration of the depth-mean flow against the driving g S: 0 when uniform.
            out.push(
                "OC-1 depth-mean acceleration / (g S)",
                (b.1 - a.1) / (b.0 - a.0) / g[0],
                "ratio",
            );
        }
    }
    let ys = (1..=100).map(|i| i as Real * DEPTH / 100.0);
    theory.extend(
        ys.clone()
            .filter(|y| y * u_tau / nu >= 30.0)
            .map(|y| (y, log_law(y, u_tau, nu))),
    );
    let nut_theory = ys
        .map(|y| (y, 0.41 * u_tau * y * (1.0 - y / DEPTH)))
        .collect();
    let figure = |stem: &str, what: &str, unit: &str, data, name: &str, curve| Figure {
        stem: stem.into(),
        title: format!("Open channel, d/Σ = {n}: mean {what}(y)"),
        axes: ["y above the bed (m)".into(), format!("{what} ({unit})")],
        series: vec![
            ("sphflume, time mean".into(), data, true),
            (name.into(), curve, false),
        ],
    };
    out.figures.push(figure(
        "eddy_viscosity",
        "ν_T",
        "m²/s",
        nut_prof,
        "κ u_τ y (1 − y/d)",
        nut_theory,
    ));
    out.figures.push(figure(
        "profile",
        "u",
        "m/s",
        prof,
        "log law (κ = 0.41, B = 5.29), u_τ = √(g S d)",
        theory,
    ));
    out
}

/// The worst relative departure of the row-mean u (`rows`: Σ u and count per row bin of
/// height `spacing` above the bed) from the log law over the log layer: rows whose centre is
/// at most 0.2 d (Nezu & Nakagawa's inner region), above the first row (whose velocity the
/// wall function itself matches to the law). A NaN row gives NaN; no row, None.
fn log_layer_error(rows: &[(Real, u64)], spacing: Real, u_tau: Real, nu: Real) -> Option<Real> {
    let mut worst: Option<Real> = None;
    for (b, &(su, c)) in rows.iter().enumerate() {
        let y = (b as Real + 0.5) * spacing;
        if c == 0 || y <= spacing || y > 0.2 * DEPTH + 1e-12 {
            continue;
        }
        let e = su / c as Real / log_law(y, u_tau, nu) - 1.0;
        worst = Some(match worst {
            Some(w) if w.is_nan() || w.abs() >= e.abs() => w,
            _ => e,
        });
    }
    worst
}

/// The start: the 1/7-power profile u = (8/7) U (y/d)^{1/7} with the depth-mean velocity U of
/// the log law, U = (u_τ/κ)(ln(d u_τ/ν) − 1) + B u_τ, and a uniform k a tenth of the log
/// layer's u_τ²/√C_μ (ε from the length bound after the first step): the profile, the wall
/// layer and k must develop to the log law's, which takes the inner region a few y/(κ u_τ).
fn prepare(sim: &mut Simulation) {
    let sc = &sim.resolved.scene;
    let (g, nu) = (sc.fluid.gravity, sc.fluid.kinematic_viscosity);
    let u_tau = (g[0] * DEPTH).sqrt();
    let mean = u_tau * (((DEPTH * u_tau / nu).ln() - 1.0) / 0.41 + 5.29);
    let c_mu = sim.set.turbulence.map_or(0.09, |m| m.c_mu);
    for i in 0..sim.fluid.len() {
        let y = (sim.fluid.pos[i][1] - BED).max(0.0);
        sim.fluid.vel[i] = [8.0 / 7.0 * mean * (y / DEPTH).powf(1.0 / 7.0), 0.0];
        if let Some(t) = sim.fluid.turb.as_mut() {
            t.k[i] = 0.1 * u_tau * u_tau / c_mu.sqrt();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::wall_function::LogLaw;

    /// The reference law and the wall function's differ only in B (5.29 against
    /// ln 9/κ = 5.36): at the first row's y_p the wall function gives u_τ back from the
    /// reference velocity within (5.36 − 5.29)/u⁺ ≈ 0.4 % (bound 0.5 %).
    #[test]
    fn reference_log_law_and_wall_function_agree() {
        let (u_tau, nu) = (0.0313, 1e-6);
        let law = LogLaw::new(0.01, nu);
        let u = log_law(law.y_p, u_tau, nu);
        let back = law.shear_velocity(u, 0.0);
        assert!((back / u_tau - 1.0).abs() < 5e-3, "{back}");
    }

    /// OC-1's log-layer check reads the log law back as 0 and fails a profile 6 % fast (the
    /// bound is 5 %), one 6 % slow, and one with a NaN row.
    #[test]
    fn log_layer_check_fails_a_wrong_profile() {
        let (u_tau, nu, spacing) = (0.0313, 1e-6, DEPTH / 40.0);
        let rows = |scale: Real| -> Vec<(Real, u64)> {
            (0..40)
                .map(|b| {
                    let y = (b as Real + 0.5) * spacing;
                    (3.0 * scale * log_law(y, u_tau, nu), 3)
                })
                .collect()
        };
        let metric = "OC-1 worst mean u / log law − 1, Σ < y ≤ 0.2 d";
        let exact = log_layer_error(&rows(1.0), spacing, u_tau, nu).unwrap();
        assert!(exact.abs() < 1e-12, "{exact}");
        assert!(crate::verify::case_passes("open_channel", metric, exact));
        for scale in [1.06, 0.94] {
            let e = log_layer_error(&rows(scale), spacing, u_tau, nu).unwrap();
            assert!(
                !crate::verify::case_passes("open_channel", metric, e),
                "{scale}: {e}"
            );
        }
        let mut bad = rows(1.0);
        bad[5].0 = Real::NAN;
        let e = log_layer_error(&bad, spacing, u_tau, nu).unwrap();
        assert!(!crate::verify::case_passes("open_channel", metric, e));
        assert!(log_layer_error(&[], spacing, u_tau, nu).is_none());
    }
}
