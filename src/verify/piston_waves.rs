//! Piston-generated waves in a flat flume (WG-1; Biesel piston theory): zero-up-crossing
//! height and period at 1L … 3L from the paddle after the ramp, and the wavelength from the
//! phase lag between two gauges 1 m apart, against linear theory (L = 4.85 m).
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::analysis::waves::{group_velocity, zero_up_crossing};
use crate::boundary::wavemaker::wavenumber;
use crate::kernel::Kernel;
use crate::real::Real;
use crate::solver::{FrameSink, Simulation};
use crate::with_kernel;
use std::f64::consts::PI;

const SCENE: &str = case_file!("piston_waves", "scene.toml");

/// The case: resolution = d/Σ.
pub const CASE: CaseDef = CaseDef {
    name: "piston_waves",
    spec: case_file!("piston_waves", "case.toml"),
    scenes: &[("verification/piston_waves/scene.toml", SCENE)],
    run,
};

/// Free-surface gauges: η(x, t) as the highest level where the kernel coverage
/// Σ_j V_j W(x − x_j) falls through ½ along the vertical (the analysis stage's definition).
#[derive(Debug, Default, Clone)]
pub struct SurfaceGauges {
    /// Gauge x (m).
    pub x: Vec<Real>,
    /// Sample interval (s).
    pub every: Real,
    /// Sample times.
    pub t: Vec<Real>,
    /// η per gauge (m, still water at z = 0).
    pub eta: Vec<Vec<Real>>,
    next: Real,
}

impl SurfaceGauges {
    /// Gauges at `x`, sampled every `every` seconds.
    pub fn new(x: Vec<Real>, every: Real) -> Self {
        let n = x.len();
        Self {
            x,
            every,
            eta: vec![Vec::new(); n],
            ..Default::default()
        }
    }

    fn sample(&mut self, sim: &Simulation) {
        let k = sim.set.kernel;
        let r = sim.set.support_radius();
        let s = sim.resolved.scene.fluid.spacing;
        let f = &sim.fluid;
        self.t.push(sim.t);
        for (q, &xg) in self.x.iter().enumerate() {
            let near: Vec<usize> = (0..f.len())
                .filter(|&i| (f.pos[i][0] - xg).abs() < r && f.pos[i][1] > -0.5)
                .collect();
            let cov = |z: Real| -> Real {
                with_kernel!(k, kk => near.iter().map(|&i| {
                    let d = [f.pos[i][0] - xg, f.pos[i][1] - z];
                    kk.w((d[0] * d[0] + d[1] * d[1]).sqrt()) * f.mass[i] / f.rho[i]
                }).sum())
            };
            let dz = 0.1 * s;
            let mut z = 0.4;
            let mut c_hi = cov(z);
            let mut eta = Real::NAN;
            while z > -0.45 {
                let c_lo = cov(z - dz);
                if c_hi < 0.5 && c_lo >= 0.5 {
                    eta = z - dz + dz * (c_lo - 0.5) / (c_lo - c_hi);
                    break;
                }
                c_hi = c_lo;
                z -= dz;
            }
            self.eta[q].push(eta);
        }
    }
}

impl FrameSink for SurfaceGauges {
    fn name(&self) -> &'static str {
        "surface_gauges"
    }
    fn frame(&mut self, _sim: &Simulation) -> Result<(), String> {
        Ok(())
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        if sim.t >= self.next {
            self.sample(sim);
            self.next += self.every;
        }
        Ok(())
    }
}

/// Centred running mean over 2`half` + 1 samples (NaN where any sample is NaN).
fn running_mean(v: &[Real], half: usize) -> Vec<Real> {
    (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(v.len()));
            v[a..b].iter().sum::<Real>() / (b - a) as Real
        })
        .collect()
}

