//! The analytic particle field shared by the interpolation benchmarks, the Python peer's
//! input and the convergence tests: a Taylor–Green-like cell on a jittered lattice.
use crate::real::{Real, Vec2};
use std::f64::consts::PI;

/// u, w and ω = ∂u/∂z − ∂w/∂x of u = sin 2πx cos 2πz, w = −cos 2πx sin 2πz.
pub fn taylor_green_at(p: Vec2) -> (Real, Real, Real) {
    let k = 2.0 * PI;
    let (sx, cx, sz, cz) = (
        (k * p[0]).sin(),
        (k * p[0]).cos(),
        (k * p[1]).sin(),
        (k * p[1]).cos(),
    );
    (sx * cz, -cx * sz, -2.0 * k * sx * sz)
}

/// n × n particles over the unit square (Σ = 1/n), jittered by ±`jitter`·Σ with a seeded
/// xorshift64*; returns positions, u, w.
pub fn taylor_green(n: usize, jitter: Real, seed: u64) -> (Vec<Vec2>, Vec<Real>, Vec<Real>) {
    let dx = 1.0 / n as Real;
    let mut s = seed.max(1);
    let mut rnd = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        2.0 * ((s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as Real / (1u64 << 53) as Real) - 1.0
    };
    let mut pos = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            pos.push([
                (i as Real + 0.5 + jitter * rnd()) * dx,
                (j as Real + 0.5 + jitter * rnd()) * dx,
            ]);
        }
    }
    let u = pos.iter().map(|&p| taylor_green_at(p).0).collect();
    let w = pos.iter().map(|&p| taylor_green_at(p).1).collect();
    (pos, u, w)
}
