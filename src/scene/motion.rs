//! Prescribed wall motion laws (the moving-wall hook the wave paddle builds on).
use super::Motion;
use crate::real::{add, scale, Real, Vec2};
use std::f64::consts::PI;

/// Displacement, velocity and acceleration of a rigid translation at time t.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Kinematics {
    /// X(t) (m).
    pub displacement: Vec2,
    /// dX/dt (m/s).
    pub velocity: Vec2,
    /// d²X/dt² (m/s²).
    pub acceleration: Vec2,
}

pub use super::PISTON_G;

/// Kinematics of `motion` at `t`; `None` is a fixed wall.
pub fn kinematics(motion: Option<&Motion>, t: Real) -> Kinematics {
    match motion {
        None => Kinematics::default(),
        Some(Motion::Piston {
            wave_height,
            period,
            depth,
            ramp_periods,
            direction,
            second_order,
        }) => {
            // The wall's stroke follows from the wave asked for; gravity is the standard 9.81
            // (validation requires the scene's gravity to match).
            let half =
                0.5 * super::wavemaker::piston_stroke(*wave_height, *period, *depth, PISTON_G);
            let ramp = ramp_periods * period;
            let first = kinematics(
                Some(&Motion::Sinusoid {
                    amplitude: scale(*direction, half),
                    period: *period,
                    phase: 0.0,
                    ramp,
                }),
                t,
            );
            if !second_order {
                return first;
            }
            // Madsen's X₂ sin(2ωt), under the same ramp.
            let x2 = super::wavemaker::madsen_second_order_amplitude(
                *wave_height,
                *period,
                *depth,
                PISTON_G,
            );
            let second = kinematics(
                Some(&Motion::Sinusoid {
                    amplitude: scale(*direction, x2),
                    period: 0.5 * period,
                    phase: 0.0,
                    ramp,
                }),
                t,
            );
            Kinematics {
                displacement: add(first.displacement, second.displacement),
                velocity: add(first.velocity, second.velocity),
                acceleration: add(first.acceleration, second.acceleration),
            }
        }
        Some(Motion::Sinusoid {
            amplitude,
            period,
            phase,
            ramp,
        }) => {
            let w = 2.0 * PI / period;
            let (s, c) = (w * t + phase).sin_cos();
            // Ramp r(t) = (1 − cos(πt/T_r))/2 and its derivatives; r ≡ 1 after the ramp.
            let (r, dr, ddr) = if *ramp > 0.0 && t < *ramp {
                let a = PI / ramp;
                let (rs, rc) = (a * t).sin_cos();
                (0.5 * (1.0 - rc), 0.5 * a * rs, 0.5 * a * a * rc)
            } else {
                (1.0, 0.0, 0.0)
            };
            // f = r sin, f' = r' sin + r w cos, f'' = r'' sin + 2 r' w cos − r w² sin.
            let f = r * s;
            let df = dr * s + r * w * c;
            let ddf = ddr * s + 2.0 * dr * w * c - r * w * w * s;
            Kinematics {
                displacement: scale(*amplitude, f),
                velocity: scale(*amplitude, df),
                acceleration: scale(*amplitude, ddf),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The piston law is the sinusoid of half Biesel's stroke, ramped over whole periods:
    /// after the ramp its amplitude is S/2 = 0.0493 m for the flume's H = 0.10 m, T = 2 s,
    /// d = 0.8 m, and it starts at rest.
    #[test]
    fn test_piston_law_moves_with_half_the_biesel_stroke() {
        let m = Motion::Piston {
            wave_height: 0.10,
            period: 2.0,
            depth: 0.8,
            ramp_periods: 3.0,
            direction: [1.0, 0.0],
            second_order: false,
        };
        let s = crate::scene::wavemaker::piston_stroke(0.10, 2.0, 0.8, PISTON_G);
        // Quarter period after the ramp (t = 6.5 s): the crest of the sine.
        let k = kinematics(Some(&m), 6.5);
        assert!((k.displacement[0] - 0.5 * s).abs() < 1e-15 && k.displacement[1] == 0.0);
        assert!(kinematics(Some(&m), 0.0).velocity == [0.0, 0.0]);
        assert!((0.5 * s - 0.04926).abs() < 5e-5, "S/2 = {}", 0.5 * s);
    }

    /// With `second_order` the paddle adds Madsen's X₂ sin(2ωt) to the first-order motion,
    /// under the same ramp; velocity and acceleration stay the derivatives of displacement.
    #[test]
    fn test_piston_second_order_adds_madsen_harmonic() {
        let mk = |second_order| Motion::Piston {
            wave_height: 0.10,
            period: 2.0,
            depth: 0.8,
            ramp_periods: 3.0,
            direction: [1.0, 0.0],
            second_order,
        };
        let x2 = crate::scene::wavemaker::madsen_second_order_amplitude(0.1, 2.0, 0.8, PISTON_G);
        for &t in &[1.0, 6.3, 7.1, 9.75] {
            let (a, b) = (
                kinematics(Some(&mk(false)), t),
                kinematics(Some(&mk(true)), t),
            );
            let r = if t < 6.0 {
                0.5 * (1.0 - (PI * t / 6.0).cos())
            } else {
                1.0
            };
            let want = x2 * r * (2.0 * PI * t).sin();
            assert!(
                (b.displacement[0] - a.displacement[0] - want).abs() < 1e-15,
                "t = {t}"
            );
            let e = 1e-5;
            let (bp, bm) = (
                kinematics(Some(&mk(true)), t + e),
                kinematics(Some(&mk(true)), t - e),
            );
            let v = (bp.displacement[0] - bm.displacement[0]) / (2.0 * e);
            assert!((v - b.velocity[0]).abs() < 1e-8, "t = {t}");
        }
    }

    #[test]
    fn test_sinusoid_derivatives_match_finite_differences() {
        let m = Motion::Sinusoid {
            amplitude: [0.05, 0.0],
            period: 2.0,
            phase: 0.3,
            ramp: 4.0,
        };
        for &t in &[0.1, 1.3, 3.9, 4.5, 7.0] {
            let e = 1e-5;
            let k = kinematics(Some(&m), t);
            let kp = kinematics(Some(&m), t + e);
            let km = kinematics(Some(&m), t - e);
            let v = (kp.displacement[0] - km.displacement[0]) / (2.0 * e);
            let a = (kp.velocity[0] - km.velocity[0]) / (2.0 * e);
            // Central differences are O(e²) accurate: 1e-8 relative to the velocity scale A·ω.
            assert!(
                (v - k.velocity[0]).abs() < 1e-8,
                "t = {t}: {v} vs {}",
                k.velocity[0]
            );
            assert!(
                (a - k.acceleration[0]).abs() < 1e-7,
                "t = {t}: {a} vs {}",
                k.acceleration[0]
            );
        }
        assert_eq!(kinematics(Some(&m), 0.0).displacement, [0.0, 0.0]);
    }
}
