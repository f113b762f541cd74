//! A run job: a resolved scene (or a checkpoint) → the simulation and its output sinks →
//! the run loop with checkpoints and clean interruption. `sphflume run` is a thin shell
//! around [`run`]; tests call it directly.
//!
//! Files of a job directory: `resolved.toml`, `diagnostics.csv`, `particles.h5`,
//! `particles.pvd` + `vtk/`, `analysis/`, and `checkpoint.bin` while the run is resumable
//! (removed when it completes), and `sphflume.lock` while a process runs the job
//! ([`crate::output::lock`]).
//! Every file is written under a temporary name and renamed when whole.
pub mod memory;

pub use crate::output::lock;

use crate::real::Real;
use crate::scene::Resolved;
use crate::solver::{self, Checkpoint, Control, FrameSink, RunSummary, Schedule, Simulation};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Name of the checkpoint file in a job directory.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// What `--resume` accepts, for its refusals.
const RESUMABLE: &str = "allowed: a directory left by an interrupted or checkpointed run";

/// Why a job did not complete.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// Bad input (exit code 2): a checkpoint or analysis table that cannot be used.
    #[error("{0}")]
    Input(String),
    /// Setting up or writing an output failed.
    #[error("{0}")]
    Output(String),
    /// The run stopped (stability guard, or an output failed while running).
    #[error(transparent)]
    Solver(#[from] solver::SolverError),
}

/// How a job starts.
pub enum Start {
    /// A new run of this scene.
    Fresh(Box<Resolved>),
    /// Continue the run whose checkpoint is in the job directory.
    Resume,
    /// Continue it, but end at this simulated time (s) instead of the stored `time.end`:
    /// extend a run, or close one early with its end-of-run products (means, report).
    ResumeTo(Real),
}

/// Job settings.
#[derive(Default)]
pub struct Options<'a> {
    /// Job directory.
    pub out: PathBuf,
    /// Simulated seconds between checkpoints (none: only on interruption).
    pub checkpoint_every: Option<Real>,
    /// Set by a signal handler to stop after the current step.
    pub stop: Option<&'a AtomicBool>,
    /// A fresh run into a directory that holds an interrupted run's checkpoint: move that
    /// checkpoint aside and start (without it the job is refused, so hours are not lost to
    /// a `run` typed for `run --resume`).
    pub force: bool,
}

/// A job that ended (completed or interrupted with a checkpoint).
pub struct Outcome {
    /// The run loop's summary (`interrupted` tells which).
    pub summary: RunSummary,
    /// The simulation at the end (counters, final state).
    pub sim: Simulation,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> JobError + '_ {
    move |e| JobError::Output(format!("{}: {e}", path.display()))
}

