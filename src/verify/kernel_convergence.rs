//! Kernel and operator convergence (K-1 … K-5, as in the case's README): kernel integrals and
//! values, lattice sums against the computed table, the renormalised gradient of a linear
//! field, and the convergence of SPH interpolation and gradient of f = sin(2πx) cos(2πy) on
//! the periodic unit square, regular and jittered, with and without renormalisation, for the
//! three kernels. No solver run: the operators are evaluated directly on lattices.
use super::{case_file, CaseDef, CaseRun, Ctx, Figure};
use crate::kernel::{integral, AnyKernel, Kernel, KernelKind};
use crate::neighbours::{CellList, NeighbourList};
use crate::real::{Mat2, Real, Vec2, IDENTITY};
use crate::solver::{correction_matrices, velocity_gradient, Workspace};
use crate::with_kernel;
use std::f64::consts::PI;
use std::time::Instant;

/// The case.
pub const CASE: CaseDef = CaseDef {
    name: "kernel_convergence",
    spec: case_file!("kernel_convergence", "case.toml"),
    scenes: &[],
    run,
};

const LATTICE_SUMS: &str = case_file!(
    "kernel_convergence",
    "reference/wendland_c2_2d_square_lattice_sums.csv"
);

const KERNELS: [(KernelKind, &str); 3] = [
    (KernelKind::WendlandC2, "wendland-c2"),
    (KernelKind::WendlandC4, "wendland-c4"),
    (KernelKind::CubicSpline, "cubic-spline"),
];

/// xorshift64*: a fixed-seed jitter, the same on every machine.
struct Rng(u64);
impl Rng {
    fn sym(&mut self) -> Real {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as Real / (1u64 << 53) as Real;
        2.0 * u - 1.0
    }
}

/// The solver's operators on particles `pos` (the first `n` queried, the rest images that
/// complete their supports), for the scalar `f` carried as the x velocity: the neighbour
/// list of the solver's search, and the velocity gradient of its turbulence pass, plain
/// (L = I) and corrected (L from its kinematics pass, inverted wherever B is: `min_eig` 0).
/// Returns (Σ_j V_j f_j W_ij with self, plain ∇f, corrected ∇f) per queried particle.
fn solver_operators<K: Kernel>(
    k: &K,
    pos: &[Vec2],
    n: usize,
    vol: Real,
    f: &[Real],
) -> (Vec<Real>, Vec<Vec2>, Vec<Vec2>) {
    let mut cells = CellList::default();
    cells.build(pos, k.support_radius());
    let mut nbrs = NeighbourList::default();
    nbrs.build(k, &cells, pos, n);
    let vel: Vec<Vec2> = f.iter().map(|&v| [v, 0.0]).collect();
    let mut ws = Workspace {
        n_fluid: n,
        pos: pos.to_vec(),
        vol: vec![vol; pos.len()],
        mass: vec![vol; pos.len()],
        rho: vec![1.0; pos.len()],
        vel_cont: vel.clone(),
        vel_visc: vel,
        corr: vec![IDENTITY; n],
        ..Default::default()
    };
    let plain = velocity_gradient(&nbrs, &ws);
    correction_matrices(k, &nbrs, &mut ws, 0.0);
    let corrected = velocity_gradient(&nbrs, &ws);
    let mut interp = vec![0.0; n];
    for ch in &nbrs.chunks {
        for a in 0..ch.len() {
            let i = ch.start + a;
            let pairs = ch.offsets[a] as usize..ch.offsets[a + 1] as usize;
            interp[i] = vol * f[i] * k.w(0.0)
                + pairs
                    .map(|q| vol * f[ch.j[q] as usize] * ch.w[q])
                    .sum::<Real>();
        }
    }
    let row = |g: Vec<Mat2>| g.into_iter().map(|m| m[0]).collect();
    (interp, row(plain), row(corrected))
}

