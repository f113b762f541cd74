//! SPH interpolation of particle fields at Eulerian points.
//!
//! For a node x and particles j (r = x − xⱼ, Vⱼ = mⱼ/ρⱼ):
//! - coverage S₀ = Σ Vⱼ W(r, hⱼ): ≈ 1 inside the fluid, ≈ ½ on a free surface, 0 outside;
//! - **Shepard**: f(x) = Σ Vⱼ fⱼ W / S₀, with the renormalised kernel gradient
//!   ∇f = A⁻¹ Σ Vⱼ (fⱼ − f(x)) ∇W, A = Σ Vⱼ ∇W ⊗ (xⱼ − x) (exact for linear f);
//! - **first order** (linear MLS): f(x) + ∇f·(xⱼ − x) fitted by kernel-weighted least squares,
//!   exact for linear fields also next to the surface; falls back to Shepard where the
//!   weighted second moment is degenerate (thin jets, a few particles in a row).
//!
//! Candidates come from a cell gather (particles binned in cells of one support radius,
//! 3 × 3 cells per node) or from the kiddo tree; both give the same sums.
// Index loops over parallel small arrays (fields × moments) read clearer than zipped iterators.
#![allow(clippy::needless_range_loop)]
use super::tree::PointTree;
use crate::kernel::{AnyKernel, Kernel, KernelKind, Scaled};
use crate::real::{Real, Vec2};
use rayon::prelude::*;

pub use crate::scene::analysis::{Backend, Method};

/// Below this smallest eigenvalue of the weighted position covariance (in units of h²) the
/// linear fit is ill-posed and the node falls back to Shepard. An interior node of a
/// Wendland C2 lattice has 5/18 ≈ 0.28; a half-space node 0.15–0.28; a 1-particle-thick jet 0.
pub const MLS_MIN_EIGENVALUE: Real = 0.03;
/// Below this det A the kernel-gradient correction is not applied (plain SPH gradient).
pub const GRAD_MIN_DET: Real = 0.1;

/// What to interpolate and how.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Kernel.
    pub kernel: KernelKind,
    /// Smoothing length used where particles carry none (m).
    pub h: Real,
    /// Order.
    pub method: Method,
    /// Nodes with coverage below this are dry: NaN values.
    pub coverage_min: Real,
    /// Also compute gradients of every field.
    pub gradients: bool,
}

/// Interpolated values at a set of points; per-point arrays interleaved by field.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sampled {
    /// Fields per point.
    pub nf: usize,
    /// Coverage Σ V W per point.
    pub coverage: Vec<Real>,
    /// Values, point-major (`k·nf + f`); NaN at dry points.
    pub values: Vec<Real>,
    /// Gradients (∂/∂x, ∂/∂z), point-major; empty unless requested; NaN at dry points.
    pub grads: Vec<Vec2>,
}

impl Sampled {
    /// Field `f` at every point.
    pub fn field(&self, f: usize) -> Vec<Real> {
        self.values
            .iter()
            .skip(f)
            .step_by(self.nf)
            .copied()
            .collect()
    }
    /// Gradient of field `f` at every point.
    pub fn grad(&self, f: usize) -> Vec<Vec2> {
        self.grads
            .iter()
            .skip(f)
            .step_by(self.nf)
            .copied()
            .collect()
    }
    /// True where the point is wet.
    pub fn wet(&self, k: usize, coverage_min: Real) -> bool {
        self.coverage[k] >= coverage_min
    }
}

/// Particles prepared for one frame: sorted by cell, with the fields to interpolate.
pub struct Interpolator {
    set: Settings,
    nf: usize,
    support: Real,
    x: Vec<Real>,
    z: Vec<Real>,
    vol: Vec<Real>,
    /// Per-particle h (empty: uniform `set.h`).
    h: Vec<Real>,
    vals: Vec<Real>,
    origin: Vec2,
    nbx: usize,
    nbz: usize,
    starts: Vec<u32>,
    tree: Option<PointTree>,
}

