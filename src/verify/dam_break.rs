//! Dam break (n² = 2: column a wide, 2a high, tank 4a) against Martin & Moyce (1952) and
//! Koshizuka & Oka (1996). Criteria DB-1 … DB-3 (verification/dam_break/README.md).
use super::reference::{interp, parse_xy, KO_FRONT, MM_FRONT, MM_HEIGHT};
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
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
    /// |g| of the run (m/s²), which scales the references' time.
    pub g: Real,
}

impl DamBreakTracker {
    /// Tracker for a column of width `a`.
    pub fn new(a: Real) -> Self {
        Self {
            a,
            history: Vec::new(),
            max_mach: [super::EMPTY; 2],
            g: Real::NAN,
        }
    }

    fn record(&mut self, sim: &Simulation) {
        let s = sim.resolved.scene.fluid.spacing;
        self.g = crate::real::norm(sim.set.gravity);
        let (mut front, mut height) = (super::EMPTY, 0.0);
        for p in &sim.fluid.pos {
            front = super::worst(front, p[0]);
            if p[0] < s {
                height = super::worst(height, p[1]);
            }
        }
        // A particle stands for a cell of side Σ: the fluid edge is Σ/2 beyond its centre.
        let z = (front + 0.5 * s) / self.a;
        self.history
            .push((sim.t, z, (height + 0.5 * s) / (2.0 * self.a)));
        let mach = sim.diagnostics().max_mach;
        self.max_mach[0] = super::worst(self.max_mach[0], mach);
        if z <= 3.9 {
            self.max_mach[1] = super::worst(self.max_mach[1], mach);
        }
    }
}

super::every_step_sink!(DamBreakTracker, "dam_break_tracker");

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
    /// The front Z = x/a at T = 2 (NaN if the run ends before).
    pub front_t2: Real,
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
    let mut mx = super::EMPTY;
    for &(t, z) in pts {
        let zs = interp(sim_tz, t - shift)?;
        let e = (zs - z) / z;
        sq += e * e;
        mx = super::worst(mx, e.abs());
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
        let g = self.g;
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
            // A reference point outside the run's record (a run cut short) is a failed point.
            let e = interp(&front, t).map_or(Real::NAN, |zs| (zs - z) / z);
            raw = [-super::worst(-raw[0], -e), super::worst(raw[1], e)];
        }
        let mut height_max = super::EMPTY;
        for (tau, h) in parse_xy(MM_HEIGHT) {
            if (0.5..=2.5).contains(&tau) {
                match interp(&height, tau) {
                    Some(hs) => height_max = super::worst(height_max, ((hs - h) / h).abs()),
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
            front_t2: interp(&front, 2.0).unwrap_or(Real::NAN),
        }
    }
}

impl DamBreakErrors {
    /// Measured values (checks in `verification/dam_break/case.toml`).
    pub fn values(&self, out: &mut CaseRun) {
        out.push("DB-2 best time shift", self.shift, "T units");
        out.push("DB-2 front rms after shift", self.front_rms, "relative");
        out.push("DB-2 front max after shift", self.front_max, "relative");
        out.push("DB-1 raw front error min", self.front_raw[0], "relative");
        out.push("DB-1 raw front error max", self.front_raw[1], "relative");
        out.push("DB-3 residual height max", self.height_max, "relative");
        out.push("front Z = x/a at T = 2", self.front_t2, "a");
        out.push("K&O front rms after shift", self.ko_rms, "relative");
        out.push("K&O best shift", self.ko_shift, "T units");
        out.push(
            "max Mach while the front is compared",
            self.max_mach[1],
            "|v|/c",
        );
        out.push("max Mach over the run", self.max_mach[0], "|v|/c");
    }
}

