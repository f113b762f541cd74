//! The free surface: contour lines of the coverage field by marching squares, the main
//! surface ordered by arc length s, its tangent angle θ, the surface-parallel velocity
//! Uₛ = U cos θ + V sin θ (De Padova et al. 2018, Eq. 6) sampled a depth δ below the surface
//! along the normal, ∂Uₛ/∂s and the convective term Uₛ ∂Uₛ/∂s; overturning (breaking) and
//! the closing of an air cavity under a plunging jet (splash-down).
//!
//! The surface is the level `level` (default ½) of the coverage Σ Vⱼ W: a half-space of
//! particles of volume V gives ½ exactly at the edge of the particles' volumes, which is
//! where a continuum surface sits (half a spacing above the top particle row).
// Marching-squares corners and edges are indexed together.
#![allow(clippy::needless_range_loop)]
use super::grid::Grid;
use crate::real::{Real, Vec2};
use std::collections::HashMap;

/// One contour line.
#[derive(Debug, Clone, PartialEq)]
pub struct Contour {
    /// Points, wet side on the left of the direction of travel.
    pub points: Vec<Vec2>,
    /// True for a closed loop.
    pub closed: bool,
}

impl Contour {
    /// Arc length.
    pub fn length(&self) -> Real {
        let mut l: Real = self.points.windows(2).map(|w| dist(w[0], w[1])).sum();
        if self.closed && self.points.len() > 1 {
            l += dist(self.points[0], self.points[self.points.len() - 1]);
        }
        l
    }
    /// Signed area (shoelace) of a closed loop: positive (counter-clockwise, wet on the left)
    /// encloses fluid (a drop); negative encloses air (a cavity).
    pub fn signed_area(&self) -> Real {
        let n = self.points.len();
        let mut a = 0.0;
        for k in 0..n {
            let p = self.points[k];
            let q = self.points[(k + 1) % n];
            a += p[0] * q[1] - q[0] * p[1];
        }
        0.5 * a
    }
    /// Mean of the points.
    pub fn centroid(&self) -> Vec2 {
        let n = self.points.len().max(1) as Real;
        let s = self
            .points
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / n, s[1] / n]
    }
}

