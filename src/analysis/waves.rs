//! Wave statistics of elevation records: zero-up-crossing heights and periods, and linear
//! shoaling (energy-flux conservation) to compare H(x) on a beach with.
use crate::boundary::wavemaker::wavenumber;
use crate::real::Real;

/// Mean statistics of the zero-up-crossing waves in a record.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaveStats {
    /// Whole waves counted.
    pub waves: usize,
    /// Mean height crest − trough (m).
    pub height: Real,
    /// Mean zero-up-crossing period (s).
    pub period: Real,
    /// Mean crest elevation above the record's mean level (m).
    pub crest: Real,
    /// Mean level of the record in the window (m).
    pub mean_level: Real,
}

/// Zero-up-crossing analysis of η(t) between `t0` and `t1` about the window's mean level;
/// crossings are placed by linear interpolation. A wave containing a NaN sample (a dry gauge)
/// is skipped. `None` when no whole wave is found.
pub fn zero_up_crossing(t: &[Real], eta: &[Real], t0: Real, t1: Real) -> Option<WaveStats> {
    let idx: Vec<usize> = (0..t.len().min(eta.len()))
        .filter(|&i| t[i] >= t0 && t[i] <= t1)
        .collect();
    let wet: Vec<Real> = idx
        .iter()
        .map(|&i| eta[i])
        .filter(|v| v.is_finite())
        .collect();
    if wet.len() < 4 {
        return None;
    }
    let mean = wet.iter().sum::<Real>() / wet.len() as Real;
    let mut ups: Vec<(Real, usize)> = Vec::new();
    for w in idx.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (ea, eb) = (eta[a] - mean, eta[b] - mean);
        if ea < 0.0 && eb >= 0.0 {
            let tc = t[a] + (t[b] - t[a]) * (-ea) / (eb - ea);
            ups.push((tc, b));
        }
    }
    let (mut n, mut hs, mut ts, mut cs) = (0, 0.0, 0.0, 0.0);
    for w in ups.windows(2) {
        let ((ta, ia), (tb, ib)) = (w[0], w[1]);
        let seg = &eta[ia..ib];
        if seg.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let hi = seg.iter().cloned().fold(Real::MIN, Real::max) - mean;
        let lo = seg.iter().cloned().fold(Real::MAX, Real::min) - mean;
        n += 1;
        hs += hi - lo;
        ts += tb - ta;
        cs += hi;
    }
    (n > 0).then(|| WaveStats {
        waves: n,
        height: hs / n as Real,
        period: ts / n as Real,
        crest: cs / n as Real,
        mean_level: mean,
    })
}

/// Group velocity of linear waves of period T at depth d (m/s).
pub fn group_velocity(period: Real, depth: Real, g: Real) -> Real {
    let k = wavenumber(period, depth, g);
    let omega = 2.0 * std::f64::consts::PI / period;
    let kd = k * depth;
    0.5 * omega / k * (1.0 + 2.0 * kd / (2.0 * kd).sinh())
}

/// Linear shoaling coefficient H/H_ref = √(C_g,ref / C_g) from depth `d_ref` to `d`
/// (energy flux conserved, no reflection, no dissipation).
pub fn shoaling(period: Real, d_ref: Real, d: Real, g: Real) -> Real {
    (group_velocity(period, d_ref, g) / group_velocity(period, d, g)).sqrt()
}

/// Amplitude of the `n`-th harmonic of the frequency 2π/`period` in η(t) over `t0 ≤ t < t1`:
/// the Fourier projection (2/N)|Σ η e^(−inωt)| over the finite samples, exact for a uniformly
/// sampled record spanning whole periods (the window's mean then projects to zero). `NaN` when
/// the window holds no finite sample.
pub fn harmonic_amplitude(
    t: &[Real],
    eta: &[Real],
    period: Real,
    n: u32,
    t0: Real,
    t1: Real,
) -> Real {
    harmonic(t, eta, period, n, t0, t1).map_or(Real::NAN, |a| a[0].hypot(a[1]))
}

/// Complex amplitude A of the `n`-th harmonic in η(t) = Re[A e^(inωt)] + …, over
/// `t0 ≤ t < t1` (the projection behind [`harmonic_amplitude`], with its phase); `None` when the
/// window holds no finite sample.
pub fn harmonic(
    t: &[Real],
    eta: &[Real],
    period: Real,
    n: u32,
    t0: Real,
    t1: Real,
) -> Option<[Real; 2]> {
    let w = 2.0 * std::f64::consts::PI * n as Real / period;
    let (mut c, mut s, mut cnt) = (0.0, 0.0, 0usize);
    for (&ti, &e) in t.iter().zip(eta) {
        if ti >= t0 && ti < t1 && e.is_finite() {
            c += e * (w * ti).cos();
            s += e * (w * ti).sin();
            cnt += 1;
        }
    }
    // η = A_r cos ωt − A_i sin ωt projects to (A_r, −A_i).
    (cnt > 0).then(|| [2.0 * c / cnt as Real, -2.0 * s / cnt as Real])
}

