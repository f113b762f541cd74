//! The verification suite (`sphflume verify`): one folder per case under `verification/`
//! (`case.toml` with tiers and tolerances, `reference/` with cited data, `README.md`); each
//! case measures values, the runner applies the case file's checks, writes `report.json`,
//! `report.md` and figures (result against reference, error against resolution and against
//! wall time), and the command exits non-zero when any check fails.

pub mod dam_break;
pub mod hard_cases;
pub mod k_epsilon_decay;
pub mod kernel_convergence;
pub mod open_channel;
pub mod outputs;
pub mod piston_second_order;
pub mod piston_waves;
pub mod poiseuille;
pub mod reference;
pub mod report;
pub mod soak;
pub mod spec;
pub mod standing_wave;
pub mod still_water;
pub mod taylor_green;

use crate::output::figures::Series;
use crate::real::Real;
use crate::scene;
use crate::solver::{self, FrameSink, Simulation};
use serde::Serialize;
use spec::{At, CaseSpec};
use std::time::Instant;

pub use report::write_report;

/// A [`FrameSink`] that calls the type's `record(&mut self, &Simulation)` at t = 0 and after
/// every step.
macro_rules! every_step_sink {
    ($t:ty, $name:literal) => {
        impl $crate::solver::FrameSink for $t {
            fn name(&self) -> &'static str {
                $name
            }
            fn frame(&mut self, sim: &$crate::solver::Simulation) -> Result<(), String> {
                if sim.step == 0 {
                    self.record(sim);
                }
                Ok(())
            }
            fn step(&mut self, sim: &$crate::solver::Simulation) -> Result<(), String> {
                self.record(sim);
                Ok(())
            }
        }
    };
}
use every_step_sink;

/// The larger of `acc` and `v`, NaN if either is NaN: `Real::max` drops a NaN, so a NaN
/// record would read as the other value and could pass a bound. Seed folds with [`EMPTY`].
pub use crate::real::max_or_nan as worst;

/// Seed of a [`worst`] fold: an empty series stays −∞, which no check accepts (a check
/// passes only finite values).
pub const EMPTY: Real = Real::NEG_INFINITY;

/// A value a case measured.
#[derive(Debug, Clone, Serialize)]
pub struct Value {
    /// Key the checks refer to.
    pub key: String,
    /// Value.
    pub value: Real,
    /// Unit or scale.
    pub unit: String,
}

/// A figure of a result against its reference.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem (without case prefix).
    pub stem: String,
    /// Title.
    pub title: String,
    /// Axis labels.
    pub axes: [String; 2],
    /// Curves and markers.
    pub series: Vec<Series>,
}

/// What one run of a case gave.
#[derive(Debug, Clone, Default)]
pub struct CaseRun {
    /// Resolution number (meaning: the case file's `resolution`).
    pub resolution: Real,
    /// Label, e.g. "a/Σ = 40".
    pub label: String,
    /// Fluid particles (0 for cases without a solver run).
    pub particles: usize,
    /// Solver steps.
    pub steps: u64,
    /// Wall time (s).
    pub wall_seconds: Real,
    /// Measured values.
    pub values: Vec<Value>,
    /// Why a run stopped early (a failure unless the case expects it; see `note`).
    pub error: Option<String>,
    /// Free text shown in the report (hard cases: stable or why not).
    pub note: Option<String>,
    /// Figures.
    pub figures: Vec<Figure>,
}

impl CaseRun {
    /// An empty run record.
    pub fn new(resolution: Real, label: impl Into<String>) -> Self {
        Self {
            resolution,
            label: label.into(),
            ..Default::default()
        }
    }
    /// Record a value.
    pub fn push(&mut self, key: &str, value: Real, unit: &str) {
        self.values.push(Value {
            key: key.into(),
            value,
            unit: unit.into(),
        });
    }
    /// A value by key.
    pub fn get(&self, key: &str) -> Option<Real> {
        self.values.iter().find(|v| v.key == key).map(|v| v.value)
    }
    /// Add the solver counts of a finished simulation.
    pub fn with_sim(mut self, s: &Sim) -> Self {
        self.particles += s.sim.fluid.len();
        self.add_run(s);
        self
    }
    /// Add the steps and wall time of a variant reported beside the gated run; its error
    /// does not fail the case (the caller reports its values as NaN).
    pub fn add_variant(&mut self, s: &Sim) -> bool {
        self.steps += s.sim.step;
        self.wall_seconds += s.wall;
        s.result.is_ok()
    }
    /// Add the steps, wall time and any error of a further run of the same resolution (its
    /// particles are not added: they are the same particles in another setting).
    pub fn add_run(&mut self, s: &Sim) {
        if !self.add_variant(s) && self.error.is_none() {
            self.error = s.result.clone().err();
        }
    }
}

