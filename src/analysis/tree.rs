//! The one place that talks to kiddo: a k-d tree over particle positions for scattered
//! query points (gauges, profiles, free-surface samples, nearest-surface lookups).
use crate::real::{Real, Vec2};
use kiddo::{ImmutableKdTree, SquaredEuclidean};

/// A static 2-D k-d tree over points; items are indices into the slice it was built from.
pub struct PointTree {
    tree: Option<ImmutableKdTree<f64, 2>>,
}

impl PointTree {
    /// Build over `points` (an empty slice gives a tree that finds nothing).
    pub fn new(points: &[Vec2]) -> Self {
        let tree = if points.is_empty() {
            None
        } else {
            Some(ImmutableKdTree::new_from_slice(points).expect("finite points"))
        };
        Self { tree }
    }

    /// Call `visit(index, r²)` for every point within `radius` of `q` (inclusive), unsorted.
    #[inline]
    pub fn within(&self, q: Vec2, radius: Real, mut visit: impl FnMut(usize, Real)) {
        if let Some(t) = &self.tree {
            t.query(&q)
                .within::<SquaredEuclidean<f64>>(radius * radius)
                .unsorted()
                .visit(|n| visit(n.item as usize, n.distance));
        }
    }

    /// The nearest point to `q` and its squared distance; `None` for an empty tree.
    pub fn nearest(&self, q: Vec2) -> Option<(usize, Real)> {
        self.tree.as_ref().map(|t| {
            let n = t.query(&q).nearest_one::<SquaredEuclidean<f64>>().execute();
            (n.item as usize, n.distance)
        })
    }
}
