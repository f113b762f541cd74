//! The solver's pair loops. Each is a rayon gather over fluid chunks that writes only
//! particle i, monomorphised on the kernel and on the terms switched on.

use crate::boundary::Ghosts;
use crate::kernel::Kernel;
use crate::neighbours::{NeighbourList, CHUNK};
use crate::particles::FluidParticles;
use crate::physics::diffusion::DensityTerm;
use crate::physics::smoothing::PressureSmoothing;
use crate::physics::turbulence::KEpsilon;
use crate::physics::viscosity::{Pair, ViscousTerm};
use crate::real::{
    add, dot, inverse, mat_vec, min_sym_eigenvalue, scale, sub, Mat2, Real, Vec2, IDENTITY,
};
use rayon::prelude::*;

/// Fluid and ghost state side by side (fluid first), so that pair loops index one array.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    /// Number of fluid particles (ghosts follow).
    pub n_fluid: usize,
    /// Positions.
    pub pos: Vec<Vec2>,
    /// Velocity for continuity and XSPH.
    pub vel_cont: Vec<Vec2>,
    /// Velocity for the viscous term.
    pub vel_visc: Vec<Vec2>,
    /// Density.
    pub rho: Vec<Real>,
    /// Pressure.
    pub p: Vec<Real>,
    /// Mass.
    pub mass: Vec<Real>,
    /// Volume m/ρ.
    pub vol: Vec<Real>,
    /// p/ρ², the pressure term's per-particle factor (one division per particle, not per pair).
    pub p_r2: Vec<Real>,
    /// Renormalisation matrix L_i per fluid particle.
    pub corr: Vec<Mat2>,
    /// Dρ/Dt per fluid particle.
    pub drho: Vec<Real>,
    /// Dv/Dt per fluid particle (including gravity).
    pub acc: Vec<Vec2>,
    /// Transport (XSPH) velocity per fluid particle.
    pub vx: Vec<Vec2>,
    /// Particles that fell back to the plain gradient in the last correction pass.
    pub n_uncorrected: usize,
    /// k, ε and ν_T of fluid and ghosts (empty without turbulence).
    pub k: Vec<Real>,
    /// See `k`.
    pub eps: Vec<Real>,
    /// See `k`.
    pub nut: Vec<Real>,
    /// Production P_k per fluid particle (m²/s³).
    pub prod: Vec<Real>,
    /// Diffusion rate of k per fluid particle.
    pub diff_k: Vec<Real>,
    /// Diffusion rate of ε per fluid particle.
    pub diff_eps: Vec<Real>,
    /// Strain and rotation invariants [2 S′:S′, 2 Ω:Ω] per fluid particle (for the limiter).
    pub inv: Vec<[Real; 2]>,
    /// Velocity gradient per fluid particle (the turbulence pass's, before any filter).
    pub vgrad: Vec<Mat2>,
    /// Scratch for the filter of `vgrad` (its last average, with `strain = "filtered"`).
    pub vgrad_f: Vec<Mat2>,
    /// Friction velocity u_τ of the log law per fluid particle in a friction wall's first row,
    /// −1 elsewhere (empty without wall friction).
    pub u_tau: Vec<Real>,
}

impl Workspace {
    /// Copy fluid and ghost state into the combined arrays (k, ε, ν_T too, when on).
    pub fn assemble(&mut self, fluid: &FluidParticles, ghosts: &Ghosts) {
        let n = fluid.len();
        self.n_fluid = n;
        fn join<T: Copy>(dst: &mut Vec<T>, a: &[T], b: &[T]) {
            dst.clear();
            dst.extend_from_slice(a);
            dst.extend_from_slice(b);
        }
        join(&mut self.pos, &fluid.pos, &ghosts.pos);
        join(&mut self.vel_cont, &fluid.vel, &ghosts.vel_cont);
        join(&mut self.vel_visc, &fluid.vel, &ghosts.vel_visc);
        join(&mut self.rho, &fluid.rho, &ghosts.rho);
        join(&mut self.p, &fluid.p, &ghosts.p);
        join(&mut self.mass, &fluid.mass, &ghosts.mass);
        self.update_volumes();
        self.corr.resize(n, IDENTITY);
        self.drho.resize(n, 0.0);
        self.acc.resize(n, [0.0; 2]);
        self.vx.resize(n, [0.0; 2]);
        self.assemble_turbulence(fluid, ghosts);
    }

