//! The run driver: steps to the end time, calls the output sinks on the frame schedule,
//! writes checkpoints, stops cleanly on request (SIGINT/SIGTERM), and closes every sink
//! whether the run ends well, is interrupted or is stopped by the guard.
use super::checkpoint::Schedule;
use super::{Simulation, SolverError};
use crate::real::Real;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Something that receives frames (snapshot writers, VTK, diagnostics, online analysis).
pub trait FrameSink {
    /// Key of this sink's state in a checkpoint (unique per run).
    fn name(&self) -> &'static str;
    /// Called at t = 0 and then every `output.interval` (or [`FrameSink::interval`]).
    fn frame(&mut self, sim: &Simulation) -> Result<(), String>;
    /// A sampling interval of the sink's own (s): it then gets frames at t = 0 and every
    /// interval, but not the extra final frame. Default: `None` (the output schedule).
    fn interval(&self) -> Option<Real> {
        None
    }
    /// Called after every step (cheap sinks only). Default: nothing.
    fn step(&mut self, _sim: &Simulation) -> Result<(), String> {
        Ok(())
    }
    /// Flush to disk and return what a resumed run needs to continue this sink exactly
    /// (frame counts, accumulators). Default: nothing to store.
    fn checkpoint(&mut self) -> Result<Vec<u8>, String> {
        Ok(Vec::new())
    }
    /// Called once at the end, also after a guard stop, so files are complete and renamed.
    fn finish(&mut self, _sim: &Simulation) -> Result<(), String> {
        Ok(())
    }
    /// Called instead of `finish` when the run is interrupted (it will be resumed): close and
    /// rename what is written so far, but write no end-of-run products. Default: `finish`.
    fn suspend(&mut self, sim: &Simulation) -> Result<(), String> {
        self.finish(sim)
    }
}

/// What a finished run did.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunSummary {
    /// Steps taken.
    pub steps: u64,
    /// Final time (s).
    pub t: Real,
    /// Frames written.
    pub frames: u64,
    /// Wall time of the stepping loop (s).
    pub wall_seconds: Real,
    /// Fluid particles.
    pub n_fluid: usize,
    /// Fluid particle-steps per second.
    pub particle_steps_per_second: Real,
    /// The run was stopped by [`Control::stop`] before its end (a checkpoint was written).
    pub interrupted: bool,
    /// Checkpoints written.
    pub checkpoints: u64,
}

/// Writes a checkpoint from the simulation, the schedule and the sinks.
pub type CheckpointFn<'a> =
    dyn FnMut(&Simulation, &Schedule, &mut [&mut dyn FrameSink]) -> Result<(), String> + 'a;

/// Optional run control: interruption, checkpoints, resumption.
#[derive(Default)]
pub struct Control<'a> {
    /// When set (by a signal handler), the run stops after the current step, writes a
    /// checkpoint and suspends the sinks.
    pub stop: Option<&'a AtomicBool>,
    /// Simulated seconds between checkpoints.
    pub checkpoint_every: Option<Real>,
    /// Writes a checkpoint (required for `checkpoint_every` and `stop` to store anything).
    pub checkpoint: Option<&'a mut CheckpointFn<'a>>,
    /// The schedule of a resumed run (from its checkpoint).
    pub resume: Option<Schedule>,
}

/// Run `sim` to `time.end` (or `time.max_steps`). `progress` is called after each step.
pub fn run(
    sim: &mut Simulation,
    sinks: &mut [&mut dyn FrameSink],
    progress: &mut dyn FnMut(&Simulation),
) -> Result<RunSummary, SolverError> {
    run_with(sim, sinks, progress, Control::default())
}