/// Up-crossing times of η after `t0` about its mean after `t0`.
fn up_crossings(t: &[Real], eta: &[Real], t0: Real) -> Vec<Real> {
    let after: Vec<Real> = (0..t.len().min(eta.len()))
        .filter(|&i| t[i] >= t0 && eta[i].is_finite())
        .map(|i| eta[i])
        .collect();
    let mean = after.iter().sum::<Real>() / after.len().max(1) as Real;
    let mut out = Vec::new();
    for i in 1..t.len().min(eta.len()) {
        let (a, b) = (eta[i - 1] - mean, eta[i] - mean);
        if t[i] >= t0 && a.is_finite() && b.is_finite() && a < 0.0 && b >= 0.0 {
            out.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    out
}

/// The wave the scene's piston makes (H, T, d at the paddle) and |g|: the theory's constants,
/// read from the scene as run so that a `--set` moves the theory with it.
#[derive(Debug, Clone, Copy)]
pub(super) struct PistonWave {
    /// Wave height H (m).
    pub height: Real,
    /// Period T (s).
    pub period: Real,
    /// Still depth at the paddle d (m).
    pub depth: Real,
    /// |g| (m/s²).
    pub g: Real,
}

impl PistonWave {
    pub(super) fn of(r: &crate::scene::Resolved) -> Self {
        let (height, period, depth) = r
            .scene
            .walls
            .iter()
            .find_map(|w| match w.motion {
                Some(crate::scene::schema::Motion::Piston {
                    wave_height,
                    period,
                    depth,
                    ..
                }) => Some((wave_height, period, depth)),
                _ => None,
            })
            .expect("the piston-wave scene has its piston");
        Self {
            height,
            period,
            depth,
            g: crate::real::norm(r.scene.fluid.gravity),
        }
    }
}

/// One flume run at d/Σ = `n` with `extra` settings: its gauges and the solver record.
fn gauge_run(
    n: Real,
    extra: &[String],
    ctx: &Ctx,
) -> (SurfaceGauges, super::Sim, Vec<Real>, PistonWave) {
    const NAME: &str = "verification/piston_waves/scene.toml";
    let wave = PistonWave::of(&ctx.resolve(NAME, SCENE, extra));
    let PistonWave {
        period, depth, g, ..
    } = wave;
    let l_lin = 2.0 * PI / wavenumber(period, depth, g);
    let xs: Vec<Real> = vec![
        l_lin,
        l_lin + 1.0,
        1.5 * l_lin,
        2.0 * l_lin,
        2.5 * l_lin,
        3.0 * l_lin,
    ];
    let mut gauges = SurfaceGauges::new(xs.clone(), 0.02);
    let mut sets = vec![format!("fluid.spacing={}", depth / n)];
    sets.extend_from_slice(extra);
    let s = ctx.simulate(NAME, SCENE, &sets, &mut [&mut gauges]);
    (gauges, s, xs, wave)
}

/// Zero-up-crossing H and T errors per gauge: (label, H error, T error); NaN where a gauge
/// saw too few waves.
fn height_errors(
    gauges: &SurfaceGauges,
    xs: &[Real],
    wave: PistonWave,
) -> Vec<(String, Real, Real)> {
    let PistonWave {
        height,
        period,
        depth,
        g,
    } = wave;
    let l_lin = 2.0 * PI / wavenumber(period, depth, g);
    let cg = group_velocity(period, depth, g);
    let t_end = gauges.t.last().copied().unwrap_or(0.0);
    xs.iter()
        .enumerate()
        .map(|(q, &x)| {
            // After the ramp's tail (3 periods) and two more periods have passed the gauge.
            let t0 = x / cg + 5.0 * period;
            let label = format!("{:.2} L", x / l_lin);
            // Periods from a 0.1 s (T/20) running mean, which removes the particle-scale
            // jitter of the coverage level that otherwise moves the up-crossings by a few
            // hundredths of a second; heights from the raw level (the mean would shave the
            // crests by ~2 %).
            let eta = running_mean(&gauges.eta[q], 2);
            let raw = zero_up_crossing(&gauges.t, &gauges.eta[q], t0, t_end);
            match (zero_up_crossing(&gauges.t, &eta, t0, t_end), raw) {
                (Some(w), Some(r)) => (label, r.height / height - 1.0, w.period / period - 1.0),
                _ => (label, Real::NAN, Real::NAN),
            }
        })
        .collect()
}

/// The largest error by magnitude (NaN if any is NaN or there is none).
fn worst(v: impl Iterator<Item = Real>) -> Real {
    let mut v = v.peekable();
    if v.peek().is_none() {
        return Real::NAN;
    }
    v.fold(0.0, |w: Real, e| {
        if e.is_nan() || w.is_nan() {
            Real::NAN
        } else if e.abs() > w.abs() {
            e
        } else {
            w
        }
    })
}

fn run(n: Real, ctx: &Ctx) -> CaseRun {
    let (gauges, s, xs, wave) = gauge_run(n, &[], ctx);
    let PistonWave {
        period, depth, g, ..
    } = wave;
    let l_lin = 2.0 * PI / wavenumber(period, depth, g);
    let cg = group_velocity(period, depth, g);
    let mut out = CaseRun::new(n, format!("d/Σ = {n} (Σ = {} m)", depth / n)).with_sim(&s);
    let errors = height_errors(&gauges, &xs, wave);
    for (label, eh, et) in &errors {
        out.push(&format!("H error at x = {label}"), *eh, "relative");
        out.push(&format!("T error at x = {label}"), *et, "relative");
    }
    push_worst(&mut out, "WG-1 ", &errors);
    let finite: Vec<Real> = errors
        .iter()
        .map(|e| e.1)
        .filter(|e| e.is_finite())
        .collect();
    out.push(
        "mean H error, 1L–3L",
        finite.iter().sum::<Real>() / finite.len().max(1) as Real,
        "relative",
    );
    let series = [0, 3, 5]
        .iter()
        .map(|&q| {
            (
                format!("x = {}", errors[q].0),
                gauges
                    .t
                    .iter()
                    .zip(&gauges.eta[q])
                    .filter(|p| p.1.is_finite())
                    .map(|(&t, &e)| (t, e))
                    .collect(),
                false,
            )
        })
        .collect();
    // Wavelength: celerity from the lag of up-crossings between x = L and L + 1 m.
    let t0 = (xs[1]) / cg + 5.0 * period;
    let (a, b) = (
        up_crossings(&gauges.t, &running_mean(&gauges.eta[0], 2), t0),
        up_crossings(&gauges.t, &running_mean(&gauges.eta[1], 2), t0),
    );
    let lags: Vec<Real> = a
        .iter()
        .filter_map(|&ta| {
            b.iter()
                .find(|&&tb| tb > ta && tb - ta < period)
                .map(|&tb| tb - ta)
        })
        .collect();
    let lag = lags.iter().sum::<Real>() / lags.len().max(1) as Real;
    let l_meas = if lags.is_empty() {
        Real::NAN
    } else {
        1.0 / lag * period
    };
    out.push(
        "WG-1 wavelength error (phase lag L → L + 1 m)",
        l_meas / l_lin - 1.0,
        "relative",
    );
    out.push("linear wavelength L", l_lin, "m");
    out.figures.push(Figure {
        stem: "gauges".into(),
        title: "Surface elevation at 1L, 2L, 3L (H = 0.10 m, T = 2 s)".into(),
        axes: ["t (s)".into(), "η (m)".into()],
        series,
    });
    // Reported beside it: h/Σ = 2 with the renormalised continuity, the variant that keeps the
    // wave (docs/notes.md, "Wave decay and h/Σ").
    let sets = [
        "physics.hdx=2.0".to_string(),
        "physics.renormalisation.continuity=true".to_string(),
    ];
    let (gauges, s, xs, wave) = gauge_run(n, &sets, ctx);
    let mut errors = height_errors(&gauges, &xs, wave);
    if !out.add_variant(&s) {
        errors
            .iter_mut()
            .for_each(|e| (e.1, e.2) = (Real::NAN, Real::NAN));
    }
    push_worst(&mut out, "h/Σ = 2, renormalised continuity: ", &errors);
    out
}

/// "{prefix}worst H error, 1L–3L" and the same for T.
fn push_worst(out: &mut CaseRun, prefix: &str, errors: &[(String, Real, Real)]) {
    let h = worst(errors.iter().map(|e| e.1));
    let t = worst(errors.iter().map(|e| e.2));
    out.push(&format!("{prefix}worst H error, 1L–3L"), h, "relative");
    out.push(&format!("{prefix}worst T error, 1L–3L"), t, "relative");
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The worst error keeps its sign, and NaN or no gauge at all is a failure (NaN).
    #[test]
    fn worst_error_fails_on_nan_and_on_nothing() {
        assert_eq!(worst([0.01, -0.03, 0.02].into_iter()), -0.03);
        assert!(worst([0.01, Real::NAN].into_iter()).is_nan());
        assert!(worst(std::iter::empty()).is_nan());
    }
}