    /// k, ε (ghosts mirror their source: zero normal gradient at walls) and ν_T.
    fn assemble_turbulence(&mut self, fluid: &FluidParticles, ghosts: &Ghosts) {
        let Some(t) = &fluid.turb else { return };
        // Fluid values, then each ghost's copy of its source particle's.
        let mirror = |dst: &mut Vec<Real>, src: &[Real]| {
            dst.clear();
            dst.extend_from_slice(src);
            dst.extend(ghosts.source.iter().map(|&s| src[s as usize]));
        };
        mirror(&mut self.k, &t.k);
        mirror(&mut self.eps, &t.eps);
        mirror(&mut self.nut, &t.nut);
    }

    /// Refresh velocities only (after the kick; positions, ρ, p unchanged).
    pub fn assemble_velocities(&mut self, fluid: &FluidParticles, ghosts: &Ghosts) {
        let n = fluid.len();
        self.vel_cont[..n].copy_from_slice(&fluid.vel);
        self.vel_cont[n..].copy_from_slice(&ghosts.vel_cont);
        self.vel_visc[..n].copy_from_slice(&fluid.vel);
        self.vel_visc[n..].copy_from_slice(&ghosts.vel_visc);
    }

    /// Refresh ρ, p and volumes (after pressure smoothing).
    pub fn assemble_pressure(&mut self, fluid: &FluidParticles, ghosts: &Ghosts) {
        let n = fluid.len();
        self.rho[..n].copy_from_slice(&fluid.rho);
        self.rho[n..].copy_from_slice(&ghosts.rho);
        self.p[..n].copy_from_slice(&fluid.p);
        self.p[n..].copy_from_slice(&ghosts.p);
        self.update_volumes();
    }

    fn update_volumes(&mut self) {
        self.vol.clear();
        self.vol
            .extend(self.mass.iter().zip(&self.rho).map(|(m, r)| m / r));
        self.p_r2.clear();
        self.p_r2
            .extend(self.p.iter().zip(&self.rho).map(|(p, r)| p / (r * r)));
    }
}

/// Correction matrix, continuity rate and XSPH velocity (pass 1 of a stage, and pass 3
/// after the kick with `NEW_L = false`, reusing L).
///
/// - B_i = Σ_j V_j (x_j − x_i) ⊗ ∇ᵢWᵢⱼ, L_i = B_i⁻¹ (identity where the smallest eigenvalue
///   of B's symmetric part is below `min_eig`);
/// - Dρ_i/Dt = Σ_j m_j (v_i − v_j)·L_i∇ᵢWᵢⱼ, accumulated as the tensor
///   M = Σ_j m_j (v_i − v_j) ⊗ ∇ᵢWᵢⱼ and contracted with L once per particle (with the
///   plain gradient, L = I, when `renorm_continuity` is false);
/// - v^X_i = (1 − φ) v_i + φ Σ_j V_j v_j W_ij / Σ_j V_j W_ij (self included);
/// - plus the density-diffusion term `diff` (outside the renormalisation: it is a
///   Laplacian, and first-order consistency of its gradient is not what it needs).
#[allow(clippy::too_many_arguments)]
pub fn kinematics_pass<
    K: Kernel,
    D: DensityTerm,
    const RENORM: bool,
    const NEW_L: bool,
    const RATES: bool,
    const XSPH: bool,
