//! Wall segments, their ghost zones and corners.
use super::motion::{kinematics, Kinematics};
use super::{Wall, WallCondition};
use crate::real::{add, cross, dot, norm, scale, sub, Real, Vec2};

/// One straight wall segment from `a` to `b` (rest position), fluid on the left.
#[derive(Debug, Clone)]
pub struct Segment {
    /// Start point at rest (m).
    pub a: Vec2,
    /// End point at rest (m).
    pub b: Vec2,
    /// Unit tangent a → b.
    pub tangent: Vec2,
    /// Unit normal pointing into the fluid (left of the tangent).
    pub normal: Vec2,
    /// Length (m).
    pub length: Real,
    /// Ghost-zone cap at `a`: a ghost g is kept when (g − a)·cap_a ≥ 0.
    pub cap_a: Vec2,
    /// Ghost-zone cap at `b`: kept when (g − b)·cap_b ≥ 0.
    pub cap_b: Vec2,
    /// Velocity condition of the owning wall.
    pub condition: WallCondition,
    /// Index of the owning wall (its motion).
    pub wall: usize,
    /// Sand roughness k_s (m) of a wall with log-law friction; `None`: no friction.
    pub friction: Option<Real>,
}

/// A concave vertex between segment `seg_in` (ending there) and `seg_out` (starting there).
#[derive(Debug, Clone)]
pub struct Corner {
    /// Vertex at rest (m).
    pub vertex: Vec2,
    /// Incoming segment.
    pub seg_in: usize,
    /// Outgoing segment.
    pub seg_out: usize,
    /// The wall whose motion the vertex follows (a paddle crossing a fixed bed: the paddle).
    pub moves_with: usize,
    /// cos 2δ, δ the turn between the two segments (π minus the interior angle): the factor
    /// on a corner ghost's free-slip velocity across its mirror normal ([`crate::boundary::ghost`]).
    pub across: Real,
}

/// cos 2δ from the two unit tangents (cos δ = t_in·t_out).
fn across_factor(t_in: Vec2, t_out: Vec2) -> Real {
    let c = dot(t_in, t_out);
    2.0 * c * c - 1.0
}

/// All walls of a scene.
#[derive(Debug, Clone, Default)]
pub struct WallSet {
    /// Segments of all walls.
    pub segments: Vec<Segment>,
    /// Concave corners (filled by point reflection).
    pub corners: Vec<Corner>,
    /// Wall names and motions, by wall index.
    pub walls: Vec<Wall>,
}

/// Wall kinematics at one instant.
#[derive(Debug, Clone, Default)]
pub struct WallState {
    /// Time (s).
    pub t: Real,
    /// Per wall.
    pub kin: Vec<Kinematics>,
}

/// Concave corners where segments of two different walls cross (a paddle reaching below the
/// bed): the fluid wedge is left of the segment arriving at the crossing and left of the one
/// leaving it, and the quadrant behind both is filled by point reflection as at a polyline
/// corner. The vertex follows the moving wall of the two (a piston sliding along the bed).
fn crossings(segments: &[Segment], walls: &[Wall]) -> Vec<Corner> {
    let mut out = Vec::new();
    for i in 0..segments.len() {
        for j in i + 1..segments.len() {
            let (s1, s2) = (&segments[i], &segments[j]);
            if s1.wall == s2.wall {
                continue;
            }
            let (d1, d2) = (sub(s1.b, s1.a), sub(s2.b, s2.a));
            let det = cross(d1, d2);
            if det.abs() < 1e-12 {
                continue;
            }
            let r = sub(s2.a, s1.a);
            let (u1, u2) = (cross(r, d2) / det, cross(r, d1) / det);
            let tol = 1e-9;
            if !((-tol..=1.0 + tol).contains(&u1) && (-tol..=1.0 + tol).contains(&u2)) {
                continue;
            }
            let vertex = add(s1.a, scale(d1, u1));
            let ((seg_in, u_in), (seg_out, u_out)) = if cross(s1.tangent, s2.tangent) > 0.0 {
                ((i, u1), (j, u2))
            } else {
                ((j, u2), (i, u1))
            };
            // The incoming segment must arrive at the vertex and the outgoing one leave it;
            // otherwise (two walls meeting end to end in a convex turn) there is no wedge to fill.
            if u_in < tol || u_out > 1.0 - tol {
                continue;
            }
            let moving = |s: usize| walls[segments[s].wall].motion.is_some();
            let moves_with = if moving(seg_out) && !moving(seg_in) {
                segments[seg_out].wall
            } else {
                segments[seg_in].wall
            };
            out.push(Corner {
                vertex,
                seg_in,
                seg_out,
                moves_with,
                across: across_factor(segments[seg_in].tangent, segments[seg_out].tangent),
            });
        }
    }
    out
}