/// [`run`] with interruption, checkpoints and resumption.
pub fn run_with(
    sim: &mut Simulation,
    sinks: &mut [&mut dyn FrameSink],
    progress: &mut dyn FnMut(&Simulation),
    mut ctl: Control,
) -> Result<RunSummary, SolverError> {
    let t_end = sim.resolved.scene.time.end;
    let interval = sim.resolved.scene.output.interval;
    let max_steps = sim.resolved.scene.time.max_steps.unwrap_or(u64::MAX);
    let started = Instant::now();
    let step0 = sim.step;
    // Each sink's own schedule: the output interval unless it asks for another.
    let intervals: Vec<(Real, bool)> = sinks
        .iter()
        .map(|s| s.interval().map_or((interval, true), |i| (i, false)))
        .collect();
    let resumed = ctl.resume.is_some();
    let mut sched = ctl.resume.take().unwrap_or_else(|| Schedule {
        next: intervals.iter().map(|(i, _)| *i).collect(),
        last_frame_step: 0,
        frames: 0,
        next_checkpoint: ctl.checkpoint_every.unwrap_or(Real::INFINITY),
    });
    if sched.next.len() != sinks.len() {
        return Err(SolverError::Output(format!(
            "checkpoint schedules {} sinks, the run has {}",
            sched.next.len(),
            sinks.len()
        )));
    }
    let frames0 = sched.frames;
    let mut checkpoints = 0u64;
    let mut interrupted = false;
    let emit = |sim: &mut Simulation,
                sinks: &mut [&mut dyn FrameSink],
                due: &dyn Fn(usize) -> bool|
     -> Result<(), SolverError> {
        let t0 = Instant::now();
        for (k, s) in sinks.iter_mut().enumerate() {
            if due(k) {
                s.frame(sim).map_err(SolverError::Output)?;
            }
        }
        sim.counters.add(super::Pass::Output, t0.elapsed());
        Ok(())
    };
    let stop_requested = |ctl: &Control| ctl.stop.is_some_and(|f| f.load(Ordering::SeqCst));
    let result = (|| {
        sim.check()?;
        if !resumed {
            emit(sim, sinks, &|_| true)?;
            sched.frames += 1;
            sched.last_frame_step = sim.step;
        }
        // Half a time step of slack so the last frame lands at t_end, not one step beyond.
        while sim.t < t_end - 1e-12 && sim.step - step0 < max_steps {
            if stop_requested(&ctl) {
                interrupted = true;
                break;
            }
            sim.step()?;
            for s in sinks.iter_mut() {
                s.step(sim).map_err(SolverError::Output)?;
            }
            progress(sim);
            let t = sim.t;
            let due: Vec<bool> = sched.next.iter().map(|&n| t >= n - 1e-12).collect();
            if due.iter().any(|&d| d) {
                emit(sim, sinks, &|k| due[k])?;
                for (k, d) in due.iter().enumerate() {
                    if *d {
                        while sched.next[k] <= t + 1e-12 {
                            sched.next[k] += intervals[k].0;
                        }
                    }
                }
                if due.iter().zip(&intervals).any(|(d, (_, out))| *d && *out) {
                    sched.last_frame_step = sim.step;
                    sched.frames += 1;
                }
            }
            if t >= sched.next_checkpoint - 1e-12 && sim.t < t_end - 1e-12 {
                let every = ctl.checkpoint_every.unwrap_or(Real::INFINITY);
                while sched.next_checkpoint <= t + 1e-12 {
                    sched.next_checkpoint += every;
                }
                if let Some(f) = ctl.checkpoint.as_mut() {
                    f(sim, &sched, sinks).map_err(SolverError::Output)?;
                    checkpoints += 1;
                }
            }
        }
        if interrupted {
            if let Some(f) = ctl.checkpoint.as_mut() {
                f(sim, &sched, sinks).map_err(SolverError::Output)?;
                checkpoints += 1;
            }
            return Ok(());
        }
        // The final state is always a frame, also when max_steps ended the run between frames.
        if sched.last_frame_step != sim.step {
            emit(sim, sinks, &|k| intervals[k].1)?;
            sched.frames += 1;
        }
        Ok(())
    })();
    let mut finish_err = None;
    for s in sinks.iter_mut() {
        let r = if interrupted && result.is_ok() {
            s.suspend(sim)
        } else {
            s.finish(sim)
        };
        if let Err(e) = r {
            finish_err.get_or_insert(e);
        }
    }
    result?;
    if let Some(e) = finish_err {
        return Err(SolverError::Output(e));
    }
    let wall = started.elapsed().as_secs_f64();
    let steps = sim.step - step0;
    Ok(RunSummary {
        steps,
        t: sim.t,
        frames: sched.frames - frames0,
        wall_seconds: wall,
        n_fluid: sim.fluid.len(),
        particle_steps_per_second: steps as Real * sim.fluid.len() as Real / wall.max(1e-12),
        interrupted,
        checkpoints,
    })
}
