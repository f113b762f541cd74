//! Fields derived on a grid: finite-difference gradients and the vorticity
//! ω = ∂U/∂z − ∂V/∂x (De Padova et al. 2018, Eq. 5: positive clockwise with x shoreward and
//! z up).
use super::grid::Grid;
use crate::real::Real;

/// d f / d(index) along a line of nodes at `k` with neighbours `at(±1)`, `at(±2)`:
/// central where both neighbours are wet, second-order one-sided next to a dry node or the
/// grid edge, first-order with a single wet neighbour, NaN when isolated or dry.
#[inline]
fn diff(at: impl Fn(isize) -> Option<Real>, d: Real) -> Real {
    let f0 = match at(0) {
        Some(v) if v.is_finite() => v,
        _ => return Real::NAN,
    };
    let g = |o| at(o).filter(|v: &Real| v.is_finite());
    match (g(-2), g(-1), g(1), g(2)) {
        (_, Some(m), Some(p), _) => (p - m) / (2.0 * d),
        (_, None, Some(p1), Some(p2)) => (-3.0 * f0 + 4.0 * p1 - p2) / (2.0 * d),
        (Some(m2), Some(m1), None, _) => (3.0 * f0 - 4.0 * m1 + m2) / (2.0 * d),
        (_, None, Some(p1), None) => (p1 - f0) / d,
        (None, Some(m1), None, _) => (f0 - m1) / d,
        _ => Real::NAN,
    }
}

/// (∂f/∂x, ∂f/∂z) on every node of `grid`; NaN entries of `f` are dry. Rows in parallel.
pub fn gradient(grid: &Grid, f: &[Real]) -> (Vec<Real>, Vec<Real>) {
    use rayon::prelude::*;
    let (nx, nz) = (grid.nx as isize, grid.nz as isize);
    let mut gx = vec![Real::NAN; f.len()];
    let mut gz = vec![Real::NAN; f.len()];
    gx.par_chunks_mut(grid.nx.max(1))
        .zip(gz.par_chunks_mut(grid.nx.max(1)))
        .enumerate()
        .for_each(|(j, (rx, rz))| {
            let j = j as isize;
            for i in 0..nx {
                rx[i as usize] = diff(
                    |o| {
                        let ii = i + o;
                        (0..nx).contains(&ii).then(|| f[(j * nx + ii) as usize])
                    },
                    grid.spacing[0],
                );
                rz[i as usize] = diff(
                    |o| {
                        let jj = j + o;
                        (0..nz).contains(&jj).then(|| f[(jj * nx + i) as usize])
                    },
                    grid.spacing[1],
                );
            }
        });
    (gx, gz)
}

/// ω = ∂u/∂z − ∂w/∂x by grid differences.
pub fn vorticity(grid: &Grid, u: &[Real], w: &[Real]) -> Vec<Real> {
    let (_, du_dz) = gradient(grid, u);
    let (dw_dx, _) = gradient(grid, w);
    du_dz.iter().zip(&dw_dx).map(|(a, b)| a - b).collect()
}
