//! The wave-flume report of a run directory (`report.md`, `report_waves.nc`, H(x) figure):
//! waves near the paddle against the target, height loss along the flat bed, H(x) on the
//! slope against linear shoaling, and the breaker against De Padova et al. (2018) §2–4.
//! It reads what the run wrote (`resolved.toml`, `analysis/wave_gauges.nc`,
//! `analysis/summary.json`, `run.json`), so it can be rerun on any finished run.
// Without NetCDF the report cannot read its gauges: only the types stay in use.
#![cfg_attr(not(feature = "netcdf"), allow(unused_imports, dead_code))]
use super::waves::{shoaling, zero_up_crossing, WaveStats};
use crate::real::Real;
use crate::scene::{Motion, Resolved};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What the report found, per gauge and overall.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FlumeReport {
    /// Gauge x (m) and its statistics over the window (None: no whole wave).
    pub gauges: Vec<(Real, Option<WaveStats>)>,
    /// Averaging window (s).
    pub window: [Real; 2],
    /// Target H, T, d of the paddle.
    pub target: [Real; 3],
    /// (a) mean H and T of the gauges 3–4 m from the paddle, errors (fractions).
    pub paddle: Option<[Real; 4]>,
    /// (b) relative H loss along the flat bed (linear fit over the flat gauges).
    pub flat_loss: Option<Real>,
    /// (c) (x, d, H, H_shoaling, H_incident, K_r) on the slope up to breaking; the last two
    /// from the two-gauge separation of the first harmonic (NaN where no pair serves).
    pub shoaling: Vec<[Real; 6]>,
    /// (d) the first breaker at the gauges.
    pub breaker: Option<Breaker>,
    /// (d) the tracked event: overturning and splash-down times and places.
    pub event: Option<crate::analysis::surface::BreakingEvent>,
    /// Every breaker with a splash-down (`analysis/summary.json`), the first included.
    pub breakers: Vec<crate::analysis::pipeline::BreakerRecord>,
    /// (f) ω of the time-mean flow in the Fig. 7 region onshore of Section 0, per band: (name, z range
    /// of the nodes used, min, median, max).
    pub section0_vorticity: Vec<Band>,
    /// The kernel coverage at which a grid node counts as wet in a sample.
    pub coverage_min: Real,
    /// The scene's `[report]` sections (Section 0 first; empty without the table).
    pub sections: Vec<Real>,
    /// The scene's `[report]` reach (m).
    pub reach: Option<[Real; 2]>,
    /// (f) Figs. 8, 10 and 11 in numbers, over `reach`: the frames before, during and after
    /// splash-down, then the time-mean flow.
    pub surface: Vec<SurfaceRow>,
}

/// (d) The first breaker: where it overturns and how it breaks.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Breaker {
    /// Overturning x (m).
    pub x: Real,
    /// Still-water depth there (m).
    pub depth: Real,
    /// H at the last gauge before it (m).
    pub height: Real,
    /// Iribarren number ξ_b = tan β / √(H_b/L0).
    pub iribarren: Real,
    /// Battjes' (1974) type: spilling, plunging, surging/collapsing.
    pub kind: &'static str,
}

/// Where along the reach the surface-parallel velocity and its convective acceleration peak,
/// and the extremes of ω below the surface, for one frame (or the time mean).
#[derive(Debug, Clone, serde::Serialize)]
pub struct SurfaceRow {
    /// "before", "during", "after" splash-down, or "time mean".
    pub label: String,
    /// Frame time (s); None for the time mean.
    pub time: Option<Real>,
    /// (x, value) of the largest Uₛ (m, m/s).
    pub us_max: Option<[Real; 2]>,
    /// (x, value) of the smallest Uₛ (m, m/s).
    pub us_min: Option<[Real; 2]>,
    /// (x, value) of the strongest deceleration, the most negative Uₛ ∂Uₛ/∂s (m, m/s²).
    pub decel: Option<[Real; 2]>,
    /// Smallest and largest ω at nodes with kernel coverage ≥ 1/2 (1/s).
    pub omega: Option<[Real; 2]>,
}

/// The variables `names` of `f`, all read as reals; None if one is missing.
#[cfg(feature = "netcdf")]
fn nc_vars<const N: usize>(f: &netcdf::File, names: [&str; N]) -> Option<[Vec<Real>; N]> {
    let v: Option<Vec<Vec<Real>>> = names
        .iter()
        .map(|n| f.variable(n)?.get_values::<Real, _>(..).ok())
        .collect();
    v?.try_into().ok()
}

/// The `analysis/mean_<grid>.nc` files of run directory `dir`, each with the path of its
/// mean surface line (`surface_mean_<grid>.nc`, which exists where the grid traced one).
#[cfg(feature = "netcdf")]
fn mean_files(dir: &Path) -> Vec<(std::path::PathBuf, std::path::PathBuf)> {
    let a = dir.join("analysis");
    let mut v: Vec<_> = std::fs::read_dir(&a)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            let grid = name.strip_prefix("mean_")?.strip_suffix(".nc")?.to_string();
            Some((e.path(), a.join(format!("surface_mean_{grid}.nc"))))
        })
        .collect();
    v.sort();
    v
}

/// What a [`SurfaceRow`] reads from a grid file (grid x, ω, coverage) and from the surface
/// file beside it (the line's x, Uₛ, Uₛ∂Uₛ/∂s).
const GRID_VARS: [&str; 3] = ["x", "omega", "coverage"];
/// [`GRID_VARS`] of a grid file and [`LINE_VARS`] of its surface file.
type GridAndLine = ([Vec<Real>; 3], [Vec<Real>; 3]);
const LINE_VARS: [&str; 3] = ["x", "us", "conv"];