/// Per-point running sums.
#[derive(Clone, Copy)]
struct Acc<const NF: usize> {
    s0: Real,
    s1: Vec2,
    s2: [Real; 3],
    a: [Real; 4],
    d: Vec2,
    f0: [Real; NF],
    f1: [Vec2; NF],
    g: [Vec2; NF],
}

impl<const NF: usize> Acc<NF> {
    fn new() -> Self {
        Self {
            s0: 0.0,
            s1: [0.0; 2],
            s2: [0.0; 3],
            a: [0.0; 4],
            d: [0.0; 2],
            f0: [0.0; NF],
            f1: [[0.0; 2]; NF],
            g: [[0.0; 2]; NF],
        }
    }

    /// Add particle values `f` at offset r = x − xⱼ with w = V W and dw = V W'/r.
    #[inline(always)]
    fn add<const MLS: bool, const GRAD: bool>(&mut self, r: Vec2, w: Real, dw: Real, f: &[Real]) {
        self.s0 += w;
        for k in 0..NF {
            self.f0[k] += w * f[k];
        }
        if MLS {
            // Basis (1, xⱼ − x) = (1, −r).
            self.s1[0] -= w * r[0];
            self.s1[1] -= w * r[1];
            self.s2[0] += w * r[0] * r[0];
            self.s2[1] += w * r[0] * r[1];
            self.s2[2] += w * r[1] * r[1];
            for k in 0..NF {
                self.f1[k][0] -= w * r[0] * f[k];
                self.f1[k][1] -= w * r[1] * f[k];
            }
        }
        if GRAD {
            // ∇ₓW = dw·r; A_ab = Σ ∂_aW (xⱼ − x)_b = −dw r_a r_b.
            self.a[0] -= dw * r[0] * r[0];
            self.a[1] -= dw * r[0] * r[1];
            self.a[3] -= dw * r[1] * r[1];
            self.d[0] += dw * r[0];
            self.d[1] += dw * r[1];
            for k in 0..NF {
                self.g[k][0] += dw * r[0] * f[k];
                self.g[k][1] += dw * r[1] * f[k];
            }
        }
    }

    /// Values and gradients into `out` / `grad`; returns the coverage.
    #[inline(always)]
    fn finish<const MLS: bool, const GRAD: bool>(
        &self,
        nf: usize,
        h: Real,
        cmin: Real,
        out: &mut [Real],
        grad: &mut [Vec2],
    ) -> Real {
        let s0 = self.s0;
        if s0.is_nan() || s0 < cmin || s0 <= 0.0 {
            out[..nf].fill(Real::NAN);
            if GRAD {
                grad[..nf].fill([Real::NAN; 2]);
            }
            return s0;
        }
        for k in 0..nf {
            out[k] = self.f0[k] / s0;
        }
        let mut mls_ok = false;
        if MLS {
            // Weighted covariance C = S2/S0 − m mᵀ with m = S1/S0.
            let m = [self.s1[0] / s0, self.s1[1] / s0];
            let c = [
                self.s2[0] / s0 - m[0] * m[0],
                self.s2[1] / s0 - m[0] * m[1],
                self.s2[2] / s0 - m[1] * m[1],
            ];
            let tr = 0.5 * (c[0] + c[2]);
            let disc = (0.25 * (c[0] - c[2]).powi(2) + c[1] * c[1]).sqrt();
            if tr - disc >= MLS_MIN_EIGENVALUE * h * h {
                mls_ok = true;
                let det = c[0] * c[2] - c[1] * c[1];
                for k in 0..nf {
                    // Centred normal equations: gradient from the covariance, value from the
                    // mean: f(x) = f̄ − ∇f·m.
                    let fbar = self.f0[k] / s0;
                    let cf = [
                        self.f1[k][0] / s0 - m[0] * fbar,
                        self.f1[k][1] / s0 - m[1] * fbar,
                    ];
                    let gx = (c[2] * cf[0] - c[1] * cf[1]) / det;
                    let gz = (c[0] * cf[1] - c[1] * cf[0]) / det;
                    out[k] = fbar - gx * m[0] - gz * m[1];
                    if GRAD {
                        grad[k] = [gx, gz];
                    }
                }
            }
        }
        if GRAD && !mls_ok {
            let a = [self.a[0], self.a[1], self.a[1], self.a[3]];
            let det = a[0] * a[3] - a[1] * a[2];
            for k in 0..nf {
                let v = [
                    self.g[k][0] - out[k] * self.d[0],
                    self.g[k][1] - out[k] * self.d[1],
                ];
                grad[k] = if det.abs() > GRAD_MIN_DET {
                    [
                        (a[3] * v[0] - a[1] * v[1]) / det,
                        (a[0] * v[1] - a[2] * v[0]) / det,
                    ]
                } else {
                    v
                };
            }
        }
        s0
    }
}

