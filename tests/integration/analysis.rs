//! The analysis stage on analytic particle fields: convergence of interpolation and
//! vorticity, the Airy-wave free surface and Uₛ, phase averaging, marching squares and
//! breaking detection, backends, dry masks and Willmott's index.
use super::common::Rng;
use sphflume::analysis::average::{PhaseAverage, Welford};
use sphflume::analysis::derived;
use sphflume::analysis::grid::Grid;
use sphflume::analysis::interp::{Backend, Interpolator, Method, Settings};
use sphflume::analysis::surface::{self, BreakingTracker};
use sphflume::analysis::willmott::{self, Variant};
use sphflume::kernel::KernelKind;
use sphflume::scene::analysis::SurfaceSpec;
use std::f64::consts::PI;

/// Particles on a lattice of spacing `dx` over the box, jittered by ±`jit`·dx, kept where
/// `inside` holds; volume dx² each.
pub fn lattice(
    lo: [f64; 2],
    hi: [f64; 2],
    dx: f64,
    jit: f64,
    seed: u64,
    inside: impl Fn(f64, f64) -> bool,
) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut rng = Rng(seed);
    let nx = ((hi[0] - lo[0]) / dx).round() as usize;
    let nz = ((hi[1] - lo[1]) / dx).round() as usize;
    let mut pos = Vec::new();
    for j in 0..nz {
        for i in 0..nx {
            let x = lo[0] + (i as f64 + 0.5) * dx + jit * dx * rng.sym();
            let z = lo[1] + (j as f64 + 0.5) * dx + jit * dx * rng.sym();
            if inside(lo[0] + (i as f64 + 0.5) * dx, lo[1] + (j as f64 + 0.5) * dx) {
                pos.push([x, z]);
            }
        }
    }
    let vol = vec![dx * dx; pos.len()];
    (pos, vol)
}

/// An interpolator with uniform h over `pos` carrying `fields`.
fn interp(
    method: Method,
    h: f64,
    pos: &[[f64; 2]],
    vol: &[f64],
    fields: &[&[f64]],
    tree: bool,
) -> Interpolator {
    Interpolator::new(settings(method, h), pos, vol, None, fields, tree)
}

fn settings(method: Method, h: f64) -> Settings {
    Settings {
        kernel: KernelKind::WendlandC2,
        h,
        method,
        coverage_min: 0.1,
        gradients: true,
    }
}

/// Taylor–Green-like cell: u = sin kx cos kz, w = −cos kx sin kz; ω = −2k sin kx sin kz.
use sphflume::analysis::bench_field::taylor_green_at as tg;

/// RMS errors (u relative to max |u| = 1, ω relative to max |ω| = 4π) on [0.25, 0.75]² for
/// particle spacing dx: (u error, ω by grid differences, ω by interpolated gradients).
fn tg_errors(dx: f64, method: Method, jit: f64) -> (f64, f64, f64) {
    let (pos, vol) = lattice([-0.2, -0.2], [1.2, 1.2], dx, jit, 7, |_, _| true);
    let u: Vec<f64> = pos.iter().map(|&p| tg(p).0).collect();
    let w: Vec<f64> = pos.iter().map(|&p| tg(p).1).collect();
    let it = interp(method, 1.5 * dx, &pos, &vol, &[&u, &w], false);
    let g = Grid::new("g", [0.25, 0.75], [0.25, 0.75], dx, dx);
    let s = it.on_grid(&g, Backend::Cells);
    let (ui, wi) = (s.field(0), s.field(1));
    let om_fd = derived::vorticity(&g, &ui, &wi);
    let (gu, gw) = (s.grad(0), s.grad(1));
    let (mut eu, mut ef, mut ek) = (0.0, 0.0, 0.0);
    for k in 0..g.len() {
        let (ue, _, oe) = tg(g.node(k));
        eu += (ui[k] - ue).powi(2);
        ef += (om_fd[k] - oe).powi(2);
        ek += (gu[k][1] - gw[k][0] - oe).powi(2);
    }
    let n = g.len() as f64;
    let om = 4.0 * PI;
    ((eu / n).sqrt(), (ef / n).sqrt() / om, (ek / n).sqrt() / om)
}

fn order(e1: f64, e2: f64) -> f64 {
    (e1 / e2).log2()
}

