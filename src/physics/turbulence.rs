//! Standard k-ε turbulence (Launder & Spalding 1974) in the SPH form of the paper's Eq. 2.
//!
//! Per fluid particle i, with V_j = m_j/ρ_j, g_ij = ∇ᵢWᵢⱼ and L_i the renormalisation matrix:
//! - velocity gradient ∂v_a/∂x_b = Σ_j V_j (v_j − v_i)_a (L_i g_ij)_b (exact for linear v);
//! - production P = 2 ν_T S′:S′ with S′ the deviatoric strain (standard; the weakly
//!   compressible dilatation produces nothing) or ν_T ω² (vorticity option);
//! - diffusion of φ ∈ {k, ε}: Σ_j V_j (2ν + (ν_Ti + ν_Tj)/σ_φ) (φ_i − φ_j) x_ij·L_i g_ij /
//!   (r² + 0.01h²), Morris' Laplacian, which reduces to ∇·((ν + ν_T/σ)∇φ) for smooth fields;
//! - Dk/Dt = P + D_k − ε, Dε/Dt = (ε/k)(C_ε1 P − C_ε2 ε) + D_ε, ν_T = C_μ k²/ε.
//!
//! Optional limiter (Larsen & Fuhrman 2018, J. Fluid Mech. 853, 419–460), off by default:
//! standard two-equation models are unconditionally unstable in nearly potential flow, where
//! k and ν_T grow exponentially under waves and damp them. In their k-ω form
//! ν_T = k/ω̃, ω̃ = max(ω, λ1 √(p0/β*), λ2 (β/(β*α)) (p0/p_Ω) ω), p0 = 2 S:S, p_Ω = 2 Ω:Ω;
//! here written with ω = ε/(C_μ k), β* = C_μ, and the k-ε model's counterpart of β/(β*α),
//! (C_ε2 − 1)/(C_ε1 − 1), which is what the ε equation becomes in ω. The λ1 term is the
//! stress limiter (Wilcox 2006); the λ2 term switches production off where p_Ω ≪ p0 and is
//! passive in sheared flow (p_Ω ≈ p0: the bound is λ2 × 2.09 ≈ 0.1 ω).
//!
//! The paper's printed Eq. 2 has (k_i + k_j) in the diffusion and + before the C_ε2 term;
//! both would make a uniform field diffuse and ε grow without bound, and neither is the
//! standard model it cites, so the standard signs are used (docs/notes.md).
use crate::real::{Mat2, Real};
use crate::scene::{Production, StrainScale, Turbulence};

/// The limiter's coefficients (see the module text).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimiterCoefficients {
    /// λ1 √(1/C_μ): ω̃ ≥ this × √p0.
    pub stress: Real,
    /// λ2 (C_ε2 − 1)/(C_ε1 − 1): ω̃ ≥ this × (p0/p_Ω) ω.
    pub potential: Real,
}

/// The model's constants, floors and options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KEpsilon {
    /// C_μ
    pub c_mu: Real,
    /// 1/σ_k
    pub inv_sigma_k: Real,
    /// 1/σ_ε
    pub inv_sigma_eps: Real,
    /// C_ε1
    pub c1: Real,
    /// C_ε2
    pub c2: Real,
    /// Floor of k.
    pub k_min: Real,
    /// Floor of ε.
    pub eps_min: Real,
    /// Initial k.
    pub k0: Real,
    /// Initial ε.
    pub eps0: Real,
    /// Production from ω² instead of 2 S:S.
    pub vorticity: bool,
    /// Production and limiter from the kernel-filtered velocity gradient.
    pub filtered: bool,
    /// Number of kernel averages the filter applies (1 unless `filter_width` widens it).
    pub filter_passes: u32,
    /// Molecular ν (m²/s).
    pub nu: Real,
    /// 0.01 h².
    pub eta2: Real,
    /// Larsen & Fuhrman's limiter, when on.
    pub limiter: Option<LimiterCoefficients>,
    /// The wall-distance bound on the length scale, when on: (C_μ^¾/κ, z0, least y).
    pub length_bound: Option<(Real, Real, Real)>,
}

impl KEpsilon {
    /// From the scene's table, molecular ν, h and the particle spacing Σ.
    pub fn new(t: &Turbulence, nu: Real, h: Real, spacing: Real) -> Self {
        Self {
            c_mu: t.c_mu,
            inv_sigma_k: 1.0 / t.sigma_k,
            inv_sigma_eps: 1.0 / t.sigma_eps,
            c1: t.c_eps1,
            c2: t.c_eps2,
            k_min: t.k_min,
            eps_min: t.eps_min,
            k0: t.k0,
            eps0: t.eps0,
            vorticity: t.production == Production::Vorticity,
            filtered: t.strain == StrainScale::Filtered,
            filter_passes: Self::filter_passes(t.filter_width, h),
            nu,
            eta2: 0.01 * h * h,
            limiter: t.limiter.map(|l| LimiterCoefficients {
                stress: l.lambda1 / t.c_mu.sqrt(),
                potential: l.lambda2 * (t.c_eps2 - 1.0) / (t.c_eps1 - 1.0),
            }),
            length_bound: t
                .length_bound
                .map(|b| (t.c_mu.powf(0.75) / b.kappa, b.z0, 0.5 * spacing)),
        }
    }