>(
    kernel: &K,
    diff: &D,
    nbrs: &NeighbourList,
    ws: &mut Workspace,
    min_eig: Real,
    renorm_continuity: bool,
    phi: Real,
) {
    let w0 = kernel.w(0.0);
    let Workspace {
        pos,
        vel_cont,
        rho,
        mass,
        vol,
        corr,
        drho,
        vx,
        n_uncorrected,
        ..
    } = ws;
    let (pos, vel, rho, mass, vol) = (&pos[..], &vel_cont[..], &rho[..], &mass[..], &vol[..]);
    let uncorrected: usize = corr
        .par_chunks_mut(CHUNK)
        .zip(drho.par_chunks_mut(CHUNK))
        .zip(vx.par_chunks_mut(CHUNK))
        .zip(nbrs.chunks.par_iter())
        .map(|(((corr, drho), vx), ch)| {
            let mut fallback = 0;
            for a in 0..ch.len() {
                let i = ch.start + a;
                let (xi, vi) = (pos[i], vel[i]);
                let mut b = [[0.0; 2]; 2];
                let mut m = [[0.0; 2]; 2];
                let (mut sh, mut xs, mut dd) = (0.0, [0.0; 2], 0.0);
                for k in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
                    let j = ch.j[k] as usize;
                    let x_ij = sub(xi, pos[j]);
                    let g = scale(x_ij, ch.dwr[k]);
                    if RENORM && NEW_L {
                        b_term(&mut b, vol[j], x_ij, g);
                    }
                    if RATES {
                        let v_ij = sub(vi, vel[j]);
                        let mj = mass[j];
                        m[0][0] += mj * v_ij[0] * g[0];
                        m[0][1] += mj * v_ij[0] * g[1];
                        m[1][0] += mj * v_ij[1] * g[0];
                        m[1][1] += mj * v_ij[1] * g[1];
                        if XSPH {
                            let vw = vol[j] * ch.w[k];
                            sh += vw;
                            xs = add(xs, scale(vel[j], vw));
                        }
                        if D::ON {
                            dd += diff.pair(rho[i], rho[j], x_ij, ch.dwr[k], vol[j]);
                        }
                    }
                }
                if RENORM && NEW_L {
                    let corrected;
                    (corr[a], corrected) = correction(&b, min_eig);
                    fallback += usize::from(!corrected);
                }
                if RATES {
                    let l = if RENORM && renorm_continuity {
                        &corr[a]
                    } else {
                        &IDENTITY
                    };
                    drho[a] = l[0][0] * m[0][0]
                        + l[0][1] * m[0][1]
                        + l[1][0] * m[1][0]
                        + l[1][1] * m[1][1]
                        + dd;
                    vx[a] = if XSPH {
                        let vw = vol[i] * w0;
                        let avg = scale(add(xs, scale(vi, vw)), 1.0 / (sh + vw));
                        add(vi, scale(sub(avg, vi), phi))
                    } else {
                        vi
                    };
                }
            }
            fallback
        })
        .sum();
    if RENORM && NEW_L {
        *n_uncorrected = uncorrected;
    }
}

/// One pair's share of B_i = Σ_j V_j (x_j − x_i) ⊗ ∇ᵢWᵢⱼ (`g` = ∇ᵢWᵢⱼ, `v` = V_j).
#[inline(always)]
fn b_term(b: &mut Mat2, v: Real, x_ij: Vec2, g: Vec2) {
    b[0][0] -= v * x_ij[0] * g[0];
    b[0][1] -= v * x_ij[0] * g[1];
    b[1][0] -= v * x_ij[1] * g[0];
    b[1][1] -= v * x_ij[1] * g[1];
}

/// L = B⁻¹, or the identity (false) where B's smallest eigenvalue is below `min_eig`.
/// Only a well-conditioned B is inverted: a thin jet or a free-surface particle has one small
/// eigenvalue, and its inverse would amplify noise along it.
#[inline(always)]
fn correction(b: &Mat2, min_eig: Real) -> (Mat2, bool) {
    if min_sym_eigenvalue(b) >= min_eig {
        (inverse(b, 0.0).unwrap_or(IDENTITY), true)
    } else {
        (IDENTITY, false)
    }
}

/// With `NEW_L`, particle i's correction matrix L_i from its pairs (the first of the
/// force passes' two loops over them, while they are in cache), stored in `corr`; the
/// identity otherwise. Adds 1 to `fallback` where B was not inverted.
#[inline(always)]
fn force_correction<const NEW_L: bool>(
    ch: &crate::neighbours::NeighbourChunk,
    a: usize,
    pos: &[Vec2],
    vol: &[Real],
    min_eig: Real,
    corr: &mut Mat2,
    fallback: &mut usize,
) -> Mat2 {
    if !NEW_L {
        return IDENTITY;
    }
    let xi = pos[ch.start + a];
    let mut b = [[0.0; 2]; 2];
    for k in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
        let j = ch.j[k] as usize;
        let x_ij = sub(xi, pos[j]);
        b_term(&mut b, vol[j], x_ij, scale(x_ij, ch.dwr[k]));
    }
    let corrected;
    (*corr, corrected) = correction(&b, min_eig);
    *fallback += usize::from(!corrected);
    *corr
}

