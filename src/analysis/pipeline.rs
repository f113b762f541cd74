//! The analysis driver: one [`Analyzer`] takes frames (from the running solver or from
//! stored snapshots) and writes everything the `[analysis]` table asks for.
//!
//! Per frame: interpolate on every grid and point set; vorticity both ways; the free
//! surface and its Uₛ analysis; breaking detection; instantaneous outputs; time and phase
//! accumulators. At the end: means, rms, wet fraction, ω of the mean velocity (Eq. 5 on
//! time-averaged U, V), the mean surface, phase averages, the breaking frames and figures.
// Without the netcdf or vtk feature some outputs, and the state kept for them, go unused.
#![cfg_attr(
    not(all(feature = "netcdf", feature = "vtk")),
    allow(unused_variables, unused_imports, dead_code)
)]
use super::average::{PhaseAverage, Welford};
use super::cloud::Cloud;
use super::derived;
use super::grid::{Grid, PointSet};
use super::interp::{Backend, Interpolator, Sampled, Settings};
use super::spec::AnalysisSpec;
use super::surface::{self, BreakingEvent, BreakingTracker, LineExtremes, SurfaceLine};
use super::tree::PointTree;
use crate::kernel::KernelKind;
use crate::real::{Real, Vec2};
use std::borrow::Cow;
use std::collections::VecDeque;
use std::path::PathBuf;

#[cfg(feature = "netcdf")]
use super::layouts::{
    define_grid, define_points, define_surface, put_frame_fields, write_breaking_nc, write_mean_nc,
    write_mean_surface_nc, write_phase_nc, Layout,
};
pub use crate::output::cf::FileMeta;
use crate::output::figures::SurfaceCurve;
#[cfg(feature = "netcdf")]
use crate::output::netcdf::{meta_of, NcFile};

/// Errors of the analysis stage.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// Bad analysis input (a value out of range, a grid outside the data).
    #[error("{0}")]
    Input(String),
    /// Writing an output failed.
    #[error("{0}")]
    Output(String),
}

/// What the analyzer needs besides the `[analysis]` table.
#[derive(Debug, Clone)]
pub struct Context {
    /// Kernel.
    pub kernel: KernelKind,
    /// Smoothing length h (m) where particles carry none.
    pub h: Real,
    /// Particle spacing Σ (m): the default grid spacing.
    pub spacing: Real,
    /// Output directory.
    pub out: PathBuf,
    /// What every output says of the run: the resolved scene (or analysis file) text, the
    /// axis labels, the run's scalar coordinates.
    pub meta: FileMeta,
    /// The particles carry k-ε: k, ε and ν_T are written (otherwise they are left out).
    pub turbulence: bool,
    /// The schedule the frames were sampled on (s): a frame's nominal time is the multiple of
    /// it that the sample fell due at. None: the frames' own times.
    pub sample_interval: Option<Real>,
    /// Fixed walls with water above them (a → b in +x), as segments: the free-surface
    /// tracing counts what lies below them as wet, so that a bed inside a grid is never
    /// taken for the surface. Empty when the analysis has no scene.
    pub beds: Vec<[crate::real::Vec2; 2]>,
}

/// Names and metadata of the grid fields (index = position in the per-node field vector).
pub const GRID_FIELDS: [(&str, &str, Option<&str>, &str); 10] = [
    (
        "u",
        "m s-1",
        Some("sea_water_x_velocity"),
        "horizontal velocity U",
    ),
    (
        "w",
        "m s-1",
        Some("upward_sea_water_velocity"),
        "vertical velocity V",
    ),
    (
        "p",
        "Pa",
        Some("sea_water_pressure_due_to_sea_water"),
        "pressure",
    ),
    (
        "omega",
        "s-1",
        None,
        "vorticity dU/dz - dV/dx by grid differences (positive clockwise, x shoreward)",
    ),
    (
        "omega_kernel",
        "s-1",
        None,
        "vorticity dU/dz - dV/dx from interpolated kernel gradients",
    ),
    (
        "us_map",
        "m s-1",
        None,
        "surface-parallel velocity U cos(theta) + V sin(theta) in the near-surface band",
    ),
    (
        "conv_map",
        "m s-2",
        None,
        "surface-parallel convective acceleration Us dUs/ds in the near-surface band",
    ),
    (
        "k",
        "m2 s-2",
        Some("specific_turbulent_kinetic_energy_of_sea_water"),
        "turbulent kinetic energy k (NaN without a k-epsilon model)",
    ),
    (
        "eps",
        "m2 s-3",
        Some("specific_turbulent_kinetic_energy_dissipation_in_sea_water"),
        "dissipation rate epsilon (NaN without a k-epsilon model)",
    ),
    (
        "nut",
        "m2 s-1",
        None,
        "eddy viscosity nu_T (NaN without a k-epsilon model)",
    ),
];
pub(crate) const NGF: usize = GRID_FIELDS.len();

/// The `GRID_FIELDS` (and coverage, `NGF`) a phase average accumulates: U and V first (their
/// rms is kept), then p, ω and the coverage that `phase_<grid>.nc` holds; k, ε and ν_T too
/// when a VTK series of the phase bins shows them.
pub(crate) fn phase_fields(with_turbulence: bool) -> Vec<usize> {
    let mut f = vec![0, 1, 2, 3];
    if with_turbulence {
        f.extend([7, 8, 9]);
    }
    f.push(NGF);
    f
}

/// One frame's fields on one grid: `GRID_FIELDS` order, then coverage.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridFrame {
    /// Time (s).
    pub time: Real,
    /// Fields in `GRID_FIELDS` order.
    pub fields: Vec<Vec<Real>>,
    /// Coverage Σ V W.
    pub coverage: Vec<Real>,
}

/// What a finished analysis did (also `summary.json`).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// Frames processed.
    pub frames: u64,
    /// Frames inside the averaging window.
    pub averaged_frames: u64,
    /// Breaking event, if seen.
    pub breaking: Option<BreakingEvent>,
    /// Times of the frames kept as before / during / after splash-down (s).
    pub breaking_frames: Vec<Real>,
    /// Every breaker with a splash-down after `detect_after`, with where Uₛ and the
    /// deceleration peak along the surface grid at its splash-down and T/10 after.
    #[serde(default)]
    pub breakers: Vec<BreakerRecord>,
    /// Files written (relative to the output directory).
    pub files: Vec<String>,
    /// Wall time per stage (s): interpolation, surface, averaging, writing.
    pub seconds: [Real; 4],
    /// Grid nodes interpolated in all.
    pub grid_nodes: u64,
}

