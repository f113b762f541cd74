//! The `[analysis]` table: the same in a scene (online, inside `sphflume run`) and in an
//! analysis file (offline, `sphflume analyze ANALYSIS.toml`). Documented field by field in
//! `docs/analysis_schema.md`.
use super::Problem;
use crate::grid::{Grid, PointSet};
use crate::kernel::KernelKind;
use crate::real::Real;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The default coverage below which a node is dry.
pub const COVERAGE_MIN_DEFAULT: Real = 0.1;

/// Whether `v` is an allowed coverage threshold: the open interval (0, 1), since the coverage
/// Σ V W is 1 inside the fluid and about ½ at its surface. The allowed range for messages.
pub fn coverage_min_allowed(v: Real) -> Result<(), &'static str> {
    if v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err("(0, 1)")
    }
}

fn d_coverage_min() -> Real {
    COVERAGE_MIN_DEFAULT
}
fn d_level() -> Real {
    0.5
}
fn d_fit_degree() -> usize {
    3
}
fn d_depth() -> Real {
    0.01
}
fn d_band() -> Real {
    0.1
}
fn d_true() -> bool {
    true
}

/// `[analysis]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Sampling interval of the online analysis (s). Default: `output.interval`. Offline,
    /// every stored frame inside the averaging window is used.
    pub interval: Option<Real>,
    /// `shepard` (default) or `first-order`.
    #[serde(default)]
    pub method: Method,
    /// `auto` (default: cells for grids, kiddo for points), `cells` or `kiddo`.
    #[serde(default)]
    pub backend: Backend,
    /// Kernel. Default: the scene's (offline: the snapshot's scene, else Wendland C2).
    pub kernel: Option<KernelKind>,
    /// h/Σ. Default: the scene's `physics.hdx` (offline: the snapshot's scene, else 1.5).
    pub hdx: Option<Real>,
    /// Nodes with coverage Σ V W below this are dry (NaN in every output). Default 0.1.
    #[serde(default = "d_coverage_min")]
    pub coverage_min: Real,
    /// Write every n-th sample's instantaneous fields (0 = none). Default 1.
    pub instantaneous_every: Option<u64>,
    /// Time and phase averaging; none without this table.
    pub average: Option<AverageSpec>,
    /// Free-surface analysis (on the first grid unless `surface.grid` says otherwise).
    #[serde(default)]
    pub surface: SurfaceSpec,
    /// Regular grids.
    #[serde(default)]
    pub grids: Vec<GridSpec>,
    /// Point gauges.
    #[serde(default)]
    pub gauges: Vec<GaugeSpec>,
    /// Vertical profiles.
    #[serde(default)]
    pub profiles: Vec<ProfileSpec>,
    /// Free-surface elevation gauges.
    pub wave_gauges: Option<WaveGaugeSpec>,
    /// PNG/SVG figures at the end. Default true.
    #[serde(default = "d_true")]
    pub figures: bool,
    /// Also write the instantaneous grid fields and the phase means as VTK image series
    /// (`vti_<grid>/`, `grid_<grid>.pvd`, `vti_phase_<grid>/`, `phase_<grid>.pvd`) beside
    /// their NetCDF. Default false: the series repeat the NetCDF (which ParaView's NetCDF
    /// CF reader opens) and would be two thirds of a flume run's output; the time means are
    /// always written as `.vti`.
    #[serde(default)]
    pub vtk_series: bool,
}

/// `[analysis.average]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AverageSpec {
    /// Wave period T (s), > 0.
    pub period: Real,
    /// Start of the window (s). Default 0.
    #[serde(default)]
    pub start: Real,
    /// Whole periods in the window, ≥ 1.
    pub periods: u32,
    /// Phase bins per period (0 = no phase average). Default 0.
    #[serde(default)]
    pub phase_bins: u32,
    /// Time of phase 0 (s). Default: `start`.
    pub reference_time: Option<Real>,
}

impl AverageSpec {
    /// End of the window (s).
    pub fn end(&self) -> Real {
        self.start + self.periods as Real * self.period
    }
    /// True when `t` is inside [start, end) (with a 1e-9 s tolerance on both ends).
    pub fn contains(&self, t: Real) -> bool {
        t >= self.start - 1e-9 && t < self.end() - 1e-9
    }
}

