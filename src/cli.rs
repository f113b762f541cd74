//! Command line: `sphflume run | check | verify | analyze | interpolate | compare`.
use crate::cli_error::CliError;
use crate::cli_progress::{ProgressMode, Ticker};
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use sphflume::scene;
use sphflume::solver::{Simulation, SolverError};
use sphflume::verify;
use std::path::{Path, PathBuf};

/// sphflume: a 2D WCSPH numerical wave flume and Lagrangian-to-Eulerian analysis.
#[derive(Parser, Debug)]
#[command(name = "sphflume", version = sphflume::VERSION, about)]
pub struct Cli {
    /// Errors only: no progress, no tables.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// Off a terminal (a batch job's log), one progress line every this many seconds.
    #[arg(long, global = true, value_name = "SECONDS", default_value_t = 60.0)]
    pub progress_every: f64,
    /// More output (-v debug, -vv trace).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,
    /// Worker threads (default: all cores).
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a scene (default: the embedded wave-flume quick start, pipelines/quickstart.toml)
    /// and write its outputs.
    Run {
        /// Scene file (TOML). Omit to run the embedded default scene.
        #[arg(conflicts_with = "resume")]
        scene: Option<PathBuf>,
        /// Output directory (created; a finished run's outputs in it are replaced, an
        /// interrupted run's checkpoint is refused unless --force).
        #[arg(long, default_value = "out", conflicts_with = "resume")]
        out: PathBuf,
        /// Start afresh in a directory that holds an interrupted run's checkpoint (the
        /// checkpoint is kept as checkpoint.superseded-N.bin).
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Override a scene value, e.g. `--set fluid.spacing=0.02` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "resume")]
        sets: Vec<String>,
        /// Write a checkpoint every this many simulated seconds (and always on SIGINT/SIGTERM).
        #[arg(long, value_name = "SECONDS")]
        checkpoint_every: Option<f64>,
        /// Continue the interrupted run in DIR from its checkpoint (outputs continue in DIR).
        #[arg(long, value_name = "DIR")]
        resume: Option<PathBuf>,
        /// With --resume: end at this simulated time (s) instead of the scene's `time.end`
        /// (extend the run, or close it early with its means and report).
        #[arg(long, value_name = "SECONDS", requires = "resume")]
        end: Option<f64>,
    },
    /// Validate a scene and print the resolved parameters without running it.
    Check {
        /// Scene file (TOML). Omit to check the embedded default scene.
        scene: Option<PathBuf>,
        /// Override a scene value (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Run the verification suite; exits non-zero if any check fails.
    Verify {
        /// Tier: quick (CI) or full (release gate).
        #[arg(long, value_enum, default_value = "quick")]
        tier: verify::Tier,
        /// Only this case.
        #[arg(long)]
        case: Option<String>,
        /// Report directory (report.json, report.md).
        #[arg(long, default_value = "target/verification")]
        report: PathBuf,
        /// Override a scene value in every case, e.g. `--set time.integrator=leapfrog`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Offline analysis of stored snapshots: `sphflume analyze ANALYSIS.toml`.
    Analyze {
        /// Analysis file (TOML with [input] and [analysis]).
        file: PathBuf,
        /// Particle file, overriding `input.path`.
        #[arg(long)]
        input: Option<PathBuf>,
        /// Output directory, overriding `out`.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The wave-flume report of a finished run: report.md, report_waves.nc, H(x) figure.
    Report {
        /// Run directory (with resolved.toml and analysis/wave_gauges.nc).
        dir: PathBuf,
        /// Runs of the same scene at other resolutions, for the crest-height table.
        #[arg(long = "compare", value_name = "DIR")]
        compare: Vec<PathBuf>,
    },
    /// Draw every figure of a run again from its NetCDF files (Figs. 7–10, η(t) at the
    /// gauges, velocity profiles), without rerunning.
    Plot {
        /// Run directory (or its analysis/ directory).
        dir: PathBuf,
    },
    /// Interpolate one particle frame onto a grid and write NetCDF (and VTK).
    Interpolate(crate::cli_analysis::InterpolateArgs),
    /// Willmott index (and RMSE, bias) of a model series against measurements.
    Compare {
        /// Model CSV: abscissa (t, x or z) then value, with a header.
        #[arg(long)]
        model: PathBuf,
        /// Measured CSV, same layout; the model is interpolated at its abscissae.
        #[arg(long)]
        measured: PathBuf,
        /// Value column name (default: the second column).
        #[arg(long)]
        column: Option<String>,
        /// Denominator mean: measured (Willmott 1981) or pooled.
        #[arg(long, value_enum, default_value_t = crate::cli_analysis::VariantArg::Measured)]
        variant: crate::cli_analysis::VariantArg,
    },
}

/// Run the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    if !(cli.progress_every.is_finite() && cli.progress_every > 0.0) {
        return Err(CliError::Input(anyhow::anyhow!(
            "--progress-every = {}: allowed a positive number of seconds",
            cli.progress_every
        ))
        .into());
    }
    let mode = ProgressMode {
        quiet: cli.quiet,
        every: cli.progress_every,
    };
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("setting up the thread pool")?;
    }
    match cli.command {
        Command::Run {
            scene,
            out,
            sets,
            checkpoint_every,
            resume,
            end,
            force,
        } => {
            if let Some(c) = checkpoint_every {
                if !(c.is_finite() && c > 0.0) {
                    return Err(CliError::Input(anyhow::anyhow!(
                        "--checkpoint-every = {c}: allowed a positive number of simulated seconds"
                    ))
                    .into());
                }
            }
            let (start, out) = match resume {
                Some(dir) => (
                    end.map_or(sphflume::job::Start::Resume, sphflume::job::Start::ResumeTo),
                    dir,
                ),
                None => (
                    sphflume::job::Start::Fresh(Box::new(load(scene.as_deref(), &sets)?)),
                    out,
                ),
            };
            run_scene(start, &out, checkpoint_every, force, mode)
        }
        Command::Check { scene, sets } => {
            let r = load(scene.as_deref(), &sets)?;
            print!("{}", r.to_toml());
            let e = sphflume::job::memory::MemoryEstimate::of(&r);
            println!("# {}", e.describe());
            if let Some(avail) = sphflume::job::memory::machine_memory() {
                println!("# this machine: {}", sphflume::job::memory::human(avail));
            }
            Ok(())
        }
        Command::Analyze { file, input, out } => {
            let mut tick = Ticker::new(mode, "analyze");
            let summary = sphflume::analysis::driver::analyze_file_with(
                &file,
                input.as_deref(),
                out.as_deref(),
                &mut |k, n| tick.update(k as f64 / n.max(1) as f64, || format!("frame {k} of {n}")),
            )
            .map_err(|e| {
                if e.is_input() {
                    anyhow::Error::new(CliError::Input(anyhow::Error::new(e)))
                } else {
                    anyhow::Error::new(e)
                }
            })?;
            tick.finish();
            if !mode.quiet {
                println!("{}", serde_json::to_string_pretty(&summary)?);
            }
            Ok(())
        }
        Command::Interpolate(args) => crate::cli_analysis::interpolate(args),
        Command::Plot { dir } => {
            #[cfg(feature = "netcdf")]
            {
                if !dir.is_dir() {
                    return Err(CliError::Input(anyhow::anyhow!(
                        "{}: no such directory (allowed: a run directory or its analysis/)",
                        dir.display()
                    ))
                    .into());
                }
                let drawn =
                    sphflume::analysis::plots::redraw(&dir).map_err(|e| anyhow::anyhow!(e))?;
                if drawn.is_empty() {
                    return Err(CliError::Input(anyhow::anyhow!(
                        "{}: no NetCDF file with a figure's data (mean_*.nc, breaking.nc, wave_gauges.nc, profile_*.nc)",
                        dir.display()
                    ))
                    .into());
                }
                for s in drawn {
                    println!("{}.png", s.display());
                }
                Ok(())
            }
            #[cfg(not(feature = "netcdf"))]
            {
                let _ = dir;
                bail!("plot needs the netcdf feature")
            }
        }
        Command::Report { dir, compare } => {
            #[cfg(feature = "netcdf")]
            {
                let p = sphflume::analysis::flume_report::write(&dir, &compare)
                    .map_err(|e| CliError::Input(anyhow::anyhow!(e)))?;
                println!("{}", p.display());
                Ok(())
            }
            #[cfg(not(feature = "netcdf"))]
            {
                let _ = (dir, compare);
                bail!("the report needs the netcdf feature")
            }
        }
        Command::Compare {
            model,
            measured,
            column,
            variant,
        } => crate::cli_analysis::compare(&model, &measured, column.as_deref(), variant),
        Command::Verify {
            tier,
            case,
            report,
            sets,
        } => {
            let names = verify::case_names();
            if let Some(c) = &case {
                if !names.contains(&c.as_str()) {
                    return Err(CliError::Input(anyhow::anyhow!(
                        "--case {c}: unknown case (allowed: {})",
                        names.join(", ")
                    ))
                    .into());
                }
            }
            // Check the overrides against every scene the chosen cases run: a bad --set is
            // bad input, found before hours of runs.
            for def in verify::CASES
                .iter()
                .filter(|d| case.as_deref().is_none_or(|c| c == d.name))
            {
                for (name, text) in def.scenes {
                    scene::from_str(name, text, &sets)
                        .map_err(|e| CliError::Input(anyhow::Error::new(e)))?;
                }
            }
            // Runs of the chosen cases at this tier: progress by runs started.
            let total: usize = verify::CASES
                .iter()
                .filter(|d| case.as_deref().is_none_or(|c| c == d.name))
                .map(|d| {
                    verify::spec::CaseSpec::parse(d.name, d.spec)
                        .resolutions(tier)
                        .len()
                })
                .sum();
            let mut tick = Ticker::new(mode, "verify");
            let mut begun = 0usize;
            let suite = verify::run_suite(tier, case.as_deref(), &sets, false, &mut |name| {
                tick.milestone(begun as f64 / total.max(1) as f64, || name.to_string());
                begun += 1;
            });
            tick.finish();
            verify::write_report(&report, tier, &suite)
                .with_context(|| format!("writing report to {}", report.display()))?;
            for r in &suite.results {
                for m in r.metrics.iter().filter(|m| !mode.quiet || !m.pass) {
                    println!(
                        "{:<5} {:<18} {:<22} {:<6} {:<58} {:>11.4e} {}",
                        match m.verdict() {
                            "FAIL (known)" => "KNOWN",
                            v => v,
                        },
                        r.case,
                        r.resolution,
                        m.id,
                        m.name,
                        m.value,
                        m.allowed()
                    );
                }
                if let Some(n) = r.note.as_ref().filter(|_| !mode.quiet) {
                    println!("      {:<18} {:<22} {n}", r.case, r.resolution);
                }
                if let Some(e) = &r.error {
                    println!("FAIL  {:<18} {:<22} run stopped: {e}", r.case, r.resolution);
                }
                if !mode.quiet {
                    println!(
                        "      {:<18} {:<22} {} particles, {} steps, {:.1} s",
                        r.case, r.resolution, r.particles, r.steps, r.wall_seconds
                    );
                }
            }
            for (c, m) in suite.trends.iter().filter(|(_, m)| !mode.quiet || !m.pass) {
                println!(
                    "{:<5} {:<18} {:<22} {:<6} {:<58} {:>11.4e} < 1",
                    if m.pass { "pass" } else { "FAIL" },
                    c,
                    "trend",
                    m.id,
                    m.name,
                    m.value
                );
            }
            let known = suite.known_failures().len();
            if known > 0 {
                println!(
                    "{known} known failures of the shipped scheme (KNOWN above; each case \
                     file names the experiment that explains it)"
                );
            }
            if !mode.quiet {
                println!("report: {}", report.join("report.md").display());
            }
            if suite.pass() {
                Ok(())
            } else {
                bail!(
                    "verification failed (see {})",
                    report.join("report.md").display()
                )
            }
        }
    }
}