/// [`SurfaceRow`]s from `analysis/breaking.nc` (the splash-down frames) and the finest
/// `analysis/mean_*.nc` that holds a mean surface line.
#[cfg(feature = "netcdf")]
fn surface_rows(dir: &Path, reach: [Real; 2]) -> Vec<SurfaceRow> {
    let row =
        |label: String, time, sx: &[Real], us: &[Real], conv: &[Real], om: Option<[Real; 2]>| {
            let e = crate::analysis::surface::LineExtremes::of(sx, us, conv, reach);
            SurfaceRow {
                label,
                time,
                us_max: e.us_max,
                us_min: e.us_min,
                decel: e.decel,
                omega: om,
            }
        };
    // ω extremes over the reach's nodes of one (z, x) slab.
    let omega_range = |gx: &[Real], om: &[Real], cov: &[Real]| -> Option<[Real; 2]> {
        let nx = gx.len();
        let v: Vec<Real> = (0..om.len())
            .filter(|&n| {
                (reach[0]..=reach[1]).contains(&gx[n % nx]) && cov[n] >= 0.5 && om[n].is_finite()
            })
            .map(|n| om[n])
            .collect();
        (!v.is_empty()).then(|| {
            [
                v.iter().copied().fold(Real::MAX, Real::min),
                v.iter().copied().fold(Real::MIN, Real::max),
            ]
        })
    };
    let mut rows = Vec::new();
    let grid_and_line = |grid: &Path, line: &Path| -> Option<GridAndLine> {
        let (g, l) = (netcdf::open(grid).ok()?, netcdf::open(line).ok()?);
        Some((nc_vars(&g, GRID_VARS)?, nc_vars(&l, LINE_VARS)?))
    };
    let a = dir.join("analysis");
    if let (Ok(f), Some(([gx, om, cov], [sx, us, conv]))) = (
        netcdf::open(a.join("breaking.nc")),
        grid_and_line(&a.join("breaking.nc"), &a.join("surface_breaking.nc")),
    ) {
        if let Some([t]) = nc_vars(&f, ["time"]) {
            let (n, m) = (t.len().max(1), sx.len() / t.len().max(1));
            let slab = om.len() / n;
            for (k, tag) in ["before", "during", "after"]
                .iter()
                .enumerate()
                .take(t.len())
            {
                let line = k * m..(k + 1) * m;
                let nodes = k * slab..(k + 1) * slab;
                rows.push(row(
                    format!("{tag} splash-down"),
                    Some(t[k]),
                    &sx[line.clone()],
                    &us[line.clone()],
                    &conv[line],
                    omega_range(&gx, &om[nodes.clone()], &cov[nodes]),
                ));
            }
        }
    }
    // The finest mean grid with a surface line.
    let mut best: Option<(Real, SurfaceRow)> = None;
    for (grid, line) in mean_files(dir) {
        let Some(([gx, om, cov], [sx, us, conv])) = grid_and_line(&grid, &line) else {
            continue;
        };
        let dx = gx.get(1).map_or(Real::MAX, |x1| x1 - gx[0]);
        if best.as_ref().is_none_or(|(d, _)| dx < *d) {
            let om = omega_range(&gx, &om, &cov);
            best = Some((dx, row("time mean".into(), None, &sx, &us, &conv, om)));
        }
    }
    rows.extend(best.map(|(_, r)| r));
    rows
}

/// The fields of one mean grid that the Fig. 7 bands need (node n = k·nx + i).
struct MeanGrid {
    dx: Real,
    x: Vec<Real>,
    z: Vec<Real>,
    u: Vec<Real>,
    w: Vec<Real>,
    counts: Vec<Real>,
}

/// A Fig. 7 band: its name, the z range of its nodes and ω's extremes and median there.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Band {
    /// Which band ("upper column …", "near the bed …").
    pub name: String,
    /// z of its lowest and highest node (m).
    pub z: [Real; 2],
    /// Least ω (1/s).
    pub min: Real,
    /// Median ω (1/s).
    pub median: Real,
    /// Largest ω (1/s).
    pub max: Real,
}

/// ω of the time-mean velocity at the paper's Fig. 7 measuring points, from the finest mean
/// grid of run directory `dir` whose x range holds them.
#[cfg(feature = "netcdf")]
fn section_vorticity(
    dir: &Path,
    x0: Real,
    level: Real,
    min_count: Real,
    bed_at: impl Fn(Real) -> Option<Real>,
) -> Vec<Band> {
    let mut best: Option<MeanGrid> = None;
    for (path, _) in mean_files(dir) {
        let Ok(f) = netcdf::open(&path) else { continue };
        let Some([x, z, u, w, counts]) = nc_vars(&f, ["x", "z", "u", "w", "counts"]) else {
            continue;
        };
        if x.len() < 2 || x0 + 0.01 < x[0] || x0 + 0.10 > x[x.len() - 1] {
            continue;
        }
        let dx = x[1] - x[0];
        if best.as_ref().is_none_or(|b| dx < b.dx) {
            best = Some(MeanGrid {
                dx,
                x,
                z,
                u,
                w,
                counts,
            });
        }
    }
    best.map_or_else(Vec::new, |g| fig7_bands(&g, x0, level, min_count, bed_at))
}

