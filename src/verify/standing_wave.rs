//! Standing wave (SW-1 … SW-3): period against the dispersion relation, amplitude decay
//! against viscous theory, and the inviscid limit over many periods.
//!
//! The mode is measured through the fluid's horizontal momentum: for the linear mode,
//! P_x(t) = ∫∫ ρ u dA = (2ρAω/k²) cos(ωt) from the quarter-period start, a global quantity
//! free of the particle-scale noise of a surface probe, proportional to the mode amplitude
//! and zero when the surface is at its extremes (u from linear potential theory).
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::real::Real;
use crate::scene::initial::standing_wave_k_omega;
use crate::solver::{FrameSink, Simulation};

const SCENE: &str = case_file!("standing_wave", "scene.toml");

/// The case: resolution = particles per wavelength (λ = 2 m).
pub const CASE: CaseDef = CaseDef {
    name: "standing_wave",
    spec: case_file!("standing_wave", "case.toml"),
    scenes: &[("verification/standing_wave/scene.toml", SCENE)],
    run,
};

/// Records (t, P_x / (ρ0 ℓ d), centroid z) after every step.
#[derive(Debug, Default, Clone)]
pub struct ModeTracker {
    /// (t, mean u, centroid height).
    pub history: Vec<(Real, Real, Real)>,
}

impl FrameSink for ModeTracker {
    fn name(&self) -> &'static str {
        "mode_tracker"
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        if sim.step == 0 {
            self.step(sim)?;
        }
        Ok(())
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        let f = &sim.fluid;
        let (mut m, mut px, mut mz) = (0.0, 0.0, 0.0);
        for i in 0..f.len() {
            m += f.mass[i];
            px += f.mass[i] * f.vel[i][0];
            mz += f.mass[i] * f.pos[i][1];
        }
        self.history.push((sim.t, px / m, mz / m));
        Ok(())
    }
}

/// What a momentum history gives: period from zero crossings, decay rate from the peaks.
#[derive(Debug, Clone, Copy)]
pub struct ModeFit {
    /// Mean period (s).
    pub period: Real,
    /// Amplitude decay rate γ of |P_x| peaks (1/s), from a least-squares fit of ln peak.
    pub gamma: Real,
    /// First peak of mean u (m/s).
    pub first_peak: Real,
    /// Number of zero crossings used.
    pub crossings: usize,
}

/// Fit a mean-u history.
pub fn fit(history: &[(Real, Real, Real)]) -> ModeFit {
    let mut zc = Vec::new();
    for w in history.windows(2) {
        let ((t0, u0, _), (t1, u1, _)) = (w[0], w[1]);
        if u0 != 0.0 && u0.signum() != u1.signum() && u1 != 0.0 {
            zc.push(t0 + (t1 - t0) * u0 / (u0 - u1));
        }
    }
    let period = if zc.len() >= 3 {
        2.0 * (zc[zc.len() - 1] - zc[0]) / (zc.len() - 1) as Real
    } else {
        Real::NAN
    };
    // Peaks: the largest |u| between consecutive crossings, refined by a parabola.
    let mut peaks = Vec::new();
    for w in zc.windows(2) {
        let seg: Vec<_> = history
            .iter()
            .filter(|p| p.0 > w[0] && p.0 < w[1])
            .collect();
        if let Some(k) = (0..seg.len()).max_by(|&a, &b| seg[a].1.abs().total_cmp(&seg[b].1.abs())) {
            let v = if k > 0 && k + 1 < seg.len() {
                let (a, b, c) = (seg[k - 1].1.abs(), seg[k].1.abs(), seg[k + 1].1.abs());
                let den = a - 2.0 * b + c;
                if den != 0.0 {
                    b - 0.125 * (a - c) * (a - c) / den
                } else {
                    b
                }
            } else {
                seg[k].1.abs()
            };
            peaks.push((seg[k].0, v));
        }
    }
    // The first half-period before the first crossing also holds a peak (t = 0 is one).
    let first_peak = history.first().map_or(Real::NAN, |p| p.1.abs());
    let gamma = if peaks.len() >= 3 {
        super::decay_rate(peaks.iter().copied())
    } else {
        Real::NAN
    };
    // A non-finite sample anywhere is a broken record, whatever the crossings around it say.
    let broken = history.iter().any(|p| !p.1.is_finite());
    let (period, gamma) = if broken {
        (Real::NAN, Real::NAN)
    } else {
        (period, gamma)
    };
    ModeFit {
        period,
        gamma,
        first_peak,
        crossings: zc.len(),
    }
}