/// `[analysis.surface]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Run the free-surface analysis. Default true when a grid exists.
    #[serde(default = "d_true")]
    pub enabled: bool,
    /// Grid whose coverage gives the surface. Default: the first grid.
    pub grid: Option<String>,
    /// Coverage level of the surface, in (0, 1). Default 0.5.
    #[serde(default = "d_level")]
    pub level: Real,
    /// Depth below the surface, along the normal, where U and V are sampled (m). Default 0.01.
    #[serde(default = "d_depth")]
    pub depth: Real,
    /// Width of the near-surface band of the Uₛ map (m). Default 0.1.
    #[serde(default = "d_band")]
    pub band: Real,
    /// Arc-length step along the line (m). Default: the grid's dx.
    pub ds: Option<Real>,
    /// σ (m) of the local fit along the line of its geometry (hence θ). Default: 3h.
    pub smoothing: Option<Real>,
    /// σ (m) of the local fit of Uₛ along the line. Default: h/2.
    pub us_smoothing: Option<Real>,
    /// Degree of the local polynomial fits along the line: 0 (a Gaussian average) to 3.
    /// Default 3.
    #[serde(default = "d_fit_degree")]
    pub fit_degree: usize,
    /// Breaking detection starts at this time (s). Default 0.
    #[serde(default)]
    pub detect_after: Real,
}

impl Default for SurfaceSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            grid: None,
            level: d_level(),
            depth: d_depth(),
            band: d_band(),
            ds: None,
            smoothing: None,
            us_smoothing: None,
            fit_degree: d_fit_degree(),
            detect_after: 0.0,
        }
    }
}

/// `[[analysis.grids]]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Name (file names).
    pub name: String,
    /// [x₀, x₁] (m).
    pub x: [Real; 2],
    /// [z₀, z₁] (m).
    pub z: [Real; 2],
    /// Node spacing in both directions (m).
    pub spacing: Option<Real>,
    /// Node spacing in x (m); overrides `spacing`.
    pub dx: Option<Real>,
    /// Node spacing in z (m); overrides `spacing`.
    pub dz: Option<Real>,
}

/// `[[analysis.gauges]]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GaugeSpec {
    /// Name.
    pub name: String,
    /// x (m).
    pub x: Real,
    /// z (m).
    pub z: Real,
}

/// `[analysis.wave_gauges]`: η(t) at each x, from the coverage along the vertical.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaveGaugeSpec {
    /// Gauge positions (m).
    pub x: Vec<Real>,
    /// [z₀, z₁] searched for the surface (m); z₁ must be above every crest.
    pub z_range: [Real; 2],
    /// Vertical sampling step (m). Default Σ/4.
    pub dz: Option<Real>,
}

/// `[[analysis.profiles]]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProfileSpec {
    /// Name.
    pub name: String,
    /// x of the vertical (m).
    pub x: Real,
    /// Explicit z values (m); or use `z_range` and `dz`.
    #[serde(default)]
    pub z: Vec<Real>,
    /// [z₀, z₁] (m).
    pub z_range: Option<[Real; 2]>,
    /// Spacing in z (m).
    pub dz: Option<Real>,
}

/// Largest grid accepted (nodes), so a typo in a spacing cannot exhaust memory.
pub const MAX_GRID_NODES: usize = 50_000_000;

impl AnalysisSpec {
    /// Grids (spacing resolved; `default_spacing` where a grid gives none).
    pub fn grids(&self, default_spacing: Real) -> Vec<Grid> {
        self.grids
            .iter()
            .map(|g| {
                let s = g.spacing.unwrap_or(default_spacing);
                Grid::new(&g.name, g.x, g.z, g.dx.unwrap_or(s), g.dz.unwrap_or(s))
            })
            .collect()
    }

    /// Gauges (one set) and profiles (one set each).
    pub fn point_sets(&self) -> Vec<PointSet> {
        let mut v = Vec::new();
        if !self.gauges.is_empty() {
            v.push(PointSet {
                name: "gauges".into(),
                points: self.gauges.iter().map(|g| [g.x, g.z]).collect(),
            });
        }
        for p in &self.profiles {
            let zs: Vec<Real> = if !p.z.is_empty() {
                p.z.clone()
            } else if let (Some([a, b]), Some(dz)) = (p.z_range, p.dz) {
                let n = ((b - a) / dz + 1e-9).floor() as usize + 1;
                (0..n).map(|k| a + k as Real * dz).collect()
            } else {
                Vec::new()
            };
            v.push(PointSet {
                name: format!("profile_{}", p.name),
                points: zs.iter().map(|&z| [p.x, z]).collect(),
            });
        }
        v
    }