/// One breaker of the run: its event and the Figs. 10 positions at and after splash-down.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BreakerRecord {
    /// Overturning and splash-down.
    pub event: BreakingEvent,
    /// Along the surface line at the splash-down frame.
    pub during: LineExtremes,
    /// The same T/10 after it (None until that frame, or without a wave period).
    pub after: Option<LineExtremes>,
}

struct GridState {
    grid: Grid,
    mean: Option<Welford>,
    phase: Option<PhaseAverage>,
    #[cfg(feature = "netcdf")]
    nc: Option<NcFile>,
    nc_frames: usize,
    vti: Vec<(Real, String)>,
}

struct PointState {
    set: PointSet,
    #[cfg(feature = "netcdf")]
    nc: Option<NcFile>,
    frames: usize,
}

struct SurfaceState {
    grid: usize,
    tracker: BreakingTracker,
    #[cfg(feature = "netcdf")]
    nc: Option<NcFile>,
    frames: usize,
    max_points: usize,
    vtp: Vec<(Real, String)>,
    /// Recent frames (grid fields and surface line), to pick the one T/4 before splash-down.
    recent: VecDeque<(GridFrame, SurfaceLine)>,
    /// Kept frames: before, during, after.
    kept: Vec<(GridFrame, SurfaceLine)>,
    after_due: Option<Real>,
}

struct WaveState {
    xs: Vec<Real>,
    pts: Vec<Vec2>,
    zs: Vec<Real>,
    #[cfg(feature = "netcdf")]
    nc: Option<NcFile>,
    frames: usize,
}

/// A grid's state in a checkpoint; the accumulators borrowed when written (no copy of the
/// largest part of a run's memory), owned when read.
#[derive(serde::Serialize, serde::Deserialize)]
struct GridSaved<'a> {
    mean: Option<Cow<'a, Welford>>,
    phase: Option<Cow<'a, PhaseAverage>>,
    nc_frames: usize,
    vti: Vec<(Real, String)>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct SurfaceSaved {
    tracker: BreakingTracker,
    frames: usize,
    vtp: Vec<(Real, String)>,
    recent: Vec<(GridFrame, SurfaceLine)>,
    kept: Vec<(GridFrame, SurfaceLine)>,
    after_due: Option<Real>,
}

/// What a checkpoint stores of an analysis in progress.
#[derive(serde::Serialize, serde::Deserialize)]
struct AnalyzerState<'a> {
    grids: Vec<GridSaved<'a>>,
    points: Vec<usize>,
    surface: Option<SurfaceSaved>,
    waves: Option<usize>,
    summary: Summary,
    last_nominal: Option<Real>,
}

/// The analysis of one run.
pub struct Analyzer {
    spec: AnalysisSpec,
    ctx: Context,
    set: Settings,
    grids: Vec<GridState>,
    points: Vec<PointState>,
    surface: Option<SurfaceState>,
    waves: Option<WaveState>,
    period: Option<Real>,
    summary: Summary,
    /// The nominal time of the last sample (see [`Analyzer::sample_times`]).
    last_nominal: Option<Real>,
    finished: bool,
}

fn out_err(e: String) -> AnalysisError {
    AnalysisError::Output(e)
}

impl Analyzer {
    /// Check `spec` and prepare the outputs under `ctx.out`.
    pub fn new(spec: AnalysisSpec, ctx: Context) -> Result<Self, AnalysisError> {
        let problems = spec.problems("analysis", ctx.spacing);
        if !problems.is_empty() {
            return Err(AnalysisError::Input(
                problems
                    .iter()
                    .map(|p| format!("  - {p}"))
                    .collect::<Vec<_>>()
                    .join("\n"),
            ));
        }
        if spec.grids.is_empty()
            && spec.gauges.is_empty()
            && spec.profiles.is_empty()
            && spec.wave_gauges.is_none()
        {
            return Err(AnalysisError::Input(
                "analysis: no grids, gauges or profiles: allowed at least one [[analysis.grids]], [[analysis.gauges]] or [[analysis.profiles]]".into(),
            ));
        }
        std::fs::create_dir_all(&ctx.out)
            .map_err(|e| out_err(format!("{}: {e}", ctx.out.display())))?;
        let hdx = spec.hdx;
        let set = Settings {
            kernel: spec.kernel.unwrap_or(ctx.kernel),
            h: hdx.map_or(ctx.h, |r| r * ctx.spacing),
            method: spec.method,
            coverage_min: spec.coverage_min,
            gradients: true,
        };
        let period = spec.average.as_ref().map(|a| a.period);
        let grids: Vec<GridState> = spec
            .grids(ctx.spacing)
            .into_iter()
            .map(|grid| {
                let n = grid.len();
                GridState {
                    mean: spec.average.as_ref().map(|_| Welford::new(n, NGF + 1)),
                    phase: spec.average.as_ref().filter(|a| a.phase_bins > 0).map(|a| {
                        PhaseAverage::new(
                            a.period,
                            a.reference_time.unwrap_or(a.start),
                            a.phase_bins as usize,
                            n,
                            phase_fields(spec.vtk_series && ctx.turbulence),
                            2,
                        )
                    }),
                    grid,
                    #[cfg(feature = "netcdf")]
                    nc: None,
                    nc_frames: 0,
                    vti: Vec::new(),
                }
            })
            .collect();
        let points = spec
            .point_sets()
            .into_iter()
            .map(|set| PointState {
                set,
                #[cfg(feature = "netcdf")]
                nc: None,
                frames: 0,
            })
            .collect();
        let surface = if spec.surface.enabled && !grids.is_empty() {
            let gi = spec
                .surface
                .grid
                .as_ref()
                .and_then(|n| grids.iter().position(|g| &g.grid.name == n))
                .unwrap_or(0);
            let g = &grids[gi].grid;
            Some(SurfaceState {
                grid: gi,
                tracker: BreakingTracker {
                    detect_after: spec.surface.detect_after,
                    min_back: 2.0 * g.spacing[0],
                    min_cavity: 4.0 * g.spacing[0] * g.spacing[1],
                    // A plunging jet closes its cavity within a fraction of a period.
                    max_wait: spec.average.as_ref().map(|a| 0.5 * a.period),
                    event: None,
                    events: Vec::new(),
                    next: None,
                    min_gap: spec.average.as_ref().map_or(0.0, |a| 0.5 * a.period),
                },
                #[cfg(feature = "netcdf")]
                nc: None,
                frames: 0,
                max_points: 4 * (g.nx + g.nz),
                vtp: Vec::new(),
                recent: VecDeque::new(),
                kept: Vec::new(),
                after_due: None,
            })
        } else {
            None
        };
        let waves = spec.wave_gauges.as_ref().map(|wg| {
            let dz = wg.dz.unwrap_or(0.25 * ctx.spacing);
            let (pts, n) = super::elevation::verticals(&wg.x, wg.z_range, dz);
            WaveState {
                xs: wg.x.clone(),
                zs: pts[..n].iter().map(|p| p[1]).collect(),
                pts,
                #[cfg(feature = "netcdf")]
                nc: None,
                frames: 0,
            }
        });
        Ok(Self {
            spec,
            ctx,
            set,
            grids,
            points,
            surface,
            waves,
            period,
            summary: Summary::default(),
            last_nominal: None,
            finished: false,
        })
    }