/// What one standing-wave run gives.
pub struct ModeRun {
    /// The run record.
    pub out: CaseRun,
    /// The fit of its mode amplitude.
    pub fit: ModeFit,
    /// (t, mean u, centroid) history.
    pub history: Vec<(Real, Real, Real)>,
    /// The wave of the scene as run (`--set` included).
    pub wave: Wave,
}

/// The linear wave of a resolved standing-wave scene: the theory's constants, read from the
/// scene so that a `--set` moves the theory with the run.
#[derive(Debug, Clone, Copy)]
pub struct Wave {
    /// Tank length ℓ (m).
    pub length: Real,
    /// Still depth d (m).
    pub depth: Real,
    /// Amplitude A (m).
    pub amp: Real,
    /// Wavenumber k (1/m).
    pub k: Real,
    /// Linear period T (s).
    pub t_lin: Real,
    /// Kinematic viscosity ν (m²/s).
    pub nu: Real,
    /// Smoothing length h (m).
    pub h: Real,
    /// Sound speed c0 (m/s).
    pub c0: Real,
}

impl Wave {
    fn of(r: &crate::scene::Resolved) -> Self {
        let f = &r.scene.fluid;
        let Some(crate::scene::initial::InitialField::StandingWave {
            amplitude,
            length,
            mode,
            depth,
            ..
        }) = f.initial
        else {
            panic!("the standing-wave scene starts from its standing wave");
        };
        let g = crate::real::norm(f.gravity);
        let (k, omega) = standing_wave_k_omega(length, mode, depth, g);
        Self {
            length,
            depth,
            amp: amplitude,
            k,
            t_lin: 2.0 * std::f64::consts::PI / omega,
            nu: f.kinematic_viscosity,
            h: r.scene.physics.hdx * f.spacing,
            c0: f.sound_speed,
        }
    }
}

/// Monaghan's artificial viscosity in a standing-wave run: α, and whether it acts on
/// approaching pairs only (his form) or on every pair.
#[derive(Debug, Clone, Copy)]
pub struct ArtificialRun {
    /// α.
    pub alpha: Real,
    /// Approaching pairs only.
    pub approaching_only: bool,
}