/// Wall-pressure probes and water-level gauges (Lobovsky et al. 2014, H = 300 mm), sampled
/// after every step: p by Shepard interpolation of fluid and ghost particles at the wall
/// point (the ghosts continue the pressure into the wall, so the point sees a full support);
/// the level as the top of the particle column connected to the bed within Σ of the gauge.
#[derive(Debug, Clone, Default)]
pub struct WallProbes {
    /// Column height H (m).
    pub height: Real,
    /// Probe points on the wall (m).
    pub probes: Vec<[Real; 2]>,
    /// Gauge x positions (m).
    pub gauges: Vec<Real>,
    /// τ = t√(g/H) of each sample.
    pub tau: Vec<Real>,
    /// p/(ρ g H) per probe.
    pub p: Vec<Vec<Real>>,
    /// h/H per gauge.
    pub level: Vec<Vec<Real>>,
}

impl WallProbes {
    fn sample(&mut self, sim: &Simulation) {
        let ws = &sim.ws;
        let r = sim.set.support_radius();
        let (rho0, g) = (sim.set.eos.rho0, crate::real::norm(sim.set.gravity));
        let k = sim.set.kernel;
        self.tau.push(sim.t * (g / self.height).sqrt());
        for (q, x) in self.probes.iter().enumerate() {
            let (mut num, mut den) = (0.0, 0.0);
            for j in 0..ws.pos.len() {
                let d = [ws.pos[j][0] - x[0], ws.pos[j][1] - x[1]];
                let dd = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if dd < r {
                    let w =
                        crate::with_kernel!(k, kk => crate::kernel::Kernel::w(&kk, dd)) * ws.vol[j];
                    num += w * ws.p[j];
                    den += w;
                }
            }
            let p = if den > 0.0 { num / den } else { 0.0 };
            self.p[q].push(p / (rho0 * g * self.height));
        }
        let s = sim.resolved.scene.fluid.spacing;
        for (q, &xg) in self.gauges.iter().enumerate() {
            let mut zs: Vec<Real> = sim
                .fluid
                .pos
                .iter()
                .filter(|p| (p[0] - xg).abs() < s)
                .map(|p| p[1])
                .collect();
            zs.sort_by(Real::total_cmp);
            let mut top = None;
            if zs.first().is_some_and(|&z| z < 2.0 * s) {
                top = Some(zs[0]);
                for w in zs.windows(2) {
                    if w[1] - w[0] > 2.0 * s {
                        break;
                    }
                    top = Some(w[1]);
                }
            }
            self.level[q].push(top.map_or(0.0, |z| (z + 0.5 * s) / self.height));
        }
    }

    /// (τ, value) series of probe `q`.
    pub fn probe_series(&self, q: usize) -> Vec<(Real, Real)> {
        self.tau
            .iter()
            .copied()
            .zip(self.p[q].iter().copied())
            .collect()
    }
    /// (τ, h/H) series of gauge `q`.
    pub fn gauge_series(&self, q: usize) -> Vec<(Real, Real)> {
        self.tau
            .iter()
            .copied()
            .zip(self.level[q].iter().copied())
            .collect()
    }
}

impl FrameSink for WallProbes {
    fn name(&self) -> &'static str {
        "wall_probes"
    }
    fn frame(&mut self, _sim: &Simulation) -> Result<(), String> {
        Ok(())
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        self.sample(sim);
        Ok(())
    }
}

/// First τ at which `series` exceeds `threshold`.
pub fn onset(series: &[(Real, Real)], threshold: Real) -> Real {
    series
        .iter()
        .find(|p| p.1 > threshold)
        .map_or(Real::NAN, |p| p.0)
}

/// Mean of `series` over τ ∈ [a, b] (time-weighted, samples are uneven).
pub fn window_mean(series: &[(Real, Real)], a: Real, b: Real) -> Real {
    let (mut s, mut t) = (0.0, 0.0);
    for w in series.windows(2) {
        let (t0, t1) = (w[0].0.max(a), w[1].0.min(b));
        if t1 > t0 {
            s += 0.5 * (w[0].1 + w[1].1) * (t1 - t0);
            t += t1 - t0;
        }
    }
    if t > 0.0 {
        s / t
    } else {
        Real::NAN
    }
}