#[inline]
fn dist(a: Vec2, b: Vec2) -> Real {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// All contour lines of `field` at `level` on `grid` (values ≥ level are wet; NaN is dry).
/// Saddle cells are resolved by the cell-centre mean.
pub fn contours(grid: &Grid, field: &[Real], level: Real) -> Vec<Contour> {
    let (nx, nz) = (grid.nx, grid.nz);
    if nx < 2 || nz < 2 {
        return Vec::new();
    }
    let val = |i: usize, j: usize| field[j * nx + i];
    let wet = |v: Real| v >= level;
    // Edge ids: horizontal edge (i,j)–(i+1,j) = 2(j·nx + i); vertical (i,j)–(i,j+1) = +1.
    let hid = |i: usize, j: usize| 2 * (j * nx + i);
    let vid = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let cross = |a: Vec2, b: Vec2, fa: Real, fb: Real| {
        let fa = if fa.is_nan() { 0.0 } else { fa };
        let fb = if fb.is_nan() { 0.0 } else { fb };
        let t = if fb != fa {
            ((level - fa) / (fb - fa)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    };
    let mut pos: HashMap<usize, Vec2> = HashMap::new();
    // segment: start edge → end edge.
    let mut next: HashMap<usize, usize> = HashMap::new();
    let mut ends: std::collections::HashSet<usize> = std::collections::HashSet::new();
    for j in 0..nz - 1 {
        for i in 0..nx - 1 {
            let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v = c.map(|(a, b)| val(a, b));
            let wv = v.map(wet);
            if wv.iter().all(|&w| w) || wv.iter().all(|&w| !w) {
                continue;
            }
            let edges = [hid(i, j), vid(i + 1, j), hid(i, j + 1), vid(i, j)];
            // Crossings in counter-clockwise order: (edge, is wet→dry).
            let mut xs: Vec<(usize, bool)> = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (e, (e + 1) % 4);
                if wv[a] != wv[b] {
                    let id = edges[e];
                    pos.entry(id).or_insert_with(|| {
                        let pa = [grid.x(c[a].0), grid.z(c[a].1)];
                        let pb = [grid.x(c[b].0), grid.z(c[b].1)];
                        cross(pa, pb, v[a], v[b])
                    });
                    xs.push((id, wv[a]));
                }
            }
            let mut link = |from: usize, to: usize| {
                next.insert(from, to);
                ends.insert(to);
            };
            if xs.len() == 2 {
                let (a, b) = if xs[0].1 {
                    (xs[0].0, xs[1].0)
                } else {
                    (xs[1].0, xs[0].0)
                };
                link(a, b);
            } else if xs.len() == 4 {
                let centre = v
                    .iter()
                    .map(|x| if x.is_nan() { 0.0 } else { *x })
                    .sum::<Real>()
                    / 4.0;
                let centre_wet = wet(centre);
                for k in 0..4 {
                    if xs[k].1 {
                        // A wet→dry crossing pairs with the next dry→wet crossing when the
                        // centre is wet (dry corners cut off), else with the previous one.
                        let b = if centre_wet {
                            xs[(k + 1) % 4].0
                        } else {
                            xs[(k + 3) % 4].0
                        };
                        link(xs[k].0, b);
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    let mut used: std::collections::HashSet<usize> = std::collections::HashSet::new();
    let follow = |start: usize, used: &mut std::collections::HashSet<usize>| {
        let mut pts = vec![pos[&start]];
        let mut e = start;
        let mut closed = false;
        used.insert(e);
        while let Some(&n) = next.get(&e) {
            if n == start {
                closed = true;
                break;
            }
            if !used.insert(n) {
                break;
            }
            pts.push(pos[&n]);
            e = n;
        }
        Contour {
            points: pts,
            closed,
        }
    };
    // Open lines start where no segment ends (the grid edge); sorted for a stable order.
    let mut starts: Vec<usize> = next.keys().copied().filter(|k| !ends.contains(k)).collect();
    starts.sort_unstable();
    for s in starts {
        out.push(follow(s, &mut used));
    }
    let mut rest: Vec<usize> = next.keys().copied().collect();
    rest.sort_unstable();
    for s in rest {
        if !used.contains(&s) {
            out.push(follow(s, &mut used));
        }
    }
    out
}

/// The main surface: the longest open contour with water below it, turned so that x
/// increases from its start (water then lies on the right). Lines with water above, such as
/// the bed of a window that reaches below it, are never the free surface: the particles'
/// edge along a sloping bed is ragged enough to run back in x like an overturning front.
pub fn main_surface(lines: &[Contour]) -> Option<Vec<Vec2>> {
    // Contours are traced with water on the left, so a surface runs in −x as traced.
    let c = lines
        .iter()
        .filter(|c| !c.closed && c.points.len() >= 2)
        .filter(|c| c.points[c.points.len() - 1][0] < c.points[0][0])
        .max_by(|a, b| a.length().total_cmp(&b.length()))?;
    let mut p = c.points.clone();
    p.reverse();
    Some(p)
}

/// Resample a polyline at equal arc-length steps of (at most) `ds`; returns (s, points).
pub fn resample(points: &[Vec2], ds: Real) -> (Vec<Real>, Vec<Vec2>) {
    let mut cum = vec![0.0];
    for w in points.windows(2) {
        cum.push(cum[cum.len() - 1] + dist(w[0], w[1]));
    }
    let total = *cum.last().unwrap_or(&0.0);
    if points.len() < 2 || total <= 0.0 {
        return (
            vec![0.0; points.len().min(1)],
            points.iter().take(1).copied().collect(),
        );
    }
    let n = (total / ds).ceil().max(1.0) as usize;
    let step = total / n as Real;
    let mut s_out = Vec::with_capacity(n + 1);
    let mut p_out = Vec::with_capacity(n + 1);
    let mut k = 0;
    for m in 0..=n {
        let s = (m as Real * step).min(total);
        while k + 2 < cum.len() && cum[k + 1] < s {
            k += 1;
        }
        let seg = cum[k + 1] - cum[k];
        let t = if seg > 0.0 {
            ((s - cum[k]) / seg).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (points[k], points[k + 1]);
        s_out.push(s);
        p_out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
    }
    (s_out, p_out)
}

/// d f/ds by central differences on a non-uniform s (one-sided at the ends).
pub fn derivative(s: &[Real], f: &[Real]) -> Vec<Real> {
    let n = s.len();
    (0..n)
        .map(|k| {
            if n < 2 {
                return Real::NAN;
            }
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            let ds = s[b] - s[a];
            // Coincident points of a smoothed line: no derivative there.
            if ds > 0.0 {
                (f[b] - f[a]) / ds
            } else {
                Real::NAN
            }
        })
        .collect()
}

/// The surface-parallel analysis of one line.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfaceLine {
    /// Arc length from the line's start (m).
    pub s: Vec<Real>,
    /// Surface points.
    pub points: Vec<Vec2>,
    /// Tangent angle θ (rad).
    pub theta: Vec<Real>,
    /// Where U, V were sampled: δ below the surface along the inward normal.
    pub sample_points: Vec<Vec2>,
    /// U there (m/s).
    pub u: Vec<Real>,
    /// V there (m/s).
    pub w: Vec<Real>,
    /// Uₛ = U cos θ + V sin θ (m/s).
    pub us: Vec<Real>,
    /// ∂Uₛ/∂s (1/s).
    pub dus_ds: Vec<Real>,
    /// Uₛ ∂Uₛ/∂s (m/s²).
    pub conv: Vec<Real>,
}

impl SurfaceLine {
    /// The line as the figures draw it (x, Uₛ, Uₛ∂Uₛ/∂s).
    pub fn curve(&self) -> crate::output::figures::SurfaceCurve<'_> {
        crate::output::figures::SurfaceCurve {
            points: &self.points,
            us: &self.us,
            conv: &self.conv,
        }
    }
}

/// Gaussian-weighted local polynomial fit of `f` along `s` (degree `degree`, 0–3; σ = `sigma`,
/// truncated at 3σ): the fitted value and slope at every sample. A Gaussian average is the
/// degree-0 case; a cubic keeps a peak's height and a slope's amplitude to O(σ⁴) where the
/// average loses them at O(σ²), so it can average the particles' Σ-scale roughness over a
/// wider window (Savitzky & Golay 1964, on a non-uniform s). Non-finite samples take no part
/// in any fit (a NaN sample's own value and slope come from its neighbours); a window with
/// fewer finite samples than the degree needs gives NaN.
pub fn local_fit(s: &[Real], f: &[Real], sigma: Real, degree: usize) -> (Vec<Real>, Vec<Real>) {
    let n = s.len();
    let m = degree.min(3) + 1;
    let (mut val, mut slope) = (vec![Real::NAN; n], vec![Real::NAN; n]);
    if sigma <= 0.0 {
        return (f.to_vec(), derivative(s, f));
    }
    let mut lo = 0;
    for k in 0..n {
        while s[k] - s[lo] > 3.0 * sigma {
            lo += 1;
        }
        // Normal equations in the scaled offset t = (s − s_k)/σ.
        let mut a = [[0.0; 4]; 4];
        let mut b = [0.0; 4];
        let mut used = 0;
        let mut j = lo;
        while j < n && s[j] - s[k] <= 3.0 * sigma {
            if f[j].is_finite() {
                let t = (s[j] - s[k]) / sigma;
                let w = (-0.5 * t * t).exp();
                let mut pw = [1.0; 7];
                for q in 1..7 {
                    pw[q] = pw[q - 1] * t;
                }
                for p in 0..m {
                    b[p] += w * pw[p] * f[j];
                    for q in 0..m {
                        a[p][q] += w * pw[p + q];
                    }
                }
                used += 1;
            }
            j += 1;
        }
        if used < m {
            continue;
        }
        if let Some(c) = solve(&mut a, &mut b, m) {
            val[k] = c[0];
            slope[k] = c[1] / sigma;
        }
    }
    // An average has no slope of its own: differences of the averaged values.
    if m == 1 {
        slope = derivative(s, &val);
    }
    (val, slope)
}

/// Gaussian elimination with partial pivoting on the leading m×m block; None if singular.
fn solve(a: &mut [[Real; 4]; 4], b: &mut [Real; 4], m: usize) -> Option<[Real; 4]> {
    let scale = (0..m).map(|p| a[p][p].abs()).fold(0.0, Real::max);
    for c in 0..m {
        let p = (c..m).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() <= 1e-12 * scale {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..m {
            let q = a[r][c] / a[c][c];
            for cc in c..m {
                a[r][cc] -= q * a[c][cc];
            }
            b[r] -= q * b[c];
        }
    }
    let mut x = [0.0; 4];
    for r in (0..m).rev() {
        let mut v = b[r];
        for cc in r + 1..m {
            v -= a[r][cc] * x[cc];
        }
        x[r] = v / a[r][r];
    }
    Some(x)
}

/// How the line is smoothed and its angle found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlongSettings {
    /// Arc-length step (m).
    pub ds: Real,
    /// Depth below the surface, along the inward normal, where U, V are sampled (m).
    pub depth: Real,
    /// σ (m) of the local fit of the line's geometry along s: the particle lattice makes the
    /// contour rough at the scale of Σ, and θ is its slope.
    pub smoothing: Real,
    /// σ (m) of the local fit of Uₛ along s; 0: none (the interpolated velocity is already a
    /// kernel average over h).
    pub us_smoothing: Real,
    /// Degree of the local polynomial fits (0: a Gaussian average; 3: a local cubic).
    pub degree: usize,
}

impl AlongSettings {
    /// The settings of `[analysis.surface]` on a grid of step `dx` for particles of smoothing
    /// length `h`. The defaults: local cubic fits (a cubic's slope is biased at O(σ⁴) where a
    /// Gaussian average's is at O(σ²)), σ = 3h for the geometry, the narrowest that brings θ
    /// on an Airy wave within 0.01 rad, and σ = h/2 for Uₛ (at least `ds`, so that a cubic
    /// sees seven samples), which keeps a 20 cm wide crest peak and its deceleration within
    /// 10 % (docs/analysis_schema.md has the measurements).
    pub fn resolve(spec: &crate::scene::analysis::SurfaceSpec, h: Real, dx: Real) -> Self {
        let ds = spec.ds.unwrap_or(dx);
        Self {
            ds,
            depth: spec.depth,
            smoothing: spec.smoothing.unwrap_or(3.0 * h),
            us_smoothing: spec.us_smoothing.unwrap_or((0.5 * h).max(ds)),
            degree: spec.fit_degree,
        }
    }
}

/// Analyse `surface` (ordered, x increasing from its start): resample at `ds`, fit the
/// geometry locally along s (value and slope: θ is the fitted slope's angle), measure s again
/// along the fitted line (the raw contour's roughness makes it longer and would shrink every
/// ∂/∂s), sample velocities at `depth` below the line with `sample` (points → (U, V)), Uₛ and
/// ∂Uₛ/∂s from a local fit of Uₛ along s, Uₛ∂Uₛ/∂s.
pub fn along(
    surface: &[Vec2],
    set: &AlongSettings,
    sample: impl Fn(&[Vec2]) -> Vec<Vec2>,
) -> SurfaceLine {
    let (s_raw, raw) = resample(surface, set.ds);
    let coord = |i: usize| raw.iter().map(|p| p[i]).collect::<Vec<_>>();
    let (xs, dx) = local_fit(&s_raw, &coord(0), set.smoothing, set.degree);
    let (zs, dz) = local_fit(&s_raw, &coord(1), set.smoothing, set.degree);
    let points: Vec<Vec2> = xs.iter().zip(&zs).map(|(&x, &z)| [x, z]).collect();
    let mut s = Vec::with_capacity(points.len());
    for (k, p) in points.iter().enumerate() {
        s.push(if k == 0 {
            0.0
        } else {
            s[k - 1] + dist(points[k - 1], *p)
        });
    }
    let theta: Vec<Real> = dz.iter().zip(&dx).map(|(z, x)| z.atan2(*x)).collect();
    // Water is on the right of the direction of travel: inward normal (sin θ, −cos θ).
    let sample_points: Vec<Vec2> = points
        .iter()
        .zip(&theta)
        .map(|(p, t)| [p[0] + set.depth * t.sin(), p[1] - set.depth * t.cos()])
        .collect();
    let uv = sample(&sample_points);
    let u: Vec<Real> = uv.iter().map(|v| v[0]).collect();
    let w: Vec<Real> = uv.iter().map(|v| v[1]).collect();
    let us_raw: Vec<Real> = (0..points.len())
        .map(|k| u[k] * theta[k].cos() + w[k] * theta[k].sin())
        .collect();
    let (us, dus_ds) = local_fit(&s, &us_raw, set.us_smoothing, set.degree);
    let conv = us.iter().zip(&dus_ds).map(|(a, b)| a * b).collect();
    SurfaceLine {
        s,
        points,
        theta,
        sample_points,
        u,
        w,
        us,
        dus_ds,
        conv,
    }
}

/// How far the line runs back in x after its running maximum (m), and where that maximum
/// is: a line that overturns (a plunging front past vertical) runs back.
pub fn overturn(points: &[Vec2]) -> (Real, Option<Vec2>) {
    let mut best = 0.0;
    let mut at = None;
    let mut top = match points.first() {
        Some(p) => *p,
        None => return (0.0, None),
    };
    for p in points {
        if p[0] > top[0] {
            top = *p;
        }
        let back = top[0] - p[0];
        if back > best {
            best = back;
            at = Some(top);
        }
    }
    (best, at)
}

/// True if two non-adjacent segments of the polyline cross.
pub fn self_intersects(p: &[Vec2]) -> bool {
    let n = p.len();
    let orient =
        |a: Vec2, b: Vec2, c: Vec2| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    for i in 0..n.saturating_sub(1) {
        let (a, b) = (p[i], p[i + 1]);
        for j in i + 2..n.saturating_sub(1) {
            let (c, d) = (p[j], p[j + 1]);
            if a[0].max(b[0]) < c[0].min(d[0]) || c[0].max(d[0]) < a[0].min(b[0]) {
                continue;
            }
            let (o1, o2) = (orient(a, b, c), orient(a, b, d));
            let (o3, o4) = (orient(c, d, a), orient(c, d, b));
            if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
                return true;
            }
        }
    }
    false
}

/// `coverage` with every node below a bed segment, or less than `margin` above it, set wet
/// (at least 1): the particles' edge along a bed is ragged at the scale of Σ and would
/// otherwise join the free surface wherever the water thins out (the swash, a backwash
/// drawdown), making a line that runs back in x like an overturning front. Segments run
/// a → b in +x with the water above (walls have the fluid on their left).
pub fn fill_below_beds(
    grid: &Grid,
    coverage: &[Real],
    beds: &[[Vec2; 2]],
    margin: Real,
) -> Vec<Real> {
    let mut out = coverage.to_vec();
    for i in 0..grid.nx {
        let x = grid.x(i);
        let top = beds
            .iter()
            .filter(|[a, b]| a[0] <= x && x <= b[0] && b[0] > a[0])
            .map(|[a, b]| a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]))
            .fold(Real::NEG_INFINITY, Real::max);
        for j in 0..grid.nz {
            if grid.z(j) < top + margin {
                let c = &mut out[j * grid.nx + i];
                *c = if c.is_nan() { 1.0 } else { c.max(1.0) };
            }
        }
    }
    out
}

/// Air cavities: closed contours enclosing dry area larger than `min_area` (m²); centroid
/// and area of each.
pub fn cavities(lines: &[Contour], min_area: Real) -> Vec<(Vec2, Real)> {
    lines
        .iter()
        .filter(|c| c.closed)
        .filter_map(|c| {
            let a = c.signed_area();
            (a < -min_area).then(|| (c.centroid(), -a))
        })
        .collect()
}

/// A breaking event seen in a sequence of frames.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BreakingEvent {
    /// Time the front face first turned vertical (s).
    pub t_break: Real,
    /// Where (the tip of the front face at that time), m.
    pub x_break: Real,
    /// z of that point, m.
    pub z_break: Real,
    /// Splash-down: the jet closed an air cavity (s); `None` if not seen.
    pub t_splash: Option<Real>,
    /// Cavity centroid x at splash-down (m).
    pub x_splash: Option<Real>,
    /// Cavity centroid z at splash-down (m).
    pub z_splash: Option<Real>,
}

/// Follows the main surface from frame to frame and records the first breaking event after
/// `detect_after`: overturning by more than `min_back` (m), then the first closed cavity
/// (or a self-intersection of the line). An overturning that closes no cavity within
/// `max_wait` (s) is dropped and the next one watched (a folded surface in the swash, or a
/// jet too thin for the grid), so that the event reported is one with a splash-down.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BreakingTracker {
    /// Ignore frames before this time (s): the paddle ramp, the first waves.
    pub detect_after: Real,
    /// Smallest run-back in x that counts as overturning (m); two grid spacings by default.
    pub min_back: Real,
    /// Smallest cavity area (m²).
    pub min_cavity: Real,
    /// Longest wait for the splash-down after an overturning (s); `None`: wait for ever.
    pub max_wait: Option<Real>,
    /// The first event, once seen (the one whose frames are kept).
    pub event: Option<BreakingEvent>,
    /// Every event with a splash-down, in order (the first is `event`).
    #[serde(default)]
    pub events: Vec<BreakingEvent>,
    /// The later event being watched, once the first is complete.
    #[serde(default)]
    pub next: Option<BreakingEvent>,
    /// Least time from a splash-down to the next overturning that counts (s): the same
    /// breaker's folded surface is not a new event. Half a wave period in the pipeline.
    #[serde(default)]
    pub min_gap: Real,
}

impl BreakingTracker {
    /// Update with the contours of the frame at `t`; returns true at the first event's
    /// splash-down frame. Later events are followed the same way into [`Self::events`]
    /// ([`Self::last_splash`] says when one completes).
    pub fn update(&mut self, t: Real, lines: &[Contour]) -> bool {
        if t < self.detect_after {
            return false;
        }
        let Some(main) = main_surface(lines) else {
            return false;
        };
        let first = self.event.is_none_or(|e| e.t_splash.is_none());
        let after = self
            .events
            .last()
            .and_then(|e| e.t_splash)
            .map_or(Real::MIN, |ts| ts + self.min_gap);
        let slot = if first {
            &mut self.event
        } else {
            &mut self.next
        };
        let done = Self::watch(
            slot,
            t,
            lines,
            &main,
            after,
            self.min_back,
            self.min_cavity,
            self.max_wait,
        );
        if let Some(e) = done {
            self.events.push(e);
            if !first {
                self.next = None;
            }
        }
        first && done.is_some()
    }

    /// The event completed by the last [`Self::update`] at `t`, if one did.
    pub fn last_splash(&self, t: Real) -> Option<&BreakingEvent> {
        self.events.last().filter(|e| e.t_splash == Some(t))
    }

    /// One event's state machine: watch for an overturning (not before `after`), then for
    /// its splash-down; the completed event when it comes.
    #[allow(clippy::too_many_arguments)]
    fn watch(
        slot: &mut Option<BreakingEvent>,
        t: Real,
        lines: &[Contour],
        main: &[Vec2],
        after: Real,
        min_back: Real,
        min_cavity: Real,
        max_wait: Option<Real>,
    ) -> Option<BreakingEvent> {
        match slot {
            None => {
                if t < after {
                    return None;
                }
                let (back, at) = overturn(main);
                if back >= min_back {
                    let at = at.expect("run-back has a maximum");
                    *slot = Some(BreakingEvent {
                        t_break: t,
                        x_break: at[0],
                        z_break: at[1],
                        t_splash: None,
                        x_splash: None,
                        z_splash: None,
                    });
                }
                None
            }
            Some(e) if e.t_splash.is_none() => {
                if max_wait.is_some_and(|w| t - e.t_break > w) {
                    *slot = None;
                    return Self::watch(
                        slot, t, lines, main, after, min_back, min_cavity, max_wait,
                    );
                }
                let cav = cavities(lines, min_cavity);
                if let Some((c, _)) = cav.first() {
                    e.t_splash = Some(t);
                    e.x_splash = Some(c[0]);
                    e.z_splash = Some(c[1]);
                    Some(*e)
                } else if self_intersects(main) {
                    e.t_splash = Some(t);
                    Some(*e)
                } else {
                    None
                }
            }
            _ => None,
        }
    }
}

/// Where along a surface line Uₛ peaks and is least, and where the convective deceleration
/// (the most negative Uₛ ∂Uₛ/∂s) is strongest, over the points with x in `reach`: (x, value)
/// each, the deceleration only where it is negative.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LineExtremes {
    /// Largest Uₛ (m, m/s).
    pub us_max: Option<[Real; 2]>,
    /// Smallest Uₛ (m, m/s).
    pub us_min: Option<[Real; 2]>,
    /// Strongest deceleration (m, m/s²).
    pub decel: Option<[Real; 2]>,
}

