//! Smoothing kernels (2D, compact support).
//!
//! Every kernel here has support radius `2h` (the paper's convention for Wendland C2),
//! so the neighbour search, the ghost band and the analysis stage share one radius.
//! Kernels are zero-sized-free small structs with precomputed factors; the solver picks
//! one at run time and then monomorphises its loops on it.

use crate::real::Real;
use serde::{Deserialize, Serialize};

/// Declares a radial kernel struct holding h, 1/h and its 2D normalisation `norm`/(π h²).
macro_rules! radial_kernel {
    ($(#[$doc:meta])* $name:ident, $norm:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy)]
        pub struct $name {
            h: Real,
            inv_h: Real,
            fac: Real,
        }

        impl $name {
            /// Kernel with smoothing length `h`.
            pub fn new(h: Real) -> Self {
                Self {
                    h,
                    inv_h: 1.0 / h,
                    fac: $norm / (std::f64::consts::PI * h * h),
                }
            }
        }

        impl $crate::kernel::Scaled for $name {
            #[inline(always)]
            fn with_h(h: Real) -> Self {
                Self::new(h)
            }
        }
    };
}

/// A radial 2D smoothing kernel W(r, h) with support radius `2h`.
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Smoothing length h (m).
    fn h(&self) -> Real;
    /// Support radius 2h (m).
    #[inline(always)]
    fn support_radius(&self) -> Real {
        2.0 * self.h()
    }
    /// W(r) in 1/m².
    fn w(&self, r: Real) -> Real;
    /// (dW/dr)/r in 1/m⁴, so that ∇ᵢWᵢⱼ = dwdr_over_r · (xᵢ − xⱼ). Finite at r = 0.
    fn dwdr_over_r(&self, r: Real) -> Real;
    /// W(r) for r known to be inside the support (r ≤ 2h): no branch, so loops over a row of
    /// grid nodes vectorise. Default: [`Kernel::w`].
    #[inline(always)]
    fn w_inside(&self, r: Real) -> Real {
        self.w(r)
    }
    /// W and (dW/dr)/r together (one square root, one polynomial).
    #[inline(always)]
    fn w_and_dwdr_over_r(&self, r: Real) -> (Real, Real) {
        (self.w(r), self.dwdr_over_r(r))
    }
}

/// Kernels that can be rebuilt for another smoothing length (per-particle h in the analysis).
pub trait Scaled: Kernel {
    /// The same kernel with smoothing length `h`.
    fn with_h(h: Real) -> Self;
}

/// Kernel choice in scene files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// Wendland C2 (the paper's kernel; Wendland 1995).
    #[default]
    WendlandC2,
    /// Wendland C4 ("quintic Wendland C4" in PySPH).
    WendlandC4,
    /// Cubic B-spline (Monaghan & Lattanzio 1985), rescaled to support 2h.
    CubicSpline,
}

radial_kernel!(
    /// Wendland C2 in 2D: W = 7/(4πh²) (1 − q/2)⁴ (2q + 1), q = r/h ≤ 2.
    WendlandC2,
    7.0 / 4.0
);

impl Kernel for WendlandC2 {
    #[inline(always)]
    fn h(&self) -> Real {
        self.h
    }
    #[inline(always)]
    fn w_inside(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let t = (1.0 - 0.5 * q).max(0.0);
        let t2 = t * t;
        self.fac * t2 * t2 * (2.0 * q + 1.0)
    }
    #[inline(always)]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let t2 = t * t;
        self.fac * t2 * t2 * (2.0 * q + 1.0)
    }
    #[inline(always)]
    fn dwdr_over_r(&self, r: Real) -> Real {
        // dW/dr = −5 fac q (1 − q/2)³ / h, so (dW/dr)/r = −5 fac (1 − q/2)³ / h².
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        -5.0 * self.fac * t * t * t * self.inv_h * self.inv_h
    }
    #[inline(always)]
    fn w_and_dwdr_over_r(&self, r: Real) -> (Real, Real) {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return (0.0, 0.0);
        }
        let t = 1.0 - 0.5 * q;
        let t3 = t * t * t;
        (
            self.fac * t3 * t * (2.0 * q + 1.0),
            -5.0 * self.fac * t3 * self.inv_h * self.inv_h,
        )
    }
}