/// Calls `$s.$f::<NF, Accumulator, GRAD>(args)` for the interpolator's field count and
/// method: one monomorphised loop per combination.
macro_rules! by_method {
    ($s:expr, $f:ident, ($($a:expr),*), $nf:literal) => {
        match ($s.set.method, $s.set.gradients) {
            (Method::Shepard, false) => $s.$f::<$nf, Plain<$nf>, false>($($a),*),
            (Method::Shepard, true) => $s.$f::<$nf, Full<$nf, false, true>, true>($($a),*),
            (Method::FirstOrder, false) => $s.$f::<$nf, Full<$nf, true, false>, false>($($a),*),
            (Method::FirstOrder, true) => $s.$f::<$nf, Full<$nf, true, true>, true>($($a),*),
        }
    };
}

macro_rules! dispatch {
    ($s:expr, $f:ident ($($a:expr),*)) => {
        match $s.nf {
            0 | 1 => by_method!($s, $f, ($($a),*), 1),
            2 => by_method!($s, $f, ($($a),*), 2),
            3 => by_method!($s, $f, ($($a),*), 3),
            4 => by_method!($s, $f, ($($a),*), 4),
            5 | 6 => by_method!($s, $f, ($($a),*), 6),
            _ => by_method!($s, $f, ($($a),*), 8),
        }
    };
}

/// A per-point accumulator: the full one (moments for MLS and kernel gradients) or the
/// 3-word one of plain Shepard values, which keeps a scatter band's nodes in cache.
trait Accum<const NF: usize>: Copy + Send + Sync {
    fn zero() -> Self;
    fn push(&mut self, r: Vec2, w: Real, dw: Real, f: &[Real]);
    fn done(&self, nf: usize, h: Real, cmin: Real, out: &mut [Real], grad: &mut [Vec2]) -> Real;
}

#[derive(Clone, Copy)]
struct Full<const NF: usize, const MLS: bool, const GRAD: bool>(Acc<NF>);

impl<const NF: usize, const MLS: bool, const GRAD: bool> Accum<NF> for Full<NF, MLS, GRAD> {
    #[inline(always)]
    fn zero() -> Self {
        Self(Acc::new())
    }
    #[inline(always)]
    fn push(&mut self, r: Vec2, w: Real, dw: Real, f: &[Real]) {
        self.0.add::<MLS, GRAD>(r, w, dw, f)
    }
    #[inline(always)]
    fn done(&self, nf: usize, h: Real, cmin: Real, out: &mut [Real], grad: &mut [Vec2]) -> Real {
        self.0.finish::<MLS, GRAD>(nf, h, cmin, out, grad)
    }
}

#[derive(Clone, Copy)]
struct Plain<const NF: usize> {
    s0: Real,
    f0: [Real; NF],
}

impl<const NF: usize> Accum<NF> for Plain<NF> {
    #[inline(always)]
    fn zero() -> Self {
        Self {
            s0: 0.0,
            f0: [0.0; NF],
        }
    }
    #[inline(always)]
    fn push(&mut self, _r: Vec2, w: Real, _dw: Real, f: &[Real]) {
        self.s0 += w;
        for k in 0..NF {
            self.f0[k] += w * f[k];
        }
    }
    #[inline(always)]
    fn done(&self, nf: usize, _h: Real, cmin: Real, out: &mut [Real], _grad: &mut [Vec2]) -> Real {
        let s0 = self.s0;
        for k in 0..nf {
            out[k] = if s0 >= cmin && s0 > 0.0 {
                self.f0[k] / s0
            } else {
                Real::NAN
            };
        }
        s0
    }
}