    /// Kernel averages that make a filter of `width` (m): the support 2h is one pass and
    /// n passes have √n times its standard deviation.
    pub fn filter_passes(width: Option<Real>, h: Real) -> u32 {
        width.map_or(1, |w| ((w / (2.0 * h)).powi(2).round() as u32).max(1))
    }

    /// ε raised, where needed, so that l = C_μ^¾ k^{3/2}/ε ≤ κ (y + z0) at wall distance `y`
    /// (unchanged without the bound). y is taken at least Σ/2, the first particle row's
    /// centre: a particle stands for a layer Σ thick and cannot resolve a smaller length.
    #[inline(always)]
    pub fn bounded_eps(&self, k: Real, eps: Real, y: Real) -> Real {
        match self.length_bound {
            Some((c, z0, y_min)) => eps.max(c * k * k.sqrt() / (y.max(y_min) + z0)),
            None => eps,
        }
    }

    /// ν_T = C_μ k²/ε (the standard model, and the limited one where no gradient is known).
    #[inline(always)]
    pub fn nu_t(&self, k: Real, eps: Real) -> Real {
        self.c_mu * k * k / eps
    }

    /// ν_T with the limiter, if on, from the invariants `[p0, p_Ω]` of [`Self::invariants`].
    #[inline(always)]
    pub fn eddy_viscosity(&self, k: Real, eps: Real, inv: [Real; 2]) -> Real {
        let Some(l) = self.limiter else {
            return self.nu_t(k, eps);
        };
        let [p0, p_om] = inv;
        let omega = eps / (self.c_mu * k);
        let mut w = omega.max(l.stress * p0.sqrt());
        // ω̃ ≥ c (p0/p_Ω) ω, written without dividing by p_Ω (zero in potential flow).
        if l.potential * p0 * omega > w * p_om {
            if p_om > 0.0 {
                w = l.potential * p0 * omega / p_om;
            } else {
                return 0.0;
            }
        }
        k / w
    }

    /// p0 = 2 S′:S′ and p_Ω = 2 Ω:Ω (= ω_y² in 2D) of the velocity gradient `g`
    /// (g[a][b] = ∂v_a/∂x_b), with S′ = S − ½ tr(S) I the deviatoric strain of the plane flow.
    /// A weakly compressible scheme has a small dilatation tr S that an incompressible flow
    /// has not; as an isotropic strain it does no work against the Reynolds stress of an
    /// eddy-viscosity model, so it is left out: 2 S′:S′ = (S_xx − S_zz)² + 4 S_xz².
    #[inline(always)]
    pub fn invariants(g: &Mat2) -> [Real; 2] {
        let sxz = 0.5 * (g[0][1] + g[1][0]);
        let d = g[0][0] - g[1][1];
        let w = g[0][1] - g[1][0];
        [d * d + 4.0 * sxz * sxz, w * w]
    }

    /// Production ν_T p0 (strain, standard) or ν_T p_Ω (vorticity option).
    #[inline(always)]
    pub fn production(&self, nu_t: Real, inv: [Real; 2]) -> Real {
        if self.vorticity {
            nu_t * inv[1]
        } else {
            nu_t * inv[0]
        }
    }

