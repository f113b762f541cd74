//! Damping zones (sponge layers): inside a zone the fluid velocity relaxes to rest,
//! v ← v exp(−β s² Δt), with s the depth into the zone from 0 at its start to 1 at its end
//! (DualSPHysics' damping zones, Altomare et al. 2017). The quadratic ramp keeps the zone's
//! entrance from reflecting the waves it is there to absorb.
use crate::real::{dot, sub, Real, Vec2};

/// One zone: from `start` (s = 0) to `end` (s = 1) along their join, unbounded across it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingZone {
    start: Vec2,
    /// (end − start)/|end − start|².
    axis: Vec2,
    /// β (1/s) at s = 1.
    rate: Real,
}

impl DampingZone {
    /// Zone from `start` to `end` with relaxation rate `rate` (1/s) at its end.
    pub fn new(start: Vec2, end: Vec2, rate: Real) -> Self {
        let d = sub(end, start);
        let l2 = dot(d, d);
        Self {
            start,
            axis: [d[0] / l2, d[1] / l2],
            rate,
        }
    }

    /// Velocity factor at x over a step Δt (1 outside the zone).
    #[inline]
    pub fn factor(&self, x: Vec2, dt: Real) -> Real {
        let s = dot(sub(x, self.start), self.axis);
        if s <= 0.0 {
            1.0
        } else {
            let s = s.min(1.0);
            (-self.rate * s * s * dt).exp()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factor_ramps_from_one_to_the_full_rate() {
        let z = DampingZone::new([10.0, 0.0], [20.0, 0.0], 5.0);
        assert_eq!(z.factor([9.0, 0.3], 0.01), 1.0);
        assert!((z.factor([15.0, -0.5], 0.01) - (-5.0 * 0.25 * 0.01_f64).exp()).abs() < 1e-15);
        // Past the end the rate stays at β: over 1 s the velocity falls by e^−5.
        assert!((z.factor([25.0, 0.0], 1.0) - (-5.0_f64).exp()).abs() < 1e-15);
    }
}