/// One standing-wave run: `periods` periods at `ppw` particles per wavelength, viscosity ν,
/// optionally Monaghan's artificial viscosity instead of the laminar term, and `extra`
/// settings (a variant of the scheme).
pub fn run_one(
    ppw: Real,
    periods: Real,
    nu: Real,
    artificial: Option<ArtificialRun>,
    extra: &[&str],
    ctx: &Ctx,
) -> ModeRun {
    const NAME: &str = "verification/standing_wave/scene.toml";
    let length = Wave::of(&ctx.resolve(NAME, SCENE, &[])).length;
    let mut sets = vec![
        format!("fluid.spacing={}", 2.0 * length / ppw),
        format!("fluid.kinematic_viscosity={nu}"),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    if let Some(a) = artificial {
        sets.push(format!(
            "physics.viscosity={{model=\"artificial\",alpha={},approaching_only={}}}",
            a.alpha, a.approaching_only
        ));
    }
    let t_lin = Wave::of(&ctx.resolve(NAME, SCENE, &sets)).t_lin;
    sets.push(format!("time.end={}", periods * t_lin));
    let mut tracker = ModeTracker::default();
    let s = ctx.simulate(NAME, SCENE, &sets, &mut [&mut tracker]);
    let out = CaseRun::new(ppw, format!("{ppw} particles per wavelength")).with_sim(&s);
    ModeRun {
        out,
        fit: fit(&tracker.history),
        history: tracker.history,
        wave: Wave::of(&s.sim.resolved),
    }
}

fn run(ppw: Real, ctx: &Ctx) -> CaseRun {
    // SW-2 with the scheme's own viscous term (the laminar Morris term, which also carries the
    // flume's eddy viscosity) at Re = ω/(νk²) = 500.
    let nu_lam = 1.075e-3;
    let ModeRun {
        mut out,
        fit: fv,
        history: hv,
        wave,
    } = run_one(ppw, 10.0, nu_lam, None, &[], ctx);
    // Every constant of the theory is the scene's as run (the user may `--set` any).
    let Wave {
        length,
        depth,
        amp,
        k,
        t_lin,
        nu,
        h,
        c0,
    } = wave;
    let omega = 2.0 * std::f64::consts::PI / t_lin;
    let u_peak = 2.0 * amp * omega / (k * k * length * depth);
    out.push("kA", k * amp, "—");
    out.push("Re = ω/(νk²)", omega / (nu * k * k), "—");
    out.push(
        "SW-1 period error (viscous run)",
        fv.period / t_lin - 1.0,
        "relative",
    );
    let g_th = 2.0 * nu * k * k;
    out.push(
        "SW-2 decay rate γ / 2νk² − 1",
        fv.gamma / g_th - 1.0,
        "relative",
    );
    out.push("decay rate γ (laminar)", fv.gamma, "1/s");
    out.push(
        "initial mode amplitude / A − 1",
        fv.first_peak / u_peak - 1.0,
        "relative",
    );
    // Reported beside it: Monaghan's artificial viscosity, ν_art = α h c0/8 in 2D (as in PySPH's
    // MonaghanSignalViscosityFluids), α = 0.02 at 50 particles per wavelength and α ∝ 1/h
    // beyond (the same Re at every resolution, as Colagrossi et al. 2013 refine). His form acts
    // only on approaching pairs (v_ij·x_ij < 0), half of each cycle of an oscillating flow with
    // the same distribution of |v_ij·x_ij|, so its cycle-mean dissipation is half that of the
    // same term on all pairs: γ = (2ν + αhc0/8)k²; the all-pairs run is the experiment.
    let alpha = 0.02 * ppw / 50.0;
    let nu_art = alpha * h * c0 / 8.0;
    let art = |approaching_only| {
        let a = ArtificialRun {
            alpha,
            approaching_only,
        };
        run_one(ppw, 10.0, 1e-6, Some(a), &[], ctx)
    };
    let (mon, ap) = (art(true), art(false));
    for r in [&mon, &ap] {
        out.steps += r.out.steps;
        out.wall_seconds += r.out.wall_seconds;
    }
    // Reported only: a failed variant shows as NaN, not as a failure of the case.
    let gamma = |r: &ModeRun| {
        if r.out.error.is_some() {
            Real::NAN
        } else {
            r.fit.gamma
        }
    };
    let nu_small = mon.wave.nu;
    out.push(
        "artificial viscosity, approaching pairs: γ / ((2ν + αhc0/8)k²) − 1",
        gamma(&mon) / ((2.0 * nu_small + nu_art) * k * k) - 1.0,
        "relative",
    );
    out.push(
        "artificial viscosity, approaching pairs: γ / (2(ν + αhc0/8)k²) − 1",
        gamma(&mon) / (2.0 * (nu_small + nu_art) * k * k) - 1.0,
        "relative",
    );
    out.push(
        "artificial viscosity, every pair: γ / (2(ν + αhc0/8)k²) − 1",
        gamma(&ap) / (2.0 * (ap.wave.nu + nu_art) * k * k) - 1.0,
        "relative",
    );
    let hv_art = mon.history;
    let g_art = (2.0 * nu_small + nu_art) * k * k;
    let periods = match ctx.tier {
        super::Tier::Quick => 20.0,
        super::Tier::Full => 50.0,
    };
    let ModeRun {
        out: inv,
        fit: fi,
        history: hi,
        wave: inv_wave,
    } = run_one(ppw, periods, 1e-6, None, &[], ctx);
    out.particles = inv.particles.max(out.particles);
    out.steps += inv.steps;
    out.wall_seconds += inv.wall_seconds;
    out.error = out.error.or(inv.error);
    out.push(
        "SW-1 period error (inviscid run)",
        fi.period / t_lin - 1.0,
        "relative",
    );
    out.push(
        "SW-3 amplitude loss per period (inviscid)",
        1.0 - (-fi.gamma * t_lin).exp(),
        "relative",
    );
    out.push("inviscid periods run", periods, "periods");
    // Mean level: the centroid of a rectangle of water is half its depth, so the level moves
    // by twice the centroid; compared over the first and last period (the wave itself moves
    // the centroid by O(A²/d), 1e-4 of A here).
    let mean_over = |a: Real, b: Real| {
        let v: Vec<Real> = hi
            .iter()
            .filter(|p| p.0 >= a && p.0 < b)
            .map(|p| p.2)
            .collect();
        // An empty window is no measurement: NaN, which no check accepts.
        if v.is_empty() {
            Real::NAN
        } else {
            v.iter().sum::<Real>() / v.len() as Real
        }
    };
    // Fewer than two periods would compare a window with itself.
    let t_end = hi.last().map_or(0.0, |p| p.0);
    let t_end = if t_end >= 2.0 * t_lin {
        t_end
    } else {
        Real::NAN
    };
    let drift = 2.0 * (mean_over(t_end - t_lin, t_end) - mean_over(0.0, t_lin));
    out.push("SW-3 mean-level drift / A", drift / amp, "relative");
    // Reported beside it: the inviscid wave at h/Σ = 2 with the renormalised continuity
    // (docs/notes.md, "Wave decay and h/Σ").
    let var = run_one(
        ppw,
        periods,
        1e-6,
        None,
        &["physics.hdx=2.0", "physics.renormalisation.continuity=true"],
        ctx,
    );
    out.steps += var.out.steps;
    out.wall_seconds += var.out.wall_seconds;
    let ok = var.out.error.is_none();
    out.push(
        "h/Σ = 2, renormalised continuity: period error (inviscid)",
        if ok {
            var.fit.period / t_lin - 1.0
        } else {
            Real::NAN
        },
        "relative",
    );
    out.push(
        "h/Σ = 2, renormalised continuity: amplitude loss per period (inviscid)",
        if ok {
            1.0 - (-var.fit.gamma * t_lin).exp()
        } else {
            Real::NAN
        },
        "relative",
    );
    let thin = |h: &[(Real, Real, Real)]| -> Vec<(Real, Real)> {
        let step = (h.len() / 3000).max(1);
        h.iter()
            .step_by(step)
            .map(|p| (p.0 / t_lin, p.1 / u_peak))
            .collect()
    };
    let theory = |gamma: Real, periods: Real| -> Vec<(Real, Real)> {
        (0..=(periods * 50.0) as usize)
            .map(|i| {
                let t = i as Real * t_lin / 50.0;
                (t / t_lin, (omega * t).cos() * (-gamma * t).exp())
            })
            .collect()
    };
    let mode_figure =
        |stem: &str, title: String, run: &[(Real, Real, Real)], label: &str, gamma| Figure {
            stem: stem.into(),
            title,
            axes: ["t / T".into(), "mode amplitude".into()],
            series: vec![
                ("sphflume".into(), thin(run), false),
                (label.into(), theory(gamma, 10.0), false),
            ],
        };
    out.figures.push(mode_figure(
        "mode_viscous",
        "Standing wave, laminar ν at Re = 500: mode amplitude (mean u / (2Aω/(k²ℓd)))".into(),
        &hv,
        "linear theory, e^(−2νk²t) cos ωt",
        g_th,
    ));
    out.figures.push(mode_figure(
        "mode_artificial",
        format!("Standing wave, artificial viscosity α = {alpha:.3}: mode amplitude"),
        &hv_art,
        "linear theory, e^(−(2ν + αhc0/8)k²t) cos ωt",
        g_art,
    ));
    out.figures.push(Figure {
        stem: "mode_inviscid".into(),
        title: "Standing wave, ν = 1e-6: mode amplitude".into(),
        axes: ["t / T".into(), "mode amplitude".into()],
        series: vec![
            ("sphflume".into(), thin(&hi), false),
            (
                "linear theory".into(),
                theory(2.0 * inv_wave.nu * k * k, periods),
                false,
            ),
        ],
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verify::case_passes;
    use std::f64::consts::PI;

    /// The mean-u record of a linear mode, u = e^(−γt) cos(2πt/T), sampled 200 times a period.
    fn mode(gamma: Real, period: Real, periods: Real) -> Vec<(Real, Real, Real)> {
        let dt = period / 200.0;
        (0..=(periods * 200.0) as usize)
            .map(|i| {
                let t = i as Real * dt;
                (t, (-gamma * t).exp() * (2.0 * PI * t / period).cos(), 0.0)
            })
            .collect()
    }

    /// SW-1 and SW-3 read a synthetic mode back (period to 1e-5, rate to 1e-3: the
    /// zero-crossing and parabola-peak errors are O((ω dt)²) at 200 samples a period), and a
    /// wave that grows by 2 % a period fails SW-3 as one that loses 2 % does.
    #[test]
    fn fit_reads_a_mode_back_and_sw3_fails_growth_and_loss() {
        let (t, g) = (0.8, 0.05);
        let f = fit(&mode(g, t, 10.0));
        assert!((f.period / t - 1.0).abs() < 1e-5, "{}", f.period);
        assert!((f.gamma / g - 1.0).abs() < 1e-3, "{}", f.gamma);
        assert!(case_passes(
            "standing_wave",
            "SW-1 period error (inviscid run)",
            f.period / t - 1.0
        ));
        let sw3 = "SW-3 amplitude loss per period (inviscid)";
        let loss = |gamma: Real| 1.0 - (-fit(&mode(gamma, t, 20.0)).gamma * t).exp();
        let per_period = |change: Real| -(1.0 + change).ln() / t;
        assert!(case_passes("standing_wave", sw3, loss(per_period(-0.005))));
        assert!(!case_passes("standing_wave", sw3, loss(per_period(0.02))));
        assert!(!case_passes("standing_wave", sw3, loss(per_period(-0.02))));
        // A period 2 % long fails SW-1.
        let long = fit(&mode(0.0, 1.02 * t, 10.0));
        assert!(!case_passes(
            "standing_wave",
            "SW-1 period error (inviscid run)",
            long.period / t - 1.0
        ));
    }

    /// A record with a NaN in it, or too short to cross zero three times, gives no period and
    /// no rate, which no check accepts.
    #[test]
    fn fit_of_a_broken_or_short_record_is_nan() {
        let mut h = mode(0.05, 1.0, 10.0);
        h[450].1 = Real::NAN;
        let f = fit(&h);
        assert!(f.period.is_nan() && f.gamma.is_nan(), "{f:?}");
        let short = fit(&mode(0.05, 1.0, 0.9));
        assert!(short.period.is_nan() && short.gamma.is_nan(), "{short:?}");
        assert!(!case_passes(
            "standing_wave",
            "SW-1 period error (inviscid run)",
            Real::NAN
        ));
    }
}
