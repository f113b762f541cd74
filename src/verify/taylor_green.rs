//! Taylor–Green vortex at Re = 100 on the periodic unit square (TG-1; Taylor & Green
//! 1937): the decay rate of max |v| against b = 8π²ν/L², PySPH's L1 velocity error.
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::real::{norm, scale, Real};
use crate::scene::initial::InitialField;
use crate::solver::{FrameSink, Simulation};
use std::f64::consts::PI;

const SCENE: &str = case_file!("taylor_green", "scene.toml");

/// The case: resolution = particles per side.
pub const CASE: CaseDef = CaseDef {
    name: "taylor_green",
    spec: case_file!("taylor_green", "case.toml"),
    scenes: &[("verification/taylor_green/scene.toml", SCENE)],
    run,
};

/// Per frame: (t, max |v|, L1 error of |v| / mean exact |v|).
#[derive(Debug)]
struct Tracker {
    b: Real,
    /// The scene's initial field, which the exact solution scales by exp(−b t).
    init: InitialField,
    rows: Vec<(Real, Real, Real)>,
}

impl FrameSink for Tracker {
    fn name(&self) -> &'static str {
        "taylor_green_tracker"
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        let f = &sim.fluid;
        let decay = (-self.b * sim.t).exp();
        let (mut vmax, mut err, mut mean) = (super::EMPTY, 0.0, 0.0);
        for i in 0..f.len() {
            let [x, z] = f.pos[i];
            let ex = scale(self.init.eval([x, z], 0.0).0, decay);
            let v = norm(f.vel[i]);
            vmax = super::worst(vmax, v);
            err += (v - norm(ex)).abs();
            mean += norm(ex);
        }
        self.rows.push((sim.t, vmax, err / mean));
        Ok(())
    }
}

/// Decay rate of max |v| (least squares on its log) of a tracker's frames.
fn rate(rows: &[(Real, Real, Real)]) -> Real {
    super::decay_rate(rows.iter().map(|r| (r.0, r.1)))
}

fn run(n: Real, ctx: &Ctx) -> CaseRun {
    // ν and L of the scene as run (a `--set` moves the theory with it): the velocity decays
    // as exp(−8π²νt/L²).
    let fluid = ctx
        .resolve("verification/taylor_green/scene.toml", SCENE, &[])
        .scene
        .fluid;
    let Some(init @ InitialField::TaylorGreen { length, .. }) = fluid.initial else {
        panic!("the Taylor–Green scene starts from its vortices");
    };
    let b = 8.0 * PI * PI * fluid.kinematic_viscosity / (length * length);
    let track = |extra: Option<&str>| {
        let mut tr = Tracker {
            b,
            init: init.clone(),
            rows: Vec::new(),
        };
        let mut sets = vec![format!("fluid.spacing={}", length / n)];
        sets.extend(extra.map(String::from));
        let s = ctx.simulate(
            "verification/taylor_green/scene.toml",
            SCENE,
            &sets,
            &mut [&mut tr],
        );
        (s, tr.rows)
    };
    // Gated: the scene as given (the flume's scheme, no shifting). Reported: with Lind's shifting,
    // which keeps the particles isotropic where the vortices stretch them (README).
    let (s, rows) = track(None);
    let (s0, rows0) = track(Some("physics.shifting={coefficient=2.0}"));
    let mut out = CaseRun::new(n, format!("{n} × {n}")).with_sim(&s);
    out.steps += s0.sim.step;
    out.wall_seconds += s0.wall;
    out.push(
        "TG-1 decay rate of max|v| / (8π²/Re) − 1",
        rate(&rows) / b - 1.0,
        "relative",
    );
    out.push("decay rate of max|v|", rate(&rows), "1/s");
    if let Some(last) = rows.last() {
        out.push(
            "L1 error of |v| at the end",
            last.2,
            "relative to mean exact |v|",
        );
        out.push(
            "max|v| at the end / exact − 1",
            last.1 / (-b * last.0).exp() - 1.0,
            "relative",
        );
    }
    match &s0.result {
        Ok(_) => out.push(
            "with shifting: decay rate / (8π²/Re) − 1",
            rate(&rows0) / b - 1.0,
            "relative",
        ),
        Err(_) => out.push(
            "with shifting: decay rate / (8π²/Re) − 1",
            Real::NAN,
            "relative (run stopped)",
        ),
    }
    out.figures.push(Figure {
        stem: "decay".into(),
        title: "Taylor–Green, Re = 100: max |v|".into(),
        axes: ["t (s)".into(), "max |v| (m/s)".into()],
        series: vec![
            (
                "sphflume".into(),
                rows.iter().map(|r| (r.0, r.1)).collect(),
                true,
            ),
            (
                "sphflume with shifting".into(),
                rows0.iter().map(|r| (r.0, r.1)).collect(),
                true,
            ),
            (
                "exact e^(−8π²t/Re)".into(),
                (0..=40)
                    .map(|i| {
                        let t = i as Real * 0.05;
                        (t, (-b * t).exp())
                    })
                    .collect(),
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

    const TG1: &str = "TG-1 decay rate of max|v| / (8π²/Re) − 1";

    fn frames(rate_: Real) -> Vec<(Real, Real, Real)> {
        (0..=40)
            .map(|i| {
                let t = i as Real * 0.05;
                (t, (-rate_ * t).exp(), 0.0)
            })
            .collect()
    }

    /// TG-1 reads an exact decay back to rounding, and a decay 22 % fast (the renormalised
    /// continuity without shifting) or 10 % slow fails it; a NaN frame or too few frames give no rate.
    #[test]
    fn tg1_reads_the_exact_decay_and_fails_a_wrong_one() {
        let b = 8.0 * PI * PI * 0.01;
        assert!((rate(&frames(b)) / b - 1.0).abs() < 1e-12);
        assert!(case_passes("taylor_green", TG1, rate(&frames(b)) / b - 1.0));
        assert!(!case_passes(
            "taylor_green",
            TG1,
            rate(&frames(1.22 * b)) / b - 1.0
        ));
        assert!(!case_passes(
            "taylor_green",
            TG1,
            rate(&frames(0.9 * b)) / b - 1.0
        ));
        let mut broken = frames(b);
        broken[20].1 = Real::NAN;
        assert!(!case_passes("taylor_green", TG1, rate(&broken) / b - 1.0));
        assert!(!case_passes(
            "taylor_green",
            TG1,
            rate(&broken[..1]) / b - 1.0
        ));
    }
}