/// Momentum: Monaghan's symmetric pressure term with the plain gradient (momentum
/// conserving), the viscous term `visc`, and gravity (no k-ε: see [`force_turbulence_pass`]).
/// With `NEW_L`, each particle's correction matrix is formed first from the same pairs
/// (see [`kinematics_pass`] for its definition) and stored in `ws.corr`; with `RENORM` the
/// viscous term reads it.
pub fn force_pass<V: ViscousTerm, const RENORM: bool, const NEW_L: bool>(
    nbrs: &NeighbourList,
    ws: &mut Workspace,
    visc: &V,
    gravity: Vec2,
    min_eig: Real,
) {
    // The outputs out of the workspace while the pass reads the rest of it.
    let (mut acc, mut corr) = (std::mem::take(&mut ws.acc), std::mem::take(&mut ws.corr));
    let f = PairForce::of(ws, false);
    let fallback: usize = acc
        .par_chunks_mut(CHUNK)
        .zip(corr.par_chunks_mut(CHUNK))
        .zip(nbrs.chunks.par_iter())
        .map(|((acc, corr), ch)| {
            let mut fallback = 0;
            for (a, acc_a) in acc.iter_mut().enumerate() {
                let pi = f.particle::<NEW_L>(ch, a, min_eig, &mut corr[a], &mut fallback);
                let mut ai = [0.0; 2];
                for k in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
                    let j = ch.j[k] as usize;
                    let x_ij = sub(pi.x, f.pos[j]);
                    let g = scale(x_ij, ch.dwr[k]);
                    f.pair::<V, RENORM, false>(visc, &pi, j, x_ij, g, &mut ai);
                }
                *acc_a = add(ai, gravity);
            }
            fallback
        })
        .sum();
    (ws.acc, ws.corr) = (acc, corr);
    if NEW_L {
        ws.n_uncorrected = fallback;
    }
}

/// The fluid and ghost arrays a force pair reads.
struct PairForce<'a> {
    pos: &'a [Vec2],
    vol: &'a [Real],
    vel: &'a [Vec2],
    rho: &'a [Real],
    p_r2: &'a [Real],
    mass: &'a [Real],
    nut: &'a [Real],
}

/// Particle i's side of its pairs.
struct ForceParticle {
    x: Vec2,
    v: Vec2,
    rho: Real,
    p_r2: Real,
    l: Mat2,
    nut: Real,
}

impl<'a> PairForce<'a> {
    /// The arrays of `ws` a force pair reads (ν_T only with `turbulence`).
    fn of(ws: &'a Workspace, turbulence: bool) -> Self {
        Self {
            pos: &ws.pos,
            vol: &ws.vol,
            vel: &ws.vel_visc,
            rho: &ws.rho,
            p_r2: &ws.p_r2,
            mass: &ws.mass,
            nut: if turbulence { &ws.nut } else { &[] },
        }
    }

    /// Query particle `a` of chunk `ch`, with its correction matrix (formed here with `NEW_L`,
    /// see [`force_correction`]).
    #[inline(always)]
    fn particle<const NEW_L: bool>(
        &self,
        ch: &crate::neighbours::NeighbourChunk,
        a: usize,
        min_eig: Real,
        corr: &mut Mat2,
        fallback: &mut usize,
    ) -> ForceParticle {
        let l = force_correction::<NEW_L>(ch, a, self.pos, self.vol, min_eig, corr, fallback);
        let i = ch.start + a;
        let rho = self.rho[i];
        ForceParticle {
            x: self.pos[i],
            v: self.vel[i],
            rho,
            p_r2: self.p_r2[i],
            l,
            nut: self.nut.get(i).copied().unwrap_or(0.0),
        }
    }

    /// Adds pair j's pressure and viscous acceleration of particle i (∇ᵢWᵢⱼ = `g`) to `ai`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn pair<V: ViscousTerm, const RENORM: bool, const TURB: bool>(
        &self,
        visc: &V,
        pi: &ForceParticle,
        j: usize,
        x_ij: Vec2,
        g: Vec2,
        ai: &mut Vec2,
    ) {
        let (rho_j, mj) = (self.rho[j], self.mass[j]);
        let coef = mj * (pi.p_r2 + self.p_r2[j]);
        *ai = sub(*ai, scale(g, coef));
        let g_hat = if RENORM { mat_vec(&pi.l, g) } else { g };
        let dv = visc.pair(&Pair {
            x_ij,
            r2: dot(x_ij, x_ij),
            v_ij: sub(pi.v, self.vel[j]),
            grad: g,
            grad_hat: g_hat,
            rho_i: pi.rho,
            rho_j,
            m_j: mj,
            nut_i: if TURB { pi.nut } else { 0.0 },
            nut_j: if TURB { self.nut[j] } else { 0.0 },
        });
        *ai = add(*ai, dv);
    }
}

