//! Viscous terms, each a per-pair acceleration on particle i from neighbour j.
use crate::real::{dot, scale, Real, Vec2};

/// What a pair term sees of the pair (i, j).
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    /// x_i − x_j
    pub x_ij: Vec2,
    /// |x_ij|²
    pub r2: Real,
    /// v_i − v_j
    pub v_ij: Vec2,
    /// Plain ∇ᵢWᵢⱼ.
    pub grad: Vec2,
    /// Renormalised L_i ∇ᵢWᵢⱼ (equal to `grad` when renormalisation is off).
    pub grad_hat: Vec2,
    /// ρ_i
    pub rho_i: Real,
    /// ρ_j
    pub rho_j: Real,
    /// m_j
    pub m_j: Real,
    /// Eddy viscosity ν_T at i (0 without turbulence).
    pub nut_i: Real,
    /// Eddy viscosity ν_T at j.
    pub nut_j: Real,
}

/// A viscous term evaluated pair by pair inside the force pass.
pub trait ViscousTerm: Sync + Send {
    /// Acceleration on i from j.
    fn pair(&self, p: &Pair) -> Vec2;
}

/// Inviscid: contributes nothing and compiles to nothing.
#[derive(Debug, Clone, Copy)]
pub struct Inviscid;

impl ViscousTerm for Inviscid {
    #[inline(always)]
    fn pair(&self, _: &Pair) -> Vec2 {
        [0.0, 0.0]
    }
}

/// Laminar ν∇²v, Morris, Fox & Zhu (1997):
/// Σ_j m_j (μ_i + μ_j)/(ρ_i ρ_j) · x_ij·∇̂W_ij/(r² + 0.01h²) · v_ij, with μ = ρν.
/// The renormalised gradient is used, as the paper prescribes for the stress term.
#[derive(Debug, Clone, Copy)]
pub struct Laminar {
    /// Kinematic viscosity ν (m²/s).
    pub nu: Real,
    eta2: Real,
}

impl Laminar {
    /// ν and h.
    pub fn new(nu: Real, h: Real) -> Self {
        Self {
            nu,
            eta2: 0.01 * h * h,
        }
    }
}

impl ViscousTerm for Laminar {
    #[inline(always)]
    fn pair(&self, p: &Pair) -> Vec2 {
        let f = p.m_j * self.nu * (p.rho_i + p.rho_j) / (p.rho_i * p.rho_j)
            * dot(p.x_ij, p.grad_hat)
            / (p.r2 + self.eta2);
        scale(p.v_ij, f)
    }
}

/// Molecular plus eddy viscosity in the Morris form: μ = ρ(ν + ν_T) per particle,
/// Σ_j m_j (μ_i + μ_j)/(ρ_i ρ_j) · x_ij·∇̂W_ij/(r² + 0.01h²) · v_ij (the paper's stress term
/// of Eq. 1 with T = μ_T S, in the form Violeau & Issa (2007) use for eddy viscosity).
#[derive(Debug, Clone, Copy)]
pub struct Eddy {
    /// Molecular kinematic viscosity ν (m²/s).
    pub nu: Real,
    eta2: Real,
}

impl Eddy {
    /// ν and h.
    pub fn new(nu: Real, h: Real) -> Self {
        Self {
            nu,
            eta2: 0.01 * h * h,
        }
    }
}

impl ViscousTerm for Eddy {
    #[inline(always)]
    fn pair(&self, p: &Pair) -> Vec2 {
        let mu = p.rho_i * (self.nu + p.nut_i) + p.rho_j * (self.nu + p.nut_j);
        let f = p.m_j * mu / (p.rho_i * p.rho_j) * dot(p.x_ij, p.grad_hat) / (p.r2 + self.eta2);
        scale(p.v_ij, f)
    }
}

/// Monaghan (1992) artificial viscosity, for comparison with other codes:
/// Π_ij = −α c μ_ij / ρ̄_ij with μ_ij = h v_ij·x_ij/(r² + 0.01h²), approaching pairs only.
/// Acts like a kinematic viscosity α h c / 8 in 2D.
#[derive(Debug, Clone, Copy)]
pub struct Artificial {
    /// α
    pub alpha: Real,
    alpha_c_h: Real,
    eta2: Real,
    approaching_only: bool,
}

impl Artificial {
    /// α, c, h, and whether the term acts on approaching pairs only (Monaghan's form).
    pub fn new(alpha: Real, c: Real, h: Real, approaching_only: bool) -> Self {
        Self {
            alpha,
            alpha_c_h: alpha * c * h,
            eta2: 0.01 * h * h,
            approaching_only,
        }
    }
}

impl ViscousTerm for Artificial {
    #[inline(always)]
    fn pair(&self, p: &Pair) -> Vec2 {
        let vx = dot(p.v_ij, p.x_ij);
        if vx >= 0.0 && self.approaching_only {
            return [0.0, 0.0];
        }
        // −m_j Π_ij ∇W with Π = −α c h vx / ((r² + η²) ρ̄) → +m_j α c h vx/((r²+η²) ρ̄) ∇W.
        let pi = self.alpha_c_h * vx / ((p.r2 + self.eta2) * 0.5 * (p.rho_i + p.rho_j));
        scale(p.grad, p.m_j * pi)
    }
}

/// The viscous model a scene chose.
#[derive(Debug, Clone, Copy)]
pub enum ViscosityModel {
    /// No viscous term.
    None,
    /// See [`Laminar`].
    Laminar(Laminar),
    /// See [`Artificial`].
    Artificial(Artificial),
}

impl ViscosityModel {
    /// Kinematic viscosity for the viscous time-step limit (0 when not laminar).
    pub fn nu(&self) -> Real {
        match self {
            Self::Laminar(l) => l.nu,
            _ => 0.0,
        }
    }
}