fn load(path: Option<&Path>, sets: &[String]) -> Result<scene::Resolved> {
    scene::load(path, sets).map_err(|e| CliError::Input(anyhow::Error::new(e)).into())
}

fn run_scene(
    start: sphflume::job::Start,
    out: &Path,
    checkpoint_every: Option<f64>,
    force: bool,
    mode: ProgressMode,
) -> Result<()> {
    use sphflume::job::{self, JobError};
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    // First SIGINT/SIGTERM: finish the step, checkpoint, close files. A second one: exit now
    // (files under their final names are still whole: they are renamed only when complete).
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&stop))
            .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&stop)))
            .context("installing the signal handlers")?;
    }
    let mut tick = Ticker::new(mode, "run");
    let started = std::time::Instant::now();
    let mut step0 = None;
    let opts = job::Options {
        out: out.to_path_buf(),
        checkpoint_every,
        stop: Some(&stop),
        force,
    };
    tracing::info!(out = %out.display(), "running");
    let result = job::run(start, &opts, &mut |s: &Simulation| {
        let s0 = *step0.get_or_insert(s.step.saturating_sub(1));
        if s.step.is_multiple_of(20) {
            let t_end = s.resolved.scene.time.end;
            let n = s.fluid.len();
            tick.update(s.t / t_end, || {
                let pps =
                    (s.step - s0) as f64 * n as f64 / started.elapsed().as_secs_f64().max(1e-9);
                format!(
                    "t = {:.4}/{t_end} s, Δt {:.2e} s, {n} particles, {:.2e} particle-steps/s",
                    s.t, s.dt, pps
                )
            });
        }
    });
    tick.finish();
    match result {
        Ok(job::Outcome { summary: sum, sim }) => {
            if !mode.quiet {
                eprintln!("{}", sim.counters.table());
            }
            if sum.interrupted {
                return Err(CliError::Interrupted {
                    t: sim.t,
                    step: sim.step,
                    dir: out.display().to_string(),
                }
                .into());
            }
            tracing::info!(
                particles = sum.n_fluid,
                steps = sum.steps,
                frames = sum.frames,
                checkpoints = sum.checkpoints,
                wall_s = format!("{:.2}", sum.wall_seconds),
                particle_steps_per_s = format!("{:.3e}", sum.particle_steps_per_second),
                fluid_force_evals_per_s =
                    format!("{:.3e}", sim.counters.force_evals as f64 / sum.wall_seconds),
                pair_visits_per_s =
                    format!("{:.3e}", sim.counters.pair_visits as f64 / sum.wall_seconds),
                pairs_per_list = sim.num_pairs(),
                ghosts = sim.ghosts.len(),
                "finished; outputs in {}",
                out.display()
            );
            Ok(())
        }
        Err(JobError::Input(m)) => Err(CliError::Input(anyhow::anyhow!(m)).into()),
        Err(JobError::Solver(e @ SolverError::Unphysical { .. })) => Err(anyhow::Error::new(e)
            .context(format!(
                "run stopped; outputs up to the last good frame are in {}",
                out.display()
            ))),
        Err(e) => Err(anyhow::Error::new(e)),
    }
}