    /// Interpolation settings in use.
    pub fn settings(&self) -> &Settings {
        &self.set
    }
    /// The `[analysis]` table.
    pub fn spec(&self) -> &AnalysisSpec {
        &self.spec
    }
    /// The grids.
    pub fn grids(&self) -> Vec<&Grid> {
        self.grids.iter().map(|g| &g.grid).collect()
    }
    /// Time accumulator of grid `k` (fields in `GRID_FIELDS` order, then coverage).
    pub fn mean_accumulator(&self, k: usize) -> Option<&Welford> {
        self.grids[k].mean.as_ref()
    }
    /// Phase accumulator of grid `k`.
    pub fn phase_accumulator(&self, k: usize) -> Option<&PhaseAverage> {
        self.grids[k].phase.as_ref()
    }
    /// The breaking event so far.
    pub fn breaking(&self) -> Option<BreakingEvent> {
        self.surface.as_ref().and_then(|s| s.tracker.event)
    }

    fn instantaneous_due(&self) -> bool {
        let every = self.spec.instantaneous_every.unwrap_or(1);
        every > 0 && self.summary.frames.is_multiple_of(every)
    }

    /// Process one frame.
    pub fn process(&mut self, cloud: &Cloud) -> Result<(), AnalysisError> {
        let t0 = std::time::Instant::now();
        let u: Vec<Real> = cloud.vel.iter().map(|v| v[0]).collect();
        let w: Vec<Real> = cloud.vel.iter().map(|v| v[1]).collect();
        let (fields, slots) = cloud_fields(cloud, &u, &w);
        let interp = Interpolator::new(
            self.set,
            &cloud.pos,
            &cloud.vol,
            cloud.h.as_deref(),
            &fields,
            // The tree serves scattered points only: build it when something queries them.
            !self.points.is_empty()
                || self.surface.is_some()
                || self.waves.is_some()
                || self.spec.backend == Backend::Kiddo,
        );
        let mut frames: Vec<GridFrame> = self
            .grids
            .iter()
            .map(|gs| {
                let mut f = grid_frame(
                    &interp,
                    &gs.grid,
                    &slots,
                    self.spec.backend,
                    Written::of(0..NGF),
                );
                f.time = cloud.time;
                f
            })
            .collect();
        if self.summary.frames == 0 {
            for (gs, f) in self.grids.iter().zip(&frames) {
                if f.coverage.iter().all(|&c| c < self.set.coverage_min) {
                    return Err(AnalysisError::Input(format!(
                        "analysis.grids '{}': x = [{}, {}], z = [{}, {}] holds no particle of the first frame (t = {} s): allowed a grid overlapping the fluid",
                        gs.grid.name,
                        gs.grid.x(0),
                        gs.grid.x(gs.grid.nx - 1),
                        gs.grid.z(0),
                        gs.grid.z(gs.grid.nz - 1),
                        cloud.time
                    )));
                }
            }
        }
        let point_samples: Vec<Sampled> = self
            .points
            .iter()
            .map(|ps| interp.at_points(&ps.set.points, Backend::Auto))
            .collect();
        let etas: Option<Vec<Real>> = self.waves.as_ref().map(|ws| {
            let s = interp.at_points(&ws.pts, Backend::Auto);
            let n = ws.zs.len();
            (0..ws.xs.len())
                .map(|g| {
                    super::elevation::elevation(
                        &s.coverage[g * n..(g + 1) * n],
                        &ws.zs,
                        self.spec.surface.level,
                    )
                })
                .collect()
        });
        self.summary.seconds[0] += t0.elapsed().as_secs_f64();
        self.summary.grid_nodes += self.grids.iter().map(|g| g.grid.len() as u64).sum::<u64>();

        // Free surface.
        let t1 = std::time::Instant::now();
        let mut line = None;
        if let Some(ss) = &mut self.surface {
            let g = &self.grids[ss.grid].grid;
            let f = &mut frames[ss.grid];
            let cov = surface::fill_below_beds(g, &f.coverage, &self.ctx.beds, self.ctx.spacing);
            let lines = surface::contours(g, &cov, self.spec.surface.level);
            let splash = ss.tracker.update(cloud.time, &lines);
            if let Some(sl) = trace(&self.spec.surface, self.set.h, g, &lines, |pts| {
                let s = interp.at_points(pts, Backend::Auto);
                (0..pts.len()).map(|k| velocity_at(&s, k)).collect()
            }) {
                surface_maps(g, f, &sl, self.spec.surface.band);
                line = Some(sl);
            }
            if let (Some(period), Some(sl)) = (self.period, &line) {
                keep_breaking_frames(ss, period, cloud.time, f, sl, splash);
            }
            if let Some(sl) = &line {
                let reach = [g.origin[0], g.origin[0] + (g.nx - 1) as Real * g.spacing[0]];
                record_breakers(
                    &mut self.summary.breakers,
                    &ss.tracker,
                    self.period,
                    cloud.time,
                    sl,
                    reach,
                );
            }
        }
        self.summary.seconds[1] += t1.elapsed().as_secs_f64();

        // Averages.
        let t2 = std::time::Instant::now();
        let in_window = self
            .spec
            .average
            .as_ref()
            .is_some_and(|a| a.contains(cloud.time));
        if in_window {
            self.summary.averaged_frames += 1;
            for (gs, f) in self.grids.iter_mut().zip(&frames) {
                let mut all: Vec<&[Real]> = f.fields.iter().map(|v| v.as_slice()).collect();
                all.push(&f.coverage);
                if let Some(m) = &mut gs.mean {
                    m.add(&all);
                }
                if let Some(ph) = &mut gs.phase {
                    ph.add(cloud.time, &all);
                }
            }
        }
        self.summary.seconds[2] += t2.elapsed().as_secs_f64();

        // Instantaneous outputs (elevation gauges: every sample).
        let t3 = std::time::Instant::now();
        let times = self.sample_times(cloud.time);
        if let Some(eta) = etas {
            self.write_elevation(times, &eta)?;
        }
        if self.instantaneous_due() {
            self.write_instantaneous(times, &frames, &point_samples, line.as_ref())?;
        }
        self.summary.seconds[3] += t3.elapsed().as_secs_f64();
        self.summary.frames += 1;
        Ok(())
    }

