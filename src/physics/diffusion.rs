//! Density diffusion (δ-SPH; Molteni & Colagrossi 2009, with the hydrostatic correction of
//! Fourtakas et al. 2019 that DualSPHysics calls "DDT2"):
//!
//! Dρ_i/Dt += δ h c0 Σ_j ψ_ij (x_ji·∇ᵢWᵢⱼ)/|x_ij|² V_j,
//! ψ_ij = 2 [(ρ_j − ρ_i) − (ρ_j^H − ρ_i^H)],  ρ_j^H − ρ_i^H = ρ0 g·(x_j − x_i)/c0².
//!
//! Without the hydrostatic part the term diffuses the hydrostatic density gradient itself
//! and the fluid slowly creeps; with it, only the acoustic noise is diffused. Not in the
//! paper's scheme (which smooths the non-hydrostatic pressure instead); the wall-pressure
//! references DB-4/DB-5 were computed with it.
use crate::real::{dot, Real, Vec2};

/// A density-diffusion term of the continuity equation: zero-sized when off.
pub trait DensityTerm: Sync + Send {
    /// Compiled in at all?
    const ON: bool;
    /// Contribution of neighbour j to Dρ_i/Dt; `dwr` = (dW/dr)/r, `x_ij` = x_i − x_j.
    fn pair(&self, rho_i: Real, rho_j: Real, x_ij: Vec2, dwr: Real, vol_j: Real) -> Real;
}

/// No diffusion (the paper's scheme).
#[derive(Debug, Clone, Copy)]
pub struct NoDiffusion;

impl DensityTerm for NoDiffusion {
    const ON: bool = false;
    #[inline(always)]
    fn pair(&self, _: Real, _: Real, _: Vec2, _: Real, _: Real) -> Real {
        0.0
    }
}

/// δ-SPH with the hydrostatic correction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeltaSph {
    /// 2 δ h c0 (m²/s).
    coefficient: Real,
    /// ρ0 g / c0² (kg/m⁴ per axis): the hydrostatic density gradient.
    hydro: Vec2,
}

impl DeltaSph {
    /// δ (0.1 in Molteni & Colagrossi and in DualSPHysics), h, c0, ρ0 and g.
    pub fn new(delta: Real, h: Real, c0: Real, rho0: Real, gravity: Vec2) -> Self {
        let s = rho0 / (c0 * c0);
        Self {
            coefficient: 2.0 * delta * h * c0,
            hydro: [s * gravity[0], s * gravity[1]],
        }
    }
}

impl DensityTerm for DeltaSph {
    const ON: bool = true;
    #[inline(always)]
    fn pair(&self, rho_i: Real, rho_j: Real, x_ij: Vec2, dwr: Real, vol_j: Real) -> Real {
        // ρ_j^H − ρ_i^H = ρ0 g·x_ji / c0² = −hydro·x_ij; x_ji·∇W/|x|² = −dW/dr / r.
        let psi = (rho_j - rho_i) + dot(self.hydro, x_ij);
        -self.coefficient * psi * dwr * vol_j
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hydrostatic density field, ρ_j − ρ_i = ρ0 g·x_ji/c0², gives no diffusion: the correction's
    /// whole point (exact: the pair term is linear in ρ_j − ρ_i).
    #[test]
    fn hydrostatic_density_is_not_diffused() {
        let (rho0, c0, g) = (1000.0, 30.0, [0.0, -9.81]);
        let d = DeltaSph::new(0.1, 0.03, c0, rho0, g);
        // z_i = 0.5, z_j = 0.45: ρ_j − ρ_i = ρ0 |g| 0.05 / c0².
        let x_ij = [0.01, 0.05];
        let rho_i = 1000.0;
        let rho_j = rho_i + rho0 * 9.81 * 0.05 / (c0 * c0);
        let r = d.pair(rho_i, rho_j, x_ij, -50.0, 1e-4);
        assert!(r.abs() < 1e-12, "{r}");
        // A denser neighbour at the same height raises ρ_i (diffusion, not anti-diffusion).
        assert!(d.pair(rho_i, rho_i + 1.0, [0.02, 0.0], -50.0, 1e-4) > 0.0);
    }
}
