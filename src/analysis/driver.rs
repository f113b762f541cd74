//! The two ways to run an analysis: online, as a [`FrameSink`] of `sphflume run` (no stored
//! snapshots needed for 30–40-wave averages), and offline over stored frames
//! (`sphflume analyze ANALYSIS.toml`). Both feed the same [`Analyzer`] the same
//! [`Cloud`]s, so they give the same fields.
use super::cloud::{Cloud, ColumnMap, Source, VolumeRule};
use super::pipeline::{AnalysisError, Analyzer, Context, FileMeta, Summary};
use super::spec::{AnalysisFile, AnalysisSpec};
use crate::kernel::KernelKind;
use crate::real::Real;
use crate::scene::Resolved;
use crate::solver::{FrameSink, Simulation};
use std::path::{Path, PathBuf};

/// Online analysis inside a run.
pub struct OnlineAnalysis {
    analyzer: Analyzer,
    interval: Real,
    /// The summary, after `finish`.
    pub summary: Option<Summary>,
}

impl OnlineAnalysis {
    /// From the scene's `[analysis]` table; outputs under `out`.
    pub fn new(
        resolved: &Resolved,
        spec: &AnalysisSpec,
        out: &Path,
    ) -> Result<Self, AnalysisError> {
        let interval = spec.interval.unwrap_or(resolved.scene.output.interval);
        let ctx = Context {
            kernel: resolved.scene.physics.kernel,
            h: resolved.derived.h,
            spacing: resolved.scene.fluid.spacing,
            out: out.to_path_buf(),
            meta: FileMeta::of_run(resolved),
            turbulence: resolved.scene.physics.turbulence.is_some(),
            sample_interval: Some(interval),
            beds: beds(resolved),
        };
        Ok(Self {
            interval,
            analyzer: Analyzer::new(spec.clone(), ctx)?,
            summary: None,
        })
    }
    /// Continue from a checkpoint's state of this sink.
    pub fn resume(
        resolved: &Resolved,
        spec: &AnalysisSpec,
        out: &Path,
        state: &[u8],
    ) -> Result<Self, AnalysisError> {
        let mut s = Self::new(resolved, spec, out)?;
        s.analyzer.restore_state(state)?;
        Ok(s)
    }
    /// The analyzer (accumulators, settings).
    pub fn analyzer(&self) -> &Analyzer {
        &self.analyzer
    }
}

impl FrameSink for OnlineAnalysis {
    fn name(&self) -> &'static str {
        "analysis"
    }
    fn checkpoint(&mut self) -> Result<Vec<u8>, String> {
        self.analyzer.save_state().map_err(|e| e.to_string())
    }
    fn suspend(&mut self, _sim: &Simulation) -> Result<(), String> {
        self.analyzer.suspend().map_err(|e| e.to_string())
    }
    fn interval(&self) -> Option<Real> {
        Some(self.interval)
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        self.analyzer
            .process(&Cloud::from_sim(sim))
            .map_err(|e| format!("analysis at t = {} s: {e}", sim.t))
    }
    fn finish(&mut self, _sim: &Simulation) -> Result<(), String> {
        self.summary = Some(self.analyzer.finish().map_err(|e| e.to_string())?);
        Ok(())
    }
}

