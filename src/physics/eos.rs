//! Linear state equation p − p0 = c²(ρ − ρ0) (the paper's Eq. 1).
use crate::real::Real;

/// Linear (acoustic) equation of state.
#[derive(Debug, Clone, Copy)]
pub struct LinearEos {
    /// Reference density ρ0 (kg/m³).
    pub rho0: Real,
    /// Sound speed c (m/s).
    pub c: Real,
    /// Background pressure p0 (Pa).
    pub p0: Real,
    c2: Real,
    inv_c2: Real,
}

impl LinearEos {
    /// State equation with reference density, sound speed and background pressure.
    pub fn new(rho0: Real, c: Real, p0: Real) -> Self {
        Self {
            rho0,
            c,
            p0,
            c2: c * c,
            inv_c2: 1.0 / (c * c),
        }
    }
    /// p(ρ)
    #[inline(always)]
    pub fn pressure(&self, rho: Real) -> Real {
        self.p0 + self.c2 * (rho - self.rho0)
    }
    /// ρ(p)
    #[inline(always)]
    pub fn density(&self, p: Real) -> Real {
        self.rho0 + (p - self.p0) * self.inv_c2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's Eq. 1 by hand: p − p0 = c²(ρ − ρ0) at c = 30 m/s, 1 % over ρ0, with a
    /// background pressure so that neither term can vanish unseen; ρ(p) is its inverse.
    #[test]
    fn linear_state_equation_and_its_inverse() {
        let eos = LinearEos::new(1000.0, 30.0, 100.0);
        assert_eq!(eos.pressure(1000.0), 100.0);
        assert!((eos.pressure(1010.0) - (100.0 + 900.0 * 10.0)).abs() < 1e-9);
        assert!((eos.pressure(990.0) - (100.0 - 900.0 * 10.0)).abs() < 1e-9);
        assert!((eos.density(9100.0) - 1010.0).abs() < 1e-12);
        assert!((eos.density(eos.pressure(1003.7)) - 1003.7).abs() < 1e-9);
    }
}