/// Convergence with Σ at fixed h/Σ = 1.5 on a ±0.25Σ jittered lattice. Theory: the
/// first-order (linear MLS) fit reproduces linear fields, so its value error is O(h²) and its
/// gradient error O(h); Shepard is only zeroth-order consistent, so on a jittered lattice its
/// value error is O(h) and differencing it gives an O(1) vorticity error (a plateau near
/// 2e-2 for Shepard plus grid differences). Orders are asserted 0.3 below theory
/// (three resolutions are too few for more), the plateau below 5e-2.
#[test]
fn interpolation_and_vorticity_converge_at_the_expected_orders() {
    let dxs = [0.04, 0.02, 0.01];
    let fo: Vec<_> = dxs
        .iter()
        .map(|&d| tg_errors(d, Method::FirstOrder, 0.25))
        .collect();
    let sh: Vec<_> = dxs
        .iter()
        .map(|&d| tg_errors(d, Method::Shepard, 0.25))
        .collect();
    for (d, (a, b)) in dxs.iter().zip(fo.iter().zip(&sh)) {
        println!(
            "Σ = {d}: first-order u {:.3e} ω_fd {:.3e} ω_kernel {:.3e} | Shepard u {:.3e} ω_fd {:.3e} ω_kernel {:.3e}",
            a.0, a.1, a.2, b.0, b.1, b.2
        );
    }
    let p_u_fo = order(fo[1].0, fo[2].0);
    let p_om_fo = order(fo[1].2, fo[2].2);
    let p_u_sh = order(sh[0].0, sh[2].0) / 2.0;
    println!("orders: first-order u {p_u_fo:.2}, ω {p_om_fo:.2}; Shepard u {p_u_sh:.2}");
    assert!(p_u_fo > 1.7, "first-order value order {p_u_fo}");
    assert!(p_om_fo > 0.7, "first-order vorticity order {p_om_fo}");
    assert!(p_u_sh > 0.7, "Shepard value order {p_u_sh}");
    assert!(
        fo[2].2 < 1e-2,
        "first-order ω error at Σ = 0.01: {}",
        fo[2].2
    );
    assert!(
        sh.iter().all(|e| e.1 < 5e-2),
        "Shepard + differences ω plateau above 5e-2"
    );
}

/// Linear fields are exact for the first-order fit, and the vorticity sign is the paper's:
/// u = z (velocity growing upward, x to the right) turns clockwise, ω = ∂u/∂z = +1.
#[test]
fn linear_shear_is_exact_and_clockwise_is_positive() {
    let dx = 0.02;
    let (pos, vol) = lattice([0.0, 0.0], [1.0, 1.0], dx, 0.3, 3, |_, _| true);
    let u: Vec<f64> = pos.iter().map(|p| p[1]).collect();
    let w: Vec<f64> = pos.iter().map(|p| 0.5 * p[0]).collect();
    let it = interp(Method::FirstOrder, 1.5 * dx, &pos, &vol, &[&u, &w], false);
    // Nodes up to the particle edge: the linear fit stays exact where it is well posed.
    let g = Grid::new("g", [0.05, 0.95], [0.05, 0.95], 0.01, 0.01);
    let s = it.on_grid(&g, Backend::Cells);
    let (ui, wi) = (s.field(0), s.field(1));
    let om = derived::vorticity(&g, &ui, &wi);
    let mut worst: f64 = 0.0;
    for k in 0..g.len() {
        let p = g.node(k);
        worst = worst
            .max((ui[k] - p[1]).abs())
            .max((wi[k] - 0.5 * p[0]).abs());
        // ω = ∂u/∂z − ∂w/∂x = 1 − 0.5.
        worst = worst.max((om[k] - 0.5).abs());
        worst = worst.max((s.grads[2 * k][1] - s.grads[2 * k + 1][0] - 0.5).abs());
    }
    println!("linear shear: worst error {worst:.2e}");
    assert!(worst < 1e-10, "linear fields not exact: {worst}");
}

/// The cell gather and the kiddo tree visit the same particles: the sums agree to
/// round-off (different summation order), with per-particle h too.
#[test]
fn cell_and_kiddo_backends_agree() {
    let dx = 0.02;
    let (pos, vol) = lattice([0.0, 0.0], [1.0, 0.6], dx, 0.3, 11, |_, z| z < 0.45);
    let u: Vec<f64> = pos.iter().map(|&p| tg(p).0).collect();
    let w: Vec<f64> = pos.iter().map(|&p| tg(p).1).collect();
    let hs: Vec<f64> = pos.iter().map(|p| 1.5 * dx * (1.0 + 0.2 * p[0])).collect();
    for h in [None, Some(hs.as_slice())] {
        for m in [Method::Shepard, Method::FirstOrder] {
            let it = Interpolator::new(settings(m, 1.5 * dx), &pos, &vol, h, &[&u, &w], true);
            let g = Grid::new("g", [-0.1, 1.1], [-0.1, 0.6], 0.013, 0.011);
            let a = it.on_grid(&g, Backend::Cells);
            let b = it.on_grid(&g, Backend::Kiddo);
            let mut worst: f64 = 0.0;
            for k in 0..a.values.len() {
                let (x, y) = (a.values[k], b.values[k]);
                assert_eq!(x.is_nan(), y.is_nan(), "dry masks differ at {k}");
                if x.is_finite() {
                    worst = worst.max((x - y).abs());
                }
            }
            for k in 0..a.coverage.len() {
                worst = worst.max((a.coverage[k] - b.coverage[k]).abs());
            }
            assert!(
                worst < 1e-12,
                "{m:?} per-particle h {}: backends differ by {worst}",
                h.is_some()
            );
        }
    }
}

