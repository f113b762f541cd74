//! Standard k-ε turbulence (Launder & Spalding 1974) in the SPH form of the paper's Eq. 2.
//!
//! Per fluid particle i, with V_j = m_j/ρ_j, g_ij = ∇ᵢWᵢⱼ and L_i the renormalisation matrix:
//! - velocity gradient ∂v_a/∂x_b = Σ_j V_j (v_j − v_i)_a (L_i g_ij)_b (exact for linear v);
//! - production P = 2 ν_T S:S (strain, standard) or ν_T ω² (vorticity option);
//! - diffusion of φ ∈ {k, ε}: Σ_j V_j (2ν + (ν_Ti + ν_Tj)/σ_φ) (φ_i − φ_j) x_ij·L_i g_ij /
//!   (r² + 0.01h²), Morris' Laplacian, which reduces to ∇·((ν + ν_T/σ)∇φ) for smooth fields;
//! - Dk/Dt = P + D_k − ε, Dε/Dt = (ε/k)(C_ε1 P − C_ε2 ε) + D_ε, ν_T = C_μ k²/ε.
//!
//! The paper's printed Eq. 2 has (k_i + k_j) in the diffusion and + before the C_ε2 term;
//! both would make a uniform field diffuse and ε grow without bound, and neither is the
//! standard model it cites, so the standard signs are used (docs/notes.md).
use crate::real::{Mat2, Real};
use crate::scene::{Production, Turbulence};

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
    /// Molecular ν (m²/s).
    pub nu: Real,
    /// 0.01 h².
    pub eta2: Real,
}

impl KEpsilon {
    /// From the scene's table, molecular ν and h.
    pub fn new(t: &Turbulence, nu: Real, h: Real) -> Self {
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
            nu,
            eta2: 0.01 * h * h,
        }
    }

    /// ν_T = C_μ k²/ε.
    #[inline(always)]
    pub fn nu_t(&self, k: Real, eps: Real) -> Real {
        self.c_mu * k * k / eps
    }

    /// Production from the velocity gradient `g` (g[a][b] = ∂v_a/∂x_b).
    #[inline(always)]
    pub fn production(&self, nu_t: Real, g: &Mat2) -> Real {
        if self.vorticity {
            let w = g[0][1] - g[1][0];
            nu_t * w * w
        } else {
            let sxz = 0.5 * (g[0][1] + g[1][0]);
            nu_t * 2.0 * (g[0][0] * g[0][0] + g[1][1] * g[1][1] + 2.0 * sxz * sxz)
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
