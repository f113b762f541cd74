//! The linear water-wave dispersion relation, ω² = g k tanh(k d): shared by the scene's
//! checks, the paddle, the initial fields and the wave statistics, so it depends on nothing
//! but the scalar type.
use crate::real::Real;
use std::f64::consts::PI;

/// Wavenumber k (rad/m) of a linear wave of period `period` (s) in depth `depth` (m) under
/// gravity `g`: the root of ω² = g k tanh(k d), by Newton's method from Fenton & McKee's
/// (1990) explicit approximation; converged to 1e-14 relative.
pub fn wavenumber(period: Real, depth: Real, g: Real) -> Real {
    let w = 2.0 * PI / period;
    let k0 = w * w / g;
    // Fenton & McKee (1990): k ≈ k0 / tanh((k0 d)^{3/4})^{2/3}.
    let mut k = k0 / (k0 * depth).powf(0.75).tanh().powf(2.0 / 3.0);
    for _ in 0..50 {
        let t = (k * depth).tanh();
        let f = g * k * t - w * w;
        let df = g * t + g * k * depth * (1.0 - t * t);
        let dk = f / df;
        k -= dk;
        if dk.abs() <= 1e-15 * k {
            break;
        }
    }
    k
}