impl LineExtremes {
    /// From the x, Uₛ and Uₛ ∂Uₛ/∂s of a line's points.
    pub fn of(x: &[Real], us: &[Real], conv: &[Real], reach: [Real; 2]) -> Self {
        let ext = |v: &[Real], max: bool| {
            x.iter()
                .zip(v)
                .filter(|(x, v)| (reach[0]..=reach[1]).contains(*x) && v.is_finite())
                .map(|(x, v)| [*x, *v])
                .reduce(|a, b| if (b[1] > a[1]) == max { b } else { a })
        };
        Self {
            us_max: ext(us, true),
            us_min: ext(us, false),
            decel: ext(conv, false).filter(|d| d[1] < 0.0),
        }
    }

    /// Of a traced line.
    pub fn of_line(l: &SurfaceLine, reach: [Real; 2]) -> Self {
        let x: Vec<Real> = l.points.iter().map(|p| p[0]).collect();
        Self::of(&x, &l.us, &l.conv, reach)
    }
}

/// Bilinear interpolation of a grid field at `p` (NaN outside or next to a dry node).
pub fn bilinear(grid: &Grid, f: &[Real], p: Vec2) -> Real {
    let fx = (p[0] - grid.origin[0]) / grid.spacing[0];
    let fz = (p[1] - grid.origin[1]) / grid.spacing[1];
    if !(fx >= 0.0 && fz >= 0.0) || fx > (grid.nx - 1) as Real || fz > (grid.nz - 1) as Real {
        return Real::NAN;
    }
    let i = (fx.floor() as usize).min(grid.nx.saturating_sub(2));
    let j = (fz.floor() as usize).min(grid.nz.saturating_sub(2));
    let (tx, tz) = (fx - i as Real, fz - j as Real);
    let at = |a: usize, b: usize| f[(j + b) * grid.nx + i + a];
    (1.0 - tz) * ((1.0 - tx) * at(0, 0) + tx * at(1, 0))
        + tz * ((1.0 - tx) * at(0, 1) + tx * at(1, 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic fit reproduces a cubic exactly, value and slope, on an uneven s and at the ends
    /// where the window is one-sided; a sample that is NaN is left out, not spread. Degree 0 is
    /// the Gaussian average: a linear f keeps its value only where the window is symmetric.
    #[test]
    fn local_fits_reproduce_their_degree_and_skip_nan() {
        let s: Vec<Real> = (0..60)
            .map(|i| 0.01 * i as Real + 0.003 * (i % 3) as Real)
            .collect();
        let f = |x: Real| 0.2 - x + 3.0 * x * x - 2.0 * x * x * x;
        let df = |x: Real| -1.0 + 6.0 * x - 6.0 * x * x;
        let mut v: Vec<Real> = s.iter().map(|&x| f(x)).collect();
        v[30] = Real::NAN;
        let (val, slope) = local_fit(&s, &v, 0.05, 3);
        for k in 0..s.len() {
            assert!((val[k] - f(s[k])).abs() < 1e-9, "value at {k}: {}", val[k]);
            assert!(
                (slope[k] - df(s[k])).abs() < 1e-7,
                "slope at {k}: {}",
                slope[k]
            );
        }
        let lin: Vec<Real> = s.iter().map(|&x| 1.0 + 2.0 * x).collect();
        let (avg, _) = local_fit(&s, &lin, 0.05, 0);
        assert!(
            (avg[0] - lin[0]).abs() > 0.05,
            "a one-sided average is biased"
        );
        let mid = (0..s.len())
            .filter(|&k| (s[k] - 0.3).abs() < 0.006)
            .collect::<Vec<_>>();
        assert!(mid.iter().all(|&k| (avg[k] - lin[k]).abs() < 0.01));
        // A sinusoid of 0.26 m wavelength (a Uₛ peak and its least value 0.13 m apart, as in
        // De Padova et al.'s Fig. 10 at splash-down) sampled every 5 mm: the cubic of the Uₛ
        // default at Σ = 0.02 m (σ = h/2 = 0.015 m) keeps 99 % of its amplitude, a Gaussian
        // average of σ = 2h = 0.06 m exp(−(kσ)²/2) = 35 % of it.
        let k = 2.0 * std::f64::consts::PI / 0.26;
        let xs: Vec<Real> = (0..400).map(|i| 0.005 * i as Real).collect();
        let wave: Vec<Real> = xs.iter().map(|x| (k * x).cos()).collect();
        let amp = |v: &[Real]| v[150..250].iter().fold(0.0, |m: Real, x| m.max(x.abs()));
        let kept = amp(&local_fit(&xs, &wave, 0.015, 3).0);
        assert!(kept > 0.99, "cubic keeps {kept}");
        let gauss = amp(&local_fit(&xs, &wave, 0.06, 0).0);
        let expect = (-0.5 * (k * 0.06).powi(2)).exp();
        assert!(
            (gauss - expect).abs() < 0.01,
            "Gaussian keeps {gauss}, theory {expect}"
        );
        // Too few finite samples for a cubic: NaN, not a guess.
        let (few, _) = local_fit(&[0.0, 0.01, 0.02], &[1.0, Real::NAN, 2.0], 0.05, 3);
        assert!(few.iter().all(|x| x.is_nan()));
    }

    #[test]
    fn line_extremes_stay_in_the_reach_and_skip_nan() {
        // Uₛ = sin over x ∈ [0, 2π): peak at π/2, least at 3π/2; conv = −Uₛ, so the strongest
        // deceleration is at the Uₛ peak. Restricted to [0, 4]: the least Uₛ is at the reach's
        // end (x = 4), not at 3π/2 = 4.71; a NaN at the true peak moves the peak one point.
        let x: Vec<Real> = (0..629).map(|k| k as Real * 0.01).collect();
        let mut us: Vec<Real> = x.iter().map(|x| x.sin()).collect();
        let conv: Vec<Real> = us.iter().map(|u| -u).collect();
        let e = LineExtremes::of(&x, &us, &conv, [0.0, 7.0]);
        assert!((e.us_max.unwrap()[0] - 1.57).abs() < 0.006);
        assert!((e.us_min.unwrap()[0] - 4.71).abs() < 0.006);
        assert!((e.decel.unwrap()[0] - 1.57).abs() < 0.006);
        let e = LineExtremes::of(&x, &us, &conv, [0.0, 4.0]);
        assert_eq!(e.us_min.unwrap()[0], 4.0);
        us[157] = Real::NAN;
        let e = LineExtremes::of(&x, &us, &conv, [0.0, 7.0]);
        assert!(e.us_max.unwrap()[1].is_finite());
        assert_ne!(e.us_max.unwrap()[0], x[157]);
        // No deceleration anywhere: none reported.
        let e = LineExtremes::of(&x, &us, &vec![0.5; x.len()], [0.0, 7.0]);
        assert!(e.decel.is_none());
    }
}