/// The Fig. 7 bands on mean grid `g`. The paper's measuring points (De Padova et al. 2018,
/// §2) are ten verticals 1–10 cm onshore of Section 0 (`x0`), sampled from the still-water
/// level `level` down, 1 cm apart in the top 4 cm (between the troughs and still water, where
/// a probe reads only while it is wet) and 0.5 cm apart below. Here: the grid columns
/// nearest those verticals, in two bands, the upper column (still water down to 0.07 m below
/// it, the paper's "upper water column") and 1–4 cm above the local bed (`bed_at`). A node
/// counts where it is wet in at least `min_count` samples (as many as the window has waves;
/// whether a sample is wet is the analysis's `coverage_min`, in the flume scenes a kernel
/// coverage ≥ ½, below the free surface). ω = ∂U/∂z − ∂V/∂x is taken again from the mean
/// U, V of those nodes only, so that a node's differences never lean on a neighbour above
/// the crests whose mean rests on a few samples (one-sided there, as at the paper's top
/// measuring point).
fn fig7_bands(
    g: &MeanGrid,
    x0: Real,
    level: Real,
    min_count: Real,
    bed_at: impl Fn(Real) -> Option<Real>,
) -> Vec<Band> {
    let MeanGrid {
        x, z, u, w, counts, ..
    } = g;
    let nx = x.len();
    let grid = crate::analysis::grid::Grid {
        name: String::new(),
        origin: [x[0], z[0]],
        spacing: [
            x.get(1).map_or(1.0, |x1| x1 - x[0]),
            z.get(1).map_or(1.0, |z1| z1 - z[0]),
        ],
        nx,
        nz: z.len(),
    };
    let keep = |f: &[Real]| -> Vec<Real> {
        f.iter()
            .zip(counts)
            .map(|(&v, &c)| if c >= min_count { v } else { Real::NAN })
            .collect()
    };
    let om = crate::analysis::derived::vorticity(&grid, &keep(u), &keep(w));
    let mut cols: Vec<usize> = (1..=10)
        .map(|k| {
            let xv = x0 + 0.01 * k as Real;
            (0..nx)
                .min_by(|&a, &b| (x[a] - xv).abs().total_cmp(&(x[b] - xv).abs()))
                .unwrap_or(0)
        })
        .collect();
    cols.dedup();
    // Rounding slack only, so that a node on a band's edge counts.
    let tol = 1e-6 * grid.spacing[1].abs();
    let upper = |_: Real| Some((level - 0.07, level));
    let near_bed = |xc: Real| bed_at(xc).map(|b| (b + 0.01, b + 0.04));
    /// A band's z range (lo, hi) at a column's x, if it has one there.
    type Range<'a> = &'a dyn Fn(Real) -> Option<(Real, Real)>;
    let bands: [(&str, Range); 2] = [
        ("upper column (z from −0.07 m to still water)", &upper),
        ("near the bed (1–4 cm above it)", &near_bed),
    ];
    bands
        .iter()
        .filter_map(|(name, range)| {
            let mut v: Vec<(Real, Real)> = Vec::new();
            for &i in &cols {
                let Some((lo, hi)) = range(x[i]) else {
                    continue;
                };
                for k in (0..z.len()).filter(|&k| z[k] >= lo - tol && z[k] <= hi + tol) {
                    let n = k * nx + i;
                    if om[n].is_finite() {
                        v.push((z[k], om[n]));
                    }
                }
            }
            if v.is_empty() {
                return None;
            }
            let zr = [
                v.iter().map(|p| p.0).fold(Real::MAX, Real::min),
                v.iter().map(|p| p.0).fold(Real::MIN, Real::max),
            ];
            v.sort_by(|a, b| a.1.total_cmp(&b.1));
            Some(Band {
                name: name.to_string(),
                z: zr,
                min: v[0].1,
                median: v[v.len() / 2].1,
                max: v[v.len() - 1].1,
            })
        })
        .collect()
}

fn read_err(p: &Path, e: impl std::fmt::Display) -> String {
    format!("{}: {e}", p.display())
}

/// z of the bed under x: the highest non-vertical wall point at x below the still-water level.
fn bed(r: &Resolved, x: Real, level: Real) -> Option<Real> {
    let mut best: Option<Real> = None;
    for w in &r.scene.walls {
        if w.motion.is_some() {
            continue;
        }
        for s in w.points.windows(2) {
            let (a, b) = (s[0], s[1]);
            let (lo, hi) = (a[0].min(b[0]), a[0].max(b[0]));
            if hi - lo < 1e-12 || x < lo || x > hi {
                continue;
            }
            let z = a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]);
            if z < level && best.is_none_or(|v| z > v) {
                best = Some(z);
            }
        }
    }
    best
}