/// rms errors over all particles of the periodic n × n lattice (cell centres, ±`jitter`·Σ):
/// (interpolation, plain gradient, renormalised gradient), gradients as |G − ∇f|/k with
/// k = 2π as in the computed table; the operators are the solver's ([`solver_operators`]),
/// periodic through images of the particles within a support of the square's edges.
fn operator_errors(kind: KernelKind, hdx: Real, n: usize, jitter: Real) -> [Real; 3] {
    let dx = 1.0 / n as Real;
    let h = hdx * dx;
    let any = AnyKernel::new(kind, h);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15 ^ (n as u64));
    let mut pos = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            pos.push([
                (i as Real + 0.5 + jitter * rng.sym()) * dx,
                (j as Real + 0.5 + jitter * rng.sym()) * dx,
            ]);
        }
    }
    let f = |x: [Real; 2]| (2.0 * PI * x[0]).sin() * (2.0 * PI * x[1]).cos();
    let grad = |x: [Real; 2]| {
        [
            2.0 * PI * (2.0 * PI * x[0]).cos() * (2.0 * PI * x[1]).cos(),
            -2.0 * PI * (2.0 * PI * x[0]).sin() * (2.0 * PI * x[1]).sin(),
        ]
    };
    // Images: every copy shifted by a unit in x and/or z that lies within a support (plus
    // the jitter) of the square; f is periodic, so an image carries its original's value.
    let margin = with_kernel!(any, k => k.support_radius()) + dx;
    let nn = n * n;
    let mut vals: Vec<Real> = pos.iter().map(|&x| f(x)).collect();
    for sx in [-1.0, 0.0, 1.0] {
        for sz in [-1.0, 0.0, 1.0] {
            if sx == 0.0 && sz == 0.0 {
                continue;
            }
            for a in 0..nn {
                let p = [pos[a][0] + sx, pos[a][1] + sz];
                if p.iter().all(|&c| c > -margin && c < 1.0 + margin) {
                    pos.push(p);
                    vals.push(vals[a]);
                }
            }
        }
    }
    let (interp, plain, corr) =
        with_kernel!(any, k => solver_operators(&k, &pos, nn, dx * dx, &vals));
    let (mut e_int, mut e_plain, mut e_corr) = (0.0, 0.0, 0.0);
    for a in 0..nn {
        let (fa, ge) = (vals[a], grad(pos[a]));
        e_int += (interp[a] - fa).powi(2);
        e_plain +=
            ((plain[a][0] - ge[0]).powi(2) + (plain[a][1] - ge[1]).powi(2)) / (4.0 * PI * PI);
        e_corr += ((corr[a][0] - ge[0]).powi(2) + (corr[a][1] - ge[1]).powi(2)) / (4.0 * PI * PI);
    }
    let nn = nn as Real;
    [
        (e_int / nn).sqrt(),
        (e_plain / nn).sqrt(),
        (e_corr / nn).sqrt(),
    ]
}

/// K-3: max relative error of the corrected gradient of f = 3x − 2y on a ±0.3Σ jittered
/// 12 × 12 patch, edge particles (truncated support) included, by the solver's operators.
fn linear_gradient_error(kind: KernelKind, hdx: Real) -> Real {
    let (n, dx) = (12usize, 0.1);
    let any = AnyKernel::new(kind, hdx * dx);
    let mut rng = Rng(42);
    let pos: Vec<Vec2> = (0..n * n)
        .map(|a| {
            [
                ((a % n) as Real + 0.3 * rng.sym()) * dx,
                ((a / n) as Real + 0.3 * rng.sym()) * dx,
            ]
        })
        .collect();
    let vals: Vec<Real> = pos.iter().map(|x| 3.0 * x[0] - 2.0 * x[1]).collect();
    let (_, _, corr) = with_kernel!(any, k => solver_operators(&k, &pos, n * n, dx * dx, &vals));
    corr.iter().fold(super::EMPTY, |w, g| {
        super::worst(
            w,
            ((g[0] - 3.0).powi(2) + (g[1] + 2.0).powi(2)).sqrt() / 13f64.sqrt(),
        )
    })
}

/// Observed order between two resolutions n1 < n2 with errors e1, e2.
fn order(n1: usize, e1: Real, n2: usize, e2: Real) -> Real {
    (e1 / e2).ln() / (n2 as Real / n1 as Real).ln()
}