    /// (nominal, actual) time of a sample at `t`: the multiple of the sample interval it fell
    /// due at (the solver samples at the first step at or after it), so that runs of a
    /// sweep share their time coordinate; `t` itself where there is no schedule or the
    /// multiple would not increase (a final frame between two samples).
    fn sample_times(&mut self, t: Real) -> (Real, Real) {
        let nominal = self
            .ctx
            .sample_interval
            .filter(|i| *i > 0.0)
            .map_or(t, |i| ((t / i + 1e-9).floor() * i * 1e9).round() / 1e9);
        let nominal = match self.last_nominal {
            Some(last) if nominal <= last => t,
            _ => nominal,
        };
        self.last_nominal = Some(nominal);
        (nominal, t)
    }

    #[allow(unused_variables)]
    fn write_elevation(
        &mut self,
        (t, t_actual): (Real, Real),
        eta: &[Real],
    ) -> Result<(), AnalysisError> {
        #[cfg(feature = "netcdf")]
        if let Some(ws) = &mut self.waves {
            if ws.nc.is_none() {
                let path = self.ctx.out.join("wave_gauges.nc");
                let mut nc = NcFile::create_for(
                    &path,
                    "sphflume free-surface elevation gauges",
                    &self.ctx.meta,
                )
                .map_err(out_err)?;
                let n = ws.xs.len();
                nc.dim("station", Some(n)).map_err(out_err)?;
                nc.time_axis().map_err(out_err)?;
                let names: Vec<String> = ws.xs.iter().map(|x| format!("x = {x} m")).collect();
                nc.station_names(&names).map_err(out_err)?;
                nc.global_attr("featureType", "timeSeries")
                    .map_err(out_err)?;
                nc.aux("x", &["station"], meta_of("m", None, "gauge x"))
                    .map_err(out_err)?;
                nc.put("x", &ws.xs, &[0], &[n]).map_err(out_err)?;
                nc.var(
                    "eta",
                    &["time", "station"],
                    meta_of(
                        "m",
                        self.ctx.meta.axes.eta_standard,
                        "free-surface elevation: highest crossing of the surface coverage level",
                    ),
                    Some(&[64, n]),
                )
                .map_err(out_err)?;
                nc.coordinates("eta", "time_actual x").map_err(out_err)?;
                ws.nc = Some(nc);
            }
            let nc = ws.nc.as_mut().expect("created");
            nc.put_time(ws.frames, t, t_actual).map_err(out_err)?;
            nc.put("eta", eta, &[ws.frames, 0], &[1, eta.len()])
                .map_err(out_err)?;
            ws.frames += 1;
        }
        Ok(())
    }

    #[allow(unused_variables)]
    fn write_instantaneous(
        &mut self,
        (t, t_actual): (Real, Real),
        frames: &[GridFrame],
        points: &[Sampled],
        line: Option<&SurfaceLine>,
    ) -> Result<(), AnalysisError> {
        let out = self.ctx.out.clone();
        let fm = self.ctx.meta.clone();
        let turbulence = self.ctx.turbulence;
        let prov = fm.provenance.as_str();
        for (gs, f) in self.grids.iter_mut().zip(frames) {
            let g = &gs.grid;
            #[cfg(feature = "netcdf")]
            {
                if gs.nc.is_none() {
                    let path = out.join(format!("grid_{}.nc", g.name));
                    let mut nc = NcFile::create_for(
                        &path,
                        &format!("sphflume instantaneous fields on grid '{}'", g.name),
                        &fm,
                    )
                    .map_err(out_err)?;
                    nc.single_precision();
                    define_grid(&mut nc, g, Some("time"), &fm.axes, Written::run(turbulence))
                        .map_err(out_err)?;
                    gs.nc = Some(nc);
                }
                let nc = gs.nc.as_mut().expect("created");
                let k = gs.nc_frames;
                nc.put_time(k, t, t_actual).map_err(out_err)?;
                put_frame_fields(nc, g, f, k, Written::run(turbulence)).map_err(out_err)?;
                gs.nc_frames += 1;
            }
            #[cfg(feature = "vtk")]
            if self.spec.vtk_series {
                let dir = out.join(format!("vti_{}", g.name));
                std::fs::create_dir_all(&dir)
                    .map_err(|e| out_err(format!("{}: {e}", dir.display())))?;
                let name = format!("frame_{:06}.vti", gs.vti.len());
                crate::output::grid_vtk::write_vti(
                    &dir.join(&name),
                    g,
                    &frame_fields(f, Written::run(turbulence)),
                    &format!("t = {t_actual}"),
                )
                .map_err(out_err)?;
                gs.vti.push((t, format!("vti_{}/{name}", g.name)));
                crate::output::vtk::write_pvd(
                    &out.join(format!("grid_{}.pvd", g.name)),
                    &gs.vti,
                    prov,
                )
                .map_err(out_err)?;
            }
        }
        #[cfg(feature = "netcdf")]
        for (ps, s) in self.points.iter_mut().zip(points) {
            if ps.nc.is_none() {
                let path = out.join(format!("{}.nc", ps.set.name));
                let mut nc = NcFile::create_for(
                    &path,
                    &format!("sphflume time series at '{}'", ps.set.name),
                    &fm,
                )
                .map_err(out_err)?;
                define_points(&mut nc, &ps.set, &fm.axes).map_err(out_err)?;
                ps.nc = Some(nc);
            }
            let nc = ps.nc.as_mut().expect("created");
            let n = ps.set.points.len();
            let k = ps.frames;
            nc.put_time(k, t, t_actual).map_err(out_err)?;
            for (f, name) in ["u", "w", "p"].iter().enumerate() {
                let v: Vec<Real> = if f < s.nf {
                    s.field(f)
                } else {
                    vec![Real::NAN; n]
                };
                nc.put(name, &v, &[k, 0], &[1, n]).map_err(out_err)?;
            }
            nc.put("coverage", &s.coverage, &[k, 0], &[1, n])
                .map_err(out_err)?;
            ps.frames += 1;
        }
        if let (Some(ss), Some(sl)) = (&mut self.surface, line) {
            #[cfg(feature = "netcdf")]
            {
                if ss.nc.is_none() {
                    let path = out.join("surface.nc");
                    let mut nc = NcFile::create_for(&path, "sphflume free-surface lines", &fm)
                        .map_err(out_err)?;
                    define_surface(&mut nc, Some("time"), ss.max_points).map_err(out_err)?;
                    ss.nc = Some(nc);
                }
                let nc = ss.nc.as_mut().expect("created");
                let k = ss.frames;
                nc.put_time(k, t, t_actual).map_err(out_err)?;
                let m = ss.max_points;
                if sl.s.len() > m {
                    tracing::warn!(
                        "surface line of {} points truncated to {m} in surface.nc",
                        sl.s.len()
                    );
                }
                for (name, v) in surface_vars(sl) {
                    let mut buf = vec![Real::NAN; m];
                    let n = v.len().min(m);
                    buf[..n].copy_from_slice(&v[..n]);
                    nc.put(name, &buf, &[k, 0], &[1, m]).map_err(out_err)?;
                }
            }
            #[cfg(feature = "vtk")]
            {
                let dir = out.join("vtp_surface");
                std::fs::create_dir_all(&dir)
                    .map_err(|e| out_err(format!("{}: {e}", dir.display())))?;
                let name = format!("line_{:06}.vtp", ss.vtp.len());
                let vars = surface_vars(sl);
                let fields: Vec<(&str, &[Real])> = vars
                    .iter()
                    .filter(|(n, _)| *n != "x" && *n != "z")
                    .map(|(n, v)| (*n, v.as_slice()))
                    .collect();
                crate::output::grid_vtk::write_vtp_line(
                    &dir.join(&name),
                    &sl.points,
                    &fields,
                    &format!("t = {t_actual}"),
                )
                .map_err(out_err)?;
                ss.vtp.push((t, format!("vtp_surface/{name}")));
                crate::output::vtk::write_pvd(&out.join("surface.pvd"), &ss.vtp, prov)
                    .map_err(out_err)?;
            }
            ss.frames += 1;
        }
        Ok(())
    }

