//! Particle samplers for scene geometry.
use super::schema::Block;
use crate::real::{Real, Vec2};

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