/// Nodes above the water have no particles within 2h: coverage 0, values NaN; interior
/// coverage is 1 within the lattice-sum error of h/Σ = 1.5 (S0 = 1.005, kernel tests).
#[test]
fn dry_nodes_are_nan_and_interior_coverage_is_one() {
    let dx = 0.02;
    let (pos, vol) = lattice([0.0, 0.0], [1.0, 1.0], dx, 0.0, 1, |_, z| z < 0.5);
    let u = vec![1.0; pos.len()];
    let it = interp(Method::Shepard, 1.5 * dx, &pos, &vol, &[&u, &u], false);
    let g = Grid::new("g", [0.2, 0.8], [0.1, 0.9], 0.01, 0.01);
    let s = it.on_grid(&g, Backend::Auto);
    for k in 0..g.len() {
        let z = g.node(k)[1];
        if z > 0.5 + 3.0 * 1.5 * dx {
            assert_eq!(s.coverage[k], 0.0);
            assert!(s.values[2 * k].is_nan());
        }
        if z < 0.5 - 2.0 * 1.5 * dx {
            assert!(
                (s.coverage[k] - 1.0).abs() < 6e-3,
                "interior coverage {}",
                s.coverage[k]
            );
            assert!((s.values[2 * k] - 1.0).abs() < 1e-12);
        }
    }
}

struct Airy {
    a: f64,
    k: f64,
    d: f64,
    om: f64,
}

impl Airy {
    fn new(a: f64, l: f64, d: f64) -> Self {
        let k = 2.0 * PI / l;
        Self {
            a,
            k,
            d,
            om: (9.81 * k * (k * d).tanh()).sqrt(),
        }
    }
    fn eta(&self, x: f64) -> f64 {
        self.a * (self.k * x).cos()
    }
    fn slope(&self, x: f64) -> f64 {
        -self.a * self.k * (self.k * x).sin()
    }
    fn vel(&self, p: [f64; 2]) -> (f64, f64) {
        let s = self.a * self.om / (self.k * self.d).sinh();
        let z = p[1].min(self.eta(p[0]));
        (
            s * (self.k * (z + self.d)).cosh() * (self.k * p[0]).cos(),
            s * (self.k * (z + self.d)).sinh() * (self.k * p[0]).sin(),
        )
    }
    /// Uₛ at depth δ below the exact surface at x.
    fn us(&self, x: f64, depth: f64) -> f64 {
        let th = self.slope(x).atan();
        let q = [x + depth * th.sin(), self.eta(x) - depth * th.cos()];
        let (u, w) = self.vel(q);
        u * th.cos() + w * th.sin()
    }
}

/// The analysis's default surface settings, sampled `depth` below the line.
fn defaults(depth: f64) -> SurfaceSpec {
    SurfaceSpec {
        depth,
        ..SurfaceSpec::default()
    }
}

/// Particles in layers that follow the surface η over a flat bed at −d: columns Σ apart,
/// layer j at z = −d + (j + ½) Σ (d + η)/d, each jittered by ±`jit`·Σ, volumes Σ²(d + η)/d.
/// A flowing free surface is a material line, so an SPH surface's particles lie in such
/// layers rather than as a fixed lattice cut by η.
pub fn layers(
    x: [f64; 2],
    d: f64,
    dx: f64,
    jit: f64,
    seed: u64,
    eta: impl Fn(f64) -> f64,
) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut rng = Rng(seed);
    let (mut pos, mut vol) = (Vec::new(), Vec::new());
    let nx = ((x[1] - x[0]) / dx).round() as usize;
    let nz = (d / dx).round() as usize;
    for i in 0..nx {
        let xc = x[0] + (i as f64 + 0.5) * dx;
        let stretch = (d + eta(xc)) / d;
        for j in 0..nz {
            let px = xc + jit * dx * rng.sym();
            let pz = -d + (j as f64 + 0.5 + jit * rng.sym()) * dx * stretch;
            pos.push([px, pz]);
            vol.push(dx * dx * stretch);
        }
    }
    (pos, vol)
}

/// The traced line of particles (`pos`, `vol`) carrying `vel`, with the `[analysis.surface]`
/// settings `spec` as the analysis resolves them, for particle spacing `sig` (h = 1.5Σ) on a
/// surface grid of step `gdx` over `gx` × `gz`.
fn trace(
    (pos, vol): (Vec<[f64; 2]>, Vec<f64>),
    vel: impl Fn([f64; 2]) -> (f64, f64),
    sig: f64,
    (gx, gz, gdx): ([f64; 2], [f64; 2], f64),
    spec: &SurfaceSpec,
) -> surface::SurfaceLine {
    let u: Vec<f64> = pos.iter().map(|&p| vel(p).0).collect();
    let w: Vec<f64> = pos.iter().map(|&p| vel(p).1).collect();
    let it = interp(Method::FirstOrder, 1.5 * sig, &pos, &vol, &[&u, &w], true);
    let g = Grid::new("surf", gx, gz, gdx, gdx);
    let lines = surface::contours(&g, &it.on_grid(&g, Backend::Cells).coverage, 0.5);
    let main = surface::main_surface(&lines).expect("a surface");
    let set = surface::AlongSettings::resolve(spec, 1.5 * sig, gdx);
    surface::along(&main, &set, |pts| {
        let r = it.at_points(pts, Backend::Kiddo);
        (0..pts.len())
            .map(|k| sphflume::analysis::pipeline::velocity_at(&r, k))
            .collect()
    })
}