radial_kernel!(
    /// Wendland C4 in 2D: W = 9/(4πh²) (1 − q/2)⁶ (35q²/12 + 3q + 1), q ≤ 2.
    WendlandC4,
    9.0 / 4.0
);

impl Kernel for WendlandC4 {
    #[inline(always)]
    fn h(&self) -> Real {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let t3 = t * t * t;
        self.fac * t3 * t3 * (35.0 / 12.0 * q * q + 3.0 * q + 1.0)
    }
    #[inline(always)]
    fn dwdr_over_r(&self, r: Real) -> Real {
        // dW/dq = −(14/3) fac q (1 + 5q/2)(1 − q/2)⁵, so (dW/dr)/r = −(14/3) fac (1 + 5q/2)(1 − q/2)⁵ / h².
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let t5 = t * t * t * t * t;
        -(14.0 / 3.0) * self.fac * (1.0 + 2.5 * q) * t5 * self.inv_h * self.inv_h
    }
}

radial_kernel!(
    /// Cubic B-spline in 2D with support 2h: W = 10/(7πh²) {1 − 1.5q² + 0.75q³ (q<1); 0.25(2 − q)³ (q<2)}.
    CubicSpline,
    10.0 / 7.0
);

impl Kernel for CubicSpline {
    #[inline(always)]
    fn h(&self) -> Real {
        self.h
    }
    #[inline(always)]
    fn w(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        if q >= 2.0 {
            0.0
        } else if q >= 1.0 {
            let t = 2.0 - q;
            self.fac * 0.25 * t * t * t
        } else {
            self.fac * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        }
    }
    #[inline(always)]
    fn dwdr_over_r(&self, r: Real) -> Real {
        let q = r * self.inv_h;
        let ih2 = self.inv_h * self.inv_h;
        if q >= 2.0 {
            0.0
        } else if q >= 1.0 {
            let t = 2.0 - q;
            -0.75 * self.fac * t * t / q * ih2
        } else {
            self.fac * (-3.0 + 2.25 * q) * ih2
        }
    }
}

/// A kernel chosen at run time; `dispatch` turns it into a monomorphised call.
#[derive(Debug, Clone, Copy)]
pub enum AnyKernel {
    /// See [`WendlandC2`].
    WendlandC2(WendlandC2),
    /// See [`WendlandC4`].
    WendlandC4(WendlandC4),
    /// See [`CubicSpline`].
    CubicSpline(CubicSpline),
}

impl AnyKernel {
    /// Build the kernel `kind` with smoothing length `h`.
    pub fn new(kind: KernelKind, h: Real) -> Self {
        match kind {
            KernelKind::WendlandC2 => Self::WendlandC2(WendlandC2::new(h)),
            KernelKind::WendlandC4 => Self::WendlandC4(WendlandC4::new(h)),
            KernelKind::CubicSpline => Self::CubicSpline(CubicSpline::new(h)),
        }
    }
}

/// Calls `$body` with `$k` bound to the concrete kernel inside an [`AnyKernel`].
#[macro_export]
macro_rules! with_kernel {
    ($any:expr, $k:ident => $body:expr) => {
        match $any {
            $crate::kernel::AnyKernel::WendlandC2($k) => $body,
            $crate::kernel::AnyKernel::WendlandC4($k) => $body,
            $crate::kernel::AnyKernel::CubicSpline($k) => $body,
        }
    };
}