/// [`force_pass`] with the eddy viscosity, fused with the k-ε rates that read the same
/// pairs: the renormalised velocity gradient and the diffusion of k and ε (see
/// [`crate::physics::turbulence`]); then production, from the gradient itself or, with
/// `m.filtered`, from its kernel average over the fluid neighbours (`w0` = W(0), the self
/// weight) in further passes over the pairs (timed apart by the caller:
/// [`turbulence_production`]).
pub fn force_turbulence_pass<V: ViscousTerm, const RENORM: bool>(
    nbrs: &NeighbourList,
    ws: &mut Workspace,
    visc: &V,
    gravity: Vec2,
    min_eig: Real,
    m: &KEpsilon,
) {
    let n = ws.n_fluid;
    ws.prod.resize(n, 0.0);
    ws.diff_k.resize(n, 0.0);
    ws.diff_eps.resize(n, 0.0);
    ws.inv.resize(n, [0.0; 2]);
    ws.vgrad.resize(n, [[0.0; 2]; 2]);
    // The outputs out of the workspace while the pass reads the rest of it.
    use std::mem::take;
    let (mut acc, mut corr) = (take(&mut ws.acc), take(&mut ws.corr));
    let (mut prod, mut diff_k, mut diff_eps) = (
        take(&mut ws.prod),
        take(&mut ws.diff_k),
        take(&mut ws.diff_eps),
    );
    let (mut inv, mut vgrad) = (take(&mut ws.inv), take(&mut ws.vgrad));
    let f = PairForce::of(ws, true);
    let (k, eps) = (&ws.k[..], &ws.eps[..]);
    let fallback: usize = acc
        .par_chunks_mut(CHUNK)
        .zip(corr.par_chunks_mut(CHUNK))
        .zip(prod.par_chunks_mut(CHUNK))
        .zip(diff_k.par_chunks_mut(CHUNK))
        .zip(diff_eps.par_chunks_mut(CHUNK))
        .zip(inv.par_chunks_mut(CHUNK))
        .zip(vgrad.par_chunks_mut(CHUNK))
        .zip(nbrs.chunks.par_iter())
        .map(|(((((((acc, corr), prod), dk), de), inv), vg), ch)| {
            let mut fallback = 0;
            for a in 0..ch.len() {
                let i = ch.start + a;
                let pi = f.particle::<RENORM>(ch, a, min_eig, &mut corr[a], &mut fallback);
                let mut ai = [0.0; 2];
                let mut grad = [[0.0; 2]; 2];
                let (mut sk, mut se) = (0.0, 0.0);
                for q in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
                    let j = ch.j[q] as usize;
                    let x_ij = sub(pi.x, f.pos[j]);
                    let dwr = ch.dwr[q];
                    f.pair::<V, RENORM, true>(visc, &pi, j, x_ij, scale(x_ij, dwr), &mut ai);
                    let vj = f.vol[j];
                    let g = gradient_term(&mut grad, &pi.l, x_ij, dwr, vj, sub(f.vel[j], pi.v));
                    let fk = vj * dot(x_ij, g) / (dot(x_ij, x_ij) + m.eta2);
                    let nu2 = pi.nut + f.nut[j];
                    sk += fk * (2.0 * m.nu + nu2 * m.inv_sigma_k) * (k[i] - k[j]);
                    se += fk * (2.0 * m.nu + nu2 * m.inv_sigma_eps) * (eps[i] - eps[j]);
                }
                acc[a] = add(ai, gravity);
                // With the filter, production comes from the filtered gradient.
                if m.filtered {
                    vg[a] = grad;
                } else {
                    inv[a] = KEpsilon::invariants(&grad);
                    prod[a] = m.production(pi.nut, inv[a]);
                }
                dk[a] = sk;
                de[a] = se;
            }
            fallback
        })
        .sum();
    (ws.acc, ws.corr) = (acc, corr);
    (ws.prod, ws.diff_k, ws.diff_eps) = (prod, diff_k, diff_eps);
    (ws.inv, ws.vgrad) = (inv, vgrad);
    if RENORM {
        ws.n_uncorrected = fallback;
    }
}

