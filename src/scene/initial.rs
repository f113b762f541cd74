//! Analytic initial velocity fields (`fluid.initial`): the verification flows start from
//! their exact solution instead of from rest.
use crate::dispersion::wavenumber;
use crate::real::{Real, Vec2};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// An initial velocity (and dynamic pressure) field over the fluid blocks.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "field", rename_all = "kebab-case", deny_unknown_fields)]
pub enum InitialField {
    /// The 2D Taylor–Green vortex on a periodic square of side `length` starting at the origin:
    /// u = −U cos(2πx/L) sin(2πz/L), w = U sin(2πx/L) cos(2πz/L),
    /// p = −ρ U² (cos(4πx/L) + cos(4πz/L))/4 (PySPH `taylor_green.py`).
    TaylorGreen {
        /// Velocity scale U (m/s), > 0.
        u0: Real,
        /// Side L of the periodic square (m), > 0.
        length: Real,
    },
    /// A linear standing wave in a closed tank of length `length` starting at x = 0, mode
    /// `mode`, still depth `depth` above a bed at z = `bed`, taken a quarter period after the
    /// surface was η = A cos(kx): the surface is flat, the pressure hydrostatic and
    /// u = Aω cosh(k(z − bed))/sinh(kd) sin(kx), w = −Aω sinh(k(z − bed))/sinh(kd) cos(kx),
    /// k = mπ/ℓ, ω² = g k tanh(kd). Afterwards η(x, t) = −A cos(kx) sin(ωt).
    StandingWave {
        /// Amplitude A (m), > 0.
        amplitude: Real,
        /// Tank length ℓ (m), > 0.
        length: Real,
        /// Mode number m ≥ 1. Default 1.
        #[serde(default = "one")]
        mode: u32,
        /// Still-water depth d (m), > 0.
        depth: Real,
        /// Bed level (m). Default 0.
        #[serde(default)]
        bed: Real,
    },
}

fn one() -> u32 {
    1
}

impl InitialField {
    /// Velocity and dynamic pressure (over ρ0) at `x` under gravity of magnitude `g`.
    pub fn eval(&self, x: Vec2, g: Real) -> (Vec2, Real) {
        match *self {
            InitialField::TaylorGreen { u0, length } => {
                let (a, b) = (2.0 * PI * x[0] / length, 2.0 * PI * x[1] / length);
                (
                    [-u0 * a.cos() * b.sin(), u0 * a.sin() * b.cos()],
                    -u0 * u0 * ((2.0 * a).cos() + (2.0 * b).cos()) / 4.0,
                )
            }
            InitialField::StandingWave {
                amplitude,
                length,
                mode,
                depth,
                bed,
            } => {
                let (k, omega) = standing_wave_k_omega(length, mode, depth, g);
                let s = (k * depth).sinh();
                let zb = x[1] - bed;
                let c = amplitude * omega / s;
                (
                    [
                        c * (k * zb).cosh() * (k * x[0]).sin(),
                        -c * (k * zb).sinh() * (k * x[0]).cos(),
                    ],
                    0.0,
                )
            }
        }
    }

    /// Allowed-range problems as (field suffix, value, allowed).
    pub fn problems(&self) -> Vec<(String, String, String)> {
        let mut out = Vec::new();
        let mut pos = |name: &str, v: Real| {
            if !(v > 0.0 && v.is_finite()) {
                out.push((name.to_string(), v.to_string(), "> 0 (finite)".to_string()));
            }
        };
        match *self {
            InitialField::TaylorGreen { u0, length } => {
                pos("u0", u0);
                pos("length", length);
            }
            InitialField::StandingWave {
                amplitude,
                length,
                mode,
                depth,
                ..
            } => {
                pos("amplitude", amplitude);
                pos("length", length);
                pos("depth", depth);
                if mode == 0 {
                    out.push(("mode".into(), "0".into(), "≥ 1".into()));
                }
            }
        }
        out
    }
}

/// k = mπ/ℓ and ω = √(g k tanh kd) of a standing-wave mode (k is fixed by the tank).
pub fn standing_wave_k_omega(length: Real, mode: u32, depth: Real, g: Real) -> (Real, Real) {
    let k = mode as Real * PI / length;
    // The paddle's dispersion solver inverts the same relation (checked in debug builds).
    let omega = (g * k * (k * depth).tanh()).sqrt();
    debug_assert!((wavenumber(2.0 * PI / omega, depth, g) - k).abs() < 1e-6 * k);
    (k, omega)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_standing_wave_field_is_divergence_free_and_wall_tangent() {
        // Potential flow: ∂u/∂x + ∂w/∂z = 0; at the end walls (x = 0, ℓ) u = 0.
        let f = InitialField::StandingWave {
            amplitude: 0.01,
            length: 1.0,
            mode: 1,
            depth: 0.5,
            bed: 0.0,
        };
        let e = 1e-6;
        for &(x, z) in &[(0.3, 0.2), (0.7, 0.45), (0.1, 0.05)] {
            let dudx = (f.eval([x + e, z], 9.81).0[0] - f.eval([x - e, z], 9.81).0[0]) / (2.0 * e);
            let dwdz = (f.eval([x, z + e], 9.81).0[1] - f.eval([x, z - e], 9.81).0[1]) / (2.0 * e);
            assert!((dudx + dwdz).abs() < 1e-7, "div = {}", dudx + dwdz);
        }
        assert!(f.eval([0.0, 0.3], 9.81).0[0].abs() < 1e-15);
        assert!(f.eval([1.0, 0.3], 9.81).0[0].abs() < 1e-12);
    }
}
