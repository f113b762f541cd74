//! Model skill against measurements: Willmott's index of agreement and companions.
//!
//! Willmott (1981), *Phys. Geogr.* 2, 184–194, as written in De Padova et al. (2018) Eq. 4:
//!
//! d = 1 − Σ (Pₖ − Oₖ)² / Σ (|Pₖ − Ō| + |Oₖ − Ō|)²
//!
//! with P modelled, O measured and Ō the **measured** mean (Willmott's definition; the paper's
//! wording "the average of the modelled and measured values" is read as the mean of the
//! measured series, the only form for which d = 1 means perfect agreement and d ∈ [0, 1]).
//! [`Variant::PooledMean`] uses the mean of both series instead, for comparison.
use crate::real::Real;

/// Which mean enters the denominator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Variant {
    /// Ō = mean of the measured values (Willmott 1981).
    #[default]
    MeasuredMean,
    /// Mean of modelled and measured values together.
    PooledMean,
}

/// Skill scores of one comparison.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Skill {
    /// Willmott index d.
    pub willmott: Real,
    /// Root-mean-square error.
    pub rmse: Real,
    /// Mean of model − measured.
    pub bias: Real,
    /// Pairs compared.
    pub n: usize,
}

/// Willmott's d of `model` against `measured` (equal lengths; NaN pairs skipped).
/// Returns NaN when fewer than one finite pair or the denominator is zero.
pub fn willmott(model: &[Real], measured: &[Real], variant: Variant) -> Real {
    skill(model, measured, variant).willmott
}

/// d, RMSE and bias together.
pub fn skill(model: &[Real], measured: &[Real], variant: Variant) -> Skill {
    assert_eq!(
        model.len(),
        measured.len(),
        "model and measured lengths differ"
    );
    let pairs: Vec<(Real, Real)> = model
        .iter()
        .zip(measured)
        .filter(|(p, o)| p.is_finite() && o.is_finite())
        .map(|(&p, &o)| (p, o))
        .collect();
    let n = pairs.len();
    if n == 0 {
        return Skill {
            willmott: Real::NAN,
            rmse: Real::NAN,
            bias: Real::NAN,
            n,
        };
    }
    let nf = n as Real;
    let obar = match variant {
        Variant::MeasuredMean => pairs.iter().map(|p| p.1).sum::<Real>() / nf,
        Variant::PooledMean => pairs.iter().map(|p| p.0 + p.1).sum::<Real>() / (2.0 * nf),
    };
    let num: Real = pairs.iter().map(|(p, o)| (p - o).powi(2)).sum();
    let den: Real = pairs
        .iter()
        .map(|(p, o)| ((p - obar).abs() + (o - obar).abs()).powi(2))
        .sum();
    Skill {
        willmott: if den > 0.0 {
            1.0 - num / den
        } else {
            Real::NAN
        },
        rmse: (num / nf).sqrt(),
        bias: pairs.iter().map(|(p, o)| p - o).sum::<Real>() / nf,
        n,
    }
}

/// Linear interpolation of (xs, ys) at `x` (NaN outside [xs₀, xsₙ]); xs ascending.
pub fn interp_at(xs: &[Real], ys: &[Real], x: Real) -> Real {
    if xs.is_empty() || x < xs[0] || x > xs[xs.len() - 1] {
        return Real::NAN;
    }
    let k = xs.partition_point(|&v| v <= x).clamp(1, xs.len() - 1);
    let (x0, x1) = (xs[k - 1], xs[k]);
    if x1 == x0 {
        return ys[k - 1];
    }
    ys[k - 1] + (ys[k] - ys[k - 1]) * (x - x0) / (x1 - x0)
}