/// A linear progressive wave at t = 0 (a = 0.05 m, L = 2 m, d = 0.8 m: ak = 0.157) made of
/// particles at Σ = 0.01 m, h = 1.5Σ, traced with the analysis's default settings
/// (`AlongSettings::resolve`): the ½-coverage contour must follow η and θ = atan(η′), and
/// Uₛ, ∂Uₛ/∂s and Uₛ∂Uₛ/∂s sampled δ = 2 cm below must match the analytic values, in the
/// middle wavelength. The particles lie in jittered layers that follow the surface
/// (`layers`): on the reference run's waves over the flat bed (Σ = 0.02 m, t = 8–12 s) the
/// particles' contour departs from a 0.3 m fit by 0.02Σ rms and its θ at the default fit by
/// 0.002–0.003 rad, on layers by 0.06–0.07Σ and 0.006–0.008 rad, on a fixed lattice cut by η
/// (a staircase of Σ-high steps Σ/|η′| apart) by 0.22Σ and 0.045–0.047 rad
/// (`examples/surface_roughness.rs`): layers are the closer,
/// still conservative, model of an SPH surface. The cut lattice is traced too and its errors
/// printed, not gated (θ 0.028 rad, ∂Uₛ/∂s 17 %). Tolerances: the contour lies within Σ/2
/// of η pointwise on both (the particles' edge is quantised to Σ); the analysis's goal for θ
/// is 0.01 rad rms (cubic fits with σ = 3h measure 0.008); a θ error δθ moves Uₛ by about
/// |V| δθ, so 1 % of the amplitude aω coth(kd); the derivatives carry the residual roughness
/// divided by the fit's width: 7 % measured, 10 % asserted.
#[test]
fn airy_wave_surface_theta_and_surface_velocity() {
    let wave = Airy::new(0.05, 2.0, 0.8);
    let (dx, depth) = (0.01, 0.02);
    let window = ([0.0, 4.0], [-0.2, 0.12], dx);
    let on_layers = layers([0.0, 4.0], 0.8, dx, 0.2, 5, |x| wave.eta(x));
    let cut = lattice([0.0, -0.8], [4.0, 0.1], dx, 0.2, 5, |x, z| z < wave.eta(x));
    let us_amp = wave.a * wave.om / (wave.k * wave.d).tanh();
    let (d_amp, c_amp) = (us_amp * wave.k, us_amp * us_amp * wave.k);
    for (name, particles, gated) in [("layers", on_layers, true), ("cut lattice", cut, false)] {
        let sl = trace(particles, |p| wave.vel(p), dx, window, &defaults(depth));
        let (mut ez_max, mut et, mut eu, mut ed, mut ec, mut n) = (0.0f64, 0.0, 0.0, 0.0, 0.0, 0.0);
        let eps = 1e-4;
        for (k, p) in sl.points.iter().enumerate() {
            let x = p[0];
            if !(1.0..=3.0).contains(&x) {
                continue;
            }
            ez_max = ez_max.max((p[1] - wave.eta(x)).abs());
            et += (sl.theta[k] - wave.slope(x).atan()).powi(2);
            let use_ = wave.us(x, depth);
            eu += (sl.us[k] - use_).powi(2);
            let ds = 2.0 * eps * (1.0 + wave.slope(x).powi(2)).sqrt();
            let d_e = (wave.us(x + eps, depth) - wave.us(x - eps, depth)) / ds;
            ed += (sl.dus_ds[k] - d_e).powi(2);
            ec += (sl.conv[k] - use_ * d_e).powi(2);
            n += 1.0;
        }
        let rms = |e: f64| (e / n).sqrt();
        let (et, eu, ed, ec) = (rms(et), rms(eu) / us_amp, rms(ed) / d_amp, rms(ec) / c_amp);
        println!(
            "Airy on {name}: {n} points; |z − η| ≤ {ez_max:.2e} m, θ rms {et:.3e} rad, Uₛ rms \
             {:.2} %, ∂Uₛ/∂s rms {:.1} %, Uₛ∂Uₛ/∂s rms {:.1} %",
            100.0 * eu,
            100.0 * ed,
            100.0 * ec
        );
        assert!(n > 150.0);
        assert!(ez_max < 0.5 * dx, "{name}: surface off η by {ez_max}");
        if gated {
            assert!(et < 0.01, "θ rms {et}");
            assert!(eu < 0.01, "Uₛ rms {eu}");
            assert!(ed < 0.10, "∂Uₛ/∂s rms {ed}");
            assert!(ec < 0.10, "Uₛ∂Uₛ/∂s rms {ec}");
        }
    }
}

/// A solitary wave (Rayleigh 1876; Boussinesq 1872): η = H sech²(κ(x − x0)) with
/// κ = √(3H/4d³) and c = √(g(d + H)); the depth-uniform u = cη/(d + η) carries the steady
/// wave's mass flux, w = −(z + d) ∂u/∂x closes continuity.
struct Solitary {
    d: f64,
    hh: f64,
    kap: f64,
    c: f64,
    x0: f64,
}

impl Solitary {
    fn new(d: f64, hh: f64, x0: f64) -> Self {
        Self {
            d,
            hh,
            kap: (3.0 * hh / (4.0 * d * d * d)).sqrt(),
            c: (9.81 * (d + hh)).sqrt(),
            x0,
        }
    }
    fn eta(&self, x: f64) -> f64 {
        self.hh / (self.kap * (x - self.x0)).cosh().powi(2)
    }
    fn slope(&self, x: f64) -> f64 {
        -2.0 * self.kap * self.eta(x) * (self.kap * (x - self.x0)).tanh()
    }
    fn vel(&self, p: [f64; 2]) -> (f64, f64) {
        let (e, de) = (self.eta(p[0]), self.slope(p[0]));
        let du = self.c * self.d * de / (self.d + e).powi(2);
        (self.c * e / (self.d + e), -(p[1].min(e) + self.d) * du)
    }
    /// Uₛ at depth δ below the exact surface at x.
    fn us(&self, x: f64, depth: f64) -> f64 {
        let th = self.slope(x).atan();
        let (u, w) = self.vel([x + depth * th.sin(), self.eta(x) - depth * th.cos()]);
        u * th.cos() + w * th.sin()
    }
}