/// Exponential decay rate γ of y(t) ≈ y0 e^(−γt): minus the least-squares slope of ln y on t
/// (standing-wave peaks, Taylor–Green max |v|).
pub fn decay_rate(points: impl Iterator<Item = (Real, Real)> + Clone) -> Real {
    let n = points.clone().count() as Real;
    let (mt, ml) = (
        points.clone().map(|p| p.0).sum::<Real>() / n,
        points.clone().map(|p| p.1.ln()).sum::<Real>() / n,
    );
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (t, y) in points {
        sxy += (t - mt) * (y.ln() - ml);
        sxx += (t - mt) * (t - mt);
    }
    -sxy / sxx
}

/// One checked (or reported) number.
#[derive(Debug, Clone, Serialize)]
pub struct Metric {
    /// Criterion id (e.g. "SW-2"; each case's README lists its criteria) or "—" for reported
    /// values.
    pub id: String,
    /// Measured value's key.
    pub name: String,
    /// Value.
    pub value: Real,
    /// Lower bound (absent: none).
    pub min: Option<Real>,
    /// Upper bound (absent: none).
    pub max: Option<Real>,
    /// Unit or scale.
    pub unit: String,
    /// Where the tolerance comes from ("reported" when not gated).
    pub basis: String,
    /// Whether it passed (reported values always pass).
    pub pass: bool,
    /// Why the shipped scheme misses it, for a failed check the case file marks as a known
    /// failure (`known_failure`): it is reported, and does not fail the tier.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub known_failure: Option<String>,
}

impl Metric {
    fn gated(id: &str, v: &Value, min: Option<Real>, max: Option<Real>, basis: &str) -> Self {
        let pass = v.value.is_finite()
            && min.is_none_or(|lo| v.value >= lo)
            && max.is_none_or(|hi| v.value <= hi);
        Self {
            id: id.into(),
            name: v.key.clone(),
            value: v.value,
            min,
            max,
            unit: v.unit.clone(),
            basis: basis.into(),
            pass,
            known_failure: None,
        }
    }
    fn reported(v: &Value) -> Self {
        Self {
            id: "—".into(),
            name: v.key.clone(),
            value: v.value,
            min: None,
            max: None,
            unit: v.unit.clone(),
            basis: "reported".into(),
            pass: true,
            known_failure: None,
        }
    }
    /// Passed, or failed as its case file says the shipped scheme does.
    pub fn acceptable(&self) -> bool {
        self.pass || self.known_failure.is_some()
    }
    /// "pass", "FAIL" or "FAIL (known)".
    pub fn verdict(&self) -> &'static str {
        match (self.pass, &self.known_failure) {
            (true, _) => "pass",
            (false, None) => "FAIL",
            (false, Some(_)) => "FAIL (known)",
        }
    }
    /// "[min, max]" for tables.
    pub fn allowed(&self) -> String {
        match (self.min, self.max) {
            (None, None) => "—".into(),
            (Some(a), None) => format!("≥ {a}"),
            (None, Some(b)) => format!("≤ {b}"),
            (Some(a), Some(b)) => format!("[{a}, {b}]"),
        }
    }
}

/// One case run at one resolution, with its checks applied.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// Case name.
    pub case: String,
    /// Resolution label.
    pub resolution: String,
    /// Resolution number.
    pub resolution_value: Real,
    /// Fluid particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// Wall time (s).
    pub wall_seconds: Real,
    /// Metrics.
    pub metrics: Vec<Metric>,
    /// Error text if the run stopped early.
    pub error: Option<String>,
    /// Note (hard cases).
    pub note: Option<String>,
}