    /// The per-frame NetCDF series with their file names and frame counts (0: not created).
    #[cfg(feature = "netcdf")]
    fn series(&mut self) -> Vec<(String, usize, &mut Option<NcFile>)> {
        let mut v = Vec::new();
        for gs in &mut self.grids {
            v.push((
                format!("grid_{}.nc", gs.grid.name),
                gs.nc_frames,
                &mut gs.nc,
            ));
        }
        for ps in &mut self.points {
            v.push((format!("{}.nc", ps.set.name), ps.frames, &mut ps.nc));
        }
        if let Some(ss) = &mut self.surface {
            v.push(("surface.nc".into(), ss.frames, &mut ss.nc));
        }
        if let Some(ws) = &mut self.waves {
            v.push(("wave_gauges.nc".into(), ws.frames, &mut ws.nc));
        }
        v
    }

    /// Close and rename every open series; their names.
    fn close_series(&mut self) -> Result<Vec<String>, AnalysisError> {
        #[allow(unused_mut)]
        let mut files = Vec::new();
        #[cfg(feature = "netcdf")]
        for (name, _, nc) in self.series() {
            if let Some(nc) = nc {
                nc.finish().map_err(out_err)?;
                files.push(name);
            }
        }
        Ok(files)
    }

    /// The accumulators and counters of the analysis so far, for a checkpoint; the open
    /// series are flushed to disk first.
    pub fn save_state(&mut self) -> Result<Vec<u8>, AnalysisError> {
        #[cfg(feature = "netcdf")]
        for (_, _, nc) in self.series() {
            if let Some(nc) = nc {
                nc.sync().map_err(out_err)?;
            }
        }
        let st = AnalyzerState {
            grids: self
                .grids
                .iter()
                .map(|g| GridSaved {
                    mean: g.mean.as_ref().map(Cow::Borrowed),
                    phase: g.phase.as_ref().map(Cow::Borrowed),
                    nc_frames: g.nc_frames,
                    vti: g.vti.clone(),
                })
                .collect(),
            points: self.points.iter().map(|p| p.frames).collect(),
            surface: self.surface.as_ref().map(|s| SurfaceSaved {
                tracker: s.tracker.clone(),
                frames: s.frames,
                vtp: s.vtp.clone(),
                recent: s.recent.iter().cloned().collect(),
                kept: s.kept.clone(),
                after_due: s.after_due,
            }),
            waves: self.waves.as_ref().map(|w| w.frames),
            summary: self.summary.clone(),
            last_nominal: self.last_nominal,
        };
        postcard::to_stdvec(&st).map_err(|e| out_err(format!("analysis checkpoint: {e}")))
    }