/// Nodes buffered per particle before the kernel loop (a 7 × 7 box at h = 1.5Σ is 49).
const BUF: usize = 64;

/// Nodes one particle reaches: accumulator index and offset node − particle.
struct NodeBuf {
    idx: [usize; BUF],
    rx: [Real; BUF],
    rz: [Real; BUF],
}

/// Kernel values for the first `m` buffered nodes (every one inside the support by
/// construction, up to round-off at its edge where W = 0), then their accumulation.
#[inline(always)]
fn flush<const NF: usize, A: Accum<NF>, const GRAD: bool, K: Kernel>(
    k: &K,
    v: Real,
    f: &[Real],
    b: &NodeBuf,
    m: usize,
    acc: &mut [A],
) {
    let mut w = [0.0; BUF];
    let mut dw = [0.0; BUF];
    for q in 0..m {
        let d = (b.rx[q] * b.rx[q] + b.rz[q] * b.rz[q]).sqrt();
        if GRAD {
            let (a, c) = k.w_and_dwdr_over_r(d);
            w[q] = v * a;
            dw[q] = v * c;
        } else {
            w[q] = v * k.w_inside(d);
        }
    }
    for q in 0..m {
        acc[b.idx[q]].push([b.rx[q], b.rz[q]], w[q], dw[q], f);
    }
}

/// A band of node rows owned by one thread during a scatter.
struct Band {
    j_lo: usize,
    j_hi: usize,
    nx: usize,
    x0: Real,
    z0: Real,
    dx: Real,
    dz: Real,
}

/// ⌊v⌋ as an integer without a libm call (x86-64 baseline has no SSE4.1 round).
#[inline(always)]
fn floor_i(v: Real) -> i64 {
    let t = v as i64;
    t - i64::from((t as Real) > v)
}

/// ⌈v⌉ as an integer.
#[inline(always)]
fn ceil_i(v: Real) -> i64 {
    let t = v as i64;
    t + i64::from((t as Real) < v)
}

/// Most fields the interpolator carries per particle (u, w and up to six scalars).
pub const MAX_FIELDS: usize = 8;

