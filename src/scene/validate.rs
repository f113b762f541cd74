//! Scene validation: every problem is collected, then reported together.
use super::geometry;
use super::schema::*;
use super::walls::WallSet;
use crate::real::{norm, Real};
use std::fmt;

/// One out-of-range or inconsistent value.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted field path, e.g. `fluid.spacing`.
    pub field: String,
    /// The value found, as text.
    pub value: String,
    /// The allowed range or rule.
    pub allowed: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {}: allowed {}",
            self.field, self.value, self.allowed
        )
    }
}

struct Checker(Vec<Problem>);

impl Checker {
    fn range(&mut self, field: &str, v: Real, lo: Real, hi: Real, allowed: &str) {
        if !(v.is_finite() && v >= lo && v <= hi) {
            self.push(field, v, allowed);
        }
    }
    fn positive(&mut self, field: &str, v: Real) {
        if !(v.is_finite() && v > 0.0) {
            self.push(field, v, "> 0 (finite)");
        }
    }
    fn push(&mut self, field: &str, v: impl fmt::Display, allowed: &str) {
        self.0.push(Problem {
            field: field.to_string(),
            value: v.to_string(),
            allowed: allowed.to_string(),
        });
    }
}

/// Largest particle count a scene may make (2D: memory grows ~1 kB per particle).
pub const MAX_PARTICLES: Real = 2e7;

/// Walls must close the fluid below and at the sides: a ray from every particle on a block's
/// edge, along gravity and both ways across it, has to meet a wall inside the domain, or the
/// water would run out of the domain (and the guard would stop the run later, less clearly).
/// `[report]`: every section and the reach within the domain's x range `[lo, hi]`.
fn report_places(r: &Report, [lo, hi]: [Real; 2], c: &mut Checker) {
    let inside = format!("within the domain's x, [{lo}, {hi}] m");
    for (k, x) in r.sections.iter().enumerate() {
        if !(x.is_finite() && (lo..=hi).contains(x)) {
            c.push(&format!("report.sections[{k}]"), x, &inside);
        }
    }
    if r.sections.is_empty() {
        c.push("report.sections", "[]", "at least one section");
    }
    let [a, b] = r.reach;
    if !(a.is_finite() && b.is_finite() && a < b && a >= lo && b <= hi) {
        c.push(
            "report.reach",
            format!("[{a}, {b}]"),
            &format!("[x0, x1] with x0 < x1, {inside}"),
        );
    }
}

fn open_sides(s: &Scene, c: &mut Checker) {
    let f = &s.fluid;
    let ws = WallSet::new(&s.walls);
    let st = ws.state(0.0);
    let gn = norm(f.gravity);
    let down = [f.gravity[0] / gn, f.gravity[1] / gn];
    let (left, right) = ([down[1], -down[0]], [-down[1], down[0]]);
    let hits = |p: crate::real::Vec2, d: crate::real::Vec2| {
        (0..ws.segments.len()).any(|k| {
            let a = ws.seg_a(k, &st);
            let e = [
                ws.segments[k].b[0] - ws.segments[k].a[0],
                ws.segments[k].b[1] - ws.segments[k].a[1],
            ];
            // p + t d = a + u e, t > 0, 0 ≤ u ≤ 1 (Cramer's rule).
            let det = e[0] * d[1] - e[1] * d[0];
            if det.abs() < 1e-14 {
                return false;
            }
            let r = [a[0] - p[0], a[1] - p[1]];
            let t = (e[0] * r[1] - e[1] * r[0]) / det;
            let u = (d[0] * r[1] - d[1] * r[0]) / det;
            t > 0.0 && (-1e-9..=1.0 + 1e-9).contains(&u)
        })
    };
    for (k, b) in f.blocks.iter().enumerate() {
        let pts = geometry::fluid_points(b, f.spacing, &ws);
        let (lo, hi) = pts
            .iter()
            .fold(([Real::MAX; 2], [Real::MIN; 2]), |(lo, hi), p| {
                (
                    [lo[0].min(p[0]), lo[1].min(p[1])],
                    [hi[0].max(p[0]), hi[1].max(p[1])],
                )
            });
        let tol = 0.5 * f.spacing;
        let edge = |p: &crate::real::Vec2| {
            (p[0] - lo[0]).abs() < tol
                || (p[0] - hi[0]).abs() < tol
                || (p[1] - lo[1]).abs() < tol
                || (p[1] - hi[1]).abs() < tol
        };
        for (dir, name) in [
            (down, "below it (along gravity)"),
            (left, "on one side"),
            (right, "on the other side"),
        ] {
            // Along a periodic axis the fluid re-enters at the other end: no wall needed.
            if (0..2).any(|a| s.domain.periodic[a] && dir[a].abs() > 0.5) {
                continue;
            }
            if let Some(p) = pts.iter().filter(|p| edge(p)).find(|&&p| !hits(p, dir)) {
                c.push(
                    &format!("fluid.blocks[{k}]"),
                    format!(
                        "fluid at ({:.4}, {:.4}) m with no wall {name}, towards ({:.2}, {:.2})",
                        p[0], p[1], dir[0], dir[1]
                    ),
                    "walls that close the fluid below and at the sides ([[walls]] polylines, fluid on their left)",
                );
                break;
            }
        }
    }
}

