//! Eulerian sampling geometry: regular grids (x fastest, then z) and point sets (gauges,
//! vertical profiles).
use crate::real::{Real, Vec2};

/// A regular grid of nodes x₀ + i·dx, z₀ + j·dz; node (i, j) is stored at j·nx + i.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Name (file names, NetCDF titles).
    pub name: String,
    /// First node (x₀, z₀), m.
    pub origin: Vec2,
    /// Node spacing (dx, dz), m.
    pub spacing: Vec2,
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along z.
    pub nz: usize,
}

impl Grid {
    /// Nodes from `x0` to `x1` (inclusive to within 1e-9 of a spacing) every `dx`, same in z.
    pub fn new(name: &str, x: [Real; 2], z: [Real; 2], dx: Real, dz: Real) -> Self {
        let n = |a: Real, b: Real, d: Real| ((b - a) / d + 1e-9).floor() as usize + 1;
        Self {
            name: name.to_string(),
            origin: [x[0], z[0]],
            spacing: [dx, dz],
            nx: n(x[0], x[1], dx),
            nz: n(z[0], z[1], dz),
        }
    }
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.nz
    }
    /// True without nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// x of column i.
    #[inline]
    pub fn x(&self, i: usize) -> Real {
        self.origin[0] + i as Real * self.spacing[0]
    }
    /// z of row j.
    #[inline]
    pub fn z(&self, j: usize) -> Real {
        self.origin[1] + j as Real * self.spacing[1]
    }
    /// Node coordinates.
    #[inline]
    pub fn node(&self, k: usize) -> Vec2 {
        [self.x(k % self.nx), self.z(k / self.nx)]
    }
    /// x coordinates of the columns.
    pub fn xs(&self) -> Vec<Real> {
        (0..self.nx).map(|i| self.x(i)).collect()
    }
    /// z coordinates of the rows.
    pub fn zs(&self) -> Vec<Real> {
        (0..self.nz).map(|j| self.z(j)).collect()
    }
}

/// A named set of points: gauges (one point each) or a vertical profile.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// Name.
    pub name: String,
    /// The points.
    pub points: Vec<Vec2>,
}