/// Set up, run and close a job. `progress` is called after every step.
pub fn run(
    start: Start,
    opts: &Options,
    progress: &mut dyn FnMut(&Simulation),
) -> Result<Outcome, JobError> {
    let out = &opts.out;
    let ck_path = out.join(CHECKPOINT);
    // A fresh scene is checked before anything is created or moved, so that a refused one
    // leaves the directory as it was; a resumed one once its checkpoint is read.
    let fits = |r: &Resolved| memory::check_fits(r, memory::machine_memory());
    let early = if let Start::Fresh(r) = &start {
        let e = fits(r).map_err(JobError::Input)?;
        std::fs::create_dir_all(out).map_err(io(out))?;
        Some(e)
    } else if out.is_dir() {
        None
    } else {
        return Err(JobError::Input(format!(
            "{}: no such directory ({RESUMABLE})",
            out.display()
        )));
    };
    let _lock = lock::DirLock::acquire(out).map_err(|e| JobError::Input(e.to_string()))?;
    let (resolved, ck) = match start {
        Start::Fresh(r) => {
            if ck_path.exists() {
                set_aside(&ck_path, opts.force)?;
            } else if out.join("resolved.toml").exists() {
                tracing::info!(
                    "{} holds the outputs of an earlier run: they are replaced",
                    out.display()
                );
            }
            (*r, None)
        }
        Start::Resume | Start::ResumeTo(_) => {
            let ck = Checkpoint::read(&ck_path)
                .map_err(|e| JobError::Input(format!("{e} ({RESUMABLE})")))?;
            let mut r: Resolved = toml::from_str(&ck.scene).map_err(|e| {
                JobError::Input(format!("{}: stored scene: {e}", ck_path.display()))
            })?;
            check_same_run(out, &ck_path, &r)?;
            if let Start::ResumeTo(end) = start {
                set_end(&mut r, end, ck.solver.t)?;
            }
            if ck.version != crate::VERSION {
                tracing::warn!(
                    "{} was written by sphflume {}, this is {}: the continuation need not be bitwise identical",
                    ck_path.display(),
                    ck.version,
                    crate::VERSION
                );
            }
            (r, Some(ck))
        }
    };
    let estimate = match early {
        Some(e) => e,
        None => fits(&resolved).map_err(JobError::Input)?,
    };
    tracing::info!("{}", estimate.describe());
    let scene_toml = resolved.to_toml();
    let mut sim = Simulation::new(&resolved);
    if let Some(ck) = &ck {
        sim.restore_state(ck.solver.clone())
            .map_err(|e| JobError::Input(format!("{}: {e}", ck_path.display())))?;
    }
    let mut sinks = make_sinks(&resolved, out, &scene_toml, ck.as_ref())?;
    // The scene as this process runs it (a new run, or a resumed one whose end was moved,
    // also by an earlier `--end` whose run was killed before its next checkpoint).
    let p = out.join("resolved.toml");
    if std::fs::read_to_string(&p).ok().as_deref() != Some(scene_toml.as_str()) {
        crate::durable::write_atomic(&p, scene_toml.as_bytes()).map_err(io(&p))?;
    }
    let mut refs: Vec<&mut dyn FrameSink> = sinks
        .iter_mut()
        .map(|b| b.as_mut() as &mut dyn FrameSink)
        .collect();
    // Wall time and segments of the run before this one (a resumed run reports the whole run).
    let (wall_before, segments_before): (Real, u32) = ck
        .as_ref()
        .and_then(|c| c.sink(WALL_STATE))
        .and_then(|b| postcard::from_bytes(b).ok())
        .unwrap_or((0.0, 0));
    let started = std::time::Instant::now();
    let mut write_ck = |sim: &Simulation,
                        sched: &Schedule,
                        sinks: &mut [&mut dyn FrameSink]|
     -> Result<(), String> {
        let mut states = Vec::with_capacity(sinks.len());
        for s in sinks.iter_mut() {
            states.push((s.name().to_string(), s.checkpoint()?));
        }
        let wall = (
            wall_before + started.elapsed().as_secs_f64(),
            segments_before + 1,
        );
        states.push((
            WALL_STATE.to_string(),
            postcard::to_stdvec(&wall).map_err(|e| e.to_string())?,
        ));
        Checkpoint {
            version: crate::VERSION.to_string(),
            scene: scene_toml.clone(),
            solver: sim.save_state(),
            schedule: sched.clone(),
            sinks: states,
        }
        .write(&ck_path)?;
        tracing::info!(
            t = sim.t,
            step = sim.step,
            "checkpoint {}",
            ck_path.display()
        );
        Ok(())
    };
    let ctl = Control {
        stop: opts.stop,
        checkpoint_every: opts.checkpoint_every,
        checkpoint: Some(&mut write_ck),
        resume: ck.map(|c| c.schedule),
    };
    let summary = solver::run_with(&mut sim, &mut refs, progress, ctl).map_err(|e| match e {
        // A write that failed (a full disk): say what is left to continue from.
        solver::SolverError::Output(m) => JobError::Output(format!(
            "{m}{}; {}",
            disk_full_hint(&m, out),
            resumable_from(&ck_path, out)
        )),
        e => JobError::Solver(e),
    })?;
    if !summary.interrupted {
        // The whole run's figures: up to the checkpoint resumed from, plus this segment (the
        // wall time lost after that checkpoint in an interrupted segment is not counted).
        let wall = wall_before + summary.wall_seconds;
        let stats = crate::analysis::flume_report::RunStats {
            particles: summary.n_fluid,
            steps: sim.step,
            wall_seconds: wall,
            particle_steps_per_second: sim.step as Real * summary.n_fluid as Real / wall.max(1e-12),
            segments: segments_before + 1,
            threads: rayon::current_num_threads(),
            spacing: sim.resolved.scene.fluid.spacing,
        };
        let p = out.join("run.json");
        let json = serde_json::to_string_pretty(&stats).unwrap_or_default();
        crate::durable::write_atomic(&p, json.as_bytes()).map_err(io(&p))?;
        #[cfg(feature = "netcdf")]
        if is_flume(&sim.resolved) {
            match crate::analysis::flume_report::write(out, &[]) {
                Ok(p) => tracing::info!("report {}", p.display()),
                Err(e) => tracing::warn!("no flume report: {e}"),
            }
        }
        // The run is complete and its last files written: nothing is left to resume (a
        // checkpoint a kill left half-written goes too).
        for p in [ck_path.clone(), crate::durable::part_path(&ck_path)] {
            if p.exists() {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
    }
    Ok(Outcome { summary, sim })
}

/// A fresh run meets an interrupted run's checkpoint at `ck_path`: refuse (bad input, with
/// both ways on), or with `force` move it aside under a name no later run overwrites.
fn set_aside(ck_path: &Path, force: bool) -> Result<(), JobError> {
    let dir = ck_path.parent().unwrap_or(Path::new("."));
    if !force {
        return Err(JobError::Input(format!(
            "{}: an interrupted run's checkpoint is here; continue that run with \
             `sphflume run --resume {}`, or start afresh with --force (the checkpoint is then \
             kept as checkpoint.superseded-N.bin)",
            ck_path.display(),
            dir.display()
        )));
    }
    let aside = (1..)
        .map(|n| dir.join(format!("checkpoint.superseded-{n}.bin")))
        .find(|p| !p.exists())
        .expect("a free name");
    std::fs::rename(ck_path, &aside).map_err(io(ck_path))?;
    crate::durable::sync_dir(&aside).map_err(io(&aside))?;
    tracing::warn!(
        "--force: the interrupted run's checkpoint is kept as {}; its other outputs are replaced",
        aside.display()
    );
    Ok(())
}

/// A checkpoint belongs to the directory it is in: its scene is the one `resolved.toml`
/// there holds, up to where the run ends (`--end` moves the end, and a kill can fall
/// between the two files' updates). Another run's checkpoint copied in is refused.
fn check_same_run(out: &Path, ck_path: &Path, ck_scene: &Resolved) -> Result<(), JobError> {
    let p = out.join("resolved.toml");
    let Ok(text) = std::fs::read_to_string(&p) else {
        tracing::warn!(
            "{} is missing: the checkpoint cannot be matched to the directory's outputs",
            p.display()
        );
        return Ok(());
    };
    let Ok(mut here) = toml::from_str::<Resolved>(&text) else {
        return Err(JobError::Input(format!(
            "{}: unreadable beside {}; the directory's outputs cannot be matched to it",
            p.display(),
            ck_path.display()
        )));
    };
    let mut theirs = ck_scene.clone();
    for r in [&mut here, &mut theirs] {
        r.scene.time.end = 0.0;
        if let Some(a) = r.scene.analysis.as_mut().and_then(|a| a.average.as_mut()) {
            a.periods = 0;
        }
    }
    if here.to_toml() != theirs.to_toml() {
        return Err(JobError::Input(format!(
            "{}: the checkpoint of another scene than {} (scene hash {:016x}); refusing to \
             continue this directory's outputs from it",
            ck_path.display(),
            p.display(),
            crate::solver::scene_hash(&ck_scene.to_toml())
        )));
    }
    Ok(())
}

/// Some libraries report a full disk vaguely (NetCDF: "HDF error"): probe the directory
/// with a small write and say so when the disk is full.
fn disk_full_hint(message: &str, out: &Path) -> &'static str {
    if message.contains("No space left") {
        return "";
    }
    let probe = out.join(".sphflume-space-probe");
    let full = std::fs::File::create(&probe)
        .and_then(|mut f| std::io::Write::write_all(&mut f, &[0u8; 1 << 16]).and(f.sync_all()))
        .is_err_and(|e| {
            e.kind() == std::io::ErrorKind::StorageFull || e.raw_os_error() == Some(28)
        });
    let _ = std::fs::remove_file(&probe);
    if full {
        " (the disk is full: No space left on device)"
    } else {
        ""
    }
}

/// What a failed run leaves to continue from, for its error message.
fn resumable_from(ck_path: &Path, out: &Path) -> String {
    match Checkpoint::read(ck_path) {
        Ok(ck) => format!(
            "the last good checkpoint, {} (t = {:.6} s), is intact: once the cause is fixed \
             (free disk space), continue with `sphflume run --resume {}`",
            ck_path.display(),
            ck.solver.t,
            out.display()
        ),
        Err(_) => "no checkpoint to resume from (run with --checkpoint-every to keep one)".into(),
    }
}

/// Move a resumed run's end to `end`, not before the checkpoint's time `t_ck`. A time-average
/// window reaching past `end` is cut to the whole periods before it; those must still hold
/// every sample already taken (the accumulators cannot give samples back).
fn set_end(r: &mut Resolved, end: Real, t_ck: Real) -> Result<(), JobError> {
    if !(end.is_finite() && end >= t_ck) {
        return Err(JobError::Input(format!(
            "--end = {end}: allowed from the checkpoint's time t = {t_ck:.6} s on"
        )));
    }
    r.scene.time.end = end;
    if let Some(a) = r.scene.analysis.as_mut().and_then(|a| a.average.as_mut()) {
        if a.end() > end + 1e-9 {
            let whole = ((end - a.start) / a.period + 1e-9).floor();
            let cut_end = a.start + whole * a.period;
            if whole < 1.0 || cut_end < t_ck - 1e-9 {
                let whole_taken = ((t_ck - a.start) / a.period - 1e-9).ceil().max(1.0);
                // Rounded to the ns: a sum of decimal seconds is not one itself.
                let least = ((a.start + whole_taken * a.period) * 1e9).round() / 1e9;
                return Err(JobError::Input(format!(
                    "--end = {end}: analysis.average (from {} s, periods of {} s) would end before \
                     the samples already taken up to t = {t_ck:.6} s; allowed: --end ≥ {least} s",
                    a.start, a.period
                )));
            }
            a.periods = whole as u32;
        }
    }
    Ok(())
}

/// The checkpoint entry (beside the sinks' states) holding the wall time (s) and the number
/// of segments of the run up to that checkpoint.
const WALL_STATE: &str = "wall_clock";

/// A wave flume: a piston paddle and elevation gauges (the report needs both).
#[cfg(feature = "netcdf")]
fn is_flume(r: &Resolved) -> bool {
    r.scene
        .walls
        .iter()
        .any(|w| matches!(w.motion, Some(crate::scene::Motion::Piston { .. })))
        && r.scene
            .analysis
            .as_ref()
            .is_some_and(|a| a.wave_gauges.is_some())
}

/// The scene's sinks, new or continued from their checkpointed states.
fn make_sinks(
    resolved: &Resolved,
    out: &Path,
    #[allow(unused_variables)] scene_toml: &str,
    ck: Option<&Checkpoint>,
) -> Result<Vec<Box<dyn FrameSink>>, JobError> {
    let o = &resolved.scene.output;
    // The state a checkpoint holds for a sink; missing = a damaged or foreign checkpoint.
    let state = |name: &str| -> Result<Option<&[u8]>, JobError> {
        match ck {
            None => Ok(None),
            Some(c) => c.sink(name).map(Some).ok_or_else(|| {
                JobError::Input(format!(
                    "{}: holds no state for output '{name}'",
                    out.join(CHECKPOINT).display()
                ))
            }),
        }
    };
    let mut sinks: Vec<Box<dyn FrameSink>> = Vec::new();
    #[cfg(feature = "hdf5")]
    if o.hdf5 {
        use crate::snapshot::Hdf5Writer;
        let path = out.join("particles.h5");
        let w = match state("particles.h5")? {
            None => Hdf5Writer::create(&path, scene_toml),
            Some(b) => {
                let frames: usize = postcard::from_bytes(b)
                    .map_err(|e| JobError::Input(format!("checkpoint, particles.h5: {e}")))?;
                Hdf5Writer::resume(&path, frames)
            }
        }
        .map_err(|e| JobError::Output(e.to_string()))?;
        sinks.push(Box::new(w));
    }
    #[cfg(feature = "vtk")]
    if o.vtk {
        use crate::output::VtuSeries;
        let v = match state("vtk")? {
            None => VtuSeries::create(out, scene_toml)
                .map_err(|e| format!("{}/vtk: {e}", out.display())),
            Some(b) => VtuSeries::resume(out, scene_toml, b),
        }
        .map_err(JobError::Output)?;
        sinks.push(Box::new(v));
    }
    if let Some(spec) = &resolved.scene.analysis {
        use crate::analysis::driver::OnlineAnalysis;
        let dir = out.join("analysis");
        let a = match state("analysis")? {
            None => OnlineAnalysis::new(resolved, spec, &dir),
            Some(b) => OnlineAnalysis::resume(resolved, spec, &dir, b),
        }
        .map_err(|e| match e {
            crate::analysis::pipeline::AnalysisError::Input(m) => {
                JobError::Input(format!("{}: {m}", resolved.source))
            }
            e => JobError::Output(e.to_string()),
        })?;
        sinks.push(Box::new(a));
    }
    let path = out.join("diagnostics.csv");
    let d = match state("diagnostics.csv")? {
        None => crate::output::DiagnosticsCsv::create(&path, o.diagnostics_every_step)
            .map_err(|e| format!("{}: {e}", path.display())),
        Some(b) => crate::output::DiagnosticsCsv::resume(&path, o.diagnostics_every_step, b),
    }
    .map_err(JobError::Output)?;
    sinks.push(Box::new(d));
    Ok(sinks)
}