    /// Advance (k, ε) over `dt` with production `p` and diffusion rates `dk`, `de`. The sinks
    /// ε and C_ε2 ε²/k are taken linearly implicit (Patankar), so k and ε stay positive at any
    /// Δt; the floors then apply.
    #[inline(always)]
    pub fn advance(&self, k: Real, eps: Real, p: Real, dk: Real, de: Real, dt: Real) -> [Real; 2] {
        let tau_inv = eps / k;
        let k1 = (k + dt * (p + dk)) / (1.0 + dt * tau_inv);
        let e1 = (eps + dt * (self.c1 * tau_inv * p + de)) / (1.0 + dt * self.c2 * tau_inv);
        [k1.max(self.k_min), e1.max(self.eps_min)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Limiter, TurbulenceModel};

    fn model(limiter: Option<Limiter>) -> KEpsilon {
        let t = Turbulence {
            model: TurbulenceModel::KEpsilon,
            k0: 1e-6,
            eps0: 1e-6,
            k_min: 1e-300,
            eps_min: 1e-300,
            production: Production::Strain,
            strain: StrainScale::Particle,
            filter_width: None,
            c_mu: 0.09,
            sigma_k: 1.0,
            sigma_eps: 1.3,
            c_eps1: 1.44,
            c_eps2: 1.92,
            limiter,
            length_bound: None,
        };
        KEpsilon::new(&t, 1e-6, 0.03, 0.02)
    }

    const LF: Limiter = Limiter {
        lambda1: 0.875,
        lambda2: 0.05,
    };

    /// Homogeneous flow with a fixed velocity gradient: k, ε from (k0, ε0) over `t_end`.
    fn homogeneous(m: &KEpsilon, g: &Mat2, k0: Real, e0: Real, t_end: Real) -> [Real; 2] {
        let inv = KEpsilon::invariants(g);
        let dt = 1e-4;
        let (mut k, mut e) = (k0, e0);
        for _ in 0..(t_end / dt).round() as usize {
            let p = m.production(m.eddy_viscosity(k, e, inv), inv);
            [k, e] = m.advance(k, e, p, 0.0, 0.0, dt);
        }
        [k, e]
    }

    #[test]
    fn without_limiter_eddy_viscosity_is_c_mu_k2_over_eps() {
        let m = model(None);
        let inv = KEpsilon::invariants(&[[0.3, 2.0], [-1.0, -0.3]]);
        assert_eq!(m.eddy_viscosity(0.01, 0.002, inv), m.nu_t(0.01, 0.002));
    }

    /// Isotropic dilatation (∂u/∂x = ∂w/∂z = a, the weakly compressible part of a velocity
    /// gradient) produces no k; added to a simple shear it leaves the shear's production
    /// 2 ν_T S:S = ν_T γ² unchanged. Exact identities of the invariants: tolerance 1e-12.
    #[test]
    fn dilatation_produces_no_k() {
        let m = model(None);
        let a = 0.7;
        let [p0, p_om] = KEpsilon::invariants(&[[a, 0.0], [0.0, a]]);
        assert_eq!((p0, p_om), (0.0, 0.0));
        assert_eq!(m.production(0.01, [p0, p_om]), 0.0);
        let gamma = 2.0;
        let shear = KEpsilon::invariants(&[[0.0, gamma], [0.0, 0.0]]);
        let both = KEpsilon::invariants(&[[a, gamma], [0.0, a]]);
        assert!((shear[0] - gamma * gamma).abs() < 1e-12, "{shear:?}");
        assert!((both[0] - shear[0]).abs() < 1e-12 && (both[1] - shear[1]).abs() < 1e-12);
        // Plane strain keeps its full production 2 S:S = 4 e² (trace-free already).
        let e = 0.5;
        let strain = KEpsilon::invariants(&[[e, 0.0], [0.0, -e]]);
        assert!((strain[0] - 4.0 * e * e).abs() < 1e-12, "{strain:?}");
    }

    /// Homogeneous shear u = S z drives S k/ε to the fixed point of d(k/ε)/dt =
    /// (1 − C_ε1) P/ε + C_ε2 − 1, i.e. P/ε = (C_ε2 − 1)/(C_ε1 − 1) = 2.091 for either model.
    /// Standard: P/ε = C_μ (Sk/ε)² gives Sk/ε = 4.820. Limited: the stress bound is active
    /// there, P/ε = (√C_μ/λ1) Sk/ε gives Sk/ε = 6.098, and the λ2 bound (0.105 ω) is not.
    /// Tolerance 1e-3: the first-order Patankar step at S Δt = 1e-4 over S t = 150.
    #[test]
    fn homogeneous_shear_reaches_the_analytic_equilibrium() {
        let s = 1.0;
        let g = [[0.0, s], [0.0, 0.0]];
        let ratio: Real = (1.92 - 1.0) / (1.44 - 1.0);
        for (lim, expect) in [
            (None, (ratio / 0.09).sqrt()),
            (Some(LF), ratio * 0.875 / (0.09 as Real).sqrt()),
        ] {
            let m = model(lim);
            let [k, e] = homogeneous(&m, &g, 1e-3, 1e-3, 150.0);
            let got = s * k / e;
            assert!(
                (got / expect - 1.0).abs() < 1e-3,
                "limiter {lim:?}: S k/ε = {got}, analytic {expect}"
            );
        }
    }

    /// Pure strain (irrotational, p_Ω = 0): the standard model's k grows without bound (the
    /// instability Larsen & Fuhrman identify under waves); with the limiter ν_T = 0, so k
    /// decays as free homogeneous turbulence, k = k0 (1 + (C_ε2 − 1) ε0 t/k0)^(−1/(C_ε2 − 1)).
    /// Tolerance 1e-3 as above.
    #[test]
    fn irrotational_strain_produces_no_k_with_the_limiter() {
        let g = [[0.5, 0.0], [0.0, -0.5]];
        let (k0, e0, t) = (1e-3, 1e-3, 20.0);
        let [k_std, _] = homogeneous(&model(None), &g, k0, e0, t);
        // Free decay would leave k/k0 = 0.04 at t = 20.
        assert!(k_std > k0, "standard k-ε: k/k0 = {}", k_std / k0);
        let [k_lim, _] = homogeneous(&model(Some(LF)), &g, k0, e0, t);
        let n = 1.0 / (1.92 - 1.0);
        let exact = k0 * (1.0 + e0 * t / (n * k0)).powf(-n);
        assert!(
            (k_lim / exact - 1.0).abs() < 1e-3,
            "limited k = {k_lim}, free decay {exact}"
        );
    }
}