impl Interpolator {
    /// Prepare `pos`, `vol`, optional per-particle `h` and `fields` (each one value per
    /// particle). `with_tree` also builds the kiddo tree.
    pub fn new(
        set: Settings,
        pos: &[Vec2],
        vol: &[Real],
        h: Option<&[Real]>,
        fields: &[&[Real]],
        with_tree: bool,
    ) -> Self {
        assert!(fields.len() <= MAX_FIELDS, "at most {MAX_FIELDS} fields");
        let n = pos.len();
        let nf = fields.len();
        let hmax = h.map_or(set.h, |h| h.iter().copied().fold(0.0, Real::max));
        let support = 2.0 * hmax;
        let (mut lo, mut hi) = pos
            .par_iter()
            .fold(
                || ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]),
                |(l, h), p| {
                    (
                        [l[0].min(p[0]), l[1].min(p[1])],
                        [h[0].max(p[0]), h[1].max(p[1])],
                    )
                },
            )
            .reduce(
                || ([Real::INFINITY; 2], [Real::NEG_INFINITY; 2]),
                |(a, b), (c, d)| {
                    (
                        [a[0].min(c[0]), a[1].min(c[1])],
                        [b[0].max(d[0]), b[1].max(d[1])],
                    )
                },
            );
        if n == 0 {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let nbx = ((hi[0] - lo[0]) / support) as usize + 1;
        let nbz = ((hi[1] - lo[1]) / support) as usize + 1;
        let bin = |p: &Vec2| {
            let bx = (((p[0] - lo[0]) / support) as usize).min(nbx - 1);
            let bz = (((p[1] - lo[1]) / support) as usize).min(nbz - 1);
            bz * nbx + bx
        };
        // Counting sort by cell (particles of one cell contiguous, in input order within it),
        // in parallel: per-chunk histograms, per-chunk offsets, disjoint placements.
        let cells: Vec<u32> = pos.par_iter().map(|p| bin(p) as u32).collect();
        let ncell = nbx * nbz;
        let chunk = n.div_ceil(4 * rayon::current_num_threads()).max(4096);
        let hists: Vec<Vec<u32>> = cells
            .par_chunks(chunk)
            .map(|cs| {
                let mut h = vec![0u32; ncell];
                for &c in cs {
                    h[c as usize] += 1;
                }
                h
            })
            .collect();
        let mut starts = vec![0u32; ncell + 1];
        for c in 0..ncell {
            starts[c + 1] = starts[c] + hists.iter().map(|h| h[c]).sum::<u32>();
        }
        // offs[t][c]: where chunk t's first particle of cell c goes.
        let offs: Vec<Vec<u32>> = (0..hists.len())
            .into_par_iter()
            .map(|t| {
                (0..ncell)
                    .map(|c| starts[c] + hists[..t].iter().map(|h| h[c]).sum::<u32>())
                    .collect()
            })
            .collect();
        let order: Vec<std::sync::atomic::AtomicU32> = (0..n)
            .map(|_| std::sync::atomic::AtomicU32::new(0))
            .collect();
        cells
            .par_chunks(chunk)
            .zip(offs)
            .enumerate()
            .for_each(|(t, (cs, mut off))| {
                for (k, &c) in cs.iter().enumerate() {
                    let slot = &mut off[c as usize];
                    order[*slot as usize]
                        .store((t * chunk + k) as u32, std::sync::atomic::Ordering::Relaxed);
                    *slot += 1;
                }
            });
        let order: Vec<u32> = order
            .into_iter()
            .map(std::sync::atomic::AtomicU32::into_inner)
            .collect();
        let x: Vec<Real> = order.par_iter().map(|&i| pos[i as usize][0]).collect();
        let z: Vec<Real> = order.par_iter().map(|&i| pos[i as usize][1]).collect();
        let vol: Vec<Real> = order.par_iter().map(|&i| vol[i as usize]).collect();
        let h: Vec<Real> = h.map_or(Vec::new(), |h| {
            order.par_iter().map(|&i| h[i as usize]).collect()
        });
        let mut vals = vec![0.0; n * nf];
        vals.par_chunks_mut(nf.max(1))
            .zip(order.par_iter())
            .for_each(|(v, &i)| {
                for (f, field) in fields.iter().enumerate() {
                    v[f] = field[i as usize];
                }
            });
        let tree = with_tree.then(|| {
            let sorted: Vec<Vec2> = x.iter().zip(&z).map(|(&a, &b)| [a, b]).collect();
            PointTree::new(&sorted)
        });
        Self {
            set,
            nf,
            support,
            x,
            z,
            vol,
            h,
            vals,
            origin: lo,
            nbx,
            nbz,
            starts,
            tree,
        }
    }

    /// Settings in use.
    pub fn settings(&self) -> &Settings {
        &self.set
    }
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }
    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Interpolate at `points` (the candidate source chosen by `backend`; `Auto` = tree).
    pub fn at_points(&self, points: &[Vec2], backend: Backend) -> Sampled {
        let use_tree = !matches!(backend, Backend::Cells) && self.tree.is_some();
        self.eval(points.len(), |k| points[k], use_tree, 256)
    }

    /// Interpolate on every node of `grid`: `Kiddo` queries the tree per node; `Cells` and
    /// `Auto` scatter each particle onto the nodes its support covers, found by index
    /// arithmetic (no candidate is tested in vain), in bands of node rows owned by one
    /// thread each.
    pub fn on_grid(&self, grid: &super::grid::Grid, backend: Backend) -> Sampled {
        if matches!(backend, Backend::Kiddo) && self.tree.is_some() {
            return self.eval(grid.len(), |k| grid.node(k), true, grid.nx.max(1));
        }
        dispatch!(self, scatter(grid))
    }

    fn scatter<const NF: usize, A: Accum<NF>, const GRAD: bool>(
        &self,
        g: &super::grid::Grid,
    ) -> Sampled {
        let (nx, nz, nf) = (g.nx, g.nz, self.nf);
        let n = g.len();
        let mut coverage = vec![0.0; n];
        let mut values = vec![0.0; n * nf];
        let mut grads = if GRAD {
            vec![[0.0; 2]; n * nf]
        } else {
            Vec::new()
        };
        if n == 0 {
            return Sampled {
                nf,
                coverage,
                values,
                grads,
            };
        }
        let rows = (nz / (8 * rayon::current_num_threads())).clamp(4, 64);
        let nb = nz.div_ceil(rows);
        let kernel = AnyKernel::new(self.set.kernel, self.set.h);
        let (h, cmin) = (self.set.h, self.set.coverage_min);
        let (x0, z0, dx, dz) = (g.origin[0], g.origin[1], g.spacing[0], g.spacing[1]);
        let mut gsplit: Vec<&mut [Vec2]> = if GRAD {
            grads.chunks_mut(rows * nx * nf).collect()
        } else {
            Vec::new()
        };
        gsplit.resize_with(nb, || &mut []);
        coverage
            .par_chunks_mut(rows * nx)
            .zip(values.par_chunks_mut((rows * nx * nf).max(1)))
            .zip(gsplit.into_par_iter())
            .enumerate()
            // One scratch band per rayon job, reused: fresh pages for every band cost a
            // fifth of a 1M-particle interpolation in page faults.
            .for_each_init(Vec::new, |acc: &mut Vec<A>, (b, ((cov, val), gr))| {
                let j_lo = b * rows;
                let j_hi = (j_lo + rows).min(nz) - 1;
                acc.clear();
                acc.resize((j_hi - j_lo + 1) * nx, A::zero());
                // Particles whose support can reach the band: whole cell rows, contiguous.
                let (zl, zh) = (g.z(j_lo) - self.support, g.z(j_hi) + self.support);
                let r_lo = ((zl - self.origin[1]) / self.support).floor().max(0.0) as usize;
                let r_hi = (((zh - self.origin[1]) / self.support).floor().max(0.0) as usize).min(self.nbz - 1);
                if zh < self.origin[1] || r_lo > self.nbz - 1 {
                    // No particle near this band.
                } else {
                    let (p0, p1) = (self.starts[r_lo * self.nbx] as usize, self.starts[(r_hi + 1) * self.nbx] as usize);
                    let band = Band { j_lo, j_hi, nx, x0, z0, dx, dz };
                    crate::with_kernel!(kernel, kern => {
                        if self.h.is_empty() {
                            self.scatter_range_dispatch::<NF, A, GRAD, false, _>(kern, &band, p0..p1, acc)
                        } else {
                            self.scatter_range_dispatch::<NF, A, GRAD, true, _>(kern, &band, p0..p1, acc)
                        }
                    });
                }
                let mut obuf = [0.0; NF];
                let mut gbuf = [[0.0; 2]; NF];
                for (k, a) in acc.iter().enumerate() {
                    cov[k] = a.done(nf, h, cmin, &mut obuf, &mut gbuf);
                    val[k * nf..k * nf + nf].copy_from_slice(&obuf[..nf]);
                    if GRAD {
                        gr[k * nf..k * nf + nf].copy_from_slice(&gbuf[..nf]);
                    }
                }
            });
        Sampled {
            nf,
            coverage,
            values,
            grads,
        }
    }

    fn eval(
        &self,
        n: usize,
        node: impl Fn(usize) -> Vec2 + Sync,
        use_tree: bool,
        chunk: usize,
    ) -> Sampled {
        dispatch!(self, eval_nf(n, &node, use_tree, chunk))
    }

    fn eval_nf<const NF: usize, A: Accum<NF>, const GRAD: bool>(
        &self,
        n: usize,
        node: &(impl Fn(usize) -> Vec2 + Sync),
        use_tree: bool,
        chunk: usize,
    ) -> Sampled {
        let nf = self.nf;
        let mut coverage = vec![0.0; n];
        let mut values = vec![0.0; n * nf];
        let mut grads = if GRAD {
            vec![[0.0; 2]; n * nf]
        } else {
            Vec::new()
        };
        let kernel = AnyKernel::new(self.set.kernel, self.set.h);
        let cmin = self.set.coverage_min;
        let h = self.set.h;
        let gchunk = if GRAD { chunk * nf } else { 0 };
        let mut gsplit: Vec<&mut [Vec2]> = if GRAD {
            grads.chunks_mut(gchunk.max(1)).collect()
        } else {
            Vec::new()
        };
        let nchunks = n.div_ceil(chunk.max(1));
        gsplit.resize_with(nchunks, || &mut []);
        coverage
            .par_chunks_mut(chunk.max(1))
            .zip(values.par_chunks_mut((chunk * nf).max(1)))
            .zip(gsplit.into_par_iter())
            .enumerate()
            .for_each(|(c, ((cov, val), gr))| {
                let k0 = c * chunk;
                let mut pad = [0.0; NF];
                for (kk, cv) in cov.iter_mut().enumerate() {
                    let q = node(k0 + kk);
                    let mut acc = A::zero();
                    crate::with_kernel!(kernel, kern => {
                        let mut visit = |j: usize| {
                            let r = [q[0] - self.x[j], q[1] - self.z[j]];
                            let d2 = r[0] * r[0] + r[1] * r[1];
                            let f = if nf == NF {
                                &self.vals[j * nf..j * nf + nf]
                            } else {
                                pad[..nf].copy_from_slice(&self.vals[j * nf..j * nf + nf]);
                                &pad[..]
                            };
                            if self.h.is_empty() {
                                if d2 < 4.0 * h * h {
                                    let d = d2.sqrt();
                                    let (w, dw) = if GRAD { kern.w_and_dwdr_over_r(d) } else { (kern.w(d), 0.0) };
                                    let v = self.vol[j];
                                    acc.push(r, v * w, v * dw, f);
                                }
                            } else {
                                let hj = self.h[j];
                                if d2 < 4.0 * hj * hj {
                                    let d = d2.sqrt();
                                    let kj = AnyKernel::new(self.set.kernel, hj);
                                    let (w, dw) = crate::with_kernel!(kj, kk => kk.w_and_dwdr_over_r(d));
                                    let v = self.vol[j];
                                    acc.push(r, v * w, v * dw, f);
                                }
                            }
                        };
                        if use_tree {
                            let tree = self.tree.as_ref().expect("tree built");
                            // The tree's radius is inclusive; the kernel is zero at 2h anyway.
                            tree.within(q, self.support, |j, _| visit(j));
                        } else {
                            self.candidates(q, |lo, hi| {
                                for j in lo..hi {
                                    visit(j);
                                }
                            });
                        }
                    });
                    let out = &mut val[kk * nf..kk * nf + nf];
                    let gout: &mut [Vec2] = if GRAD { &mut gr[kk * nf..kk * nf + nf] } else { &mut [] };
                    let mut obuf = [0.0; NF];
                    let mut gbuf = [[0.0; 2]; NF];
                    *cv = acc.done(nf, h, cmin, &mut obuf, &mut gbuf);
                    out.copy_from_slice(&obuf[..nf]);
                    if GRAD {
                        gout.copy_from_slice(&gbuf[..nf]);
                    }
                }
            });
        Sampled {
            nf,
            coverage,
            values,
            grads,
        }
    }

    /// [`Self::scatter_range`] compiled for AVX2 where the CPU has it (4 kernel values per
    /// instruction instead of 2; the same IEEE operations, so the same bits).
    fn scatter_range_dispatch<
        const NF: usize,
        A: Accum<NF>,
        const GRAD: bool,
        const PER_H: bool,
        K: Scaled,
    >(
        &self,
        kern: K,
        b: &Band,
        range: std::ops::Range<usize>,
        acc: &mut [A],
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 is available on this CPU (checked just above).
            unsafe { self.scatter_range_avx2::<NF, A, GRAD, PER_H, K>(kern, b, range, acc) };
            return;
        }
        self.scatter_range::<NF, A, GRAD, PER_H, K>(kern, b, range, acc)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn scatter_range_avx2<
        const NF: usize,
        A: Accum<NF>,
        const GRAD: bool,
        const PER_H: bool,
        K: Scaled,
    >(
        &self,
        kern: K,
        b: &Band,
        range: std::ops::Range<usize>,
        acc: &mut [A],
    ) {
        self.scatter_range::<NF, A, GRAD, PER_H, K>(kern, b, range, acc)
    }

    /// Scatter particles `range` onto the nodes of `band` their support covers.
    #[inline(always)]
    fn scatter_range<
        const NF: usize,
        A: Accum<NF>,
        const GRAD: bool,
        const PER_H: bool,
        K: Scaled,
    >(
        &self,
        kern: K,
        b: &Band,
        range: std::ops::Range<usize>,
        acc: &mut [A],
    ) {
        let nf = self.nf;
        let mut pad = [0.0; NF];
        let mut buf = NodeBuf {
            idx: [0; BUF],
            rx: [0.0; BUF],
            rz: [0.0; BUF],
        };
        for j in range {
            let (xj, zj, v) = (self.x[j], self.z[j], self.vol[j]);
            let kj = if PER_H { K::with_h(self.h[j]) } else { kern };
            let rad = kj.support_radius();
            let r2 = rad * rad;
            let f: &[Real] = if nf == NF {
                &self.vals[j * nf..j * nf + nf]
            } else {
                pad[..nf].copy_from_slice(&self.vals[j * nf..j * nf + nf]);
                &pad[..]
            };
            // Node rows and columns by index arithmetic (`ceil_i`/`floor_i` avoid libm calls);
            // the nodes of all rows are buffered so the kernel loop is long enough to vectorise.
            let mut m = 0;
            let ja = ceil_i((zj - rad - b.z0) / b.dz).max(b.j_lo as i64);
            let jb = floor_i((zj + rad - b.z0) / b.dz).min(b.j_hi as i64);
            for jj in ja..=jb {
                let rz = b.z0 + jj as Real * b.dz - zj;
                let rem = r2 - rz * rz;
                if rem <= 0.0 {
                    continue;
                }
                let half = rem.sqrt();
                let ia = ceil_i((xj - half - b.x0) / b.dx).max(0);
                let ib = floor_i((xj + half - b.x0) / b.dx).min(b.nx as i64 - 1);
                if ib < ia {
                    continue;
                }
                let row = (jj as usize - b.j_lo) * b.nx;
                let rx0 = b.x0 + ia as Real * b.dx - xj;
                for (k, i) in (ia as usize..=ib as usize).enumerate() {
                    if m == BUF {
                        flush::<NF, A, GRAD, K>(&kj, v, f, &buf, m, acc);
                        m = 0;
                    }
                    buf.idx[m] = row + i;
                    buf.rx[m] = rx0 + k as Real * b.dx;
                    buf.rz[m] = rz;
                    m += 1;
                }
            }
            flush::<NF, A, GRAD, K>(&kj, v, f, &buf, m, acc);
        }
    }

    /// Call `run(lo, hi)` for the particle ranges of the 3 × 3 cells around `q`.
    #[inline(always)]
    fn candidates(&self, q: Vec2, mut run: impl FnMut(usize, usize)) {
        let fx = (q[0] - self.origin[0]) / self.support;
        let fz = (q[1] - self.origin[1]) / self.support;
        if fx < -1.0 || fz < -1.0 || fx >= self.nbx as Real + 1.0 || fz >= self.nbz as Real + 1.0 {
            return;
        }
        let bx = fx.floor() as isize;
        let bz = fz.floor() as isize;
        let x0 = (bx - 1).max(0) as usize;
        let x1 = ((bx + 1).min(self.nbx as isize - 1)) as usize;
        for cz in (bz - 1).max(0)..=(bz + 1).min(self.nbz as isize - 1) {
            let row = cz as usize * self.nbx;
            // Cells of one row are contiguous in the sort: one range per row.
            let lo = self.starts[row + x0] as usize;
            let hi = self.starts[row + x1 + 1] as usize;
            run(lo, hi);
        }
    }
}