/// Moving average over a window of width `width` in τ (centred).
pub fn smooth(series: &[(Real, Real)], width: Real) -> Vec<(Real, Real)> {
    let mut out = Vec::with_capacity(series.len());
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0);
    for &(t, _) in series {
        while hi < series.len() && series[hi].0 <= t + 0.5 * width {
            sum += series[hi].1;
            hi += 1;
        }
        while series[lo].0 < t - 0.5 * width {
            sum -= series[lo].1;
            lo += 1;
        }
        out.push((t, sum / (hi - lo) as Real));
    }
    out
}

/// Max of `series` over τ ∈ [a, b]: (τ, value); NaN for both when a sample there is NaN
/// (a comparison would skip it) and −∞ for the value when the window is empty.
pub fn window_max(series: &[(Real, Real)], a: Real, b: Real) -> (Real, Real) {
    series
        .iter()
        .filter(|p| p.0 >= a && p.0 <= b)
        .fold((Real::NAN, Real::NEG_INFINITY), |m, p| {
            if p.1.is_nan() || m.1.is_nan() {
                (Real::NAN, Real::NAN)
            } else if p.1 > m.1 {
                *p
            } else {
                m
            }
        })
}

const COLUMN: &str = include_str!("../../pipelines/dam_break.toml");
const PRESSURE: &str = case_file!("dam_break", "pressure.toml");

/// The case: resolution N = a/Σ of the n² = 2 column and H/Σ of the pressure tank.
pub const CASE: CaseDef = CaseDef {
    name: "dam_break",
    spec: case_file!("dam_break", "case.toml"),
    scenes: &[
        ("pipelines/dam_break.toml", COLUMN),
        ("verification/dam_break/pressure.toml", PRESSURE),
    ],
    run,
};

/// The n² = 2 column at a/Σ = `n` (DB-1 … DB-3) with extra overrides.
pub fn column(
    n: Real,
    ctx: &Ctx,
    extra: &[String],
) -> (CaseRun, DamBreakErrors, Vec<(Real, Real)>) {
    let mut sets = vec![format!("fluid.spacing={}", 1.0 / n)];
    sets.extend_from_slice(extra);
    let mut tracker = DamBreakTracker::new(1.0);
    let s = ctx.simulate(
        "pipelines/dam_break.toml",
        COLUMN,
        &sets,
        &mut [&mut tracker],
    );
    let errors = tracker.errors();
    let mut out = CaseRun::new(n, format!("a/Σ = {n}")).with_sim(&s);
    errors.values(&mut out);
    let ts = (2.0 * tracker.g / tracker.a).sqrt();
    let front = tracker
        .history
        .iter()
        .map(|&(t, z, _)| (t * ts, z))
        .collect();
    (out, errors, front)
}