impl CaseResult {
    /// The run completed and every metric passed or failed as a known failure.
    pub fn pass(&self) -> bool {
        self.error.is_none() && self.metrics.iter().all(Metric::acceptable)
    }
}

/// Which runs to make.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tier {
    /// Coarse resolutions, about 15 minutes on 2 cores (CI).
    Quick,
    /// All resolutions and the hard cases' long runs (release gate).
    Full,
}

/// What a case run is given.
#[derive(Debug, Clone)]
pub struct Ctx<'a> {
    /// Tier.
    pub tier: Tier,
    /// Scene overrides applied to every solver run.
    pub sets: &'a [String],
    /// One-step smoke run (`cargo test`): set up, step once, measure, gate nothing.
    pub smoke: bool,
}

/// A finished solver run.
pub struct Sim {
    /// Final state.
    pub sim: Simulation,
    /// How the run ended.
    pub result: Result<solver::RunSummary, String>,
    /// Wall time (s).
    pub wall: Real,
}

impl Ctx<'_> {
    /// Run the embedded scene `text` with the case's overrides, then the user's, then (smoke)
    /// `time.max_steps = 1`.
    pub fn simulate(
        &self,
        name: &str,
        text: &str,
        case_sets: &[String],
        sinks: &mut [&mut dyn FrameSink],
    ) -> Sim {
        self.simulate_prepared(name, text, case_sets, &|_| {}, sinks)
    }

    /// The scene a [`Ctx::simulate`] with these overrides runs: where a case's theory takes
    /// a constant of the scene (ν, g, c0, h), it reads it here, so that a user's `--set`
    /// moves the theory with the run.
    pub fn resolve(&self, name: &str, text: &str, case_sets: &[String]) -> scene::Resolved {
        let mut sets = case_sets.to_vec();
        sets.extend_from_slice(self.sets);
        if self.smoke {
            sets.push("time.max_steps=1".into());
        }
        scene::from_str(name, text, &sets)
            .expect("embedded scenes are valid and overrides were checked by the caller")
    }

    /// [`Ctx::simulate`] with the initial state set by `prepare` before the first step.
    pub fn simulate_prepared(
        &self,
        name: &str,
        text: &str,
        case_sets: &[String],
        prepare: &dyn Fn(&mut Simulation),
        sinks: &mut [&mut dyn FrameSink],
    ) -> Sim {
        let resolved = self.resolve(name, text, case_sets);
        let mut sim = Simulation::new(&resolved);
        prepare(&mut sim);
        let t0 = Instant::now();
        let result = solver::run(&mut sim, sinks, &mut |_| {}).map_err(|e| e.to_string());
        Sim {
            sim,
            result,
            wall: t0.elapsed().as_secs_f64(),
        }
    }
}

/// A case: its name, case file, embedded scenes (checked against `--set`) and runner.
pub struct CaseDef {
    /// Folder name under `verification/`.
    pub name: &'static str,
    /// `case.toml` text.
    pub spec: &'static str,
    /// (file name, text) of the scenes it runs.
    pub scenes: &'static [(&'static str, &'static str)],
    /// Run at one resolution.
    pub run: fn(Real, &Ctx) -> CaseRun,
}

macro_rules! case_file {
    ($name:literal, $file:literal) => {
        include_str!(concat!("../../verification/", $name, "/", $file))
    };
}
pub(crate) use case_file;

/// Every case, in report order.
pub const CASES: &[CaseDef] = &[
    kernel_convergence::CASE,
    dam_break::CASE,
    still_water::CASE,
    standing_wave::CASE,
    taylor_green::CASE,
    poiseuille::CASE,
    piston_waves::CASE,
    piston_second_order::CASE,
    k_epsilon_decay::CASE,
    open_channel::CASE,
    hard_cases::CASE,
    soak::CASE,
];

/// Case names.
pub fn case_names() -> Vec<&'static str> {
    CASES.iter().map(|c| c.name).collect()
}

