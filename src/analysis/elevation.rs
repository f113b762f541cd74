//! Free-surface elevation gauges: η(x) is the highest level on a vertical where the coverage
//! crosses the surface level (½), found from the top down with linear interpolation between
//! samples. Where the surface overturns, that is the upper face of the jet.
use crate::real::{Real, Vec2};

/// Sample points of the verticals at `xs` from `z_range[1]` down to `z_range[0]` every `dz`.
pub fn verticals(xs: &[Real], z_range: [Real; 2], dz: Real) -> (Vec<Vec2>, usize) {
    let n = ((z_range[1] - z_range[0]) / dz + 1e-9).floor() as usize + 1;
    let mut pts = Vec::with_capacity(xs.len() * n);
    for &x in xs {
        for k in 0..n {
            pts.push([x, z_range[1] - k as Real * dz]);
        }
    }
    (pts, n)
}

/// η from coverage samples `c` at heights `z` ordered from the top down: the first crossing of
/// `level`; NaN when the vertical is dry throughout or wet already at its top.
pub fn elevation(c: &[Real], z: &[Real], level: Real) -> Real {
    if c.is_empty() || c[0] >= level {
        return Real::NAN;
    }
    for k in 1..c.len() {
        if c[k] >= level {
            let t = (level - c[k - 1]) / (c[k] - c[k - 1]);
            return z[k - 1] + t * (z[k] - z[k - 1]);
        }
    }
    Real::NAN
}