/// Build the report of run directory `dir`.
#[cfg(feature = "netcdf")]
pub fn build(dir: &Path) -> Result<FlumeReport, String> {
    let rp = dir.join("resolved.toml");
    let r: Resolved = toml::from_str(&std::fs::read_to_string(&rp).map_err(|e| read_err(&rp, e))?)
        .map_err(|e| read_err(&rp, e))?;
    let Some((h_t, t_t, d_t)) = r.scene.walls.iter().find_map(|w| match &w.motion {
        Some(Motion::Piston {
            wave_height,
            period,
            depth,
            ..
        }) => Some((*wave_height, *period, *depth)),
        _ => None,
    }) else {
        return Err(format!(
            "{}: no piston paddle: not a wave flume",
            rp.display()
        ));
    };
    let level = r
        .scene
        .fluid
        .blocks
        .iter()
        .map(|b| b.max[1])
        .fold(Real::MIN, Real::max);
    let g = crate::boundary::motion::PISTON_G;
    let wp = dir.join("analysis/wave_gauges.nc");
    let f = netcdf::open(&wp).map_err(|e| read_err(&wp, e))?;
    let get = |name: &str| -> Result<Vec<Real>, String> {
        f.variable(name)
            .ok_or_else(|| read_err(&wp, format!("no variable {name}")))?
            .get_values::<Real, _>(..)
            .map_err(|e| read_err(&wp, e))
    };
    let (t, xs, eta) = (get("time")?, get("x")?, get("eta")?);
    let ns = xs.len();
    let window = r
        .scene
        .analysis
        .as_ref()
        .and_then(|a| a.average.as_ref())
        .map(|a| [a.start, a.start + a.periods as Real * a.period])
        .unwrap_or([0.5 * r.scene.time.end, r.scene.time.end]);
    let series: Vec<Vec<Real>> = (0..ns)
        .map(|s| (0..t.len()).map(|k| eta[k * ns + s]).collect())
        .collect();
    let gauges: Vec<(Real, Option<WaveStats>)> = (0..ns)
        .map(|s| {
            (
                xs[s],
                zero_up_crossing(&t, &series[s], window[0], window[1]),
            )
        })
        .collect();
    let depth = |x: Real| bed(&r, x, level).map(|z| level - z);
    // (a) 3–4 m from the paddle.
    let near: Vec<&WaveStats> = gauges
        .iter()
        .filter(|(x, _)| (3.0..=4.0).contains(x))
        .filter_map(|(_, s)| s.as_ref())
        .collect();
    let paddle = (!near.is_empty()).then(|| {
        let h = near.iter().map(|s| s.height).sum::<Real>() / near.len() as Real;
        let p = near.iter().map(|s| s.period).sum::<Real>() / near.len() as Real;
        [h, p, h / h_t - 1.0, p / t_t - 1.0]
    });
    // (b) flat bed: gauges where the depth is the paddle's, from 1 m on (the paddle's
    // evanescent modes decay within about a depth).
    let flat: Vec<(Real, Real)> = gauges
        .iter()
        .filter(|(x, s)| {
            *x >= 1.0 && s.is_some() && depth(*x).is_some_and(|d| (d - d_t).abs() < 1e-6)
        })
        .map(|(x, s)| (*x, s.unwrap().height))
        .collect();
    let flat_loss = (flat.len() >= 3).then(|| {
        let n = flat.len() as Real;
        let (mx, my) = (
            flat.iter().map(|p| p.0).sum::<Real>() / n,
            flat.iter().map(|p| p.1).sum::<Real>() / n,
        );
        let slope = flat.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<Real>()
            / flat.iter().map(|p| (p.0 - mx).powi(2)).sum::<Real>();
        let (x0, x1) = (flat[0].0, flat[flat.len() - 1].0);
        let h0 = my + slope * (x0 - mx);
        -slope * (x1 - x0) / h0
    });
    let summary = std::fs::read_to_string(dir.join("analysis/summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok());
    let field = |name: &str| summary.as_ref().and_then(|v| v.get(name)).cloned();
    let event = field("breaking")
        .and_then(|b| serde_json::from_value::<crate::analysis::surface::BreakingEvent>(b).ok());
    let breakers = field("breakers")
        .and_then(|b| serde_json::from_value(b).ok())
        .unwrap_or_default();
    let breaking = event.map(|e| e.x_break);
    // (c) the slope, from its toe (the last flat gauge) to breaking.
    let reference = flat.last().copied();
    // The beach reflects part of each wave, and the partial standing wave moves a gauge's
    // H by up to ±K_r H along x: the incident height scales the gauge's H by the incident
    // share of its first harmonic, from the two-gauge method with the next gauge shoreward
    // (or, where that pair is ill-conditioned or past breaking, the previous one).
    let first_harmonic: Vec<Option<[Real; 2]>> = series
        .iter()
        .map(|e| super::waves::harmonic(&t, e, t_t, 1, window[0], window[1]))
        .collect();
    let incident = |j: usize| -> Option<[Real; 2]> {
        let a = first_harmonic[j]?;
        let amp = a[0].hypot(a[1]);
        // On the slope both waves shoal between the gauges: in the WKB approximation each
        // keeps its energy flux, so the second gauge's amplitude is divided by the linear
        // shoaling factor between them, and the phase is ∫k dx (Simpson's rule).
        let pair = |i1: usize, i2: usize| -> Option<[Real; 2]> {
            let (x1, x2) = (xs[i1], xs[i2]);
            let (d1, dm, d2) = (depth(x1)?, depth(0.5 * (x1 + x2))?, depth(x2)?);
            let k = |d: Real| crate::boundary::wavemaker::wavenumber(t_t, d, g);
            let k_mean = (k(d1) + 4.0 * k(dm) + k(d2)) / 6.0;
            let ks = shoaling(t_t, d1, d2, g);
            let a2 = first_harmonic[i2]?;
            let [ai, ar] = super::waves::incident_reflected(
                first_harmonic[i1]?,
                [a2[0] / ks, a2[1] / ks],
                k_mean,
                x2 - x1,
            )?;
            // The incident amplitude at gauge j: A_I at the first gauge, shoaled to the second.
            let at_j = if i2 == j { ai * ks } else { ai };
            Some([at_j / amp, ar / ai])
        };
        let next = (j + 1..ns).find(|&i| xs[i] > xs[j]);
        let prev = (0..j).rev().find(|&i| xs[i] < xs[j]);
        next.filter(|&i| breaking.is_none_or(|xb| xs[i] <= xb))
            .and_then(|i| pair(j, i))
            .or_else(|| prev.and_then(|i| pair(i, j)))
    };
    let shoal: Vec<[Real; 6]> = match reference {
        Some((x_ref, h_ref)) => (0..ns)
            .filter(|&j| {
                let (x, s) = &gauges[j];
                *x > x_ref && s.is_some() && breaking.is_none_or(|xb| *x <= xb)
            })
            .filter_map(|j| {
                let (x, s) = &gauges[j];
                let d = depth(*x)?;
                let h = s.unwrap().height;
                let [share, kr] = incident(j).unwrap_or([Real::NAN; 2]);
                (d > 0.0).then(|| [*x, d, h, h_ref * shoaling(t_t, d_t, d, g), h * share, kr])
            })
            .collect(),
        None => Vec::new(),
    };
    // (d) breaker: height at the last gauge before the break point; Iribarren ξ_b =
    // tan β / √(H_b/L0), L0 = g T²/2π; Battjes (1974): < 0.4 spilling, 0.4–2.0 plunging.
    let breaker = breaking.and_then(|xb| {
        let db = depth(xb)?;
        let hb = gauges
            .iter()
            .rfind(|(x, s)| *x <= xb && s.is_some())
            .map(|(_, s)| s.unwrap().height)?;
        let slope = {
            let (za, zb) = (bed(&r, xb - 0.5, level)?, bed(&r, xb + 0.5, level)?);
            (zb - za).abs()
        };
        let l0 = g * t_t * t_t / (2.0 * std::f64::consts::PI);
        let xi = slope / (hb / l0).sqrt();
        let kind = if xi < 0.4 {
            "spilling"
        } else if xi <= 2.0 {
            "plunging"
        } else {
            "surging/collapsing"
        };
        Some(Breaker {
            x: xb,
            depth: db,
            height: hb,
            iribarren: xi,
            kind,
        })
    });
    let analysis = r.scene.analysis.as_ref();
    let periods = analysis
        .and_then(|a| a.average.as_ref())
        .map_or(1, |a| a.periods);
    let (sections, reach) = r
        .scene
        .report
        .as_ref()
        .map_or((Vec::new(), None), |p| (p.sections.clone(), Some(p.reach)));
    let section0_vorticity = sections.first().map_or(Vec::new(), |&x0| {
        section_vorticity(dir, x0, level, periods as Real, |x| bed(&r, x, level))
    });
    let coverage_min = analysis.map_or(0.0, |a| a.coverage_min);
    let surface = reach.map_or(Vec::new(), |reach| surface_rows(dir, reach));
    Ok(FlumeReport {
        gauges,
        window,
        target: [h_t, t_t, d_t],
        paddle,
        flat_loss,
        shoaling: shoal,
        breaker,
        event,
        breakers,
        section0_vorticity,
        coverage_min,
        sections,
        reach,
        surface,
    })
}

/// Median and range of `v` (NaN and empty: "—").
fn median_range(v: &mut [Real]) -> String {
    if v.is_empty() {
        return "—".into();
    }
    v.sort_by(Real::total_cmp);
    let n = v.len();
    let med = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    format!("{med:.3} ({:.3} … {:.3})", v[0], v[n - 1])
}

/// Every breaker whose overturning falls in the averaging window: where it overturns and
/// where Uₛ and the deceleration peak at its splash-down and T/10 after, as median and
/// range over the breakers (the paper's Fig. 10 shows one breaker's frames).
fn breakers_table(
    md: &mut String,
    all: &[crate::analysis::pipeline::BreakerRecord],
    window: [Real; 2],
) {
    let b: Vec<_> = all
        .iter()
        .filter(|r| (window[0]..=window[1]).contains(&r.event.t_break))
        .collect();
    if b.is_empty() {
        return;
    }
    let col = |f: &dyn Fn(&crate::analysis::pipeline::BreakerRecord) -> Option<Real>| {
        let mut v: Vec<Real> = b
            .iter()
            .filter_map(|r| f(r))
            .filter(|x| x.is_finite())
            .collect();
        (median_range(&mut v), v.len())
    };
    let _ = writeln!(
        md,
        "Every breaker of the window ({} with a splash-down, overturning at t = {:.1}–{:.1} s): median (range) over them, and how many have the quantity.\n\n| quantity | paper | ours | breakers |\n|---|---|---|---|",
        b.len(),
        b.first().map_or(0.0, |r| r.event.t_break),
        b.last().map_or(0.0, |r| r.event.t_break),
    );
    type Row<'a> = (
        &'a str,
        &'a str,
        Box<dyn Fn(&crate::analysis::pipeline::BreakerRecord) -> Option<Real>>,
    );
    let rows: Vec<Row> = vec![
        (
            "overturning x (m)",
            "14.9",
            Box::new(|r| Some(r.event.x_break)),
        ),
        (
            "cavity at splash-down, x (m)",
            "—",
            Box::new(|r| r.event.x_splash),
        ),
        (
            "overturning to splash-down (s)",
            "—",
            Box::new(|r| r.event.t_splash.map(|t| t - r.event.t_break)),
        ),
        (
            "during: deceleration peak x (m)",
            "14.6",
            Box::new(|r| r.during.decel.map(|d| d[0])),
        ),
        (
            "during: Uₛ peak x (m)",
            "14.57",
            Box::new(|r| r.during.us_max.map(|d| d[0])),
        ),
        (
            "during: least Uₛ x (m)",
            "14.7",
            Box::new(|r| r.during.us_min.map(|d| d[0])),
        ),
        (
            "after (T/10): deceleration peak x (m)",
            "15.0",
            Box::new(|r| r.after.and_then(|a| a.decel).map(|d| d[0])),
        ),
        (
            "after: Uₛ peak x (m)",
            "14.98",
            Box::new(|r| r.after.and_then(|a| a.us_max).map(|d| d[0])),
        ),
        (
            "after: least Uₛ x (m)",
            "15.07",
            Box::new(|r| r.after.and_then(|a| a.us_min).map(|d| d[0])),
        ),
    ];
    for (name, paper, f) in &rows {
        let (s, n) = col(f.as_ref());
        let _ = writeln!(md, "| {name} | {paper} | {s} | {n} |");
    }
    md.push('\n');
}

/// Run statistics a finished job leaves in `run.json`.
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct RunStats {
    /// Fluid particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// Wall time of the run loop (s), over all its segments when it was resumed (each up to
    /// the checkpoint the next one continued from).
    pub wall_seconds: Real,
    /// Particle-steps per second (all steps over that wall time).
    pub particle_steps_per_second: Real,
    /// Run segments: 1, plus one per resume (0 in files of older builds).
    #[serde(default)]
    pub segments: u32,
    /// Worker threads.
    pub threads: usize,
    /// Particle spacing Σ (m).
    pub spacing: Real,
}

/// Write `report.md`, `report_waves.nc` and `fig_wave_height.{png,svg}` into `dir`; `others`
/// are runs of the same scene at other resolutions for the crest-height comparison.
#[cfg(feature = "netcdf")]
pub fn write(dir: &Path, others: &[PathBuf]) -> Result<PathBuf, String> {
    let rep = build(dir)?;
    let mut md = String::new();
    let [h_t, t_t, d_t] = rep.target;
    let pct = |v: Real| format!("{:+.2} %", 100.0 * v);
    let _ = writeln!(md, "# Wave-flume report: {}\n", dir.display());
    let _ = writeln!(
        md,
        "Target: H = {h_t} m, T = {t_t} s, d = {d_t} m. Statistics of zero-up-crossing waves over t = {:.1}–{:.1} s (the averaging window).\n",
        rep.window[0], rep.window[1]
    );
    let _ = writeln!(
        md,
        "## (a) Waves 3–4 m from the paddle (goal: H within 5 %, T within 1 %)\n"
    );
    match rep.paddle {
        Some([h, p, eh, ep]) => {
            let _ = writeln!(
                md,
                "H = {h:.4} m ({}, {}), T = {p:.4} s ({}, {})\n",
                pct(eh),
                if eh.abs() <= 0.05 { "pass" } else { "FAIL" },
                pct(ep),
                if ep.abs() <= 0.01 { "pass" } else { "FAIL" }
            );
        }
        None => md.push_str("no whole wave at gauges between 3 and 4 m\n\n"),
    }
    let _ = writeln!(
        md,
        "## (b) Height loss along the flat bed (goal: below 5 %)\n"
    );
    match rep.flat_loss {
        Some(l) => {
            let _ = writeln!(
                md,
                "linear fit of H over the flat-bed gauges from 1 m: loss {} ({})\n",
                pct(l),
                if l < 0.05 { "pass" } else { "FAIL" }
            );
        }
        None => md.push_str("fewer than 3 flat-bed gauges with waves\n\n"),
    }
    let _ = writeln!(
        md,
        "## (c) H(x) on the slope against linear shoaling, until breaking\n"
    );
    md.push_str("The incident H is the gauge's H times the incident share of its first harmonic, separated from the beach's reflection with the next gauge (Goda & Suzuki 1976, two gauges; K_r the reflected over the incident amplitude).\n\n");
    md.push_str(
        "| x (m) | d (m) | H (m) | H linear shoaling (m) | difference | incident H (m) | K_r | difference, incident |\n|---|---|---|---|---|---|---|---|\n",
    );
    for [x, d, h, hs, hi, kr] in &rep.shoaling {
        let (hi_s, kr_s, di_s) = if hi.is_finite() {
            (format!("{hi:.4}"), format!("{kr:.3}"), pct(hi / hs - 1.0))
        } else {
            ("—".into(), "—".into(), "—".into())
        };
        let _ = writeln!(
            md,
            "| {x:.2} | {d:.3} | {h:.4} | {hs:.4} | {} | {hi_s} | {kr_s} | {di_s} |",
            pct(h / hs - 1.0)
        );
    }
    let _ = writeln!(
        md,
        "\n## (d) The breaker (paper: x ≈ 14.9 m, d ≈ 0.11 m, ξ_b = 0.71, plunging)\n"
    );
    match &rep.breaker {
        Some(b) => {
            let _ = writeln!(
                md,
                "first overturning at x = {:.3} m, depth {:.3} m; H_b (last gauge before it) = {:.4} m; ξ_b = {:.3}: {}\n",
                b.x, b.depth, b.height, b.iribarren, b.kind
            );
        }
        None => {
            md.push_str("no breaking event detected in the analysis window");
            // How far the waves got from breaking: the largest H/d on the slope against the
            // depth-limited breaker index of solitary-wave theory, H/d ≈ 0.78 (McCowan 1894).
            if let Some([x, d, h, ..]) = rep
                .shoaling
                .iter()
                .copied()
                .max_by(|a, b| (a[2] / a[1]).total_cmp(&(b[2] / b[1])))
            {
                let _ = write!(
                    md,
                    "; the largest H/d at the slope gauges is {:.2} (H = {h:.4} m at x = {x:.2} m, d = {d:.3} m), against the depth-limited breaker index of about 0.78",
                    h / d
                );
            }
            md.push_str("\n\n");
        }
    }
    if let Some(e) = &rep.event {
        let _ = writeln!(
            md,
            "overturning first seen at t = {:.2} s (tip at z = {:+.3} m); {}\n",
            e.t_break,
            e.z_break,
            match (e.t_splash, e.x_splash, e.z_splash) {
                (Some(ts), Some(xs), Some(zs)) => format!(
                    "splash-down (the jet closes an air cavity) at t = {ts:.2} s, {:.2} s after it, cavity at x = {xs:.3} m, z = {zs:+.3} m",
                    ts - e.t_break
                ),
                (Some(ts), _, _) => format!(
                    "splash-down (the surface line crosses itself) at t = {ts:.2} s, {:.2} s after it",
                    ts - e.t_break
                ),
                _ => "no splash-down seen after it (no air cavity closed)".to_string(),
            }
        );
    }
    breakers_table(&mut md, &rep.breakers, rep.window);
    let _ = writeln!(md, "## (e) Crest heights at the sections, by resolution\n");
    // The sections shoreward last, as along the flume.
    let mut at = rep.sections.clone();
    at.sort_by(Real::total_cmp);
    let head: Vec<String> = ["run", "Σ (m)", "particles", "wall time (s)"]
        .map(String::from)
        .into_iter()
        .chain(at.iter().map(|x| format!("x = {x}")))
        .collect();
    let _ = writeln!(
        md,
        "| {} |\n|{}",
        head.join(" | "),
        "---|".repeat(head.len())
    );
    for d in std::iter::once(dir.to_path_buf()).chain(others.iter().cloned()) {
        let stats: RunStats = std::fs::read_to_string(d.join("run.json"))
            .ok()
            .and_then(|s| serde_json::from_str(&s).ok())
            .unwrap_or_default();
        // One build per run (it reads the run's NetCDF); this run's report is already built.
        let other = if d == dir { None } else { build(&d).ok() };
        let r = if d == dir { Some(&rep) } else { other.as_ref() };
        let crest = |x: Real| {
            r.and_then(|r| {
                r.gauges
                    .iter()
                    .find(|(gx, _)| (gx - x).abs() < 1e-6)
                    .and_then(|(_, s)| s.map(|s| format!("{:.4}", s.crest)))
            })
        };
        let cells: Vec<String> = [
            d.display().to_string(),
            stats.spacing.to_string(),
            stats.particles.to_string(),
            format!("{:.0}", stats.wall_seconds),
        ]
        .into_iter()
        .chain(at.iter().map(|&x| crest(x).unwrap_or_else(|| "—".into())))
        .collect();
        let _ = writeln!(md, "| {} |", cells.join(" | "));
    }
    md.push_str("\nNo measured crest heights are available here (the paper's Fig. 4 data are not published): the table compares resolutions with each other.\n");
    let _ = writeln!(md, "\n## (f) Vorticity and surface velocity\n");
    if !rep.section0_vorticity.is_empty() {
        let _ = writeln!(
            md,
            "ω = ∂U/∂z − ∂V/∂x of the time-mean flow at the paper's Fig. 7 measuring points: the ten verticals 1–10 cm onshore of Section 0 (x = {} m), from the still-water level down (the paper samples from still water down, so its top 4 cm lie between the troughs and still water and are read while wet); wet-conditional means, a node wet in a sample where its kernel coverage is ≥ {:.2}, counted where it is wet in at least as many samples as the window has waves, and ω taken from the means of those nodes only (one-sided at the top). The paper (Fig. 7): a positive background of 0–3 s⁻¹ with local maxima near 7 s⁻¹ in the upper column, negative values down to about −4 s⁻¹ near the bed.\n\n| band | z of the nodes (m) | min (1/s) | median (1/s) | max (1/s) |\n|---|---|---|---|---|",
            rep.sections[0],
            rep.coverage_min
        );
        for b in &rep.section0_vorticity {
            let _ = writeln!(
                md,
                "| {} | {:.3} to {:.3} | {:.2} | {:.2} | {:.2} |",
                b.name, b.z[0], b.z[1], b.min, b.median, b.max
            );
        }
        md.push('\n');
    }
    if let (false, Some(reach)) = (rep.surface.is_empty(), rep.reach) {
        let _ = writeln!(
            md,
            "Along the free surface of the reach x = {:.1}–{:.1} m (Figs. 8, 10, 11): where Uₛ peaks and is least, the strongest convective deceleration (most negative Uₛ∂Uₛ/∂s) and the range of ω at nodes with kernel coverage ≥ 1/2. The paper: during splash-down the deceleration peaks at x = 14.6 m, Uₛ at 14.57 m, least Uₛ at 14.7 m; after it 15.0, 14.98 and 15.07 m; in the time mean (Fig. 11) the deceleration peaks 3 cm onshore of Section 0 (14.63 m).\n\n| frame | t (s) | Uₛ max: x (m), value (m/s) | Uₛ min: x (m), value (m/s) | deceleration: x (m), Uₛ∂Uₛ/∂s (m/s²) | ω min, max (1/s) |\n|---|---|---|---|---|---|",
            reach[0], reach[1]
        );
        let pair = |p: Option<[Real; 2]>, d: usize| {
            p.map_or("—".to_string(), |[a, b]| {
                format!("{a:.3}, {b:.prec$}", prec = d)
            })
        };
        for r in &rep.surface {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} |",
                r.label,
                r.time.map_or("—".into(), |t| format!("{t:.2}")),
                pair(r.us_max, 3),
                pair(r.us_min, 3),
                pair(r.decel, 2),
                r.omega
                    .map_or("—".into(), |[a, b]| format!("{a:.1}, {b:.1}"))
            );
        }
        md.push('\n');
    }
    for name in [
        "fig7_mean_vorticity_section0",
        "fig7_mean_vorticity_surf_zone",
        "fig8_vorticity_before_splash_down",
        "fig8_vorticity_during_splash_down",
        "fig8_vorticity_after_splash_down",
        "fig10_surface_velocity",
    ] {
        if dir.join("analysis").join(format!("{name}.png")).exists() {
            let _ = writeln!(md, "- `analysis/{name}.png` / `.svg`");
        }
    }
    md.push_str("\nFields behind them: `analysis/mean_*.nc` (time means, ω of the mean velocity), `analysis/surface_mean_*.nc` (the mean surface line with Uₛ and Uₛ∂Uₛ/∂s), `analysis/phase_*.nc` (40 phase bins), `analysis/breaking.nc` and `analysis/surface_breaking.nc` (before / during / after splash-down, when detected), `analysis/surface.nc` (Uₛ, Uₛ∂Uₛ/∂s).\n");
    let path = dir.join("report.md");
    crate::durable::write_atomic(&path, md.as_bytes()).map_err(|e| read_err(&path, e))?;
    // H(x) figure and its numbers.
    let hx: Vec<(Real, Real)> = rep
        .gauges
        .iter()
        .filter_map(|(x, s)| s.map(|s| (*x, s.height)))
        .collect();
    let hs: Vec<(Real, Real)> = rep.shoaling.iter().map(|r| (r[0], r[3])).collect();
    crate::output::figures::xy_plot(
        &dir.join("fig_wave_height"),
        "Wave height along the flume",
        ["x (m)", "H (m)"],
        &[
            ("model".into(), hx.clone(), true),
            ("linear shoaling".into(), hs, false),
        ],
    )?;
    let np = dir.join("report_waves.nc");
    // The run's scene, for the provenance: the report reads a finished run's directory.
    let scene = std::fs::read_to_string(dir.join("resolved.toml")).unwrap_or_default();
    let mut nc =
        crate::output::netcdf::NcFile::create(&np, "sphflume wave-flume statistics", &scene)?;
    let n = rep.gauges.len();
    nc.dim("station", Some(n))?;
    let names: Vec<String> = rep
        .gauges
        .iter()
        .map(|g| format!("x = {} m", g.0))
        .collect();
    nc.station_names(&names)?;
    let meta = |u: &'static str, l: &'static str| crate::output::netcdf::VarMeta {
        units: u,
        long_name: l,
        ..Default::default()
    };
    let col = |f: &dyn Fn(&WaveStats) -> Real| -> Vec<Real> {
        rep.gauges
            .iter()
            .map(|(_, s)| s.as_ref().map_or(Real::NAN, f))
            .collect()
    };
    let xs: Vec<Real> = rep.gauges.iter().map(|g| g.0).collect();
    for (name, m, v) in [
        ("x", meta("m", "gauge x"), xs),
        (
            "height",
            meta("m", "mean zero-up-crossing wave height"),
            col(&|s| s.height),
        ),
        (
            "period",
            meta("s", "mean zero-up-crossing period"),
            col(&|s| s.period),
        ),
        (
            "crest",
            meta("m", "mean crest elevation above the mean level"),
            col(&|s| s.crest),
        ),
    ] {
        if name == "x" {
            nc.aux(name, &["station"], m)?;
        } else {
            nc.var(name, &["station"], m, None)?;
            nc.coordinates(name, "x")?;
        }
        nc.put(name, &v, &[0], &[n])?;
    }
    nc.finish()?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mean grid over x 14.6–14.72 m, z −0.14–0.05 m (5 mm), V = 0: U = z below −0.04 m
    /// (ω = 1 s⁻¹), slope 8 from −0.04 m to still water (ω = 8 s⁻¹, wet in `wet_top` of the
    /// 1,200 samples), slope 50 above still water wet in 10 samples (fewer than the 30 waves).
    fn grid(wet_top: Real) -> MeanGrid {
        let x: Vec<Real> = (0..=24).map(|i| 14.6 + 0.005 * i as Real).collect();
        let z: Vec<Real> = (0..=38).map(|k| -0.14 + 0.005 * k as Real).collect();
        let (mut u, mut counts) = (Vec::new(), Vec::new());
        for &zk in &z {
            for _ in &x {
                let (v, c) = if zk > 1e-9 {
                    (0.28 + 50.0 * zk, 10.0)
                } else if zk > -0.04 - 1e-9 {
                    (-0.04 + 8.0 * (zk + 0.04), wet_top)
                } else {
                    (zk, 1200.0)
                };
                u.push(v);
                counts.push(c);
            }
        }
        let w = vec![0.0; u.len()];
        MeanGrid {
            dx: 0.005,
            x,
            z,
            u,
            w,
            counts,
        }
    }

    /// The paper samples from still water down: the intermittently wet layer between the
    /// troughs and still water is in the upper band, the air above it is not, and a node
    /// wet in fewer samples than there are waves is left out.
    #[test]
    fn fig7_bands_reach_still_water_and_no_higher() {
        let bed = |_: Real| Some(-0.14);
        let near = |a: Real, b: Real| (a - b).abs() < 1e-9;
        let b = fig7_bands(&grid(600.0), 14.6, 0.0, 30.0, bed);
        assert_eq!(b.len(), 2);
        // Still water is the top node, its ω one-sided from below (the node above has
        // too few samples): 8, not a difference across the air's slope of 50.
        let u = &b[0];
        assert!(near(u.z[0], -0.07) && near(u.z[1], 0.0), "{u:?}");
        assert!(near(u.min, 1.0) && near(u.max, 8.0), "{u:?}");
        let n = &b[1];
        assert!(near(n.z[0], -0.13) && near(n.z[1], -0.10), "{n:?}");
        assert!(near(n.min, 1.0) && near(n.median, 1.0) && near(n.max, 1.0));
        // Wet in 20 samples over 30 waves: the layer is left out, down to −0.045 m.
        let b = fig7_bands(&grid(20.0), 14.6, 0.0, 30.0, bed);
        assert!(near(b[0].max, 1.0), "{:?}", b[0]);
        assert!(near(b[0].z[1], -0.045), "{:?}", b[0]);
    }
}