/// Results of a suite run.
#[derive(Debug, Clone, Default)]
pub struct Suite {
    /// Per case and resolution.
    pub results: Vec<CaseResult>,
    /// Cross-resolution checks, per case.
    pub trends: Vec<(String, Metric)>,
    /// Figures, per case.
    pub figures: Vec<(String, Figure)>,
    /// Speed–accuracy points per case: (case, resolution, wall s, error, error key).
    pub front: Vec<(String, Real, Real, Real, String)>,
    /// The `--set` overrides every case's scenes ran with (the report records them: a
    /// suite run with overrides does not verify the scenes as shipped).
    pub sets: Vec<String>,
    /// Checks and trends this tier cannot evaluate, per case: (case, what and why). The
    /// report lists them, so that a tier's pass says what it did not look at.
    pub not_evaluated: Vec<(String, String)>,
}

impl Suite {
    /// Every run and trend passed (known failures aside).
    pub fn pass(&self) -> bool {
        self.results.iter().all(CaseResult::pass) && self.trends.iter().all(|(_, m)| m.pass)
    }
    /// The known failures seen: (case, resolution, metric).
    pub fn known_failures(&self) -> Vec<(&str, &str, &Metric)> {
        self.results
            .iter()
            .flat_map(|r| {
                r.metrics
                    .iter()
                    .filter(|m| !m.pass && m.known_failure.is_some())
                    .map(move |m| (r.case.as_str(), r.resolution.as_str(), m))
            })
            .collect()
    }
}

/// "−∞"/"∞" for an open side of a band.
fn fmt_bound(b: Option<Real>) -> String {
    b.map_or("±∞".into(), |b| format!("{b}"))
}

/// Apply the case file's checks to one run; `marks`: honour its known-failure marks (not
/// under `--set` overrides, which run another scheme than the one the marks describe).
fn gate(spec: &CaseSpec, run: &CaseRun, smoke: bool, marks: bool) -> Vec<Metric> {
    let finest = spec.tiers.full.iter().copied().fold(Real::MIN, Real::max);
    let mut out = Vec::new();
    let mut used = vec![false; run.values.len()];
    for c in &spec.check {
        if !c.gates(run.resolution, finest) {
            continue;
        }
        match run.values.iter().position(|v| v.key == c.metric) {
            Some(k) => {
                used[k] = true;
                let mut m = Metric::gated(&c.id, &run.values[k], c.min, c.max, &c.basis);
                if let Some(k) = c.known_at(run.resolution).filter(|_| marks) {
                    if m.pass {
                        // Passing a check marked as missed: the mark and its explanation
                        // no longer describe the scheme.
                        m.pass = false;
                        m.basis = format!(
                            "{}; marked as a known failure but passes: the mark is stale",
                            c.basis
                        );
                    } else if k.holds(m.value, c) {
                        m.known_failure = Some(k.why.clone());
                    } else {
                        // A NaN is no measurement, and a miss beyond its band is a new one.
                        m.basis = format!(
                            "{}; beyond its known miss [{}, {}]",
                            c.basis,
                            fmt_bound(k.min.or(c.min)),
                            fmt_bound(k.max.or(c.max))
                        );
                    }
                }
                out.push(if smoke { Metric { pass: true, ..m } } else { m });
            }
            None if c.optional => {}
            None => out.push(Metric {
                id: c.id.clone(),
                name: c.metric.clone(),
                value: Real::NAN,
                min: c.min,
                max: c.max,
                unit: String::new(),
                basis: format!("not measured ({})", c.basis),
                pass: smoke,
                known_failure: None,
            }),
        }
    }
    for (v, _) in run.values.iter().zip(&used).filter(|(_, u)| !**u) {
        out.push(Metric::reported(v));
    }
    out
}

