//! Particle samplers for scene geometry.
use super::schema::Block;
use crate::real::{Real, Vec2};

/// The block's particles: its lattice, without the points behind a wall or within Σ/2 of one
/// when the block is `clip`ped (the nearest wall segment whose foot holds the point decides).
pub fn fluid_points(block: &Block, spacing: Real, walls: &super::walls::WallSet) -> Vec<Vec2> {
    let pts = block_lattice(block, spacing);
    if !block.clip {
        return pts;
    }
    let st = walls.state(0.0);
    pts.into_iter()
        .filter(|&x| {
            let mut best: Option<(Real, Real)> = None;
            for s in 0..walls.segments.len() {
                let (d, within) = walls.signed_distance(s, &st, x);
                if within && best.is_none_or(|(a, _)| d.abs() < a) {
                    best = Some((d.abs(), d));
                }
            }
            !matches!(best, Some((_, d)) if d < 0.5 * spacing)
        })
        .collect()
}

/// Particles [`block_lattice`] makes, as a real number (no overflow for absurd inputs).
pub fn block_count(block: &Block, spacing: Real) -> Real {
    let n = |d: usize| ((block.max[d] - block.min[d]) / spacing).round().max(0.0);
    n(0) * n(1)
}

/// Lattice points of a block: spacing Σ, offset Σ/2 from the block edges, so that a block
/// bounded by walls leaves each wall Σ/2 from the first particle row (its mirror image then
/// sits exactly one Σ away).
pub fn block_lattice(block: &Block, spacing: Real) -> Vec<Vec2> {
    let nx = ((block.max[0] - block.min[0]) / spacing).round().max(0.0) as usize;
    let nz = ((block.max[1] - block.min[1]) / spacing).round().max(0.0) as usize;
    let mut pts = Vec::with_capacity(nx * nz);
    for iz in 0..nz {
        for ix in 0..nx {
            pts.push([
                block.min[0] + (ix as Real + 0.5) * spacing,
                block.min[1] + (iz as Real + 0.5) * spacing,
            ]);
        }
    }
    pts
}