/// The sharp crest of a steep solitary wave at the depth where the paper's wave breaks
/// (d = 0.11 m, H/d = 0.73, largest slope 0.41, crest radius of curvature 0.14 m), its
/// particles in jittered layers (`layers`, three seeds) sampled like the reference run
/// (Σ = 0.02 m, h = 1.5Σ, the surface grid at Σ/4, δ = 1 cm): its Uₛ peak is 0.20 m wide at
/// half height. With the default fits the traced peak must keep 90 % of the exact one and lie
/// within Σ/2 of it, and the largest deceleration Uₛ∂Uₛ/∂s on the front keep 90 % as well:
/// the accuracy the Fig. 10 comparison asks. A Gaussian average of σ = 2h on the geometry
/// and on Uₛ loses 17 % of the peak: the bound tells the two apart. (The paper's own
/// splash-down feature, a Uₛ peak and its least value 0.13 m apart, is sharper still;
/// `local_fits_reproduce_their_degree_and_skip_nan` shows the Uₛ fit keeping such a
/// wavelength.)
#[test]
fn solitary_wave_crest_keeps_its_surface_velocity_peak() {
    let wave = Solitary::new(0.11, 0.08, 2.0);
    let (sig, depth) = (0.02, 0.01);
    let window = ([0.5, 3.5], [-0.06, 0.14], 0.005);
    // The exact Uₛ along the surface, its peak and its largest deceleration on the front.
    let xs: Vec<f64> = (0..=30_000).map(|i| 0.5 + i as f64 * 1e-4).collect();
    let us_e: Vec<f64> = xs.iter().map(|&x| wave.us(x, depth)).collect();
    let (mut peak, mut x_peak, mut decel) = (f64::MIN, 0.0, 0.0f64);
    for k in 1..xs.len() - 1 {
        if us_e[k] > peak {
            (peak, x_peak) = (us_e[k], xs[k]);
        }
        let ds = (xs[k + 1] - xs[k - 1]) * (1.0 + wave.slope(xs[k]).powi(2)).sqrt();
        decel = decel.min(us_e[k] * (us_e[k + 1] - us_e[k - 1]) / ds);
    }
    let particles = |seed| layers([0.0, 4.0], wave.d, sig, 0.2, seed, |x| wave.eta(x));
    let extremes = |sl: &surface::SurfaceLine| {
        let k = (0..sl.us.len())
            .max_by(|&a, &b| sl.us[a].total_cmp(&sl.us[b]))
            .expect("a line");
        let front = (0..sl.us.len())
            .filter(|&j| sl.points[j][0] > x_peak)
            .map(|j| sl.conv[j])
            .fold(0.0, f64::min);
        (
            1.0 - sl.us[k] / peak,
            sl.points[k][0] - x_peak,
            1.0 - front / decel,
        )
    };
    for seed in [5, 11, 23] {
        let sl = trace(
            particles(seed),
            |p| wave.vel(p),
            sig,
            window,
            &defaults(depth),
        );
        let (loss, dx, dloss) = extremes(&sl);
        println!(
            "solitary crest, seed {seed}: Uₛ peak {peak:.4} m/s lost {:.2} %, {dx:+.4} m off; \
             deceleration {decel:.3} m/s² lost {:.2} %",
            100.0 * loss,
            100.0 * dloss
        );
        assert!(loss.abs() < 0.10, "Uₛ peak lost {loss}");
        assert!(dx.abs() < 0.5 * sig, "Uₛ peak {dx} m off");
        assert!(dloss.abs() < 0.10, "deceleration lost {dloss}");
    }
    // The same particles with Gaussian averages of σ = 2h.
    let h = 1.5 * sig;
    let gauss = SurfaceSpec {
        smoothing: Some(2.0 * h),
        us_smoothing: Some(2.0 * h),
        fit_degree: 0,
        ..defaults(depth)
    };
    let sl = trace(particles(5), |p| wave.vel(p), sig, window, &gauss);
    let (loss, _, _) = extremes(&sl);
    println!(
        "solitary crest, Gaussian σ = 2h: Uₛ peak lost {:.2} %",
        100.0 * loss
    );
    assert!(loss > 0.10, "{loss}");
}