    /// Every out-of-range value, with `prefix` (e.g. `analysis`) on the field paths.
    pub fn problems(&self, prefix: &str, default_spacing: Real) -> Vec<Problem> {
        let mut p = Vec::new();
        let mut push = |field: String, value: String, allowed: &str| {
            p.push(Problem {
                field,
                value,
                allowed: allowed.into(),
            })
        };
        let pos = |v: Real| v.is_finite() && v > 0.0;
        if let Some(i) = self.interval {
            if !pos(i) {
                push(format!("{prefix}.interval"), i.to_string(), "> 0 s");
            }
        }
        if let Some(h) = self.hdx {
            let [lo, hi] = super::ANALYSIS_HDX_RANGE;
            if !(h.is_finite() && (lo..=hi).contains(&h)) {
                push(
                    format!("{prefix}.hdx"),
                    h.to_string(),
                    &format!("[{lo:?}, {hi:?}]"),
                );
            }
        }
        if let Err(allowed) = coverage_min_allowed(self.coverage_min) {
            push(
                format!("{prefix}.coverage_min"),
                self.coverage_min.to_string(),
                allowed,
            );
        }
        if let Some(a) = &self.average {
            if !pos(a.period) {
                push(
                    format!("{prefix}.average.period"),
                    a.period.to_string(),
                    "> 0 s",
                );
            }
            if a.periods == 0 {
                push(
                    format!("{prefix}.average.periods"),
                    "0".into(),
                    "≥ 1 whole period",
                );
            }
            if !(a.start.is_finite() && a.start >= 0.0) {
                push(
                    format!("{prefix}.average.start"),
                    a.start.to_string(),
                    "≥ 0 s",
                );
            }
            if a.phase_bins > 10_000 {
                push(
                    format!("{prefix}.average.phase_bins"),
                    a.phase_bins.to_string(),
                    "0 (off) to 10000",
                );
            }
        }
        let s = &self.surface;
        if !(s.level > 0.0 && s.level < 1.0) {
            push(
                format!("{prefix}.surface.level"),
                s.level.to_string(),
                "(0, 1)",
            );
        }
        if !(s.depth.is_finite() && s.depth >= 0.0) {
            push(
                format!("{prefix}.surface.depth"),
                s.depth.to_string(),
                "≥ 0 m",
            );
        }
        if !pos(s.band) {
            push(
                format!("{prefix}.surface.band"),
                s.band.to_string(),
                "> 0 m",
            );
        }
        if let Some(ds) = s.ds {
            if !pos(ds) {
                push(format!("{prefix}.surface.ds"), ds.to_string(), "> 0 m");
            }
        }
        for (name, v) in [("smoothing", s.smoothing), ("us_smoothing", s.us_smoothing)] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                push(
                    format!("{prefix}.surface.{name}"),
                    v.to_string(),
                    "≥ 0 m (0 = none)",
                );
            }
        }
        if s.fit_degree > 3 {
            push(
                format!("{prefix}.surface.fit_degree"),
                s.fit_degree.to_string(),
                "0, 1, 2 or 3",
            );
        }
        if let Some(g) = &s.grid {
            if !self.grids.iter().any(|x| &x.name == g) {
                push(
                    format!("{prefix}.surface.grid"),
                    format!("'{g}'"),
                    &format!(
                        "the name of a grid ({})",
                        self.grids
                            .iter()
                            .map(|g| g.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                );
            }
        }
        let mut names = std::collections::HashSet::new();
        for (k, g) in self.grids.iter().enumerate() {
            let f = format!("{prefix}.grids[{k}]");
            if !names.insert(g.name.clone()) {
                push(
                    format!("{f}.name"),
                    format!("'{}'", g.name),
                    "a name not used by another grid",
                );
            }
            if g.name.is_empty()
                || !g
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                push(
                    format!("{f}.name"),
                    format!("'{}'", g.name),
                    "letters, digits, _ and - (used in file names)",
                );
            }
            for (axis, r) in [("x", g.x), ("z", g.z)] {
                if !(r[0].is_finite() && r[1].is_finite() && r[1] > r[0]) {
                    push(
                        format!("{f}.{axis}"),
                        format!("{r:?}"),
                        "[lo, hi] with hi > lo (m)",
                    );
                }
            }
            let sp = g.spacing.unwrap_or(default_spacing);
            let (dx, dz) = (g.dx.unwrap_or(sp), g.dz.unwrap_or(sp));
            for (name, v) in [("dx", dx), ("dz", dz)] {
                if !pos(v) {
                    push(
                        format!("{f}.{name}"),
                        v.to_string(),
                        "> 0 m (or set spacing)",
                    );
                }
            }
            if pos(dx) && pos(dz) && g.x[1] > g.x[0] && g.z[1] > g.z[0] {
                let n = ((g.x[1] - g.x[0]) / dx + 1.0) * ((g.z[1] - g.z[0]) / dz + 1.0);
                if n > MAX_GRID_NODES as Real {
                    push(
                        format!("{f}.spacing"),
                        format!("{dx} × {dz} ({n:.3e} nodes)"),
                        &format!("at most {MAX_GRID_NODES} nodes"),
                    );
                }
            }
        }
        if let Some(wg) = &self.wave_gauges {
            let f = format!("{prefix}.wave_gauges");
            if wg.x.is_empty() || wg.x.iter().any(|x| !x.is_finite()) {
                push(
                    format!("{f}.x"),
                    format!("{:?}", wg.x),
                    "at least one finite x (m)",
                );
            }
            if !(wg.z_range[0].is_finite() && wg.z_range[1] > wg.z_range[0]) {
                push(
                    format!("{f}.z_range"),
                    format!("{:?}", wg.z_range),
                    "[lo, hi] with hi > lo (m)",
                );
            }
            if let Some(dz) = wg.dz {
                if !pos(dz) {
                    push(format!("{f}.dz"), dz.to_string(), "> 0 m");
                }
            }
        }
        for (k, pr) in self.profiles.iter().enumerate() {
            let f = format!("{prefix}.profiles[{k}]");
            let ok = !pr.z.is_empty()
                || matches!((pr.z_range, pr.dz), (Some([a, b]), Some(d)) if b > a && d > 0.0);
            if !ok {
                push(
                    f,
                    format!("'{}'", pr.name),
                    "z = [..] or z_range = [lo, hi] with dz > 0",
                );
            }
        }
        p
    }
}

