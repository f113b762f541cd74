//! Madsen's second-order piston (WG-2): a first-order piston radiates, besides the wave and
//! its bound second harmonic, a free second harmonic; the two second harmonics travel at
//! different speeds (2k against the free k₂), so the second-harmonic amplitude a₂(x) beats
//! along the flume between a_bound − a_free and a_bound + a_free. Madsen's X₂ sin(2ωt) on the
//! paddle cancels the free wave, leaving a₂(x) ≈ a_bound. Both runs, against second-order
//! theory (`crate::boundary::wavemaker`).
use super::piston_waves::{PistonWave, SurfaceGauges};
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::analysis::waves::harmonic_amplitude;
use crate::boundary::wavemaker::{
    free_second_harmonic, madsen_second_order_amplitude, stokes_bound_second_harmonic, wavenumber,
};
use crate::real::Real;
use std::f64::consts::PI;

const SCENE: &str = case_file!("piston_second_order", "scene.toml");

/// The case: resolution = d/Σ.
pub const CASE: CaseDef = CaseDef {
    name: "piston_second_order",
    spec: case_file!("piston_second_order", "case.toml"),
    scenes: &[("verification/piston_second_order/scene.toml", SCENE)],
    run,
};

/// Analysis window (s): eight whole periods after the free harmonic (group velocity
/// 1.15 m/s) has passed the last gauge.
const WINDOW: (Real, Real) = (20.0, 40.0);

/// a₁, a₂, a₃ (m) at each gauge over the window.
fn harmonics(g: &SurfaceGauges, period: Real) -> Vec<[Real; 3]> {
    g.eta
        .iter()
        .map(|eta| [1, 2, 3].map(|n| harmonic_amplitude(&g.t, eta, period, n, WINDOW.0, WINDOW.1)))
        .collect()
}

/// Mean and half-range (max − min)/2 over the gauges; NaN if any gauge is NaN, so that a dry
/// or unsampled gauge fails the checks instead of dropping out of the range.
fn stats(v: impl Iterator<Item = Real> + Clone) -> (Real, Real) {
    if v.clone().any(Real::is_nan) {
        return (Real::NAN, Real::NAN);
    }
    let n = v.clone().count().max(1) as Real;
    let mean = v.clone().sum::<Real>() / n;
    let (lo, hi) = v.fold((Real::MAX, Real::MIN), |(a, b), x| (a.min(x), b.max(x)));
    (mean, 0.5 * (hi - lo))
}

/// WG-2's beat checks from the half-ranges of a₂ along the flume of the first- and the
/// second-order paddle and the free wave of theory.
fn beat_checks(half_range: [Real; 2], free: Real) -> [(&'static str, Real, &'static str); 2] {
    [
        (
            "WG-2 first-order paddle: a2 half-range / free-wave theory − 1",
            half_range[0] / free - 1.0,
            "relative",
        ),
        (
            "WG-2 second-order paddle: a2 half-range / first-order paddle's",
            half_range[1] / half_range[0],
            "ratio",
        ),
    ]
}