/// Errors of an offline analysis.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    /// The analysis file cannot be read or parsed.
    #[error("{path}: {message}")]
    File {
        /// File.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The particle input is unreadable.
    #[error(transparent)]
    Read(#[from] super::cloud::ReadError),
    /// Analysis failed.
    #[error("{path}: {source}")]
    Analysis {
        /// The analysis file.
        path: PathBuf,
        /// Cause.
        source: AnalysisError,
    },
}

impl AnalyzeError {
    /// True for bad input (exit code 2), false for an output failure.
    pub fn is_input(&self) -> bool {
        !matches!(
            self,
            AnalyzeError::Analysis {
                source: AnalysisError::Output(_),
                ..
            }
        )
    }
}

/// Read and parse an analysis file.
pub fn load_file(path: &Path) -> Result<AnalysisFile, AnalyzeError> {
    let text = std::fs::read_to_string(path).map_err(|e| AnalyzeError::File {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    toml::from_str(&text).map_err(|e| AnalyzeError::File {
        path: path.to_path_buf(),
        message: crate::scene::describe(&text, &e),
    })
}

/// The resolved scene stored with a sphflume snapshot, if any.
fn snapshot_scene(source: &Source) -> Option<Resolved> {
    match source {
        #[cfg(feature = "hdf5")]
        Source::Hdf5(r) => toml::from_str(&r.scene().ok()?).ok(),
        Source::Single(_) | Source::Series { .. } => None,
    }
}

/// The output metadata of a sphflume snapshot's run (its axes and run coordinates), or the
/// defaults for frames of another code.
pub fn snapshot_meta(source: &Source) -> FileMeta {
    snapshot_scene(source)
        .as_ref()
        .map(FileMeta::of_run)
        .unwrap_or_default()
}

/// Kernel, h/Σ and Σ stored with a sphflume snapshot (its resolved scene), if any.
pub fn snapshot_defaults(source: &Source) -> Option<(KernelKind, Real, Real)> {
    snapshot_scene(source).map(|res| {
        (
            res.scene.physics.kernel,
            res.scene.physics.hdx,
            res.scene.fluid.spacing,
        )
    })
}

/// The fixed walls with water above them (segments running in +x; walls have the fluid on
/// their left), for the surface tracing ([`Context::beds`]).
pub fn beds(resolved: &Resolved) -> Vec<[crate::real::Vec2; 2]> {
    resolved
        .scene
        .walls
        .iter()
        .filter(|w| w.motion.is_none())
        .flat_map(|w| w.points.windows(2).map(|s| [s[0], s[1]]))
        .filter(|s| s[1][0] > s[0][0])
        .collect()
}

/// Σ estimated from particle volumes: the square root of the median volume.
pub fn spacing_from_volumes(c: &Cloud) -> Real {
    let mut v = c.vol.clone();
    v.sort_by(|a, b| a.total_cmp(b));
    v.get(v.len() / 2).copied().unwrap_or(0.0).sqrt()
}

/// Run the analysis file `path` (input and output paths relative to it unless overridden).
pub fn analyze_file(
    path: &Path,
    input: Option<&Path>,
    out: Option<&Path>,
) -> Result<Summary, AnalyzeError> {
    analyze_file_with(path, input, out, &mut |_, _| {})
}

/// [`analyze_file`], calling `progress(k, n)` before frame k of n.
pub fn analyze_file_with(
    path: &Path,
    input: Option<&Path>,
    out: Option<&Path>,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Summary, AnalyzeError> {
    let file = load_file(path)?;
    if let Some(dt) = file
        .input
        .frame_interval
        .filter(|dt| !(dt.is_finite() && *dt > 0.0))
    {
        return Err(AnalyzeError::File {
            path: path.to_path_buf(),
            message: format!("input.frame_interval = {dt}: allowed a finite time > 0 (s)"),
        });
    }
    let base = path.parent().unwrap_or(Path::new("."));
    if input.is_none() && file.input.path.as_os_str().is_empty() {
        return Err(AnalyzeError::File {
            path: path.to_path_buf(),
            message: "input.path: none given: allowed a particle file (.h5, .csv, .vtu) as [input] path = \"…\" or --input FILE".into(),
        });
    }
    let input = input.map_or_else(|| base.join(&file.input.path), Path::to_path_buf);
    let out = out.map_or_else(
        || {
            base.join(
                file.out
                    .clone()
                    .unwrap_or_else(|| PathBuf::from("analysis")),
            )
        },
        Path::to_path_buf,
    );
    let series = super::series::SeriesOptions {
        frame_interval: file.input.frame_interval,
        time_start: file.input.time_start.unwrap_or(0.0),
        array: file.input.array.clone(),
    };
    let source = Source::open_with(
        &input,
        &file.input.columns,
        VolumeRule {
            spacing: file.input.spacing,
        },
        &series,
    )?;
    let defaults = snapshot_defaults(&source);
    let first = source.frame(0, &input)?;
    // One process per output directory, as for `run` (taken once the input has been read).
    let _lock = std::fs::create_dir_all(&out)
        .map_err(|e| e.to_string())
        .and_then(|_| crate::output::lock::DirLock::acquire(&out).map_err(|e| e.to_string()))
        .map_err(|message| AnalyzeError::File {
            path: out.clone(),
            message,
        })?;
    let spacing = file
        .input
        .spacing
        .or(defaults.map(|d| d.2))
        .unwrap_or_else(|| spacing_from_volumes(&first));
    let (kernel, hdx) = defaults.map_or((KernelKind::WendlandC2, crate::scene::HDX_DEFAULT), |d| {
        (d.0, d.1)
    });
    let provenance = format!(
        "# analysis file {}\n# input {}\n{}",
        path.display(),
        input.display(),
        toml::to_string_pretty(&file).unwrap_or_default()
    );
    let scene = snapshot_scene(&source);
    // The run's metadata when the frames are a sphflume run's; the analysis file's axes win.
    let mut meta = scene.as_ref().map(FileMeta::of_run).unwrap_or_default();
    meta.provenance = provenance;
    if let Some(axes) = &file.input.axes {
        meta.axes = crate::output::cf::AxisLabels::of(axes);
    }
    let ctx = Context {
        kernel,
        h: hdx * spacing,
        spacing,
        out,
        meta,
        turbulence: first.scalar("k").is_some(),
        // Another code's frames keep their own times (or time_start + k·frame_interval).
        sample_interval: scene.as_ref().map(|r| r.scene.output.interval),
        beds: scene.as_ref().map_or_else(Vec::new, beds),
    };
    let wrap = |source| AnalyzeError::Analysis {
        path: path.to_path_buf(),
        source,
    };
    let mut an = Analyzer::new(file.analysis.clone(), ctx).map_err(wrap)?;
    let mut cloud = first;
    let mut last_time = None;
    for k in 0..source.len() {
        progress(k, source.len());
        if k > 0 {
            cloud = source.frame(k, &input)?;
        }
        // Averages need frames in time: files without times need input.frame_interval.
        if let Some(t0) = last_time.filter(|t0| cloud.time <= *t0) {
            return Err(AnalyzeError::Read(super::cloud::ReadError::Format {
                path: input.clone(),
                place: format!("frame {k}"),
                expected: format!(
                    "a time after the previous frame's {t0} s (files that carry no time need input.frame_interval)"
                ),
                found: format!("{} s", cloud.time),
            }));
        }
        last_time = Some(cloud.time);
        an.process(&cloud).map_err(wrap)?;
    }
    an.finish().map_err(wrap)
}

/// Column mapping and spacing for the one-shot `interpolate`.
pub fn open_single(
    input: &Path,
    columns: &ColumnMap,
    spacing: Option<Real>,
) -> Result<Source, AnalyzeError> {
    Ok(Source::open(input, columns, VolumeRule { spacing })?)
}