/// With `m.filtered`, production and invariants from the velocity gradient of
/// [`force_turbulence_pass`] averaged `m.filter_passes` times over the fluid neighbours with
/// the kernel's weights (`w0` = W(0), the self weight); nothing otherwise.
pub fn turbulence_production(nbrs: &NeighbourList, ws: &mut Workspace, m: &KEpsilon, w0: Real) {
    if !m.filtered {
        return;
    }
    let n = ws.n_fluid;
    // All but the last average go through the scratch buffer; the last one gives P.
    ws.vgrad_f.resize(n, [[0.0; 2]; 2]);
    for _ in 1..m.filter_passes {
        kernel_average(nbrs, &ws.vol, &ws.vgrad, w0, n, &mut ws.vgrad_f);
        std::mem::swap(&mut ws.vgrad, &mut ws.vgrad_f);
    }
    kernel_average(nbrs, &ws.vol, &ws.vgrad, w0, n, &mut ws.vgrad_f);
    let nut = &ws.nut[..];
    ws.prod
        .par_iter_mut()
        .zip(ws.inv.par_iter_mut())
        .zip(ws.vgrad_f.par_iter())
        .enumerate()
        .for_each(|(i, ((prod, inv), g))| {
            *inv = KEpsilon::invariants(g);
            *prod = m.production(nut[i], *inv);
        });
}

/// One pair's share of the renormalised velocity gradient of particle i,
/// ∇v_i += V_j (v_j − v_i) ⊗ L_i ∇_i W_ij, with ∇_i W_ij = `dwr` x_ij; returns L_i ∇_i W_ij.
#[inline(always)]
fn gradient_term(grad: &mut Mat2, l: &Mat2, x_ij: Vec2, dwr: Real, vj: Real, dv: Vec2) -> Vec2 {
    let g = mat_vec(l, scale(x_ij, dwr));
    grad[0][0] += vj * dv[0] * g[0];
    grad[0][1] += vj * dv[0] * g[1];
    grad[1][0] += vj * dv[1] * g[0];
    grad[1][1] += vj * dv[1] * g[1];
    g
}

/// The renormalisation matrices L_i of [`kinematics_pass`] alone, into `ws.corr` (the
/// identity where B's smallest eigenvalue is below `min_eig`); returns how many fell back.
pub fn correction_matrices<K: Kernel>(
    kernel: &K,
    nbrs: &NeighbourList,
    ws: &mut Workspace,
    min_eig: Real,
) -> usize {
    let n = ws.n_fluid;
    ws.corr.resize(n, IDENTITY);
    ws.drho.resize(n, 0.0);
    ws.vx.resize(n, [0.0; 2]);
    kinematics_pass::<K, crate::physics::diffusion::NoDiffusion, true, true, false, false>(
        kernel,
        &crate::physics::diffusion::NoDiffusion,
        nbrs,
        ws,
        min_eig,
        false,
        0.0,
    );
    ws.n_uncorrected
}

/// The velocity gradient of [`force_turbulence_pass`] alone: `ws.vel_visc` differentiated over the
/// pairs of `nbrs` with the correction `ws.corr` (the identity gives the plain gradient),
/// at each of the first `ws.n_fluid` particles. The operator that the verification of the
/// kernels (K-3 … K-5) measures.
pub fn velocity_gradient(nbrs: &NeighbourList, ws: &Workspace) -> Vec<Mat2> {
    let mut out = vec![[[0.0; 2]; 2]; ws.n_fluid];
    let (pos, vel, vol, corr) = (&ws.pos, &ws.vel_visc, &ws.vol, &ws.corr);
    out.par_chunks_mut(CHUNK)
        .zip(nbrs.chunks.par_iter())
        .for_each(|(out, ch)| {
            for (a, grad) in out.iter_mut().enumerate().take(ch.len()) {
                let i = ch.start + a;
                for q in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
                    let j = ch.j[q] as usize;
                    let dv = sub(vel[j], vel[i]);
                    gradient_term(grad, &corr[i], sub(pos[i], pos[j]), ch.dwr[q], vol[j], dv);
                }
            }
        });
    out
}