/// What checking a scene finds out on the way, for [`super::resolve::derive`].
#[derive(Debug, Clone, Copy)]
pub struct Facts {
    /// Number of fluid particles the blocks make.
    pub n_fluid: usize,
    /// The highest fluid block top (m).
    pub top: Real,
    /// Expected Mach number: expected velocity / c.
    pub expected_mach: Real,
}

/// Check `scene`: every problem, each naming its field and the allowed range.
pub fn validate(s: &Scene) -> Result<Facts, Vec<Problem>> {
    let mut c = Checker(Vec::new());
    let f = &s.fluid;
    c.positive("fluid.spacing", f.spacing);
    c.positive("fluid.rho0", f.rho0);
    c.positive("fluid.sound_speed", f.sound_speed);
    c.range(
        "fluid.kinematic_viscosity",
        f.kinematic_viscosity,
        0.0,
        1.0,
        "0 to 1 m²/s",
    );
    if !(f.gravity[0].is_finite() && f.gravity[1].is_finite()) {
        c.push(
            "fluid.gravity",
            format!("{:?}", f.gravity),
            "finite components",
        );
    }
    // De Padova et al. (2018) §4: "a value η/Σ ≥ 1.2 should be preferred" (their ref. 45);
    // below it the kernel sums of a lattice lose accuracy fast.
    let [lo, hi] = super::HDX_RANGE;
    c.range(
        "physics.hdx",
        s.physics.hdx,
        lo,
        hi,
        &format!(
            "{lo:?} to {hi:?} (De Padova et al. 2018 §4: h/Σ ≥ 1.2 should be preferred; the paper uses {})",
            super::HDX_DEFAULT
        ),
    );
    if let Some(r) = &s.physics.renormalisation {
        c.range(
            "physics.renormalisation.min_eigenvalue",
            r.min_eigenvalue,
            0.01,
            0.9,
            "0.01 to 0.9",
        );
    }
    if let Some(x) = &s.physics.xsph {
        c.range(
            "physics.xsph.phi",
            x.phi,
            0.0,
            0.5,
            "0 to 0.5 (the paper: 0.01 to 0.02)",
        );
    }
    if let Some(p) = &s.physics.pressure_smoothing {
        if p.every == 0 {
            c.push("physics.pressure_smoothing.every", 0, "≥ 1 step");
        }
    }
    match &s.physics.viscosity {
        Some(Viscosity::Artificial { alpha, .. }) => {
            c.range("physics.viscosity.alpha", *alpha, 0.0, 1.0, "0 to 1")
        }
        Some(Viscosity::Laminar) => c.positive("fluid.kinematic_viscosity", f.kinematic_viscosity),
        None => {}
    }
    if let Some(tb) = &s.physics.turbulence {
        let m = "physics.turbulence";
        for (name, v) in [
            ("k0", tb.k0),
            ("eps0", tb.eps0),
            ("k_min", tb.k_min),
            ("eps_min", tb.eps_min),
            ("c_mu", tb.c_mu),
            ("sigma_k", tb.sigma_k),
            ("sigma_eps", tb.sigma_eps),
            ("c_eps1", tb.c_eps1),
        ] {
            c.positive(&format!("{m}.{name}"), v);
        }
        // n = 1/(C_ε2 − 1) is the decay exponent of homogeneous turbulence: C_ε2 ≤ 1 has none.
        c.range(
            &format!("{m}.c_eps2"),
            tb.c_eps2,
            1.0 + 1e-6,
            10.0,
            "(1, 10]",
        );
        if let Some(l) = &tb.limiter {
            c.range(
                &format!("{m}.limiter.lambda1"),
                l.lambda1,
                0.0,
                10.0,
                "0 to 10",
            );
            c.range(
                &format!("{m}.limiter.lambda2"),
                l.lambda2,
                0.0,
                10.0,
                "0 to 10",
            );
            // The potential-flow bound scales with (C_ε2 − 1)/(C_ε1 − 1).
            if tb.c_eps1 <= 1.0 {
                c.push(
                    &format!("{m}.c_eps1"),
                    tb.c_eps1,
                    "above 1 with physics.turbulence.limiter",
                );
            }
        }
        if let Some(w) = tb.filter_width {
            c.range(&format!("{m}.filter_width"), w, 1e-6, 1.0, "(0, 1] m");
            if tb.strain != crate::scene::StrainScale::Filtered {
                c.push(
                    &format!("{m}.filter_width"),
                    w,
                    "only with physics.turbulence.strain = \"filtered\"",
                );
            }
        }
        if let Some(b) = &tb.length_bound {
            c.range(
                &format!("{m}.length_bound.kappa"),
                b.kappa,
                1e-3,
                1.0,
                "0.001 to 1",
            );
            c.range(&format!("{m}.length_bound.z0"), b.z0, 0.0, 1.0, "0 to 1 m");
        }
        if matches!(s.physics.viscosity, Some(Viscosity::Artificial { .. })) {
            c.push(
                "physics.viscosity.model",
                "artificial",
                "laminar or absent with physics.turbulence (the eddy viscosity enters the laminar Morris term)",
            );
        }
    }
    let t = &s.time;
    c.positive("time.end", t.end);
    c.range("time.cfl", t.cfl, 1e-6, 1.5, "(0, 1.5]");
    c.positive("time.viscous_coefficient", t.viscous_coefficient);
    c.positive("time.force_coefficient", t.force_coefficient);
    c.positive("output.interval", s.output.interval);
    c.range("guard.max_mach", s.guard.max_mach, 1e-6, 1.0, "(0, 1]");
    let band = s.guard.density_band;
    if !(band[0] > 0.0 && band[0] < 1.0 && band[1] > 1.0 && band[1].is_finite()) {
        c.push(
            "guard.density_band",
            format!("{band:?}"),
            "[lo, hi] with 0 < lo < 1 < hi",
        );
    }
    let d = &s.domain;
    if !(d.min[0] < d.max[0] && d.min[1] < d.max[1]) {
        c.push(
            "domain",
            format!("min {:?} max {:?}", d.min, d.max),
            "min < max in x and z",
        );
    }
    if f.blocks.is_empty() {
        c.push("fluid.blocks", "[]", "at least one block");
    }
    if let Some(sh) = &s.physics.shifting {
        c.range(
            "physics.shifting.coefficient",
            sh.coefficient,
            0.0,
            6.0,
            "0 to 6 (Lind et al. 2012 use 1–6)",
        );
        c.range(
            "physics.shifting.min_kernel_sum",
            sh.min_kernel_sum,
            0.5,
            1.0,
            "0.5 to 1",
        );
    }
    if let Some(d) = &s.physics.density_diffusion {
        c.range(
            "physics.density_diffusion.delta",
            d.delta,
            0.0,
            1.0,
            "0 to 1 (0.1 in Molteni & Colagrossi 2009 and DualSPHysics)",
        );
    }
    for (i, z) in s.physics.damping.iter().enumerate() {
        c.positive(&format!("physics.damping[{i}].rate"), z.rate);
        if z.start == z.end {
            c.push(
                &format!("physics.damping[{i}].end"),
                format!("{:?}", z.end),
                "a point other than start",
            );
        }
    }
    if let Some(init) = &f.initial {
        for (k, v, allowed) in init.problems() {
            c.push(&format!("fluid.initial.{k}"), v, &allowed);
        }
    }
    // A periodic lattice must close across the seam: the period a whole number of spacings,
    // every block spanning it, or particles would overlap or leave a gap at the seam.
    for a in 0..2 {
        if !d.periodic[a] || f.spacing.is_nan() || f.spacing <= 0.0 {
            continue;
        }
        let axis = ["x", "z"][a];
        let len = d.max[a] - d.min[a];
        let cells = len / f.spacing;
        if (cells - cells.round()).abs() > 1e-6 * cells.max(1.0) {
            c.push(
                "domain.periodic",
                format!("{axis}: period {len} m = {cells:.4} spacings"),
                "a period that is a whole number of fluid.spacing",
            );
        }
        for (k, b) in f.blocks.iter().enumerate() {
            if (b.min[a] - d.min[a]).abs() > 1e-9 || (b.max[a] - d.max[a]).abs() > 1e-9 {
                c.push(
                    &format!("fluid.blocks[{k}]"),
                    format!("{axis} = [{}, {}]", b.min[a], b.max[a]),
                    &format!(
                        "blocks spanning the periodic {axis} extent [{}, {}] of [domain]",
                        d.min[a], d.max[a]
                    ),
                );
            }
        }
    }
    let mut top: Real = Real::MIN;
    let mut bottom: Real = Real::MAX;
    let mut n_count: Real = 0.0;
    for (k, b) in f.blocks.iter().enumerate() {
        let field = format!("fluid.blocks[{k}]");
        if !(b.min[0] < b.max[0] && b.min[1] < b.max[1]) {
            c.push(
                &field,
                format!("min {:?} max {:?}", b.min, b.max),
                "min < max in x and z",
            );
            continue;
        }
        if b.min[0] < d.min[0] || b.min[1] < d.min[1] || b.max[0] > d.max[0] || b.max[1] > d.max[1]
        {
            c.push(
                &field,
                format!("min {:?} max {:?}", b.min, b.max),
                "inside [domain]",
            );
        }
        top = top.max(b.max[1]);
        bottom = bottom.min(b.min[1]);
        if f.spacing > 0.0 {
            n_count += geometry::block_count(b, f.spacing);
        }
    }
    // Counted before any lattice is built: a typo in the spacing must not exhaust memory.
    if n_count > MAX_PARTICLES {
        c.push(
            "fluid.spacing",
            format!("{} ({n_count:.3e} particles)", f.spacing),
            &format!("a spacing that gives ≤ {MAX_PARTICLES:.0e} particles (the paper's finest run has 24,000)"),
        );
    }
    let n_fluid = if !c.0.is_empty() {
        0
    } else if f.blocks.iter().any(|b| b.clip) {
        let ws = WallSet::new(&s.walls);
        f.blocks
            .iter()
            .map(|b| geometry::fluid_points(b, f.spacing, &ws).len())
            .sum()
    } else {
        n_count as usize
    };
    let mut walls_ok = true;
    for (w, wall) in s.walls.iter().enumerate() {
        let field = format!("walls[{w}].points");
        if wall.points.len() < 2 {
            c.push(&field, format!("{:?}", wall.points), "at least 2 points");
            walls_ok = false;
        }
        for pair in wall.points.windows(2) {
            if norm([pair[1][0] - pair[0][0], pair[1][1] - pair[0][1]]) < 1e-12 {
                c.push(&field, format!("{:?}", pair), "consecutive points distinct");
                walls_ok = false;
            }
        }
        if let Some(fr) = &wall.friction {
            c.range(
                &format!("walls[{w}].friction.roughness"),
                fr.roughness,
                0.0,
                1.0,
                "0 to 1 m",
            );
            // A no-slip mirror already puts a shear at the wall: the log law would count it twice.
            if wall.condition != WallCondition::FreeSlip {
                c.push(
                    &format!("walls[{w}].condition"),
                    format!("{:?}", wall.condition),
                    "\"free-slip\" with walls[].friction (the log law gives the wall stress)",
                );
            }
        }
        if let Some(Motion::Sinusoid { period, ramp, .. }) = &wall.motion {
            c.positive(&format!("walls[{w}].motion.period"), *period);
            c.range(
                &format!("walls[{w}].motion.ramp"),
                *ramp,
                0.0,
                Real::MAX,
                "≥ 0 s",
            );
        }
        if let Some(Motion::Piston {
            wave_height,
            period,
            depth,
            ramp_periods,
            direction,
            ..
        }) = &wall.motion
        {
            let m = format!("walls[{w}].motion");
            c.positive(&format!("{m}.wave_height"), *wave_height);
            c.positive(&format!("{m}.period"), *period);
            c.positive(&format!("{m}.depth"), *depth);
            c.range(
                &format!("{m}.ramp_periods"),
                *ramp_periods,
                0.0,
                1e3,
                "[0, 1000] periods",
            );
            if (norm(*direction) - 1.0).abs() > 1e-9 {
                c.push(
                    &format!("{m}.direction"),
                    format!("{direction:?}"),
                    "a unit vector",
                );
            }
            let g = norm(f.gravity);
            if (g - super::PISTON_G).abs() > 1e-9 {
                c.push("fluid.gravity", format!("{:?}", f.gravity), "magnitude 9.81 m/s² with a piston wavemaker (its transfer function assumes it)");
            }
            if *wave_height > 0.0 && *depth > 0.0 && *period > 0.0 {
                // Miche's limit for a progressive wave: H/L ≤ 0.142 tanh(kd); beyond it the
                // paddle would make breaking waves at the paddle.
                let k = crate::dispersion::wavenumber(*period, *depth, g.max(1e-9));
                let limit = 0.142 * (k * depth).tanh() * 2.0 * std::f64::consts::PI / k;
                if *wave_height > limit {
                    c.push(
                        &format!("{m}.wave_height"),
                        wave_height,
                        &format!(
                            "≤ {limit:.4} m (Miche's steepness limit at this period and depth)"
                        ),
                    );
                }
            }
        }
    }
    // Fluid must start on the fluid side of every wall it is close to.
    if walls_ok && f.spacing > 0.0 && c.0.is_empty() {
        let ws = WallSet::new(&s.walls);
        let st = ws.state(0.0);
        for (k, b) in f.blocks.iter().enumerate() {
            let behind = geometry::fluid_points(b, f.spacing, &ws)
                .into_iter()
                .filter(|&x| {
                    // The nearest segment whose foot contains x decides the side.
                    let mut best: Option<(Real, Real)> = None;
                    for sgi in 0..ws.segments.len() {
                        let (dist, within) = ws.signed_distance(sgi, &st, x);
                        if within && best.is_none_or(|(a, _)| dist.abs() < a) {
                            best = Some((dist.abs(), dist));
                        }
                    }
                    matches!(best, Some((_, dist)) if dist < 0.25 * f.spacing)
                })
                .count();
            if behind > 0 {
                c.push(
                    &format!("fluid.blocks[{k}]"),
                    format!("{behind} particle(s) behind or on a wall"),
                    "fluid on the fluid side (left of each wall's direction) and ≥ Σ/4 from it",
                );
            }
        }
    }
    if walls_ok && f.spacing > 0.0 && c.0.is_empty() && norm(f.gravity) > 0.0 {
        open_sides(s, &mut c);
    }
    let g = norm(f.gravity);
    let height = if top > bottom { top - bottom } else { 0.0 };
    let v_expected = f.expected_velocity.unwrap_or((2.0 * g * height).sqrt());
    let mach = v_expected / f.sound_speed;
    if f.sound_speed > 0.0 && mach > s.guard.max_mach {
        c.push(
            "fluid.sound_speed",
            f.sound_speed,
            &format!(
                "≥ {:.3} m/s = expected velocity {:.3} m/s / guard.max_mach {} (set fluid.expected_velocity if the flow is slower)",
                v_expected / s.guard.max_mach,
                v_expected,
                s.guard.max_mach
            ),
        );
    }
    if let Some(a) = &s.analysis {
        c.0.extend(a.problems("analysis", f.spacing));
    }
    if let Some(r) = &s.report {
        report_places(r, [s.domain.min[0], s.domain.max[0]], &mut c);
    }
    if !c.0.is_empty() {
        return Err(c.0);
    }
    Ok(Facts {
        n_fluid,
        top,
        expected_mach: mach,
    })
}
