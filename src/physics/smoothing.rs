//! Smoothing of the non-hydrostatic pressure (the paper's §3, after Sibilla's group):
//! p_i ← p_h,i + Σ_j V_j (p_j − p_h,j) W_ij / Σ_j V_j W_ij, self included (Shepard).
//!
//! Smoothing p − p_h instead of p keeps the hydrostatic gradient intact at the free
//! surface and near the bed, where a Shepard average of p itself would be biased.
use crate::real::{Real, Vec2};

/// Constants of the smoothing step.
#[derive(Debug, Clone, Copy)]
pub struct PressureSmoothing {
    /// Apply every this many steps.
    pub every: u32,
    /// ρ0 (kg/m³).
    pub rho0: Real,
    /// Gravity (m/s²).
    pub gravity: Vec2,
    /// z_ref (m): p_h = 0 there.
    pub reference_level: Real,
}

impl PressureSmoothing {
    /// Hydrostatic reference pressure at x: p_h = ρ0 g·(x − (0, z_ref)).
    #[inline(always)]
    pub fn hydrostatic(&self, x: Vec2) -> Real {
        self.rho0 * (self.gravity[0] * x[0] + self.gravity[1] * (x[1] - self.reference_level))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// p_h = ρ0 g·(x − (0, z_ref)): 0.3 m below the reference level under g = (0.5, −9.81)
    /// at x = 1 m, ρ0 (0.5 · 1 + 9.81 · 0.3) = 3443 Pa.
    #[test]
    fn hydrostatic_reference_pressure() {
        let ps = PressureSmoothing {
            every: 20,
            rho0: 1000.0,
            gravity: [0.5, -9.81],
            reference_level: 0.5,
        };
        assert!((ps.hydrostatic([1.0, 0.2]) - 3443.0).abs() < 1e-9);
        assert!((ps.hydrostatic([0.0, 0.5])).abs() < 1e-12);
    }
}
