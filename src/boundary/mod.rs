//! Wall boundaries: polyline walls (fixed or moving) and the ghost particles mirrored across
//! them each stage (Randles & Libersky 1996; the paper's §3).
//!
//! Corners, for polylines listed with the fluid on the left:
//! - **concave** (the fluid sees an interior angle below 180°: tank corners, the beach toe):
//!   each segment mirrors the particles whose foot lies on it; the wedge that no mirror
//!   reaches is filled by point reflection through the vertex, keeping only the images that
//!   land in that wedge. For a right angle this is the usual double mirror; for the 174° beach
//!   toe it fills the 6° gap exactly, so the ghost band has neither holes nor double cover.
//! - **convex** (interior angle above 180°: a step, the top of a submerged wall): the two
//!   segments' ghost zones overlap behind the vertex; the bisector of the solid angle splits
//!   them, so each part of the overlap is filled once.
//! - **free ends**: the ghost zone stops at the normal through the end point.

pub mod ghost;
pub mod periodic;
// The walls' geometry, motion laws and paddle theory are the scene's; the ghosts built on
// them are the boundary condition.
pub use crate::scene::{motion, walls, wavemaker};

pub use ghost::Ghosts;
pub use periodic::Periodic;
pub use walls::{WallSet, WallState};