/// Run the suite (or one case) at a tier.
pub fn run_suite(
    tier: Tier,
    case: Option<&str>,
    sets: &[String],
    smoke: bool,
    progress: &mut dyn FnMut(&str),
) -> Suite {
    let ctx = Ctx { tier, sets, smoke };
    let mut suite = Suite {
        sets: sets.to_vec(),
        ..Suite::default()
    };
    let chosen = || CASES.iter().filter(|d| case.is_none_or(|c| c == d.name));
    let total: usize = chosen()
        .map(|d| CaseSpec::parse(d.name, d.spec).resolutions(tier).len())
        .sum();
    let mut started = 0;
    for def in chosen() {
        let spec = CaseSpec::parse(def.name, def.spec);
        let res = spec.resolutions(tier).to_vec();
        let mut runs = Vec::new();
        for &r in &res {
            started += 1;
            progress(&format!(
                "run {started} of {total}: {} ({} = {r})",
                def.name, spec.case.resolution
            ));
            let run = (def.run)(r, &ctx);
            let metrics = gate(&spec, &run, smoke, sets.is_empty());
            if let Some(key) = &spec.case.error_metric {
                if let Some(e) = run.get(key) {
                    suite
                        .front
                        .push((def.name.into(), r, run.wall_seconds, e, key.clone()));
                }
            }
            suite.results.push(CaseResult {
                case: def.name.into(),
                resolution: run.label.clone(),
                resolution_value: r,
                particles: run.particles,
                steps: run.steps,
                wall_seconds: run.wall_seconds,
                metrics,
                error: run.error.clone(),
                note: run.note.clone(),
            });
            for f in &run.figures {
                let mut f = f.clone();
                if res.len() > 1 {
                    f.stem = format!("{}_{}", f.stem, r);
                    f.title = format!("{} ({} = {r})", f.title, spec.case.resolution);
                }
                suite.figures.push((def.name.into(), f));
            }
            runs.push(run);
        }
        let full_finest = spec.tiers.full.iter().copied().fold(Real::MIN, Real::max);
        let tier_finest = res.iter().copied().fold(Real::MIN, Real::max);
        if !res.is_empty() && tier_finest < full_finest {
            for c in spec.check.iter().filter(|c| c.at == At::Finest) {
                suite.not_evaluated.push((
                    def.name.into(),
                    format!(
                        "{} `{}`: gated at {} = {full_finest}, the full tier's finest",
                        c.id, c.metric, spec.case.resolution
                    ),
                ));
            }
        }
        for t in &spec.trend {
            if runs.len() < t.runs_needed() {
                suite.not_evaluated.push((
                    def.name.into(),
                    format!(
                        "trend {} `{}`: needs {} resolutions, this tier runs {}",
                        t.id,
                        t.metric,
                        t.runs_needed(),
                        runs.len()
                    ),
                ));
            } else {
                for m in trend(t, &runs, smoke) {
                    suite.trends.push((def.name.into(), m));
                }
            }
        }
    }
    suite
}

/// The trend `t` over `runs` (coarsest first): the worst ratio |e_{k+1}|/|e_k| of one
/// resolution to the next must stay below 1, and with `min_order` the observed order over the
/// whole range, ln(|e_first|/|e_last|)/ln(n_last/n_first), must reach it. A missing, zero or
/// non-finite value fails (an infinite coarsest value would give a ratio of 0).
fn trend(t: &spec::Trend, runs: &[CaseRun], smoke: bool) -> Vec<Metric> {
    let raw: Vec<Option<Real>> = runs.iter().map(|r| r.get(&t.metric)).collect();
    // A self-convergence trend reads the change from each resolution to the next, placed at
    // the finer of the two.
    let (values, runs, what): (Vec<Option<Real>>, &[CaseRun], &str) = match t.kind {
        spec::TrendKind::Error => (raw, runs, ""),
        spec::TrendKind::SelfConvergence => (
            raw.windows(2)
                .map(|w| match (w[0], w[1]) {
                    (Some(a), Some(b)) => Some(b - a),
                    _ => None,
                })
                .collect(),
            &runs[1..],
            " change from the resolution before",
        ),
    };
    let finite = |v: Option<Real>| v.filter(|x| x.is_finite() && *x != 0.0).map(Real::abs);
    let mut worst_ratio = EMPTY;
    for w in values.windows(2) {
        let r = match (finite(w[0]), finite(w[1])) {
            (Some(a), Some(b)) => b / a,
            _ => Real::NAN,
        };
        worst_ratio = worst(worst_ratio, r);
    }
    let (first, last) = (&runs[0], &runs[runs.len() - 1]);
    let order = match (finite(values[0]), finite(values[values.len() - 1])) {
        (Some(a), Some(b)) => (a / b).ln() / (last.resolution / first.resolution).ln(),
        _ => Real::NAN,
    };
    let names: Vec<String> = runs.iter().map(|r| format!("{}", r.resolution)).collect();
    let mut out = vec![Metric {
        id: t.id.clone(),
        name: format!(
            "|{}|{what} worst ratio of one resolution to the next ({})",
            t.metric,
            names.join(" → ")
        ),
        value: worst_ratio,
        min: Some(0.0),
        max: Some(1.0),
        unit: "ratio".into(),
        basis: t.basis.clone(),
        pass: smoke || (worst_ratio.is_finite() && worst_ratio < 1.0),
        known_failure: None,
    }];
    out.push(Metric {
        id: if t.min_order.is_some() {
            t.id.clone()
        } else {
            "—".into()
        },
        name: format!(
            "|{}|{what} observed order {} → {}",
            t.metric,
            names[0],
            names[names.len() - 1]
        ),
        value: order,
        min: t.min_order,
        max: None,
        unit: "order".into(),
        basis: if t.min_order.is_some() {
            t.basis.clone()
        } else {
            "reported".into()
        },
        pass: smoke || t.min_order.is_none_or(|p| order.is_finite() && order >= p),
        known_failure: None,
    });
    out
}