/// Incident and reflected wave at two gauges `dx` apart (the second shoreward, +x) from the
/// complex first-harmonic amplitudes `a1`, `a2` there and the wavenumber `k` between them:
/// the two-gauge method of Goda & Suzuki (1976, Proc. 15th Coastal Eng. Conf., 828–845).
/// With A_I e^(−ikx) travelling to +x and A_R e^(ikx) to −x, phases taken at the first gauge:
/// a1 = A_I + A_R, a2 = A_I e^(−ikΔ) + A_R e^(ikΔ), so
/// A_I = (a1 e^(ikΔ) − a2)/(2i sin kΔ) and A_R = (a2 − a1 e^(−ikΔ))/(2i sin kΔ).
/// Returns (|A_I|, |A_R|); `None` where kΔ is within 0.1π of 0 or π, where the method is
/// ill-conditioned (Goda & Suzuki's own limits).
pub fn incident_reflected(a1: [Real; 2], a2: [Real; 2], k: Real, dx: Real) -> Option<[Real; 2]> {
    let kd = k * dx;
    let frac = (kd / std::f64::consts::PI).fract();
    if !(0.1..=0.9).contains(&frac) {
        return None;
    }
    let (c, s) = (kd.cos(), kd.sin());
    let mul = |a: [Real; 2], b: [Real; 2]| [a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0]];
    let (ep, em) = ([c, s], [c, -s]);
    let (p, q) = (mul(a1, ep), mul(a1, em));
    let num_i = [p[0] - a2[0], p[1] - a2[1]];
    let num_r = [a2[0] - q[0], a2[1] - q[1]];
    let den = 2.0 * s;
    Some([
        num_i[0].hypot(num_i[1]) / den.abs(),
        num_r[0].hypot(num_r[1]) / den.abs(),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An incident wave plus a reflected one of 15 % (any phase) at two gauges: the method
    /// returns both amplitudes to the precision of the sampled projection (whole periods at
    /// T/100: exact to round-off), and refuses a spacing of half a wavelength.
    #[test]
    fn two_gauges_separate_incident_and_reflected_waves() {
        let (a, kr, per, k, dx) = (0.05, 0.15, 2.0, 1.3, 0.5);
        let w = 2.0 * std::f64::consts::PI / per;
        let t: Vec<Real> = (0..2000).map(|i| i as Real * 0.02).collect();
        for phase in [0.0, 1.0, 2.5] {
            let at = |x: Real| -> Vec<Real> {
                t.iter()
                    .map(|&t| a * (w * t - k * x).cos() + kr * a * (w * t + k * x + phase).cos())
                    .collect()
            };
            let (e1, e2) = (at(3.0), at(3.0 + dx));
            let a1 = harmonic(&t, &e1, per, 1, 0.0, 40.0).unwrap();
            let a2 = harmonic(&t, &e2, per, 1, 0.0, 40.0).unwrap();
            let [ai, ar] = incident_reflected(a1, a2, k, dx).unwrap();
            assert!((ai - a).abs() < 1e-9 * a, "{ai}");
            assert!((ar - kr * a).abs() < 1e-9 * a, "{ar}");
        }
        let half = std::f64::consts::PI / k;
        assert!(incident_reflected([1.0, 0.0], [1.0, 0.0], k, half).is_none());
    }

    #[test]
    fn sine_record_gives_its_height_and_period() {
        // η = a sin(2πt/T) + 0.3: H = 2a, T exact, crest a above the mean level 0.3.
        let (a, per) = (0.05, 2.0);
        let t: Vec<Real> = (0..4000).map(|i| i as Real * 0.01).collect();
        let eta: Vec<Real> = t
            .iter()
            .map(|&t| a * (2.0 * std::f64::consts::PI * t / per).sin() + 0.3)
            .collect();
        let s = zero_up_crossing(&t, &eta, 0.0, 40.0).unwrap();
        assert_eq!(s.waves, 19);
        // Sampling at T/200 puts the sampled extremes within a(1 − cos(π/200)) of the peaks.
        assert!(
            (s.height - 2.0 * a).abs() < 2.0 * a * 1.3e-4,
            "{}",
            s.height
        );
        assert!((s.period - per).abs() < 1e-9, "{}", s.period);
        assert!((s.mean_level - 0.3).abs() < 1e-3);
    }

    #[test]
    fn shoaling_is_one_at_the_reference_and_follows_greens_law_in_shallow_water() {
        assert!((shoaling(2.0, 0.8, 0.8, 9.81) - 1.0).abs() < 1e-12);
        // Shallow water: C_g → √(g d), so H ∝ d^(−1/4) (Green's law) between two shallow depths.
        let r = shoaling(60.0, 0.2, 0.05, 9.81);
        assert!((r / 4f64.powf(0.25) - 1.0).abs() < 2e-3, "{r}");
    }

    #[test]
    fn harmonic_amplitude_separates_the_harmonics() {
        // η = 0.3 + 0.05 cos ωt + 0.004 sin(2ωt + 1) + 0.001 cos 3ωt over 8 whole periods.
        let per: Real = 2.5;
        let w = 2.0 * std::f64::consts::PI / per;
        let t: Vec<Real> = (0..400).map(|i| i as Real * 0.05).collect();
        let eta: Vec<Real> = t
            .iter()
            .map(|&t| {
                0.3 + 0.05 * (w * t).cos()
                    + 0.004 * (2.0 * w * t + 1.0).sin()
                    + 0.001 * (3.0 * w * t).cos()
            })
            .collect();
        for (n, a) in [(1, 0.05), (2, 0.004), (3, 0.001), (4, 0.0)] {
            let got = harmonic_amplitude(&t, &eta, per, n, 0.0, 20.0);
            // Uniform samples over whole periods: orthogonal to round-off.
            assert!((got - a).abs() < 1e-12, "harmonic {n}: {got} vs {a}");
        }
        assert!(harmonic_amplitude(&t, &eta, per, 1, 30.0, 40.0).is_nan());
    }
}