    /// Continue from a checkpoint's state (the analyzer must be built from the same spec):
    /// accumulators restored, the series reopened for appending.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), AnalysisError> {
        let bad = |what: &str| out_err(format!("analysis checkpoint: {what}"));
        let st: AnalyzerState = postcard::from_bytes(bytes).map_err(|e| bad(&e.to_string()))?;
        if st.grids.len() != self.grids.len()
            || st.points.len() != self.points.len()
            || st.surface.is_some() != self.surface.is_some()
            || st.waves.is_some() != self.waves.is_some()
        {
            return Err(bad(
                "grids, gauges or surface differ from the scene's [analysis]",
            ));
        }
        for (g, s) in self.grids.iter_mut().zip(st.grids) {
            g.mean = s.mean.map(Cow::into_owned);
            g.phase = s.phase.map(Cow::into_owned);
            g.nc_frames = s.nc_frames;
            g.vti = s.vti;
        }
        for (p, n) in self.points.iter_mut().zip(st.points) {
            p.frames = n;
        }
        if let (Some(ss), Some(s)) = (&mut self.surface, st.surface) {
            ss.tracker = s.tracker;
            ss.frames = s.frames;
            ss.vtp = s.vtp;
            ss.recent = s.recent.into();
            ss.kept = s.kept;
            ss.after_due = s.after_due;
        }
        if let (Some(ws), Some(n)) = (&mut self.waves, st.waves) {
            ws.frames = n;
        }
        self.summary = st.summary;
        self.last_nominal = st.last_nominal;
        #[cfg(feature = "netcdf")]
        {
            let (out, prov) = (self.ctx.out.clone(), self.ctx.meta.provenance.clone());
            for (name, frames, nc) in self.series() {
                if frames > 0 {
                    *nc = Some(NcFile::reopen(&out.join(name), &prov).map_err(out_err)?);
                }
            }
        }
        Ok(())
    }

    /// Close the series written so far (an interrupted run); the averages and figures are
    /// written by the resumed run's [`Analyzer::finish`].
    pub fn suspend(&mut self) -> Result<(), AnalysisError> {
        self.close_series().map(|_| ())
    }

    /// Write the averages, the breaking frames, figures and `summary.json`; close every file.
    /// Safe to call twice (the second call does nothing).
    pub fn finish(&mut self) -> Result<Summary, AnalysisError> {
        if self.finished {
            return Ok(self.summary.clone());
        }
        self.finished = true;
        let t3 = std::time::Instant::now();
        let out = self.ctx.out.clone();
        let fm = self.ctx.meta.clone();
        let turbulence = self.ctx.turbulence;
        let prov = fm.provenance.as_str();
        // Close the series first, so they are complete whatever follows.
        let mut files = self.close_series()?;
        let mut mean_surface: Option<(usize, GridFrame, SurfaceLine)> = None;
        for (gi, gs) in self.grids.iter().enumerate() {
            let g = &gs.grid;
            if let Some(m) = &gs.mean {
                if m.samples == 0 {
                    continue;
                }
                let mean = MeanFields::from(g, m);
                if self.surface.as_ref().is_some_and(|s| s.grid == gi) {
                    let cov = surface::fill_below_beds(
                        g,
                        &mean.fields[NGF],
                        &self.ctx.beds,
                        self.ctx.spacing,
                    );
                    let lines = surface::contours(g, &cov, self.spec.surface.level);
                    let (u, w) = (&mean.fields[0], &mean.fields[1]);
                    if let Some(sl) = trace(&self.spec.surface, self.set.h, g, &lines, |pts| {
                        pts.iter()
                            .map(|&p| [surface::bilinear(g, u, p), surface::bilinear(g, w, p)])
                            .collect()
                    }) {
                        let mut gf = GridFrame {
                            time: 0.0,
                            fields: mean.fields[..NGF].to_vec(),
                            coverage: mean.fields[NGF].clone(),
                        };
                        surface_maps(g, &mut gf, &sl, self.spec.surface.band);
                        mean_surface = Some((gi, gf, sl));
                    }
                }
                let maps = mean_surface
                    .as_ref()
                    .filter(|(i, ..)| *i == gi)
                    .map(|(_, gf, sl)| (gf, sl));
                #[cfg(feature = "netcdf")]
                {
                    let name = format!("mean_{}.nc", g.name);
                    let window = self.spec.average.as_ref().expect("mean has a window");
                    let layout = Layout {
                        meta: &fm,
                        turbulence,
                    };
                    write_mean_nc(&out.join(&name), g, &mean, maps, window, &layout)
                        .map_err(out_err)?;
                    files.push(name);
                    if let Some((_, l)) = maps.filter(|(_, l)| !l.s.is_empty()) {
                        let name = format!("surface_mean_{}.nc", g.name);
                        write_mean_surface_nc(&out.join(&name), g, l, window, &fm)
                            .map_err(out_err)?;
                        files.push(name);
                    }
                }
                #[cfg(feature = "vtk")]
                {
                    let name = format!("mean_{}.vti", g.name);
                    let mut list: Vec<(&str, &[Real])> = mean.named(turbulence);
                    if let Some((gf, _)) = maps {
                        list.push(("us_map", &gf.fields[5]));
                        list.push(("conv_map", &gf.fields[6]));
                    }
                    crate::output::grid_vtk::write_vti(&out.join(&name), g, &list, "time mean")
                        .map_err(out_err)?;
                    files.push(name);
                }
                if self.spec.figures {
                    let name = format!("fig7_mean_vorticity_{}", g.name);
                    crate::output::figures::vorticity_map(
                        &out.join(&name),
                        g,
                        &mean.omega_of_mean,
                        &mean.fields[0],
                        &mean.fields[1],
                        &fig7_title(g, {
                            let a = self.spec.average.as_ref().expect("mean has a window");
                            [a.start, a.end()]
                        }),
                    )
                    .map_err(out_err)?;
                    files.push(format!("{name}.png"));
                    files.push(format!("{name}.svg"));
                }
            }
            if let Some(ph) = &gs.phase {
                #[cfg(feature = "netcdf")]
                {
                    let name = format!("phase_{}.nc", g.name);
                    let window = self.spec.average.as_ref().expect("phase has a window");
                    write_phase_nc(&out.join(&name), g, ph, window, &fm).map_err(out_err)?;
                    files.push(name);
                }
                #[cfg(feature = "vtk")]
                if self.spec.vtk_series {
                    let mut entries = Vec::new();
                    let dir = out.join(format!("vti_phase_{}", g.name));
                    std::fs::create_dir_all(&dir)
                        .map_err(|e| out_err(format!("{}: {e}", dir.display())))?;
                    for (b, t) in ph.phase_times().into_iter().enumerate() {
                        let mean = MeanFields::from_phase(g, ph, b);
                        let file = format!("bin_{b:04}.vti");
                        crate::output::grid_vtk::write_vti(
                            &dir.join(&file),
                            g,
                            &mean.named(turbulence),
                            &format!("phase {t} s"),
                        )
                        .map_err(out_err)?;
                        entries.push((t, format!("vti_phase_{}/{file}", g.name)));
                    }
                    let pvd = format!("phase_{}.pvd", g.name);
                    crate::output::vtk::write_pvd(&out.join(&pvd), &entries, prov)
                        .map_err(out_err)?;
                    files.push(pvd);
                }
            }
        }
        if let Some(ss) = &self.surface {
            let g = &self.grids[ss.grid].grid;
            self.summary.breaking = ss.tracker.event;
            self.summary.breaking_frames = ss.kept.iter().map(|(f, _)| f.time).collect();
            #[cfg(feature = "netcdf")]
            if !ss.kept.is_empty() {
                let layout = Layout {
                    meta: &fm,
                    turbulence,
                };
                write_breaking_nc(&out, g, &ss.kept, &layout).map_err(out_err)?;
                files.push("breaking.nc".into());
                files.push("surface_breaking.nc".into());
            }
            if self.spec.figures {
                let mut curves: Vec<(String, SurfaceCurve)> = ss
                    .kept
                    .iter()
                    .zip(["before", "during", "after"])
                    .map(|((f, l), tag)| {
                        (format!("{tag} splash-down, t = {:.3} s", f.time), l.curve())
                    })
                    .collect();
                if let Some((_, _, l)) = &mean_surface {
                    curves.push(("time mean".into(), l.curve()));
                }
                // Fig. 8: the instantaneous ω maps of the three frames around splash-down.
                for ((f, _), tag) in ss.kept.iter().zip(["before", "during", "after"]) {
                    let name = format!("fig8_vorticity_{tag}_splash_down");
                    crate::output::figures::vorticity_map(
                        &out.join(&name),
                        g,
                        &f.fields[3],
                        &f.fields[0],
                        &f.fields[1],
                        &fig8_title(g, tag, f.time),
                    )
                    .map_err(out_err)?;
                    files.push(format!("{name}.png"));
                    files.push(format!("{name}.svg"));
                }
                if !curves.is_empty() {
                    let name = "fig10_surface_velocity";
                    crate::output::figures::surface_curves(
                        &out.join(name),
                        &curves,
                        "Surface-parallel velocity and convective acceleration",
                    )
                    .map_err(out_err)?;
                    files.push(format!("{name}.png"));
                    files.push(format!("{name}.svg"));
                }
            }
        }
        #[cfg(feature = "vtk")]
        {
            for gs in &self.grids {
                if !gs.vti.is_empty() {
                    files.push(format!("grid_{}.pvd", gs.grid.name));
                }
            }
            if self.surface.as_ref().is_some_and(|s| !s.vtp.is_empty()) {
                files.push("surface.pvd".into());
            }
        }
        self.summary.seconds[3] += t3.elapsed().as_secs_f64();
        self.summary.files = files;
        let json = serde_json::to_string_pretty(&self.summary).expect("summary serialises");
        crate::durable::write_atomic(&out.join("summary.json"), json.as_bytes())
            .map_err(|e| out_err(format!("{}: {e}", out.join("summary.json").display())))?;
        Ok(self.summary.clone())
    }
}