/// The bounds a case file puts on one metric, for the cases' own tests: a measurement fed a
/// record that must fail is checked against the gate's numbers, not a copy of them.
#[cfg(test)]
pub(crate) fn case_passes(case: &str, metric: &str, value: Real) -> bool {
    let def = CASES
        .iter()
        .find(|d| d.name == case)
        .unwrap_or_else(|| panic!("no case {case}"));
    let spec = CaseSpec::parse(def.name, def.spec);
    let c = spec
        .check
        .iter()
        .find(|c| c.metric == metric)
        .unwrap_or_else(|| panic!("{case} gates no `{metric}`"));
    let v = Value {
        key: metric.into(),
        value,
        unit: String::new(),
    };
    Metric::gated(&c.id, &v, c.min, c.max, &c.basis).pass
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_keeps_a_nan_and_an_empty_series_fails_a_bound() {
        assert!(worst(worst(EMPTY, 0.1), Real::NAN).is_nan());
        assert!(worst(Real::NAN, 0.1).is_nan());
        assert_eq!(worst(worst(EMPTY, 0.1), 0.05), 0.1);
        let v = |x: Real| Value {
            key: "k".into(),
            value: x,
            unit: String::new(),
        };
        for bad in [EMPTY, Real::NAN] {
            assert!(!Metric::gated("X", &v(bad), None, Some(1.0), "").pass);
        }
        assert!(Metric::gated("X", &v(0.5), None, Some(1.0), "").pass);
    }

    /// Every scene a case runs has the flume's numerical scheme (kernel, h/Σ, renormalisation
    /// and continuity, δ-SPH, XSPH, pressure smoothing, no shifting, the viscous model), so
    /// the gate checks the scheme that ships. The exceptions are listed with their reason.
    #[test]
    fn every_case_runs_the_flume_scheme() {
        const FLUME: &str = include_str!("../../pipelines/plunging_breaker.toml");
        const KEYS: [&str; 8] = [
            "kernel",
            "hdx",
            "renormalisation",
            "density_diffusion",
            "xsph",
            "pressure_smoothing",
            "shifting",
            "viscosity",
        ];
        // (scene, key): why it differs.
        const EXCEPT: [(&str, &str, &str); 2] = [
            (
                "verification/poiseuille/scene.toml",
                "density_diffusion",
                "its `gravity` is the body force driving a periodic channel, not hydrostatic",
            ),
            (
                "verification/poiseuille/scene.toml",
                "pressure_smoothing",
                "the same: no hydrostatic level to smooth against",
            ),
        ];
        let physics = |name: &str, text: &str| {
            let r = crate::scene::from_str(name, text, &[]).expect("embedded scene");
            serde_json::to_value(&r.scene.physics).expect("serialisable")
        };
        let flume = physics("pipelines/plunging_breaker.toml", FLUME);
        let mut seen = 0;
        for def in CASES {
            for (name, text) in def.scenes {
                let p = physics(name, text);
                for key in KEYS {
                    if EXCEPT.iter().any(|e| e.0 == *name && e.1 == key) {
                        continue;
                    }
                    assert_eq!(p[key], flume[key], "{name}: physics.{key}");
                }
                seen += 1;
            }
        }
        assert!(seen >= 12, "{seen} scenes");
    }

    /// Every known-failure mark names resolutions that its check gates in some tier, so that
    /// no mark is silently idle, and its band lies beyond the check's bounds on one side.
    #[test]
    fn every_known_failure_mark_names_gated_resolutions() {
        let mut marks = 0;
        for def in CASES {
            let spec = CaseSpec::parse(def.name, def.spec);
            let finest = spec.tiers.full.iter().copied().fold(Real::MIN, Real::max);
            for c in &spec.check {
                let Some(k) = &c.known_failure else { continue };
                assert!(
                    !k.at.is_empty(),
                    "{}: {} marks no resolution",
                    def.name,
                    c.metric
                );
                for &n in &k.at {
                    let in_tier = spec.tiers.quick.contains(&n) || spec.tiers.full.contains(&n);
                    assert!(
                        in_tier && c.gates(n, finest),
                        "{}: {} at {n} is never gated",
                        def.name,
                        c.metric
                    );
                }
                let wider = k.min.is_some_and(|lo| c.min.is_some_and(|b| lo < b))
                    || k.max.is_some_and(|hi| c.max.is_some_and(|b| hi > b));
                assert!(
                    wider,
                    "{}: {} has no band beyond its bounds",
                    def.name, c.metric
                );
                marks += 1;
            }
        }
        assert!(marks > 0, "no marks read");
    }

    /// A check marked as a known failure: a miss is reported as one and leaves the run
    /// acceptable; a pass fails (the mark is stale); a NaN fails as with any check.
    #[test]
    fn a_known_failure_is_reported_and_a_stale_mark_fails() {
        let spec = CaseSpec::parse(
            "x",
            r#"
            [case]
            name = "x"
            description = "x"
            resolution = "n"
            [tiers]
            quick = [10]
            full = [10]
            [[check]]
            id = "X-1"
            metric = "e"
            max = 0.01
            basis = "b"
            known_failure = { why = "the experiment of section S", at = [10], max = 0.03 }
            [[check]]
            id = "X-2"
            metric = "f"
            max = 0.01
            basis = "b"
            "#,
        );
        let gated_at = |n: Real, e: Real, f: Real| {
            let mut run = CaseRun::new(n, "");
            run.push("e", e, "");
            run.push("f", f, "");
            CaseResult {
                case: "x".into(),
                resolution: "10".into(),
                resolution_value: 10.0,
                particles: 0,
                steps: 0,
                wall_seconds: 0.0,
                metrics: gate(&spec, &run, false, true),
                error: None,
                note: None,
            }
        };
        let gated = |e, f| gated_at(10.0, e, f);
        let missed = gated(0.02, 0.0);
        assert!(missed.pass(), "{:?}", missed.metrics);
        assert_eq!(missed.metrics[0].verdict(), "FAIL (known)");
        assert!(!missed.metrics[0].pass);
        // The unmarked check still fails the run.
        assert!(!gated(0.02, 0.02).pass());
        // Passing the marked check fails: the mark is stale.
        let stale = gated(0.005, 0.0);
        assert!(!stale.pass());
        assert!(
            stale.metrics[0].basis.contains("stale"),
            "{:?}",
            stale.metrics
        );
        // A NaN is no measurement, and a miss beyond the band is a new failure.
        assert!(!gated(Real::NAN, 0.0).pass());
        let beyond = gated(0.04, 0.0);
        assert!(!beyond.pass());
        assert!(
            beyond.metrics[0].basis.contains("beyond"),
            "{:?}",
            beyond.metrics
        );
        // At a resolution the mark does not name, the check gates as any other.
        assert!(!gated_at(20.0, 0.02, 0.0).pass());
        assert!(gated_at(20.0, 0.005, 0.0).pass());
    }

    /// A trend passes errors that fall at every step and fails one that rises between two
    /// resolutions though its ends fall, a NaN, a missing value and a zero; with a least
    /// order, second-order errors (e ∝ n⁻²) pass p ≥ 1.5 and first-order ones fail it.
    #[test]
    fn trends_fail_a_rise_anywhere_and_a_low_order() {
        let runs = |errs: &[Option<Real>]| -> Vec<CaseRun> {
            errs.iter()
                .zip([20.0, 40.0, 80.0])
                .map(|(e, n)| {
                    let mut r = CaseRun::new(n, "");
                    if let Some(e) = e {
                        r.push("e", *e, "");
                    }
                    r
                })
                .collect()
        };
        let t = |min_order| spec::Trend {
            id: "T".into(),
            metric: "e".into(),
            basis: String::new(),
            min_order,
            kind: spec::TrendKind::Error,
        };
        let pass = |errs: &[Option<Real>], p: Option<Real>| {
            trend(&t(p), &runs(errs), false).iter().all(|m| m.pass)
        };
        assert!(pass(&[Some(0.04), Some(0.01), Some(0.0025)], Some(1.5)));
        assert!(!pass(&[Some(0.04), Some(0.02), Some(0.01)], Some(1.5)));
        assert!(pass(&[Some(0.04), Some(0.02), Some(0.01)], None));
        assert!(!pass(&[Some(0.04), Some(0.05), Some(0.01)], None));
        for bad in [Real::NAN, 0.0] {
            assert!(!pass(&[Some(0.04), Some(bad), Some(0.01)], None));
        }
        assert!(!pass(&[Some(0.04), None, Some(0.01)], None));
        let m = trend(
            &t(None),
            &runs(&[Some(0.04), Some(0.01), Some(0.0025)]),
            false,
        );
        assert!((m[1].value - 2.0).abs() < 1e-12, "order {}", m[1].value);
    }

    /// No check in any case file is decorative at the gate: each has a bound, and a record
    /// just outside it, a NaN, an empty series (−∞ or +∞ from a [`worst`] fold) and a
    /// missing value each fail it, in the run the check gates; a value within passes.
    #[test]
    fn every_case_check_fails_a_value_outside_its_bounds() {
        let mut checks = 0;
        for def in CASES {
            let spec = CaseSpec::parse(def.name, def.spec);
            let finest = spec.tiers.full.iter().copied().fold(Real::MIN, Real::max);
            for c in &spec.check {
                let what = format!("{} {} `{}`", def.name, c.id, c.metric);
                assert!(c.min.is_some() || c.max.is_some(), "{what}: no bound");
                let resolution = match (c.at, c.resolution) {
                    (_, Some(r)) => r,
                    (At::Finest, None) => finest,
                    _ => spec.tiers.full.first().copied().unwrap_or(1.0),
                };
                let gated = |value: Option<Real>| {
                    let mut run = CaseRun::new(resolution, "test");
                    if let Some(x) = value {
                        run.values.push(Value {
                            key: c.metric.clone(),
                            value: x,
                            unit: String::new(),
                        });
                    }
                    // The bounds alone: a known-failure mark inverts a pass (its own test).
                    let single = CaseSpec {
                        check: vec![spec::Check {
                            known_failure: None,
                            ..c.clone()
                        }],
                        trend: Vec::new(),
                        ..spec.clone()
                    };
                    let m = gate(&single, &run, false, true);
                    assert!(m.len() <= 1, "{what}: one check, one metric");
                    m.first().map(|m| m.pass)
                };
                let step = |b: Real| 1e-6 * b.abs().max(1.0);
                let mut outside = vec![Real::NAN, Real::NEG_INFINITY, Real::INFINITY];
                outside.extend(c.min.map(|lo| lo - step(lo)));
                outside.extend(c.max.map(|hi| hi + step(hi)));
                for x in outside {
                    assert_eq!(gated(Some(x)), Some(false), "{what}: {x} passes");
                }
                if !c.optional {
                    assert_eq!(gated(None), Some(false), "{what}: a missing value passes");
                }
                let inside = match (c.min, c.max) {
                    (Some(lo), Some(hi)) => 0.5 * (lo + hi),
                    (Some(lo), None) => lo,
                    (None, Some(hi)) => hi,
                    (None, None) => unreachable!(),
                };
                assert_eq!(gated(Some(inside)), Some(true), "{what}: {inside} fails");
                checks += 1;
            }
        }
        assert!(checks > 50, "{checks} checks found");
    }
}
