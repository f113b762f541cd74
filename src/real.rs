//! Scalar and 2-vector types, plus the handful of vector operations the solver needs.
//!
//! Vectors are plain `[Real; 2]` so that particle arrays stay structure-of-arrays with
//! one packed small vector per quantity (the DualSPHysics `Pos`/`Velrho` layout).

/// Floating-point type of every physical quantity.
pub type Real = f64;
/// A 2D vector (x, z): x horizontal, z vertical (up).
pub type Vec2 = [Real; 2];
/// A 2×2 matrix, row-major: `m[row][col]`.
pub type Mat2 = [[Real; 2]; 2];

/// The larger of a and b, NaN if either is (`f64::max` drops a NaN, so a fold with it
/// reads a NaN series as its other values).
#[inline(always)]
pub fn max_or_nan(a: Real, b: Real) -> Real {
    if a.is_nan() || b.is_nan() {
        Real::NAN
    } else {
        a.max(b)
    }
}
/// The smaller of a and b, NaN if either is.
#[inline(always)]
pub fn min_or_nan(a: Real, b: Real) -> Real {
    -max_or_nan(-a, -b)
}

/// a + b
#[inline(always)]
pub fn add(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] + b[0], a[1] + b[1]]
}
/// a − b
#[inline(always)]
pub fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}
/// s·a
#[inline(always)]
pub fn scale(a: Vec2, s: Real) -> Vec2 {
    [a[0] * s, a[1] * s]
}
/// a·b
#[inline(always)]
pub fn dot(a: Vec2, b: Vec2) -> Real {
    a[0] * b[0] + a[1] * b[1]
}
/// z-component of a × b.
#[inline(always)]
pub fn cross(a: Vec2, b: Vec2) -> Real {
    a[0] * b[1] - a[1] * b[0]
}
/// |a|
#[inline(always)]
pub fn norm(a: Vec2) -> Real {
    dot(a, a).sqrt()
}
/// m·v
#[inline(always)]
pub fn mat_vec(m: &Mat2, v: Vec2) -> Vec2 {
    [
        m[0][0] * v[0] + m[0][1] * v[1],
        m[1][0] * v[0] + m[1][1] * v[1],
    ]
}
/// The 2×2 identity.
pub const IDENTITY: Mat2 = [[1.0, 0.0], [0.0, 1.0]];

/// det m
#[inline(always)]
pub fn det(m: &Mat2) -> Real {
    m[0][0] * m[1][1] - m[0][1] * m[1][0]
}

/// Inverse of m, or `None` when |det m| is not above `min_eigenvalue`.
#[inline(always)]
pub fn inverse(m: &Mat2, min_eigenvalue: Real) -> Option<Mat2> {
    let d = det(m);
    if d.abs() <= min_eigenvalue || !d.is_finite() {
        return None;
    }
    let r = 1.0 / d;
    Some([[m[1][1] * r, -m[0][1] * r], [-m[1][0] * r, m[0][0] * r]])
}

/// Smallest eigenvalue of the symmetric part of m.
#[inline(always)]
pub fn min_sym_eigenvalue(m: &Mat2) -> Real {
    let half_tr = 0.5 * (m[0][0] + m[1][1]);
    let half_diff = 0.5 * (m[0][0] - m[1][1]);
    let off = 0.5 * (m[0][1] + m[1][0]);
    half_tr - (half_diff * half_diff + off * off).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_inverse_of_rotation_scaling_is_exact() {
        let m = [[2.0, -1.0], [0.5, 3.0]];
        let inv = inverse(&m, 1e-12).unwrap();
        let v = mat_vec(&inv, mat_vec(&m, [0.3, -0.7]));
        assert!((v[0] - 0.3).abs() < 1e-14 && (v[1] + 0.7).abs() < 1e-14);
        assert!(inverse(&[[1.0, 2.0], [2.0, 4.0]], 1e-12).is_none());
        // diag(2, 0.25) rotated: eigenvalues 2 and 0.25.
        let (c, s) = (0.6_f64, 0.8_f64);
        let r = [
            [c * c * 2.0 + s * s * 0.25, c * s * (2.0 - 0.25)],
            [c * s * (2.0 - 0.25), s * s * 2.0 + c * c * 0.25],
        ];
        assert!((min_sym_eigenvalue(&r) - 0.25).abs() < 1e-14);
    }
}