fn read_dat(text: &str) -> Vec<(Real, Real)> {
    let mut v: Vec<(Real, Real)> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter_map(|l| {
            let mut it = l
                .split([',', '\t', ' '])
                .filter(|s| !s.is_empty())
                .map(|s| s.parse::<Real>());
            match (it.next(), it.next()) {
                (Some(Ok(a)), Some(Ok(b))) => Some((a, b)),
                _ => None,
            }
        })
        .collect();
    // The PySPH digitisations are scatter, not time-ordered.
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

const BUCHNER: &str = case_file!("dam_break", "reference/buchner_2002_pressure_P1.csv");
const LOB_S1: &str = case_file!("dam_break", "reference/Fig18_peak_event_5_sensors_5.dat");
const LOB_S3: &str = case_file!("dam_break", "reference/Fig18_peak_event_5_sensors_2.dat");
const LOB_S4: &str = case_file!("dam_break", "reference/Fig18_peak_event_5_sensors_1.dat");
/// De Courcy et al. (2024), 2D incompressible δ-SPH, at Lobovsky's sensor heights (TrixiParticles).
const DECOURCY: [&str; 4] = [
    case_file!("dam_break", "reference/decourcy_pressure_sensor_P1.csv"),
    case_file!("dam_break", "reference/decourcy_pressure_sensor_P2.csv"),
    case_file!("dam_break", "reference/decourcy_pressure_sensor_P3.csv"),
    case_file!("dam_break", "reference/decourcy_pressure_sensor_P4.csv"),
];
const LOB_H: [&str; 4] = [
    case_file!("dam_break", "reference/Fig16_WaterLevels_H1_2.dat"),
    case_file!("dam_break", "reference/Fig16_WaterLevels_H2_3.dat"),
    case_file!("dam_break", "reference/Fig16_WaterLevels_H3_3.dat"),
    case_file!("dam_break", "reference/Fig16_WaterLevels_H4_4.dat"),
];

/// Window of the moving average applied to the probe pressure before onset, peak and plateau
/// are read (see the case README: WCSPH acoustic noise, and the sensors' finite size).
pub const PRESSURE_WINDOW: Real = 0.02;

/// The Lobovsky tank at H/Σ = `n` (DB-4, DB-5).
pub fn pressure(n: Real, ctx: &Ctx, extra: &[String]) -> (CaseRun, WallProbes) {
    let h = 0.3;
    let mut sets = vec![format!("fluid.spacing={}", h / n)];
    sets.extend_from_slice(extra);
    // Lobovsky's sensors 1–4, then 0.2H = 60 mm, where PySPH samples Buchner's P1.
    let heights = [0.003, 0.015, 0.03, 0.08, 0.06];
    let (sensor4, p1) = (3, 4);
    let gauges = vec![0.3, 0.865, 1.114, 1.3625];
    let mut probes = WallProbes {
        height: h,
        probes: heights.iter().map(|&y| [1.61, y]).collect(),
        p: vec![Vec::new(); heights.len()],
        level: vec![Vec::new(); gauges.len()],
        gauges,
        ..Default::default()
    };
    let s = ctx.simulate(
        "verification/dam_break/pressure.toml",
        PRESSURE,
        &sets,
        &mut [&mut probes],
    );
    let mut out = CaseRun::new(n, format!("H/Σ = {n}")).with_sim(&s);
    let p: Vec<Vec<(Real, Real)>> = (0..probes.probes.len())
        .map(|q| smooth(&probes.probe_series(q), PRESSURE_WINDOW))
        .collect();
    let plateau: Vec<Real> = p.iter().map(|s| window_mean(s, 3.5, 5.5)).collect();
    // DB-4, Buchner's P1, at 0.2H (PySPH's placement; README, "Where Buchner's P1 sits").
    out.push(
        "DB-4 P1 (y = 0.2H) onset τ, p > 0.2",
        onset(&p[p1], 0.2),
        "τ",
    );
    let (tp, pk) = window_max(&p[p1], 0.0, 3.5);
    out.push("DB-4 P1 (y = 0.2H) first peak (τ < 3.5)", pk, "p/ρgH");
    out.push("P1 (y = 0.2H) first peak τ", tp, "τ");
    // The first peak may be the arrival spike; Buchner's own peak is 0.687 at τ = 2.77, so
    // the largest value in τ 2.6–3.0 is reported beside it.
    let (tb, pb) = window_max(&p[p1], 2.6, 3.0);
    out.push(
        "P1 (y = 0.2H) peak in τ 2.6–3.0 (Buchner: 0.687 at 2.77)",
        pb,
        "p/ρgH",
    );
    out.push("P1 (y = 0.2H) peak in τ 2.6–3.0, at τ", tb, "τ");
    out.push(
        "DB-4 P1 (y = 0.2H) plateau mean τ 3.5–5.5",
        plateau[p1],
        "p/ρgH",
    );
    // The same metrics at 0.267H (TrixiParticles' placement, Lobovsky's sensor 4): reported.
    out.push(
        "0.267H (80 mm) onset τ, p > 0.2",
        onset(&p[sensor4], 0.2),
        "τ",
    );
    out.push(
        "0.267H (80 mm) first peak (τ < 3.5)",
        window_max(&p[sensor4], 0.0, 3.5).1,
        "p/ρgH",
    );
    out.push(
        "DB-5 sensor 1 (3 mm) onset τ, p > 0.1",
        onset(&p[0], 0.1),
        "τ",
    );
    // The plateau profile: against the 2D computation (gated for sensors 3 and 4, DB-5) and
    // against the experiment (reported: the 2D–3D gap, README).
    // Lobovsky's event 5 (TNL-SPH); sensor 2's file is not among the references.
    let lobovsky = [Some(LOB_S1), None, Some(LOB_S3), Some(LOB_S4)];
    for (q, name) in [
        "sensor 1 (3 mm)",
        "sensor 2 (15 mm)",
        "sensor 3 (30 mm)",
        "sensor 4 (80 mm)",
    ]
    .iter()
    .enumerate()
    {
        let theirs = window_mean(&read_dat(DECOURCY[q]), 3.5, 5.5);
        out.push(
            &format!("{name} plateau mean τ 3.5–5.5"),
            plateau[q],
            "p/ρgH",
        );
        out.push(
            &format!("{name} plateau / De Courcy 2024 (2D δ-SPH) − 1"),
            plateau[q] / theirs - 1.0,
            "relative",
        );
        if let Some(exp) = lobovsky[q] {
            out.push(
                &format!("{name} plateau / Lobovsky 2014 (experiment) − 1"),
                plateau[q] / window_mean(&read_dat(exp), 3.5, 5.5) - 1.0,
                "relative",
            );
        }
    }
    out.push("sensor 1 peak", window_max(&p[0], 0.0, 3.5).1, "p/ρgH");
    out.push("sensor 3 peak", window_max(&p[2], 0.0, 3.5).1, "p/ρgH");
    let (t2, p2) = window_max(&p[sensor4], 5.0, 7.0);
    out.push("sensor 4 second-impact peak (τ 5–7)", p2, "p/ρgH");
    out.push("sensor 4 second-impact τ", t2, "τ");
    for (q, name) in [(1, "H2"), (2, "H3"), (3, "H4")] {
        let (sim_t, exp_t) = (
            onset(&probes.gauge_series(q), 0.01),
            onset(&read_dat(LOB_H[q]), 0.01),
        );
        out.push(&format!("gauge {name} arrival error"), sim_t - exp_t, "τ");
        out.push(
            &format!("DB-5 gauge {name} arrival relative error"),
            sim_t / exp_t - 1.0,
            "relative",
        );
    }
    let h1 = probes.gauge_series(0);
    let h1_ref = read_dat(LOB_H[0]);
    let mut worst = super::EMPTY;
    for tau in [1.0, 2.0, 3.0, 4.0, 6.0] {
        match (interp(&h1, tau), interp(&h1_ref, tau)) {
            (Some(a), Some(b)) => worst = super::worst(worst, (a - b).abs()),
            _ => worst = Real::NAN,
        }
    }
    out.push("DB-5 gauge H1 max |h/H − data|, τ = 1–6", worst, "h/H");
    let thin = |v: Vec<(Real, Real)>| -> Vec<(Real, Real)> {
        let step = (v.len() / 2000).max(1);
        v.into_iter().step_by(step).collect()
    };
    out.figures.push(Figure {
        stem: "pressure_P1".into(),
        title: "Far-wall pressure at y = 0.2H (Buchner's P1)".into(),
        axes: ["τ = t √(g/H)".into(), "p / ρgH".into()],
        series: vec![
            ("sphflume".into(), thin(p[p1].clone()), false),
            (
                "Buchner 2002 P1 (PySPH digitisation)".into(),
                read_dat(BUCHNER),
                true,
            ),
        ],
    });
    out.figures.push(Figure {
        stem: "pressure_sensor4".into(),
        title: "Far-wall pressure at y = 80 mm (0.267H)".into(),
        axes: ["τ = t √(g/H)".into(), "p / ρgH".into()],
        series: vec![
            ("sphflume".into(), thin(p[sensor4].clone()), false),
            (
                "Lobovsky 2014 sensor 4 (event 5)".into(),
                thin(read_dat(LOB_S4)),
                false,
            ),
            (
                "De Courcy 2024 (2D δ-SPH)".into(),
                thin(read_dat(DECOURCY[sensor4])),
                false,
            ),
        ],
    });
    out.figures.push(Figure {
        stem: "pressure_sensor1".into(),
        title: "Far-wall pressure at y = 3 mm and 30 mm".into(),
        axes: ["τ = t √(g/H)".into(), "p / ρgH".into()],
        series: vec![
            ("sphflume 3 mm".into(), thin(p[0].clone()), false),
            (
                "Lobovsky sensor 1 (3 mm)".into(),
                thin(read_dat(LOB_S1)),
                false,
            ),
            ("sphflume 30 mm".into(), thin(p[2].clone()), false),
            (
                "Lobovsky sensor 3 (30 mm)".into(),
                thin(read_dat(LOB_S3)),
                false,
            ),
        ],
    });
    let mut levels = Vec::new();
    for (q, name) in ["H1", "H2", "H3", "H4"].iter().enumerate() {
        levels.push((
            format!("sphflume {name}"),
            thin(probes.gauge_series(q)),
            false,
        ));
        levels.push((format!("Lobovsky {name}"), read_dat(LOB_H[q]), true));
    }
    out.figures.push(Figure {
        stem: "water_levels".into(),
        title: "Water levels H1–H4".into(),
        axes: ["τ = t √(g/H)".into(), "h / H".into()],
        series: levels,
    });
    (out, probes)
}

fn run(n: Real, ctx: &Ctx) -> CaseRun {
    let (mut out, _, front) = column(n, ctx, &[]);
    out.figures.push(Figure {
        stem: "front".into(),
        title: "Surge front, n² = 2".into(),
        axes: ["T = t √(2g/a)".into(), "Z = z/a".into()],
        series: vec![
            ("sphflume".into(), front, false),
            ("Martin & Moyce 1952".into(), parse_xy(MM_FRONT), true),
            ("Koshizuka & Oka 1996".into(), parse_xy(KO_FRONT), true),
        ],
    });
    let (p, _) = pressure(n, ctx, &[]);
    out.particles += p.particles;
    out.steps += p.steps;
    out.wall_seconds += p.wall_seconds;
    out.error = match (out.error.take(), p.error) {
        (None, None) => None,
        (a, b) => Some(format!(
            "{}{}",
            a.map(|e| format!("column: {e}. ")).unwrap_or_default(),
            b.map(|e| format!("pressure tank: {e}")).unwrap_or_default()
        )),
    };
    out.values.extend(p.values);
    out.figures.extend(p.figures);
    out.label = format!("a/Σ = H/Σ = {n}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A NaN inside the window spoils the peak (the comparison would skip it), an empty
    /// window has no peak, and a clean window gives its largest sample.
    #[test]
    fn window_max_fails_on_nan_and_empty() {
        let s = [(0.0, 1.0), (1.0, 3.0), (2.0, 2.0)];
        assert_eq!(window_max(&s, 0.0, 2.0), (1.0, 3.0));
        let bad = [(0.0, 1.0), (1.0, Real::NAN), (2.0, 2.0)];
        assert!(window_max(&bad, 0.0, 2.0).1.is_nan());
        assert_eq!(window_max(&s, 5.0, 6.0).1, Real::NEG_INFINITY);
    }
}
