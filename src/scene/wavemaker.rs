//! Piston wavemaker theory: Biesel's first-order transfer function between paddle stroke and
//! wave height over the linear dispersion relation of [`crate::dispersion`] (Biesel & Suquet 1951; Dean & Dalrymple,
//! *Water Wave Mechanics for Engineers and Scientists*, §6.2).
//!
//! With T = 2 s and d = 0.80 m linear theory gives L = 4.85 m (De Padova et al. 2018 quote
//! 5.10 m, which is not the linear value; sphflume uses the dispersion relation).
use crate::real::Real;

pub use crate::dispersion::wavenumber;

/// Wave height per unit piston stroke, H/S = 2 (cosh 2kd − 1) / (sinh 2kd + 2kd) (Biesel):
/// kd in shallow water, 2 in deep water.
pub fn piston_height_per_stroke(kd: Real) -> Real {
    let a = 2.0 * kd;
    2.0 * (a.cosh() - 1.0) / (a.sinh() + a)
}

/// Stroke S (m, peak to peak) that makes a first-order wave of height `height` (m) with a
/// piston at period `period` (s) in depth `depth` (m).
pub fn piston_stroke(height: Real, period: Real, depth: Real, g: Real) -> Real {
    let kd = wavenumber(period, depth, g) * depth;
    height / piston_height_per_stroke(kd)
}

/// Amplitude X₂ (m) of the second-harmonic paddle motion X₂ sin(2ωt) that, added to the
/// first-order (S/2) sin(ωt), cancels the spurious free second harmonic a piston otherwise
/// radiates (Madsen 1971, in the form used for DualSPHysics' second-order piston by Altomare
/// et al. 2017): X₂ = H²/(32 d) · (3 cosh kd / sinh³ kd − 2/m₁), with m₁ = H/S Biesel's
/// first-order transfer function.
pub fn madsen_second_order_amplitude(height: Real, period: Real, depth: Real, g: Real) -> Real {
    let kd = wavenumber(period, depth, g) * depth;
    let m1 = piston_height_per_stroke(kd);
    height * height / (32.0 * depth) * (3.0 * kd.cosh() / kd.sinh().powi(3) - 2.0 / m1)
}

/// Amplitude (m) of the second harmonic bound to a Stokes wave of height `height` (second-order
/// Stokes theory, Dean & Dalrymple §11.2): a₂ = (k a²/4) cosh kd (2 + cosh 2kd)/sinh³ kd with
/// a = H/2; it travels with the first harmonic, at k₂ = 2k.
pub fn stokes_bound_second_harmonic(height: Real, period: Real, depth: Real, g: Real) -> Real {
    let k = wavenumber(period, depth, g);
    let (kd, a) = (k * depth, 0.5 * height);
    0.25 * k * a * a * kd.cosh() * (2.0 + (2.0 * kd).cosh()) / kd.sinh().powi(3)
}