/// Box–Muller normal deviate.
fn normal(rng: &mut Rng) -> f64 {
    let u1 = rng.uniform().max(1e-300);
    let u2 = rng.uniform();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// A periodic field plus Gaussian noise (σ = 0.1) sampled 40 times a period for 200 periods:
/// the phase mean must recover A sin(2πt/T) within 4 standard errors (σ/√200 = 0.007) and the
/// rms about the phase mean must recover σ within 4 standard errors of a standard deviation
/// (σ/√(2·200) = 0.005); the time mean is 0 within 4σ/√8000. Dry samples (NaN) are not counted.
#[test]
fn phase_average_recovers_the_periodic_signal_and_the_noise() {
    let (t_period, bins, waves, sigma, amp) = (2.0, 40usize, 200usize, 0.1, 0.7);
    let nodes = 3;
    let mut ph = PhaseAverage::new(t_period, 1.0, bins, nodes, vec![0], 1);
    let mut tm = Welford::<f64>::new(nodes, 1);
    let mut rng = Rng(99);
    for n in 0..waves * bins {
        let t = 1.0 + n as f64 * t_period / bins as f64;
        let clean = amp * (2.0 * PI * (t - 1.0) / t_period).sin();
        let v: Vec<f64> = (0..nodes)
            .map(|k| {
                if k == 2 && (n / bins) % 2 == 0 {
                    f64::NAN
                } else {
                    clean + sigma * normal(&mut rng)
                }
            })
            .collect();
        ph.add(t, &[&v]);
        tm.add(&[&v]);
    }
    let mut worst_mean: f64 = 0.0;
    let mut worst_rms: f64 = 0.0;
    for (b, acc) in ph.bins.iter().enumerate() {
        assert_eq!(acc.counts(0)[0], waves as u32, "bin {b} count");
        assert_eq!(
            acc.counts(0)[2],
            (waves / 2) as u32,
            "dry samples counted in bin {b}"
        );
        let exact = amp * (2.0 * PI * b as f64 / bins as f64).sin();
        for k in 0..2 {
            worst_mean = worst_mean.max((acc.mean(0)[k] - exact).abs());
            worst_rms = worst_rms.max((acc.rms(0)[k] - sigma).abs());
        }
    }
    println!("phase average: worst mean error {worst_mean:.4}, worst rms error {worst_rms:.4}");
    assert!(worst_mean < 4.0 * sigma / (waves as f64).sqrt());
    assert!(worst_rms < 4.0 * sigma / (2.0 * waves as f64).sqrt());
    assert!(tm.mean(0)[0].abs() < 4.0 * sigma / ((waves * bins) as f64).sqrt());
    // rms about the time mean includes the periodic part: √(A²/2 + σ²).
    let expect = (amp * amp / 2.0 + sigma * sigma).sqrt();
    assert!(
        (tm.rms(0)[0] - expect).abs() < 0.01,
        "time rms {}",
        tm.rms(0)[0]
    );
}

/// Marching squares on a field with a circular air cavity under water: one open surface,
/// one closed loop enclosing dry area ≈ πr² (within the 2·perimeter·dx band of the grid).
#[test]
fn cavity_is_a_closed_dry_loop() {
    let dx = 0.01;
    let (c, r) = ([0.5, 0.2], 0.1);
    let (pos, vol) = lattice([0.0, -0.2], [1.0, 0.4], dx, 0.1, 2, |x, z| {
        (x - c[0]).hypot(z - c[1]) > r
    });
    let u = vec![0.0; pos.len()];
    let it = interp(Method::Shepard, 1.5 * dx, &pos, &vol, &[&u, &u], false);
    let g = Grid::new("g", [0.0, 1.0], [-0.1, 0.55], dx, dx);
    let s = it.on_grid(&g, Backend::Cells);
    let lines = surface::contours(&g, &s.coverage, 0.5);
    let cav = surface::cavities(&lines, 4.0 * dx * dx);
    assert_eq!(cav.len(), 1, "cavities {cav:?}");
    let area = cav[0].1;
    let exact = PI * r * r;
    println!(
        "cavity area {area:.5} vs {exact:.5}, centroid {:?}",
        cav[0].0
    );
    assert!((area - exact).abs() < 2.0 * PI * r * dx, "area {area}");
    assert!((cav[0].0[0] - c[0]).abs() < dx && (cav[0].0[1] - c[1]).abs() < dx);
    assert!(surface::main_surface(&lines).is_some());
}

/// A synthetic plunging sequence: flat water; a crest whose front overhangs (a lip reaching
/// forward over the trough, the surface running back in x); the lip touching down and
/// closing an air pocket. The tracker must report breaking at the overhang frame, at the
/// lip's tip, and splash-down at the closing frame.
/// A wet region as a predicate on (x, z).
type Region = Box<dyn Fn(f64, f64) -> bool>;

#[test]
fn breaking_and_splash_down_are_detected() {
    let dx = 0.01;
    let h = 1.5 * dx;
    let frames: [(f64, Region); 3] = [
        (1.0, Box::new(|_x, z| z < 0.0)),
        // Crest at x ∈ [0.3, 0.5] up to z = 0.3 with a lip from x = 0.5 to 0.7 at z ∈ [0.2, 0.3].
        (
            1.5,
            Box::new(|x, z| {
                z < 0.0
                    || ((0.3..0.5).contains(&x) && z < 0.3)
                    || ((0.5..0.7).contains(&x) && (0.2..0.3).contains(&z))
            }),
        ),
        // The lip bends down to the water at x ∈ [0.7, 0.8]: the pocket under it closes.
        (
            2.0,
            Box::new(|x, z| {
                z < 0.0
                    || ((0.3..0.5).contains(&x) && z < 0.3)
                    || ((0.5..0.8).contains(&x) && (0.2..0.3).contains(&z))
                    || ((0.7..0.8).contains(&x) && z < 0.3)
            }),
        ),
    ];
    let g = Grid::new("g", [0.0, 1.0], [-0.1, 0.4], dx, dx);
    let lines: Vec<(f64, Vec<surface::Contour>)> = frames
        .iter()
        .map(|(t, inside)| {
            let (pos, vol) = lattice([0.0, -0.2], [1.0, 0.4], dx, 0.0, 4, inside);
            let u = vec![0.0; pos.len()];
            let it = interp(Method::Shepard, h, &pos, &vol, &[&u, &u], false);
            let s = it.on_grid(&g, Backend::Cells);
            (*t, surface::contours(&g, &s.coverage, 0.5))
        })
        .collect();
    let track = |max_wait: Option<f64>| {
        let mut tr = BreakingTracker {
            detect_after: 0.5,
            min_back: 2.0 * dx,
            min_cavity: 4.0 * dx * dx,
            max_wait,
            event: None,
            events: Vec::new(),
            next: None,
            min_gap: 0.0,
        };
        let mut splash_at = None;
        for (t, l) in &lines {
            if tr.update(*t, l) {
                splash_at = Some(*t);
            }
        }
        (tr.event, splash_at)
    };
    // Waiting shorter than the 0.5 s from overturning to splash-down drops that event.
    let (short, short_splash) = track(Some(0.3));
    assert!(
        short_splash.is_none() && short.is_none_or(|e| e.t_break > 1.5),
        "{short:?}"
    );
    let (event, splash_at) = track(Some(0.6));
    let e = event.expect("breaking detected");
    println!("breaking {e:?}");
    assert_eq!(e.t_break, 1.5);
    assert!((e.x_break - 0.7).abs() < 2.0 * dx, "tip x {}", e.x_break);
    assert_eq!(splash_at, Some(2.0));
    assert!((e.x_splash.unwrap() - 0.6).abs() < 0.05 && (e.z_splash.unwrap() - 0.1).abs() < 0.05);

    // Every breaker: the same three frames again 3 s later are a second event, and the
    // overturned and closed frames repeated 0.1 and 0.2 s after the first splash-down (the
    // same breaker's folded surface) are not, with a gap of half a 2 s period (without the
    // gap they would make a third event).
    let mut tr = BreakingTracker {
        detect_after: 0.5,
        min_back: 2.0 * dx,
        min_cavity: 4.0 * dx * dx,
        max_wait: Some(0.6),
        event: None,
        events: Vec::new(),
        next: None,
        min_gap: 1.0,
    };
    let mut completed = Vec::new();
    let sequence = [
        (0, 0.0),
        (1, 0.0),
        (2, 0.0),
        (1, 0.6),
        (2, 0.2),
        (0, 3.0),
        (1, 3.0),
        (2, 3.0),
    ];
    for (k, dt) in sequence {
        let (t, l) = &lines[k];
        let first = tr.update(t + dt, l);
        if let Some(e) = tr.last_splash(t + dt) {
            completed.push((e.t_break, e.t_splash, first));
        }
    }
    println!("events {:?}", tr.events);
    assert_eq!(tr.events.len(), 2, "{:?}", tr.events);
    assert_eq!(tr.events[0], tr.event.unwrap());
    assert_eq!(
        completed,
        vec![(1.5, Some(2.0), true), (4.5, Some(5.0), false)]
    );
}

/// Flat water over a bed inside the grid whose edge runs back in x (a ledge with a dry
/// notch under it, as the particles' ragged edge along a sloping bed makes): the bed line
/// is longer than the surface and overturns, but water lies above it, so it is neither the
/// main surface nor a breaker.
/// A tracker watching from t = 0 with the grid-scale thresholds of the flume pipeline.
fn still_tracker(dx: f64) -> BreakingTracker {
    BreakingTracker {
        detect_after: 0.0,
        min_back: 2.0 * dx,
        min_cavity: 4.0 * dx * dx,
        max_wait: None,
        event: None,
        events: Vec::new(),
        next: None,
        min_gap: 0.0,
    }
}

#[test]
fn the_bed_line_is_not_the_surface() {
    let dx = 0.01;
    let solid = |x: f64, z: f64| {
        z < -0.12
            || (x < 0.5 && z < -0.045)
            || ((0.5..0.65).contains(&x) && (-0.085..-0.045).contains(&z))
    };
    // Water beyond the grid's sides, so that both lines leave through them.
    let (pos, vol) = lattice([-0.1, -0.2], [1.2, 0.4], dx, 0.0, 4, |x, z| {
        z < 0.0 && !solid(x, z)
    });
    let u = vec![0.0; pos.len()];
    let it = interp(Method::Shepard, 1.5 * dx, &pos, &vol, &[&u, &u], false);
    let g = Grid::new("g", [0.0, 1.0], [-0.18, 0.1], dx, dx);
    let s = it.on_grid(&g, Backend::Cells);
    let lines = surface::contours(&g, &s.coverage, 0.5);
    let longest = lines
        .iter()
        .max_by(|a, b| a.length().total_cmp(&b.length()))
        .expect("lines");
    let (back, _) = surface::overturn(&longest.points);
    assert!(back > 0.05, "the bed line runs back by {back} m");
    let main = surface::main_surface(&lines).expect("a surface");
    let zmax = main.iter().map(|p| p[1].abs()).fold(0.0, f64::max);
    assert!(zmax < dx, "main surface strays {zmax} m from z = 0");
    let mut tr = still_tracker(dx);
    tr.update(1.0, &lines);
    assert!(tr.event.is_none(), "{:?}", tr.event);

    // A beach z = −0.15 + 0.2 x that comes out of the water inside the grid (x = 0.75 m): the
    // water's edge runs up the beach to the shoreline and back along the surface, one line
    // with both ends on the grid's left side, unless the beach is filled in first.
    let beach = |x: f64| -0.15 + 0.2 * x;
    let (pos, vol) = lattice([-0.1, -0.2], [1.2, 0.4], dx, 0.0, 4, |x, z| {
        z < 0.0 && z > beach(x)
    });
    let it = interp(Method::Shepard, 1.5 * dx, &pos, &vol, &[&u, &u], false);
    let s = it.on_grid(&g, Backend::Cells);
    let track = |cov: &[f64]| {
        let lines = surface::contours(&g, cov, 0.5);
        let mut tr = still_tracker(dx);
        tr.update(1.0, &lines);
        (tr.event, surface::main_surface(&lines))
    };
    // Unfilled, the only line has both ends on the left edge: no surface, or a false breaker.
    let (raw, raw_main) = track(&s.coverage);
    assert!(raw_main.is_none() || raw.is_some());
    let beds = [[[-1.0, beach(-1.0)], [2.0, beach(2.0)]]];
    let filled = surface::fill_below_beds(&g, &s.coverage, &beds, dx);
    let (event, main) = track(&filled);
    assert!(event.is_none(), "{event:?}");
    let main = main.expect("a surface");
    let (back, _) = surface::overturn(&main);
    assert!(back < 2.0 * dx, "filled surface runs back {back} m");
}

/// Willmott's d by hand: identical series give 1; P = [2, 2, 2] against O = [1, 2, 3]
/// (Ō = 2) gives 1 − 2/2 = 0; P = O + 1 for O = [1, 2, 3] gives 1 − 3/(1 + 9 + 9)·… worked:
/// |P−Ō| + |O−Ō| = [0+1, 1+0, 2+1] → den = 1 + 1 + 9 = 11, num = 3, d = 1 − 3/11.
#[test]
fn willmott_index_by_hand() {
    let o = [1.0, 2.0, 3.0];
    assert_eq!(willmott::willmott(&o, &o, Variant::MeasuredMean), 1.0);
    assert_eq!(
        willmott::willmott(&[2.0, 2.0, 2.0], &o, Variant::MeasuredMean),
        0.0
    );
    let p = [2.0, 3.0, 4.0];
    let d = willmott::willmott(&p, &o, Variant::MeasuredMean);
    assert!((d - (1.0 - 3.0 / 11.0)).abs() < 1e-15, "{d}");
    // Pooled mean 2.5: |P−2.5| + |O−2.5| = [2, 1, 2] → den 9, d = 1 − 3/9.
    let d = willmott::willmott(&p, &o, Variant::PooledMean);
    assert!((d - (1.0 - 3.0 / 9.0)).abs() < 1e-15, "{d}");
    let s = willmott::skill(&p, &o, Variant::MeasuredMean);
    assert_eq!((s.rmse, s.bias, s.n), (1.0, 1.0, 3));
    assert_eq!(willmott::interp_at(&[0.0, 1.0], &[0.0, 2.0], 0.25), 0.5);
}

/// Elevation gauges on the Airy wave of `airy_wave_surface_theta_and_surface_velocity`: η from
/// the top-down ½-coverage crossing on verticals matches a cos kx within Σ/2 (the lattice
/// quantises the particles' edge to Σ, the same origin as the contour's tolerance).
#[test]
fn elevation_gauges_follow_the_airy_surface() {
    use sphflume::analysis::elevation::{elevation, verticals};
    let wave = Airy::new(0.05, 2.0, 0.8);
    let dx = 0.01;
    let (pos, vol) = lattice([0.0, -0.8], [4.0, 0.1], dx, 0.2, 5, |x, z| z < wave.eta(x));
    let u = vec![0.0; pos.len()];
    let it = interp(Method::Shepard, 1.5 * dx, &pos, &vol, &[&u, &u], true);
    let xs = [0.5, 1.0, 1.37, 2.0, 2.5, 3.1];
    let (pts, n) = verticals(&xs, [-0.2, 0.2], 0.25 * dx);
    let s = it.at_points(&pts, Backend::Auto);
    let zs: Vec<f64> = pts[..n].iter().map(|p| p[1]).collect();
    let mut worst: f64 = 0.0;
    for (g, &x) in xs.iter().enumerate() {
        let eta = elevation(&s.coverage[g * n..(g + 1) * n], &zs, 0.5);
        worst = worst.max((eta - wave.eta(x)).abs());
    }
    println!("elevation gauges: worst |η − a cos kx| = {worst:.2e} m");
    assert!(worst < 0.5 * dx, "{worst}");
    // A vertical that never reaches the water, or starts under it, has no surface.
    assert!(elevation(&[0.0, 0.0], &[0.1, 0.0], 0.5).is_nan());
    assert!(elevation(&[1.0, 1.0], &[0.1, 0.0], 0.5).is_nan());
}