impl WallSet {
    /// Build segments and corners from the scene's polylines.
    pub fn new(walls: &[Wall]) -> Self {
        let mut segments = Vec::new();
        let mut corners = Vec::new();
        for (wi, wall) in walls.iter().enumerate() {
            let first = segments.len();
            for pair in wall.points.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let d = sub(b, a);
                let length = norm(d);
                let tangent = scale(d, 1.0 / length);
                segments.push(Segment {
                    a,
                    b,
                    tangent,
                    normal: [-tangent[1], tangent[0]],
                    length,
                    cap_a: tangent,
                    cap_b: scale(tangent, -1.0),
                    condition: wall.condition,
                    wall: wi,
                    friction: wall.friction.map(|f| f.roughness),
                });
            }
            // Interior vertices of the polyline: classify and set caps.
            for s in first + 1..segments.len() {
                let (p, q) = (s - 1, s);
                let turn = cross(segments[p].tangent, segments[q].tangent);
                if turn > 1e-12 {
                    corners.push(Corner {
                        vertex: segments[q].a,
                        seg_in: p,
                        seg_out: q,
                        moves_with: wi,
                        across: across_factor(segments[p].tangent, segments[q].tangent),
                    });
                } else if turn < -1e-12 {
                    // Convex: split the overlapping ghost zones along the bisector u of the solid angle.
                    let u = add(segments[p].normal, segments[q].normal);
                    let u = scale(u, -1.0 / norm(u));
                    let perp = |t: Vec2| {
                        let m = sub(t, scale(u, dot(t, u)));
                        scale(m, 1.0 / norm(m))
                    };
                    segments[q].cap_a = perp(segments[q].tangent);
                    segments[p].cap_b = perp(scale(segments[p].tangent, -1.0));
                }
            }
        }
        corners.extend(crossings(&segments, walls));
        Self {
            segments,
            corners,
            walls: walls.to_vec(),
        }
    }

    /// Kinematics of every wall at `t`.
    pub fn state(&self, t: Real) -> WallState {
        WallState {
            t,
            kin: self
                .walls
                .iter()
                .map(|w| kinematics(w.motion.as_ref(), t))
                .collect(),
        }
    }

    /// Segment `s` start point displaced to the state's time.
    #[inline(always)]
    pub fn seg_a(&self, s: usize, st: &WallState) -> Vec2 {
        let seg = &self.segments[s];
        add(seg.a, st.kin[seg.wall].displacement)
    }

    /// Whether `g` lies in the ghost zone of segment `s` (behind it, between its caps).
    #[inline(always)]
    pub fn in_zone(&self, s: usize, st: &WallState, g: Vec2) -> bool {
        let seg = &self.segments[s];
        let off = st.kin[seg.wall].displacement;
        let a = add(seg.a, off);
        let b = add(seg.b, off);
        dot(sub(g, a), seg.normal) <= 0.0
            && dot(sub(g, a), seg.cap_a) >= 0.0
            && dot(sub(g, b), seg.cap_b) >= 0.0
    }

    /// Signed distance from `x` to segment `s`'s line (positive on the fluid side), and
    /// whether the foot of the perpendicular lies within the segment.
    #[inline(always)]
    pub fn signed_distance(&self, s: usize, st: &WallState, x: Vec2) -> (Real, bool) {
        let seg = &self.segments[s];
        let a = self.seg_a(s, st);
        let r = sub(x, a);
        let tau = dot(r, seg.tangent);
        (dot(r, seg.normal), (0.0..=seg.length).contains(&tau))
    }

    /// The friction wall closest to `x` within `row` (m) on its fluid side, with the foot of
    /// the perpendicular on the segment: (segment, distance).
    pub fn friction_row(&self, st: &WallState, x: Vec2, row: Real) -> Option<(usize, Real)> {
        let mut best: Option<(usize, Real)> = None;
        for (s, seg) in self.segments.iter().enumerate() {
            if seg.friction.is_none() {
                continue;
            }
            let (d, within) = self.signed_distance(s, st, x);
            if within && (0.0..row).contains(&d) && best.is_none_or(|b| d < b.1) {
                best = Some((s, d));
            }
        }
        best
    }

    /// Distance from `x` to the nearest point of any wall segment at state `st` (m).
    pub fn distance(&self, st: &WallState, x: Vec2) -> Real {
        let mut d2 = Real::INFINITY;
        for (s, seg) in self.segments.iter().enumerate() {
            let r = sub(x, self.seg_a(s, st));
            let tau = dot(r, seg.tangent).clamp(0.0, seg.length);
            let e = sub(r, scale(seg.tangent, tau));
            d2 = d2.min(dot(e, e));
        }
        d2.sqrt()
    }

    /// Reflect a particle that crossed a wall back to the fluid side (position mirrored,
    /// normal relative velocity reversed). Returns true if it was corrected.
    ///
    /// Only a particle at most `depth` behind a wall has crossed it in this move (`depth` =
    /// the move's length plus the wall's): one found deeper was already on the far side, as
    /// a particle that flew over a wall's end and fell beside it, and folding it would carry
    /// it through the wall. It is left where it is (the guard's domain bound stops the run
    /// if it leaves the domain).
    pub fn correct_penetration(
        &self,
        st: &WallState,
        radius: Real,
        depth: Real,
        x: &mut Vec2,
        v: &mut Vec2,
    ) -> bool {
        let deepest = depth.min(radius);
        for s in 0..self.segments.len() {
            let (d, within) = self.signed_distance(s, st, *x);
            if within && d < 0.0 && d >= -deepest {
                let seg = &self.segments[s];
                let vw = st.kin[seg.wall].velocity;
                *x = sub(*x, scale(seg.normal, 2.0 * d));
                let vn = dot(sub(*v, vw), seg.normal);
                if vn < 0.0 {
                    *v = sub(*v, scale(seg.normal, 2.0 * vn));
                }
                return true;
            }
        }
        false
    }
}