/// Amplitude (m) of the free second harmonic a first-order piston radiates with the wave of
/// height `height`: the wave Madsen's X₂ sin(2ωt) cancels, i.e. |X₂| times Biesel's H/S at the
/// free wavenumber of 2ω (the paddle's own second-harmonic stroke is 2|X₂|). It travels at
/// the free k₂ (dispersion relation at T/2), so against the bound harmonic it beats with
/// period 2π/(k₂ − 2k) along the flume.
pub fn free_second_harmonic(height: Real, period: Real, depth: Real, g: Real) -> Real {
    let k2d = wavenumber(0.5 * period, depth, g) * depth;
    madsen_second_order_amplitude(height, period, depth, g).abs() * piston_height_per_stroke(k2d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// m₁ = H/S equals 2 sinh²kd / (sinh kd cosh kd + kd), the form Madsen's formula is
    /// usually written with; in shallow water X₂ → 3H²/(32 k³ d⁴) (the 3 cosh/sinh³ term
    /// dominates); the flume's wave (H = 0.1 m, T = 2 s, d = 0.8 m) needs X₂ = 0.224 mm,
    /// 0.46 % of the first-order amplitude S/2 = 49.3 mm (hand computation of the formula).
    #[test]
    fn madsen_second_order_amplitude_values() {
        for kd in [0.1_f64, 1.037, 3.0] {
            let m1 = 2.0 * kd.sinh().powi(2) / (kd.sinh() * kd.cosh() + kd);
            assert!((piston_height_per_stroke(kd) - m1).abs() < 1e-12 * m1);
        }
        let (h, t, d, g) = (0.01, 20.0, 0.5, 9.81);
        let k = wavenumber(t, d, g);
        let shallow = 3.0 * h * h / (32.0 * k.powi(3) * d.powi(4));
        let x2 = madsen_second_order_amplitude(h, t, d, g);
        assert!((x2 / shallow - 1.0).abs() < 0.01, "{x2} vs {shallow}");
        let x2 = madsen_second_order_amplitude(0.10, 2.0, 0.8, g);
        assert!((x2 - 2.243e-4).abs() < 0.005e-4, "X2 = {x2}");
    }

    /// The root satisfies the dispersion relation to round-off, and the flume's wave
    /// (T = 2 s, d = 0.8 m) has L = 4.85 m (kd = 1.037).
    #[test]
    fn dispersion_relation_root_and_the_flume_wavelength() {
        let g = 9.81;
        for (t, d) in [(2.0, 0.8), (0.5, 10.0), (20.0, 0.5), (1.0, 1.0)] {
            let k = wavenumber(t, d, g);
            let w = 2.0 * PI / t;
            assert!(
                (g * k * (k * d).tanh() - w * w).abs() < 1e-12 * w * w,
                "T {t}, d {d}"
            );
        }
        let l = 2.0 * PI / wavenumber(2.0, 0.8, g);
        assert!((l - 4.85).abs() < 0.005, "L = {l}");
        // Deep water (kd ≫ 1): L → gT²/2π; shallow (kd ≪ 1): L → T√(gd) (to O((kd)²)).
        let l0 = g * 0.25 / (2.0 * PI);
        assert!((2.0 * PI / wavenumber(0.5, 10.0, g) - l0).abs() < 1e-9 * l0);
        let ls = 20.0 * (g * 0.05).sqrt();
        assert!((2.0 * PI / wavenumber(20.0, 0.05, g) / ls - 1.0).abs() < 1e-3);
    }

    /// Biesel's H/S: kd for kd → 0, 2 for kd → ∞, and the flume's value.
    #[test]
    fn biesel_transfer_function_limits() {
        for kd in [1e-3, 1e-2] {
            assert!(
                (piston_height_per_stroke(kd) / kd - 1.0).abs() < kd,
                "kd = {kd}"
            );
        }
        assert!((piston_height_per_stroke(20.0) - 2.0).abs() < 1e-12);
        let kd = wavenumber(2.0, 0.8, 9.81) * 0.8;
        let s = piston_stroke(0.10, 2.0, 0.8, 9.81);
        println!(
            "kd = {kd:.4}, H/S = {:.4}, stroke S = {s:.4} m",
            piston_height_per_stroke(kd)
        );
        assert!((s * piston_height_per_stroke(kd) - 0.10).abs() < 1e-15);
    }

    /// Deep water: the bound harmonic tends to Stokes' k a²/2; shallow water: it grows as
    /// 3 k a²/(4 (kd)³). The flume probe of `verification/piston_second_order` (H = 0.06 m,
    /// T = 2.5 s, d = 0.5 m): bound 4.73 mm, free 3.18 mm (hand computation of the formulas).
    #[test]
    fn second_harmonic_amplitudes_limits_and_values() {
        let g = 9.81;
        let (h, t): (Real, Real) = (0.01, 0.8);
        let k = wavenumber(t, 10.0, g);
        let deep = k * (0.5 * h).powi(2) / 2.0;
        let a2 = stokes_bound_second_harmonic(h, t, 10.0, g);
        assert!((a2 / deep - 1.0).abs() < 1e-9, "{a2} vs {deep}");
        let (t, d) = (20.0, 0.5);
        let kd = wavenumber(t, d, g) * d;
        let shallow = 0.75 * wavenumber(t, d, g) * (0.5 * h).powi(2) / kd.powi(3);
        let a2 = stokes_bound_second_harmonic(h, t, d, g);
        assert!((a2 / shallow - 1.0).abs() < 0.01, "{a2} vs {shallow}");
        let bound = stokes_bound_second_harmonic(0.06, 2.5, 0.5, g);
        let free = free_second_harmonic(0.06, 2.5, 0.5, g);
        assert!((bound - 4.73e-3).abs() < 0.01e-3, "bound {bound}");
        assert!((free - 3.18e-3).abs() < 0.01e-3, "free {free}");
    }
}