/// The particle fields the grids carry: u, w, then p, k, eps and nut when the cloud has them,
/// with the `GRID_FIELDS` slot of each.
pub fn cloud_fields<'a>(
    cloud: &'a Cloud,
    u: &'a [Real],
    w: &'a [Real],
) -> (Vec<&'a [Real]>, Vec<usize>) {
    let mut fields = vec![u, w];
    let mut slots = vec![0, 1];
    for (name, slot) in [("p", 2), ("k", 7), ("eps", 8), ("nut", 9)] {
        if let Some(v) = cloud.scalar(name) {
            fields.push(v);
            slots.push(slot);
        }
    }
    (fields, slots)
}

/// Interpolate one frame on grid `g` (interpolator field f goes to `GRID_FIELDS[slots[f]]`;
/// u and w first), with the vorticity of `w` by grid differences (`omega`) and from the
/// interpolated gradients (`omega_kernel`, which needs an interpolator with gradients). The
/// fields outside `w` are left empty, those of `w` that are not interpolated here (the
/// surface maps) NaN.
pub fn grid_frame(
    interp: &Interpolator,
    g: &Grid,
    slots: &[usize],
    backend: Backend,
    w: Written,
) -> GridFrame {
    let s = interp.on_grid(g, backend);
    // A field neither computed nor written stays empty (no pages touched for it).
    let mut fields: Vec<Vec<Real>> = (0..NGF)
        .map(|i| {
            if w.has(i) {
                vec![Real::NAN; g.len()]
            } else {
                Vec::new()
            }
        })
        .collect();
    for (f, &slot) in slots.iter().enumerate() {
        fields[slot] = s.field(f);
    }
    if w.has(3) {
        fields[3] = derived::vorticity(g, &fields[0], &fields[1]);
    }
    if w.has(4) {
        let (gu, gw) = (s.grad(0), s.grad(1));
        assert_eq!(
            gu.len(),
            g.len(),
            "omega_kernel needs the interpolated gradients"
        );
        fields[4] = gu.iter().zip(&gw).map(|(a, b)| a[1] - b[0]).collect();
    }
    GridFrame {
        time: 0.0,
        fields,
        coverage: s.coverage,
    }
}

/// The fields of a frame as (name, values), those of `w`, and the coverage.
pub fn frame_fields(f: &GridFrame, w: Written) -> Vec<(&'static str, &[Real])> {
    let mut v: Vec<(&str, &[Real])> = GRID_FIELDS
        .iter()
        .zip(&f.fields)
        .enumerate()
        .filter(|(i, _)| w.has(*i))
        .map(|(_, ((n, ..), x))| (*n, x.as_slice()))
        .collect();
    v.push(("coverage", &f.coverage));
    v
}

/// Indices of k, ε and ν_T in [`GRID_FIELDS`].
pub const TURBULENCE_FIELDS: [usize; 3] = [7, 8, 9];

/// Which of the [`GRID_FIELDS`] a grid file holds (the coverage always).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Written(u16);

impl Written {
    /// A run's grid files: every field, the k-ε ones only where the particles carry them.
    pub fn run(turbulence: bool) -> Self {
        Self::of((0..NGF).filter(|i| turbulence || !TURBULENCE_FIELDS.contains(i)))
    }

    /// Exactly the fields `fields` (indices into [`GRID_FIELDS`]).
    pub fn of(fields: impl IntoIterator<Item = usize>) -> Self {
        Written(fields.into_iter().fold(0, |m, i| m | (1 << i)))
    }

    /// Whether field `i` is written.
    pub fn has(self, i: usize) -> bool {
        self.0 & (1 << i) != 0
    }
}

/// The main surface of `lines` analysed along s with the `[analysis.surface]` settings
/// (`AlongSettings::resolve`); `sample` gives (U, V) at points.
fn trace(
    spec: &super::spec::SurfaceSpec,
    h: Real,
    g: &Grid,
    lines: &[surface::Contour],
    sample: impl Fn(&[Vec2]) -> Vec<Vec2>,
) -> Option<SurfaceLine> {
    let main = surface::main_surface(lines)?;
    let set = surface::AlongSettings::resolve(spec, h, g.spacing[0]);
    Some(surface::along(&main, &set, sample))
}

/// A new record at each breaker's splash-down frame; its `after` extremes T/10 later.
fn record_breakers(
    records: &mut Vec<BreakerRecord>,
    tracker: &BreakingTracker,
    period: Option<Real>,
    t: Real,
    sl: &SurfaceLine,
    reach: [Real; 2],
) {
    if let Some(e) = tracker.last_splash(t) {
        records.push(BreakerRecord {
            event: *e,
            during: LineExtremes::of_line(sl, reach),
            after: None,
        });
    } else if let (Some(r), Some(p)) = (records.last_mut(), period) {
        let due = r.event.t_splash.map(|ts| ts + p / 10.0);
        if r.after.is_none() && due.is_some_and(|d| t >= d - 1e-9) {
            r.after = Some(LineExtremes::of_line(sl, reach));
        }
    }
}