/// ∫W dA = 2π∫ W r dr by composite Simpson on [0, 2h]; the kernels are polynomial pieces,
/// so 20,000 intervals give round-off-level quadrature error (K-1).
pub fn integral<K: Kernel>(k: &K) -> Real {
    let n = 20_000;
    let dr = k.support_radius() / n as Real;
    let mut s = 0.0;
    for i in 0..=n {
        let r = i as Real * dr;
        let wgt = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        s += wgt * k.w(r) * r;
    }
    2.0 * std::f64::consts::PI * s * dr / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free W the analysis interpolates with is the kernel's W inside the
    /// support, for every kernel (Wendland C2 overrides it, the others inherit it): the same
    /// values to round-off.
    #[test]
    fn test_w_inside_is_w_within_the_support() {
        let h = 0.3;
        for kind in [
            KernelKind::WendlandC2,
            KernelKind::WendlandC4,
            KernelKind::CubicSpline,
        ] {
            let any = AnyKernel::new(kind, h);
            crate::with_kernel!(any, k => {
                for i in 0..=200 {
                    let r = 2.0 * h * i as Real / 200.0;
                    let (a, b) = (k.w_inside(r), k.w(r));
                    assert!((a - b).abs() <= 1e-12 * k.w(0.0), "{kind:?} r = {r}: {a} vs {b}");
                }
                assert!(k.w(0.0) > 0.0);
            });
        }
    }

    #[test]
    fn test_kernels_integrate_to_one() {
        // K-1 (verification/kernel_convergence/README.md): ∫W = 1 to 1e-10.
        for h in [0.01, 0.3, 1.7] {
            assert!((integral(&WendlandC2::new(h)) - 1.0).abs() < 1e-10);
            assert!((integral(&WendlandC4::new(h)) - 1.0).abs() < 1e-10);
            assert!((integral(&CubicSpline::new(h)) - 1.0).abs() < 1e-10);
        }
    }

    #[test]
    fn test_wendland_c2_second_moment() {
        // ∫ r² W dA = (5/9) h² (from the closed form); the first moment vanishes by symmetry.
        let h = 0.37;
        let k = WendlandC2::new(h);
        let n = 20_000;
        let dr = 2.0 * h / n as Real;
        let m2: Real = (0..n)
            .map(|i| {
                let r = (i as Real + 0.5) * dr;
                2.0 * std::f64::consts::PI * r * r * r * k.w(r) * dr
            })
            .sum();
        assert!((m2 / (5.0 / 9.0 * h * h) - 1.0).abs() < 1e-8, "{m2}");
    }

    #[test]
    fn test_wendland_c2_reference_values() {
        // W(0) = 7/(4πh²) = 0.557042/h², min dW/dr = −0.587506/h³ at q = 0.5 (Wendland 1995, 2D).
        let h = 0.7;
        let k = WendlandC2::new(h);
        assert!((k.w(0.0) * h * h / (7.0 / (4.0 * std::f64::consts::PI)) - 1.0).abs() < 1e-12);
        let dwdr = k.dwdr_over_r(0.5 * h) * 0.5 * h;
        assert!((dwdr * h * h * h / -0.587_506 - 1.0).abs() < 1e-6);
        assert_eq!(k.w(2.0 * h), 0.0);
    }

    #[test]
    fn test_kernel_derivatives_match_finite_differences() {
        fn check<K: Kernel>(k: K) {
            let h = k.h();
            for i in 1..40 {
                let r = i as Real * 0.05 * h;
                let e = 1e-6 * h;
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                let an = k.dwdr_over_r(r) * r;
                assert!(
                    (fd - an).abs() < 1e-6 * k.w(0.0) / h,
                    "r/h = {}: fd {fd} analytic {an}",
                    r / h
                );
                let (w, d) = k.w_and_dwdr_over_r(r);
                assert!((w - k.w(r)).abs() <= 1e-14 * k.w(0.0));
                assert!((d - k.dwdr_over_r(r)).abs() <= 1e-12 * d.abs());
            }
        }
        check(WendlandC2::new(0.13));
        check(WendlandC4::new(0.13));
        check(CubicSpline::new(0.13));
    }
}
