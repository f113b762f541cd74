//! Decaying homogeneous turbulence (KE-1): the fitted decay exponent of k against
//! n = 1/(C_ε2 − 1), and k at the end against the closed form.
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::real::Real;
use crate::solver::{FrameSink, Simulation};

const SCENE: &str = case_file!("k_epsilon_decay", "scene.toml");

/// The case (one resolution: the solution is uniform in space).
pub const CASE: CaseDef = CaseDef {
    name: "k_epsilon_decay",
    spec: case_file!("k_epsilon_decay", "case.toml"),
    scenes: &[("verification/k_epsilon_decay/scene.toml", SCENE)],
    run,
};

/// (t, k of particle 0) per step, and whether k stayed uniform and the fluid at rest.
#[derive(Debug)]
pub struct Decay {
    /// Samples.
    pub history: Vec<(Real, Real)>,
    /// Largest |k_i − k_0| over every step ([`super::EMPTY`] before the first).
    pub spread: Real,
    /// Largest |v| over every step.
    pub speed: Real,
}

impl Default for Decay {
    fn default() -> Self {
        Self {
            history: Vec::new(),
            spread: super::EMPTY,
            speed: super::EMPTY,
        }
    }
}

impl FrameSink for Decay {
    fn name(&self) -> &'static str {
        "k_decay"
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        if sim.step == 0 {
            self.step(sim)?;
        }
        Ok(())
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        let t = sim.fluid.turb.as_ref().ok_or("k-epsilon is off")?;
        self.history.push((sim.t, t.k[0]));
        // The worst over the run, so that a transient that dies out still counts.
        self.spread = t.k.iter().fold(self.spread, |m: Real, &v| {
            super::worst(m, (v - t.k[0]).abs())
        });
        self.speed = sim
            .fluid
            .vel
            .iter()
            .fold(self.speed, |m: Real, v| super::worst(m, v[0].hypot(v[1])));
        Ok(())
    }
}

/// Least-squares residual of a straight line through (t, y), relative to the spread of y.
fn line_residual(t: &[Real], y: &[Real]) -> Real {
    let n = t.len() as Real;
    let (mt, my) = (t.iter().sum::<Real>() / n, y.iter().sum::<Real>() / n);
    let sxy: Real = t.iter().zip(y).map(|(a, b)| (a - mt) * (b - my)).sum();
    let sxx: Real = t.iter().map(|a| (a - mt) * (a - mt)).sum();
    let syy: Real = y.iter().map(|b| (b - my) * (b - my)).sum();
    let slope = sxy / sxx;
    let res: Real = t
        .iter()
        .zip(y)
        .map(|(a, b)| (b - my - slope * (a - mt)).powi(2))
        .sum();
    res / syy
}

/// The exponent n fitted without assuming t0: k^(−1/n) is linear in t exactly when n is
/// right; golden-section search on the straight-line residual over n ∈ [0.5, 2]. NaN when a
/// sample is not finite or there are fewer than three (a line through two points fits any
/// n; the search would otherwise end at a bound and report it).
pub fn fit_exponent(history: &[(Real, Real)]) -> Real {
    if history.len() < 3
        || history
            .iter()
            .any(|p| !(p.0.is_finite() && p.1.is_finite()))
    {
        return Real::NAN;
    }
    let k0 = history[0].1;
    let t: Vec<Real> = history.iter().map(|p| p.0).collect();
    let resid = |n: Real| {
        let y: Vec<Real> = history.iter().map(|p| (p.1 / k0).powf(-1.0 / n)).collect();
        line_residual(&t, &y)
    };
    let (mut a, mut b) = (0.5, 2.0);
    let g = 0.5 * (5.0f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if resid(c) < resid(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// Run the decay; `sets` are extra overrides.
pub fn measure(ctx: &Ctx, sets: &[String]) -> (CaseRun, Decay) {
    let mut d = Decay::default();
    let s = ctx.simulate(
        "verification/k_epsilon_decay/scene.toml",
        SCENE,
        sets,
        &mut [&mut d],
    );
    let mut out = CaseRun::new(1.0, "Σ = 0.1 m, 400 particles").with_sim(&s);
    // The theory's constants from the resolved scene, so that `verify --set` moves both.
    let (c2, eps0) = s
        .sim
        .resolved
        .scene
        .physics
        .turbulence
        .as_ref()
        .map_or((Real::NAN, Real::NAN), |t| (t.c_eps2, t.eps0));
    let n_th = 1.0 / (c2 - 1.0);
    if d.history.len() >= 2 {
        let n_fit = fit_exponent(&d.history);
        out.push(
            "KE-1 decay exponent n / (1/(Cε2 − 1)) − 1",
            n_fit / n_th - 1.0,
            "relative",
        );
        let (k0, t_end, k_end) = (
            d.history[0].1,
            d.history.last().unwrap().0,
            d.history.last().unwrap().1,
        );
        // t0 = k0/((C_ε2 − 1) ε0).
        let t0 = n_th * k0 / eps0;
        let k_exact = k0 * (1.0 + t_end / t0).powf(-n_th);
        out.push(
            "k(t_end) / closed form − 1",
            k_end / k_exact - 1.0,
            "relative",
        );
        out.figures.push(Figure {
            stem: "k".into(),
            title: "Decaying homogeneous turbulence".into(),
            axes: ["t (s)".into(), "k (m²/s²)".into()],
            series: vec![
                (
                    "sphflume".into(),
                    d.history
                        .iter()
                        .step_by((d.history.len() / 500).max(1))
                        .copied()
                        .collect(),
                    false,
                ),
                (
                    "k0 (1 + t/t0)^(−n)".into(),
                    (0..=100)
                        .map(|i| {
                            let t = t_end * i as Real / 100.0;
                            (t, k0 * (1.0 + t / t0).powf(-n_th))
                        })
                        .collect(),
                    false,
                ),
            ],
        });
    }
    out.push("k spread across particles", d.spread, "m²/s²");
    out.push("max |v| (fluid must stay at rest)", d.speed, "m/s");
    (out, d)
}

fn run(_res: Real, ctx: &Ctx) -> CaseRun {
    measure(ctx, &[]).0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit recovers the exponent of an exact power-law decay (golden section over 80
    /// steps: the bracket is far below 1e-6), and a NaN sample gives NaN, not a bound of
    /// the search.
    #[test]
    fn fit_exponent_recovers_n_and_fails_on_nan() {
        let (n, t0) = (1.087, 5.0);
        let mut h: Vec<(Real, Real)> = (0..200)
            .map(|i| {
                let t = 0.1 * i as Real;
                (t, 0.01 * (1.0 + t / t0).powf(-n))
            })
            .collect();
        assert!((fit_exponent(&h) - n).abs() < 1e-6);
        assert!(fit_exponent(&h[..2]).is_nan() && fit_exponent(&[]).is_nan());
        h[50].1 = Real::NAN;
        assert!(fit_exponent(&h).is_nan());
    }
}