/// Keep the frame T/4 before, at and T/10 after splash-down (De Padova et al. 2018, §5).
fn keep_breaking_frames(
    ss: &mut SurfaceState,
    period: Real,
    t: Real,
    f: &GridFrame,
    sl: &SurfaceLine,
    splash: bool,
) {
    if splash && ss.kept.is_empty() {
        let target = t - period / 4.0;
        let before = ss
            .recent
            .iter()
            .min_by(|a, b| {
                (a.0.time - target)
                    .abs()
                    .total_cmp(&(b.0.time - target).abs())
            })
            .cloned();
        if let Some(b) = before {
            ss.kept.push(b);
        } else {
            tracing::warn!(
                "no frame T/4 before splash-down at t = {t} s: the run started too late"
            );
        }
        ss.kept.push((f.clone(), sl.clone()));
        ss.after_due = Some(t + period / 10.0);
    } else if let Some(due) = ss.after_due {
        if t >= due - 1e-9 {
            ss.kept.push((f.clone(), sl.clone()));
            ss.after_due = None;
        }
    }
    if ss.tracker.event.is_none_or(|e| e.t_splash.is_none()) {
        ss.recent.push_back((f.clone(), sl.clone()));
        while ss
            .recent
            .front()
            .is_some_and(|(g, _)| g.time < t - 0.3 * period)
        {
            ss.recent.pop_front();
        }
    } else {
        ss.recent.clear();
    }
}

/// The Fig. 9b map form: on wet nodes within `band` of the surface, θ from the nearest
/// surface point, Uₛ = U cos θ + V sin θ and Uₛ ∂Uₛ/∂s with ∂/∂s = cos θ ∂/∂x + sin θ ∂/∂z.
fn surface_maps(g: &Grid, f: &mut GridFrame, sl: &SurfaceLine, band: Real) {
    let tree = PointTree::new(&sl.points);
    let n = g.len();
    let mut us = vec![Real::NAN; n];
    let mut th = vec![Real::NAN; n];
    for k in 0..n {
        let (u, w) = (f.fields[0][k], f.fields[1][k]);
        if !(u.is_finite() && w.is_finite()) {
            continue;
        }
        if let Some((i, d2)) = tree.nearest(g.node(k)) {
            if d2 <= band * band {
                let t = sl.theta[i];
                th[k] = t;
                us[k] = u * t.cos() + w * t.sin();
            }
        }
    }
    let (dx, dz) = derived::gradient(g, &us);
    f.fields[6] = (0..n)
        .map(|k| us[k] * (th[k].cos() * dx[k] + th[k].sin() * dz[k]))
        .collect();
    f.fields[5] = us;
}

/// A surface line's variables as (name, values), in the order of the NetCDF layout's `SURFACE_VARS`.
pub fn surface_vars(sl: &SurfaceLine) -> Vec<(&'static str, Vec<Real>)> {
    vec![
        ("s", sl.s.clone()),
        ("x", sl.points.iter().map(|p| p[0]).collect()),
        ("z", sl.points.iter().map(|p| p[1]).collect()),
        ("theta", sl.theta.clone()),
        ("u", sl.u.clone()),
        ("w", sl.w.clone()),
        ("us", sl.us.clone()),
        ("dus_ds", sl.dus_ds.clone()),
        ("conv", sl.conv.clone()),
    ]
}

/// Time-mean fields of one accumulator.
pub struct MeanFields {
    /// Means in `GRID_FIELDS` order, then mean coverage.
    pub fields: Vec<Vec<Real>>,
    /// rms about the mean, same order.
    pub rms: Vec<Vec<Real>>,
    /// Fraction of samples in which the node was wet.
    pub wet_fraction: Vec<Real>,
    /// Wet samples per node.
    pub counts: Vec<Real>,
    /// ω of the mean velocity: Eq. 5 applied to time-averaged U, V (the paper's Fig. 7).
    pub omega_of_mean: Vec<Real>,
}

impl MeanFields {
    /// From an accumulator holding `GRID_FIELDS` then coverage.
    pub fn from(g: &Grid, m: &Welford) -> Self {
        let fields: Vec<Vec<Real>> = (0..m.nf).map(|f| m.mean(f)).collect();
        let rms = (0..m.nf).map(|f| m.rms(f)).collect();
        Self::with(g, m.wet_fraction(0), m.counts(0), fields, rms)
    }

    /// From bin `b` of a phase average over `GRID_FIELDS` then coverage: the fields it does
    /// not accumulate (see [`phase_fields`]) and their rms are NaN.
    pub fn from_phase(g: &Grid, ph: &PhaseAverage, b: usize) -> Self {
        let acc = &ph.bins[b];
        let nan = || vec![Real::NAN; g.len()];
        let pick = |f: usize, rms: bool| match ph.slot(f) {
            Some(s) if !rms => acc.mean(s),
            Some(s) if s < acc.m2_fields => acc.rms(s),
            _ => nan(),
        };
        let fields = (0..=NGF).map(|f| pick(f, false)).collect();
        let rms = (0..=NGF).map(|f| pick(f, true)).collect();
        Self::with(g, acc.wet_fraction(0), acc.counts(0), fields, rms)
    }

    fn with(
        g: &Grid,
        wet_fraction: Vec<Real>,
        counts: Vec<u32>,
        fields: Vec<Vec<Real>>,
        rms: Vec<Vec<Real>>,
    ) -> Self {
        let omega_of_mean = derived::vorticity(g, &fields[0], &fields[1]);
        Self {
            wet_fraction,
            counts: counts.iter().map(|&c| c as Real).collect(),
            fields,
            rms,
            omega_of_mean,
        }
    }
    /// (name, values) for VTK: k, ε and ν_T only with `turbulence`.
    pub fn named(&self, turbulence: bool) -> Vec<(&'static str, &[Real])> {
        let mut v = vec![
            ("u", self.fields[0].as_slice()),
            ("w", &self.fields[1]),
            ("p", &self.fields[2]),
        ];
        if turbulence {
            v.extend([
                ("k", self.fields[7].as_slice()),
                ("eps", &self.fields[8]),
                ("nut", &self.fields[9]),
            ]);
        }
        v.extend([
            ("omega_mean", self.fields[3].as_slice()),
            ("omega", &self.omega_of_mean),
            ("coverage", &self.fields[NGF]),
            ("u_rms", &self.rms[0]),
            ("w_rms", &self.rms[1]),
            ("wet_fraction", &self.wet_fraction),
            ("counts", &self.counts),
        ]);
        v
    }
}

/// The title of a grid's Fig. 7 map (also `sphflume plot`'s, which redraws it from the file).
pub fn fig7_title(g: &Grid, [start, end]: [Real; 2]) -> String {
    format!(
        "Time-mean vorticity of the mean flow, grid '{}' ({start} s to {end} s)",
        g.name
    )
}

/// The title of a Fig. 8 map of the frame `tag` splash-down at `t`.
pub fn fig8_title(g: &Grid, tag: &str, t: Real) -> String {
    format!(
        "Instantaneous vorticity {tag} splash-down, t = {t:.3} s, grid '{}'",
        g.name
    )
}

/// The (u, w) pair of sampled point `k` (u and w are the interpolator's first two fields).
pub fn velocity_at(s: &Sampled, k: usize) -> Vec2 {
    [s.values[k * s.nf], s.values[k * s.nf + 1]]
}