/// An offline analysis file: `sphflume analyze ANALYSIS.toml`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AnalysisFile {
    /// Where the particles are (may be left out when `--input` names the file).
    #[serde(default)]
    pub input: InputSpec,
    /// Output directory (relative to the analysis file). Default `analysis`.
    pub out: Option<PathBuf>,
    /// What to compute.
    pub analysis: AnalysisSpec,
}

/// `[input]`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// Particle file (relative to the analysis file): sphflume's `particles.h5`, a `.csv`,
    /// `.vtu` or PySPH `.hdf5` frame, a `.pvd` collection, or a pattern with one `*` in the
    /// file name (`PartFluid_*.csv`) for a series of frames.
    #[serde(default)]
    pub path: PathBuf,
    /// Particle spacing Σ (m): volume Σ² where the file has no mass/density, and the default
    /// grid spacing. Default: the snapshot's scene.
    pub spacing: Option<Real>,
    /// Column mapping for CSV files.
    #[serde(default)]
    pub columns: ColumnMap,
    /// Time between frames (s) of a series whose files carry no time (`.vtu` or plain CSV
    /// frames matched by a pattern), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_interval: Option<Real>,
    /// Time of the first such frame (s). Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_start: Option<Real>,
    /// The particle array of a PySPH file. Default `fluid` (or the only one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub array: Option<String>,
    /// The frame of the coordinates, as in a scene's `[scene.axes]`. Default: the snapshot's
    /// scene, or none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axes: Option<super::schema::Axes>,
}

/// Interpolation order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Shepard-normalised SPH sum (fast, first-order accurate at the surface).
    #[default]
    Shepard,
    /// Linear moving least squares (first-order consistent everywhere it is well posed).
    FirstOrder,
}

/// Where candidate particles come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Backend {
    /// Cells for grids, the tree for scattered points (the benchmark's choice).
    #[default]
    Auto,
    /// Particles binned in cells of one support radius.
    Cells,
    /// kiddo k-d tree radius queries.
    Kiddo,
}

/// Which columns (or arrays) hold which quantity. Unset entries use the recognised names.
#[derive(Debug, Clone, Default, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Column of x.
    pub x: Option<String>,
    /// Column of z (vertical).
    pub z: Option<String>,
    /// Column of u.
    pub u: Option<String>,
    /// Column of w.
    pub w: Option<String>,
    /// Column of mass.
    pub mass: Option<String>,
    /// Column of density.
    pub rho: Option<String>,
    /// Column of smoothing length.
    pub h: Option<String>,
}

impl ColumnMap {
    /// Parse `x=Pos.x,z=Pos.z,…` (the CLI's `--columns`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut m = Self::default();
        for part in text.split(',').filter(|s| !s.trim().is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("--columns: '{part}' is not KEY=COLUMN"))?;
            let v = Some(v.trim().to_string());
            match k.trim() {
                "x" => m.x = v,
                "z" => m.z = v,
                "u" => m.u = v,
                "w" => m.w = v,
                "mass" => m.mass = v,
                "rho" => m.rho = v,
                "h" => m.h = v,
                other => {
                    return Err(format!(
                        "--columns: unknown key '{other}' (allowed: x, z, u, w, mass, rho, h)"
                    ))
                }
            }
        }
        Ok(m)
    }
}