fn run(_res: Real, _ctx: &Ctx) -> CaseRun {
    let t0 = Instant::now();
    let mut out = CaseRun::new(1.0, "n = 20 … 160, h/Σ = 1.3");
    // K-1: integral, W(0) and the extreme of dW/dr of Wendland C2 in closed form.
    for (kind, name) in KERNELS {
        let any = AnyKernel::new(kind, 0.7);
        let i = with_kernel!(any, k => integral(&k));
        out.push(
            &format!("K-1 |∫W dA − 1| {name}"),
            (i - 1.0).abs(),
            "absolute",
        );
    }
    let h = 0.7;
    let c2 = crate::kernel::WendlandC2::new(h);
    let w0 = 7.0 / (4.0 * PI * h * h);
    out.push(
        "K-1 W(0) relative error wendland-c2",
        ((c2.w(0.0) - w0) / w0).abs(),
        "relative",
    );
    // dW/dr at q = 0.5, where it is smallest: −(35/(4π h³)) q (1 − q/2)³.
    let r = 0.5 * h;
    let exact = -(35.0 / (4.0 * PI * h.powi(3))) * 0.5 * 0.75f64.powi(3);
    out.push(
        "K-1 min dW/dr relative error wendland-c2",
        ((c2.dwdr_over_r(r) * r - exact) / exact).abs(),
        "relative",
    );
    // K-2: lattice sums against the computed table.
    let (mut e_s0, mut e_b) = (super::EMPTY, super::EMPTY);
    for line in LATTICE_SUMS.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<Real> = line
            .split(',')
            .filter_map(|s| s.trim().parse().ok())
            .collect();
        if v.len() < 3 {
            continue;
        }
        let (hdx, s0_ref, bxx_ref) = (v[0], v[1], v[2]);
        let k = crate::kernel::WendlandC2::new(hdx);
        let m = (2.0 * hdx).ceil() as i32 + 1;
        let (mut s0, mut bxx) = (0.0, 0.0);
        for i in -m..=m {
            for j in -m..=m {
                let (x, z) = (i as Real, j as Real);
                let r = (x * x + z * z).sqrt();
                s0 += k.w(r);
                bxx += x * (k.dwdr_over_r(r) * -x);
            }
        }
        e_s0 = super::worst(e_s0, (s0 - s0_ref).abs());
        e_b = super::worst(e_b, (bxx - bxx_ref).abs());
    }
    out.push("K-2 max |S0 − table|", e_s0, "absolute");
    out.push("K-2 max |Bxx − table|", e_b, "absolute");
    // K-3.
    for (kind, name) in KERNELS {
        out.push(
            &format!("K-3 corrected gradient of a linear field {name}"),
            linear_gradient_error(kind, 1.3),
            "relative",
        );
    }
    // K-4, K-5.
    // No solver run here: the smoke run is the full case (seconds).
    let ns: &[usize] = &[20, 40, 80, 160];
    for (kind, name) in KERNELS {
        let mut series = Vec::new();
        for (jitter, tag) in [(0.0, "regular"), (0.2, "jittered ±0.2Σ")] {
            let errs: Vec<[Real; 3]> = ns
                .iter()
                .map(|&n| operator_errors(kind, 1.3, n, jitter))
                .collect();
            let last = ns.len() - 1;
            if jitter == 0.0 {
                out.push(
                    &format!("K-4 corrected gradient order {name}"),
                    order(ns[last - 1], errs[last - 1][2], ns[last], errs[last][2]),
                    "order",
                );
                for k in 1..=last {
                    if k >= 2 {
                        out.push(
                            &format!(
                                "K-4 plain gradient error ratio n={}→{} {name}",
                                ns[k - 1],
                                ns[k]
                            ),
                            errs[k][1] / errs[k - 1][1],
                            "ratio",
                        );
                    }
                }
                out.push(
                    &format!("K-4 plain gradient plateau n={} {name}", ns[last]),
                    errs[last][1],
                    "relative (/2π)",
                );
            } else {
                out.push(
                    &format!(
                        "K-5 corrected gradient order n={}→{} {name}",
                        ns[1.min(last)],
                        ns[last]
                    ),
                    order(
                        ns[1.min(last)],
                        errs[1.min(last)][2],
                        ns[last],
                        errs[last][2],
                    ),
                    "order",
                );
                out.push(
                    &format!(
                        "K-5 plain gradient error n={} / n={} {name}",
                        ns[last],
                        ns[1.min(last)]
                    ),
                    errs[last][1] / errs[1.min(last)][1],
                    "ratio",
                );
            }
            for (col, what) in [
                (0, "interpolation"),
                (1, "plain gradient"),
                (2, "corrected gradient"),
            ] {
                series.push((
                    format!("{what}, {tag}"),
                    ns.iter()
                        .zip(&errs)
                        .map(|(&n, e)| ((n as Real).log10(), e[col].log10()))
                        .collect(),
                    false,
                ));
            }
            if kind == KernelKind::WendlandC2 {
                for (k, &n) in ns.iter().enumerate() {
                    out.push(
                        &format!("{tag} n={n} corrected gradient rms wendland-c2"),
                        errs[k][2],
                        "relative (/2π)",
                    );
                }
            }
        }
        out.figures.push(Figure {
            stem: format!("operator_errors_{name}"),
            title: format!("SPH operator errors, {name}, h/Σ = 1.3, f = sin 2πx cos 2πy"),
            axes: [
                "log10 n (particles per unit length)".into(),
                "log10 rms error".into(),
            ],
            series,
        });
    }
    out.wall_seconds = t0.elapsed().as_secs_f64();
    out
}