/// One Shepard kernel average of the fluid particles' velocity gradients into `out`.
fn kernel_average(
    nbrs: &NeighbourList,
    vol: &[Real],
    vgrad: &[Mat2],
    w0: Real,
    n: usize,
    out: &mut [Mat2],
) {
    out.par_chunks_mut(CHUNK)
        .zip(nbrs.chunks.par_iter())
        .for_each(|(out, ch)| average_chunk(ch, vol, vgrad, w0, n, out));
}

fn average_chunk(
    ch: &crate::neighbours::NeighbourChunk,
    vol: &[Real],
    vgrad: &[Mat2],
    w0: Real,
    n: usize,
    out: &mut [Mat2],
) {
    for (a, o) in out.iter_mut().enumerate().take(ch.len()) {
        let i = ch.start + a;
        let wi = vol[i] * w0;
        let mut g = [
            [vgrad[i][0][0] * wi, vgrad[i][0][1] * wi],
            [vgrad[i][1][0] * wi, vgrad[i][1][1] * wi],
        ];
        let mut sum = wi;
        for q in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
            let j = ch.j[q] as usize;
            // Ghosts carry no gradient of their own: the filter is over fluid only.
            if j >= n {
                continue;
            }
            let wj = vol[j] * ch.w[q];
            for (r, row) in g.iter_mut().enumerate() {
                row[0] += wj * vgrad[j][r][0];
                row[1] += wj * vgrad[j][r][1];
            }
            sum += wj;
        }
        for row in g.iter_mut() {
            row[0] /= sum;
            row[1] /= sum;
        }
        *o = g;
    }
}

/// Shepard smoothing of p − p_h; writes the smoothed p and the matching ρ into `fluid`.
pub fn smoothing_pass<K: Kernel>(
    kernel: &K,
    nbrs: &NeighbourList,
    ws: &Workspace,
    ps: &PressureSmoothing,
    eos: &crate::physics::eos::LinearEos,
    fluid: &mut FluidParticles,
) {
    let w0 = kernel.w(0.0);
    let (pos, p, vol) = (&ws.pos[..], &ws.p[..], &ws.vol[..]);
    fluid
        .p
        .par_chunks_mut(CHUNK)
        .zip(fluid.rho.par_chunks_mut(CHUNK))
        .zip(nbrs.chunks.par_iter())
        .for_each(|((pf, rf), ch)| {
            for a in 0..ch.len() {
                let i = ch.start + a;
                let vw0 = vol[i] * w0;
                let mut num = vw0 * (p[i] - ps.hydrostatic(pos[i]));
                let mut den = vw0;
                for k in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
                    let j = ch.j[k] as usize;
                    let vw = vol[j] * ch.w[k];
                    num += vw * (p[j] - ps.hydrostatic(pos[j]));
                    den += vw;
                }
                pf[a] = ps.hydrostatic(pos[i]) + num / den;
                rf[a] = eos.density(pf[a]);
            }
        });
}

/// Particle shifting: per fluid particle, the concentration gradient
/// ∇C_i = Σ_j V_j (1 + R (W_ij/W(Σ))^n) ∇_iW_ij and the kernel sum Σ_j V_j W_ij (self
/// included), on the last stage's neighbour list (`physics::shifting`).
pub fn shifting_pass<K: Kernel>(
    kernel: &K,
    nbrs: &NeighbourList,
    ws: &Workspace,
    sh: &crate::physics::shifting::Shifting,
    grad: &mut Vec<Vec2>,
    sum: &mut Vec<Real>,
) {
    let n = ws.n_fluid;
    grad.resize(n, [0.0; 2]);
    sum.resize(n, 0.0);
    let w0 = kernel.w(0.0);
    let (pos, vol) = (&ws.pos[..], &ws.vol[..]);
    grad.par_chunks_mut(CHUNK)
        .zip(sum.par_chunks_mut(CHUNK))
        .zip(nbrs.chunks.par_iter())
        .for_each(|((g, s), ch)| {
            for a in 0..ch.len() {
                let i = ch.start + a;
                let (mut gx, mut gz, mut ks) = (0.0, 0.0, vol[i] * w0);
                for k in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
                    let j = ch.j[k] as usize;
                    let f = vol[j] * sh.factor(ch.w[k]) * ch.dwr[k];
                    gx += f * (pos[i][0] - pos[j][0]);
                    gz += f * (pos[i][1] - pos[j][1]);
                    ks += vol[j] * ch.w[k];
                }
                g[a] = [gx, gz];
                s[a] = ks;
            }
        });
}
