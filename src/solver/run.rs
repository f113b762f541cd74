//! The run driver: steps to the end time, calls the output sinks on the frame schedule,
//! and closes every sink cleanly whether the run ends well or is stopped by the guard.
use super::{Simulation, SolverError};
use crate::real::Real;
use std::time::Instant;

/// Something that receives frames (snapshot writers, VTK, diagnostics, online analysis).
pub trait FrameSink {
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
    /// Called once at the end, also after a guard stop, so files are complete and renamed.
    fn finish(&mut self, _sim: &Simulation) -> Result<(), String> {
        Ok(())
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
}

/// Run `sim` to `time.end` (or `time.max_steps`). `progress` is called after each step.
pub fn run(
    sim: &mut Simulation,
    sinks: &mut [&mut dyn FrameSink],
    progress: &mut dyn FnMut(&Simulation),
) -> Result<RunSummary, SolverError> {
    let t_end = sim.resolved.scene.time.end;
    let interval = sim.resolved.scene.output.interval;
    let max_steps = sim.resolved.scene.time.max_steps.unwrap_or(u64::MAX);
    let started = Instant::now();
    let step0 = sim.step;
    let mut frames = 0u64;
    // Each sink's own schedule: the output interval unless it asks for another.
    let intervals: Vec<(Real, bool)> = sinks
        .iter()
        .map(|s| s.interval().map_or((interval, true), |i| (i, false)))
        .collect();
    let mut next: Vec<Real> = intervals
        .iter()
        .map(|(i, _)| (sim.t / i).floor() * i + i)
        .collect();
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
        sim.counters.time[8] += t0.elapsed();
        Ok(())
    };
    let result = (|| {
        sim.check()?;
        if sim.step == 0 {
            emit(sim, sinks, &|_| true)?;
            frames += 1;
        }
        let mut last_frame_step = sim.step;
        // Half a time step of slack so the last frame lands at t_end, not one step beyond.
        while sim.t < t_end - 1e-12 && sim.step - step0 < max_steps {
            sim.step()?;
            for s in sinks.iter_mut() {
                s.step(sim).map_err(SolverError::Output)?;
            }
            progress(sim);
            let t = sim.t;
            let due: Vec<bool> = next.iter().map(|&n| t >= n - 1e-12).collect();
            if due.iter().any(|&d| d) {
                emit(sim, sinks, &|k| due[k])?;
                for (k, d) in due.iter().enumerate() {
                    if *d {
                        while next[k] <= t + 1e-12 {
                            next[k] += intervals[k].0;
                        }
                    }
                }
                if due.iter().zip(&intervals).any(|(d, (_, out))| *d && *out) {
                    last_frame_step = sim.step;
                    frames += 1;
                }
            }
        }
        // The final state is always a frame, also when max_steps ended the run between frames.
        if last_frame_step != sim.step {
            emit(sim, sinks, &|k| intervals[k].1)?;
            frames += 1;
        }
        Ok(())
    })();
    let mut finish_err = None;
    for s in sinks.iter_mut() {
        if let Err(e) = s.finish(sim) {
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
        frames,
        wall_seconds: wall,
        n_fluid: sim.fluid.len(),
        particle_steps_per_second: steps as Real * sim.fluid.len() as Real / wall.max(1e-12),
    })
}