fn run(n: Real, ctx: &Ctx) -> CaseRun {
    // The wave of the scene as run (a `--set` moves the theory with it).
    const NAME: &str = "verification/piston_second_order/scene.toml";
    let PistonWave {
        height,
        period,
        depth,
        g,
    } = PistonWave::of(&ctx.resolve(NAME, SCENE, &[]));
    let xs: Vec<Real> = (2..=27).map(|i| 0.5 * i as Real).collect();
    let bound = stokes_bound_second_harmonic(height, period, depth, g);
    let free = free_second_harmonic(height, period, depth, g);
    let mut out = CaseRun::new(n, format!("d/Σ = {n} (Σ = {} m)", depth / n));
    let mut a2_series = Vec::new();
    let mut half_range = [Real::NAN; 2];
    for (r, second_order) in [false, true].into_iter().enumerate() {
        let mut gauges = SurfaceGauges::new(xs.clone(), 0.05);
        let sets = vec![
            format!("fluid.spacing={}", depth / n),
            format!("walls.0.motion.second_order={second_order}"),
        ];
        let s = ctx.simulate(NAME, SCENE, &sets, &mut [&mut gauges]);
        if r == 0 {
            out.particles = s.sim.fluid.len();
        }
        out.add_run(&s);
        let h = harmonics(&gauges, period);
        let name = if second_order {
            "second-order"
        } else {
            "first-order"
        };
        let (a1, _) = stats(h.iter().map(|a| a[0]));
        let (a2, half) = stats(h.iter().map(|a| a[1]));
        let (a3, _) = stats(h.iter().map(|a| a[2]));
        half_range[r] = half;
        out.push(
            &format!("{name} paddle: mean a1 / (H/2) − 1"),
            a1 / (0.5 * height) - 1.0,
            "relative",
        );
        out.push(
            &format!("{name} paddle: mean a2 / Stokes bound − 1"),
            a2 / bound - 1.0,
            "relative",
        );
        out.push(
            &format!("{name} paddle: a2 half-range along 1–13.5 m"),
            half,
            "m",
        );
        out.push(&format!("{name} paddle: mean a3"), a3, "m");
        a2_series.push((
            format!("{name} paddle (SPH)"),
            xs.iter().zip(&h).map(|(&x, a)| (x, a[1])).collect(),
            true,
        ));
    }
    for (key, value, unit) in beat_checks(half_range, free) {
        out.push(key, value, unit);
    }
    let k = wavenumber(period, depth, g);
    let k2 = wavenumber(0.5 * period, depth, g);
    out.push("Stokes bound a2", bound, "m");
    out.push("free a2 of a first-order piston (Madsen)", free, "m");
    out.push(
        "Madsen X2",
        madsen_second_order_amplitude(height, period, depth, g),
        "m",
    );
    out.push("beat length 2π/(k2 − 2k)", 2.0 * PI / (k2 - 2.0 * k), "m");
    let line = |label: &str, a: Real| {
        (
            label.to_string(),
            vec![(xs[0], a), (xs[xs.len() - 1], a)],
            false,
        )
    };
    // The first-order paddle's theory: a₂ = |a_b + a_f e^{i(k₂ − 2k)x + φ}|; its envelope.
    a2_series.push(line(
        "Stokes bound a2 (second-order paddle's theory)",
        bound,
    ));
    a2_series.push(line(
        "bound + free (first-order paddle's envelope)",
        bound + free,
    ));
    a2_series.push(line("bound − free", bound - free));
    out.figures.push(Figure {
        stem: "a2".into(),
        title: "Second-harmonic amplitude along the flume (H = 0.06 m, T = 2.5 s, d = 0.5 m)"
            .into(),
        axes: ["x (m)".into(), "a2 (m)".into()],
        series: a2_series,
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthetic gauge records of the case's wave (H = 0.06 m, T = 2.5 s, d = 0.5 m): the wave,
    /// its bound harmonic, and a free harmonic of amplitude `free` at k₂; one gauge never
    /// finding the surface (all NaN) on request. Read through the case's harmonics and half-range.
    fn half_range(free: Real, nan: bool) -> Real {
        let (height, period, depth, g) = (0.06, 2.5, 0.5, 9.81);
        let (k, k2) = (
            wavenumber(period, depth, g),
            wavenumber(0.5 * period, depth, g),
        );
        let bound = stokes_bound_second_harmonic(height, period, depth, g);
        let om = 2.0 * PI / period;
        let xs: Vec<Real> = (2..=27).map(|i| 0.5 * i as Real).collect();
        let mut gauges = SurfaceGauges::new(xs.clone(), 0.05);
        gauges.t = (0..=900).map(|i| i as Real * 0.05).collect();
        gauges.eta = xs
            .iter()
            .enumerate()
            .map(|(j, &x)| {
                let eta = |t: Real| {
                    let ph = k * x - om * t;
                    0.5 * height * ph.cos()
                        + bound * (2.0 * ph).cos()
                        + free * (k2 * x - 2.0 * om * t).cos()
                };
                let mut v: Vec<Real> = gauges.t.iter().map(|&t| eta(t)).collect();
                if nan && j == 3 {
                    v.fill(Real::NAN);
                }
                v
            })
            .collect();
        stats(harmonics(&gauges, period).iter().map(|a| a[1])).1
    }

    /// WG-2 passes the beat theory predicts and fails one 30 % too strong or too weak, a gauge
    /// that never finds the surface, and a second-order paddle that leaves half of the free
    /// wave.
    #[test]
    fn beat_checks_fail_a_wrong_free_wave() {
        let free = free_second_harmonic(0.06, 2.5, 0.5, 9.81);
        let passes = |first: Real, second: Real| {
            beat_checks([first, second], free)
                .iter()
                .map(|(key, v, _)| crate::verify::case_passes("piston_second_order", key, *v))
                .collect::<Vec<_>>()
        };
        let exact = half_range(free, false);
        assert!((exact / free - 1.0).abs() < 0.02, "{exact} against {free}");
        let cancelled = half_range(0.1 * free, false);
        assert_eq!(passes(exact, cancelled), [true, true]);
        for wrong in [1.3, 0.7] {
            assert!(
                !passes(half_range(wrong * free, false), cancelled)[0],
                "{wrong}"
            );
        }
        assert_eq!(passes(half_range(free, true), cancelled), [false, false]);
        assert!(!passes(exact, half_range(0.5 * free, false))[1]);
    }
}
