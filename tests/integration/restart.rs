//! Checkpoint and restart: a run stopped and resumed gives the same bits as one never stopped,
//! particles, diagnostics, VTK frames and the online analysis' series and averages alike.
//! The reference is the uninterrupted run itself: equality is bitwise, no tolerance.
use super::common::scene;
use sphflume::job::{self, Options, Start, CHECKPOINT};
use sphflume::solver::Simulation;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

pub const DAM: &str = include_str!("../../pipelines/dam_break.toml");

/// Analysis online: a grid with time and phase means, a gauge, a profile, the surface
/// tracker and elevation gauges: every accumulator a checkpoint has to carry.
pub const ANALYSIS: &str = r#"
[analysis]
interval = 0.02
method = "first-order"
figures = true
[analysis.average]
period = 0.1
start = 0.05
periods = 2
phase_bins = 4
[analysis.surface]
depth = 0.05
detect_after = 0.0
[[analysis.grids]]
name = "tank"
x = [0.0, 4.0]
z = [0.0, 2.2]
spacing = 0.1
[[analysis.gauges]]
name = "far_wall"
x = 3.9
z = 0.1
[[analysis.profiles]]
name = "column"
x = 0.5
z_range = [0.05, 2.0]
dz = 0.05
[analysis.wave_gauges]
x = [0.5, 2.0]
z_range = [0.0, 2.2]
"#;

pub const SETS: &[&str] = &[
    "fluid.spacing=0.1",
    "fluid.sound_speed=70",
    "time.end=0.3",
    "time.reorder_every=7",
    "output.interval=0.02",
];

pub fn run_to_end(dir: &Path, sets: &[&str]) -> job::Outcome {
    let text = format!("{DAM}\n{ANALYSIS}");
    let r = scene(&text, sets);
    let opts = Options {
        out: dir.to_path_buf(),
        checkpoint_every: None,
        stop: None,
        force: false,
    };
    job::run(Start::Fresh(Box::new(r)), &opts, &mut |_| {}).unwrap()
}

/// A fresh run of the analysis dam break in `dir`, stopped after step `stop_at` (it writes
/// its checkpoint then, and every `checkpoint_every` simulated seconds before).
pub fn run_stopped_at(
    dir: &Path,
    sets: &[&str],
    stop_at: u64,
    checkpoint_every: Option<f64>,
) -> job::Outcome {
    let stop = AtomicBool::new(false);
    let text = format!("{DAM}\n{ANALYSIS}");
    let opts = Options {
        out: dir.to_path_buf(),
        checkpoint_every,
        stop: Some(&stop),
        force: false,
    };
    job::run(
        Start::Fresh(Box::new(scene(&text, sets))),
        &opts,
        &mut |s: &Simulation| {
            if s.step == stop_at {
                stop.store(true, Ordering::SeqCst);
            }
        },
    )
    .unwrap()
}

/// Every file of `a` has a twin in `b` with the same content, bit for bit
/// ([`sphflume::verify::outputs::differences`]).
pub fn assert_same_outputs(a: &Path, b: &Path) {
    let d = sphflume::verify::outputs::differences(a, b);
    assert!(d.is_empty(), "the two runs differ:\n{}", d.join("\n"));
    let n = walk(a).len();
    assert!(n > 10, "only {n} files compared");
}

use sphflume::verify::outputs::walk;

#[test]
fn test_stopped_and_resumed_run_is_bitwise_identical() {
    let base = tempfile::tempdir().unwrap();
    let (a, b) = (base.path().join("a"), base.path().join("b"));
    let full = run_to_end(&a, SETS);
    assert!(!full.summary.interrupted);
    assert!(
        !a.join(CHECKPOINT).exists(),
        "a complete run leaves no checkpoint"
    );

    // Stop between frames and off the reorder cycle, mid-way through the averaging window.
    let stop_at = full.summary.steps / 2 + 3;
    let first = run_stopped_at(&b, SETS, stop_at, Some(0.07));
    assert!(first.summary.interrupted);
    assert_eq!(first.sim.step, stop_at);
    assert!(
        first.summary.checkpoints >= 2,
        "periodic and final checkpoints"
    );
    assert!(b.join(CHECKPOINT).exists());
    // Interrupted: the series are closed under their final names, no temporary file is left,
    // and the end-of-run products (means) are not written yet.
    assert!(b.join("particles.h5").exists());
    assert!(b.join("analysis/grid_tank.nc").exists());
    assert!(!b.join("analysis/mean_tank.nc").exists());
    assert!(walk(&b)
        .iter()
        .all(|p| !p.to_string_lossy().contains(".part")));

    let opts = Options {
        out: b.clone(),
        checkpoint_every: None,
        stop: None,
        force: false,
    };
    let second = job::run(Start::Resume, &opts, &mut |_| {}).unwrap();
    assert!(!second.summary.interrupted);
    assert_eq!(
        first.summary.steps + second.summary.steps,
        full.summary.steps
    );
    assert!(!b.join(CHECKPOINT).exists());
    assert_eq!(second.sim.fluid, full.sim.fluid, "final particles");
    assert!(a.join("analysis/mean_tank.nc").exists());
    assert!(a.join("analysis/phase_tank.nc").exists());
    assert_same_outputs(&a, &b);
    // run.json of the resumed run counts both segments: its wall time is the first one's up
    // to the checkpoint plus the second's (not the second's alone), and its rate uses all steps.
    let stats: sphflume::analysis::flume_report::RunStats =
        serde_json::from_str(&std::fs::read_to_string(b.join("run.json")).unwrap()).unwrap();
    assert_eq!(stats.segments, 2);
    assert!(
        stats.wall_seconds > second.summary.wall_seconds
            && stats.wall_seconds <= first.summary.wall_seconds + second.summary.wall_seconds + 0.5,
        "{stats:?}: segments {} s and {} s",
        first.summary.wall_seconds,
        second.summary.wall_seconds
    );
    let rate = stats.steps as f64 * stats.particles as f64 / stats.wall_seconds;
    assert!((stats.particle_steps_per_second / rate - 1.0).abs() < 1e-9);
    assert_eq!(stats.steps, full.summary.steps);
}

/// Run the analysis dam break with `extra` overrides to the end in `a`, and stopped at a
/// third of its steps then resumed in `b`; both must hold the same bits.
fn assert_restart_is_exact(extra: &[&str]) -> job::Outcome {
    let sets: Vec<&str> = SETS.iter().copied().chain(extra.iter().copied()).collect();
    let base = tempfile::tempdir().unwrap();
    let (a, b) = (base.path().join("a"), base.path().join("b"));
    let full = run_to_end(&a, &sets);
    run_stopped_at(&b, &sets, full.summary.steps / 3, None);
    let opts = Options {
        out: b.clone(),
        checkpoint_every: None,
        stop: None,
        force: false,
    };
    let second = job::run(Start::Resume, &opts, &mut |_| {}).unwrap();
    assert_eq!(second.sim.fluid, full.sim.fluid);
    assert_same_outputs(&a, &b);
    full
}

#[test]
fn test_leapfrog_rates_survive_a_restart() {
    // The leapfrog reuses the last step's half-drift rates: they are part of the state.
    assert_restart_is_exact(&["time.integrator=leapfrog", "time.end=0.1"]);
}

#[test]
fn test_turbulence_fields_survive_a_restart() {
    // k and ε are state: a restart of a dam break with k-ε on must continue them exactly.
    let full = assert_restart_is_exact(&[
        "physics.turbulence={ model = \"k-epsilon\", k0 = 1e-4, eps0 = 1e-4 }",
        "time.end=0.1",
    ]);
    assert!(full.sim.fluid.turb.is_some());
}

#[test]
fn test_wall_function_and_length_bound_survive_a_restart() {
    // The flume's closure: the bound, the limiter and a log-law wall. u_τ is recomputed every
    // step from the state, so a restart must continue bitwise with nothing more stored.
    let full = assert_restart_is_exact(&[
        "physics.turbulence={ model = \"k-epsilon\", k0 = 1e-4, eps0 = 1e-4, length_bound = {}, limiter = {} }",
        "walls.0.condition=\"free-slip\"",
        "walls.0.friction={}",
        "time.end=0.1",
    ]);
    assert!(
        full.sim.ws.u_tau.iter().any(|&t| t > 0.0),
        "the first row along the tank's bed felt the wall function"
    );
}

#[test]
fn test_resume_to_an_earlier_end_gives_the_shorter_run() {
    // `run --resume DIR --end T`: a run stopped on its way to 0.3 s and resumed to end at
    // 0.15 s holds the bits of a run set to end at 0.15 s from the start, its time-average
    // window (0.05 s + 2 × 0.1 s) cut to the one whole period before the new end.
    let base = tempfile::tempdir().unwrap();
    let (a, b) = (base.path().join("a"), base.path().join("b"));
    let short: Vec<&str> = SETS
        .iter()
        .copied()
        .chain(["time.end=0.15", "analysis.average.periods=1"])
        .collect();
    let full = run_to_end(&a, &short);
    let first = run_stopped_at(&b, SETS, full.summary.steps / 2, None);
    assert!(first.summary.interrupted);
    let t_ck = first.sim.t;
    assert!(t_ck < 0.15, "stopped at {t_ck}");
    let opts = Options {
        out: b.clone(),
        checkpoint_every: None,
        stop: None,
        force: false,
    };
    // An end before the checkpoint, or one that would cut the average below the samples
    // already taken, is refused with the allowed range, and the checkpoint is kept.
    for (end, says) in [(0.5 * t_ck, "checkpoint's time"), (0.1, "--end ≥ 0.15")] {
        let Err(e) = job::run(Start::ResumeTo(end), &opts, &mut |_| {}) else {
            panic!("resumed to end at {end}")
        };
        assert!(matches!(e, job::JobError::Input(_)), "{e}");
        assert!(e.to_string().contains(says), "{e}");
        assert!(b.join(CHECKPOINT).exists());
    }
    let second = job::run(Start::ResumeTo(0.15), &opts, &mut |_| {}).unwrap();
    assert!(!second.summary.interrupted);
    assert_eq!(
        first.summary.steps + second.summary.steps,
        full.summary.steps
    );
    assert_eq!(second.sim.fluid, full.sim.fluid, "final particles");
    assert!(b.join("analysis/mean_tank.nc").exists());
    assert_same_outputs(&a, &b);
}

#[test]
fn test_resume_without_checkpoint_is_bad_input() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("keep.txt"), "x").unwrap();
    let opts = Options {
        out: d.path().to_path_buf(),
        checkpoint_every: None,
        stop: None,
        force: false,
    };
    let Err(e) = job::run(Start::Resume, &opts, &mut |_| {}) else {
        panic!("resumed without a checkpoint")
    };
    assert!(matches!(e, job::JobError::Input(_)), "{e}");
    assert!(e.to_string().contains(CHECKPOINT), "{e}");
    // A damaged checkpoint is named as such.
    std::fs::write(d.path().join(CHECKPOINT), b"sphflume-ckpt-4\n\x01\x02").unwrap();
    let Err(e) = job::run(Start::Resume, &opts, &mut |_| {}) else {
        panic!("resumed from garbage")
    };
    assert!(e.to_string().contains("damaged checkpoint"), "{e}");
    assert_eq!(std::fs::read(d.path().join("keep.txt")).unwrap(), b"x");
}

/// Every file under its final name in `dir` opens with its format's reader and holds whole
/// data (HDF5: every frame; NetCDF: every variable; VTK XML: parsed by vtkio); temporary
/// `.part` files are allowed only after a hard kill.
pub fn assert_all_files_open(dir: &Path, allow_part: bool) -> usize {
    let mut n = 0;
    for p in walk(dir) {
        let name = p.to_string_lossy().to_string();
        if name.contains(".part") {
            assert!(allow_part, "{name} left behind by a clean stop");
            continue;
        }
        // A killed process cannot remove its lock file (the kernel has released the lock).
        if name.ends_with(sphflume::job::lock::LOCK) {
            assert!(allow_part, "{name} left behind by a clean stop");
            continue;
        }
        let ext = p.extension().map(|e| e.to_string_lossy().to_string());
        match ext.as_deref() {
            Some("h5") => {
                let r = sphflume::snapshot::Hdf5Reader::open(&p).unwrap();
                for k in 0..r.len() {
                    r.read(k).unwrap_or_else(|e| panic!("{name}: {e}"));
                }
            }
            Some("nc") => {
                let f = netcdf::open(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
                for v in f.variables() {
                    if matches!(v.vartype(), netcdf::types::NcVariableType::String) {
                        (0..v.len()).for_each(|k| {
                            v.get_string([k])
                                .unwrap_or_else(|e| panic!("{name}: {}: {e}", v.name()));
                        });
                        continue;
                    }
                    v.get_values::<f64, _>(..)
                        .unwrap_or_else(|e| panic!("{name}: {}: {e}", v.name()));
                }
            }
            Some("vtu" | "vti" | "vtp") => {
                vtkio::Vtk::import(&p).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("pvd") => {
                let s = std::fs::read_to_string(&p).unwrap();
                assert!(s.trim_end().ends_with("</VTKFile>"), "{name} truncated");
            }
            Some("png") => {
                let b = std::fs::read(&p).unwrap();
                assert!(
                    b.starts_with(b"\x89PNG") && b.ends_with(b"IEND\xaeB`\x82"),
                    "{name} cut"
                );
            }
            Some("svg") => {
                let s = std::fs::read_to_string(&p).unwrap();
                assert!(s.trim_end().ends_with("</svg>"), "{name} cut");
            }
            Some("json") => {
                serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&p).unwrap())
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("toml") => {
                toml::from_str::<toml::Table>(&std::fs::read_to_string(&p).unwrap())
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("csv") => {
                let s = std::fs::read_to_string(&p).unwrap();
                let cols = s.lines().nth(1).unwrap().split(',').count();
                assert!(s.ends_with('\n'), "{name}: last row cut");
                assert!(
                    s.lines().skip(2).all(|l| l.split(',').count() == cols),
                    "{name}"
                );
            }
            Some("bin") => {
                sphflume::solver::Checkpoint::read(&p).unwrap_or_else(|e| panic!("{e}"));
            }
            Some("xdmf") => {
                let s = std::fs::read_to_string(&p).unwrap();
                assert!(s.trim_end().ends_with("</Xdmf>"), "{name} cut");
            }
            _ => panic!("unexpected file {name}"),
        }
        n += 1;
    }
    n
}

pub fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|s| s.lines().count().saturating_sub(2))
        .unwrap_or(0)
}

/// Poll until `cond` holds (the run makes progress) or fail after a minute.
pub fn wait_for(what: &str, mut cond: impl FnMut() -> bool) {
    let t0 = std::time::Instant::now();
    while !cond() {
        assert!(t0.elapsed().as_secs() < 60, "timed out waiting for {what}");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

/// Start `cmd`, wait until it has written `frames` diagnostics rows into `dir`, send it
/// `signal` and wait for it.
fn interrupt(
    mut cmd: std::process::Command,
    signal: &str,
    dir: &Path,
    frames: usize,
) -> std::process::Output {
    let child = cmd.stderr(std::process::Stdio::piped()).spawn().unwrap();
    wait_for("frames", || {
        rows(&dir.join("diagnostics.part.csv")) >= frames
    });
    let st = std::process::Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    child.wait_with_output().unwrap()
}

#[test]
fn test_signals_stop_cleanly_resume_bitwise_and_threads_agree() {
    use std::process::Command;
    let base = tempfile::tempdir().unwrap();
    let scene_path = base.path().join("dam_analysis.toml");
    std::fs::write(&scene_path, format!("{DAM}\n{ANALYSIS}")).unwrap();
    let bin = env!("CARGO_BIN_EXE_sphflume");
    // Long enough (a few seconds) to be caught mid-way.
    let sets = [
        "fluid.spacing=0.025",
        "fluid.sound_speed=120",
        "time.end=0.4",
        "output.interval=0.02",
    ];
    let cmd = |out: &Path| {
        let mut c = Command::new(bin);
        c.args(["-q", "run"]).arg(&scene_path).arg("--out").arg(out);
        for s in sets {
            c.args(["--set", s]);
        }
        c
    };
    let reference = base.path().join("ref");
    assert!(cmd(&reference).status().unwrap().success());
    // Resume `dir` to the end and compare it with the reference, bit for bit.
    let resume_and_compare = |dir: &Path| {
        let out = Command::new(bin)
            .args(["-q", "run", "--resume"])
            .arg(dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_same_outputs(&reference, dir);
    };
    // Determinism: one thread gives the same bits as two (particles, frames, analysis).
    let one = base.path().join("one");
    assert!(cmd(&one)
        .args(["--threads", "1"])
        .status()
        .unwrap()
        .success());
    assert_same_outputs(&reference, &one);

    // SIGINT: the step finishes, a checkpoint is written, every file is closed and renamed.
    let int = base.path().join("sigint");
    let out = interrupt(cmd(&int), "-INT", &int, 5);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("--resume"), "{err}");
    let files = assert_all_files_open(&int, false);
    assert!(files > 20, "{files} files");
    resume_and_compare(&int);

    // SIGTERM (what a batch scheduler sends) behaves as SIGINT.
    let term = base.path().join("sigterm");
    let out = interrupt(cmd(&term), "-TERM", &term, 8);
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_all_files_open(&term, false);
    resume_and_compare(&term);

    // SIGKILL after a periodic checkpoint and a few more frames: nothing under a final name
    // is truncated, and the resumed run drops the frames written after the checkpoint.
    let kill = base.path().join("sigkill");
    let mut child = cmd(&kill)
        .args(["--checkpoint-every", "0.1"])
        .spawn()
        .unwrap();
    wait_for("a checkpoint", || kill.join(CHECKPOINT).exists());
    let at = rows(&kill.join("diagnostics.part.csv"));
    wait_for("frames after it", || {
        rows(&kill.join("diagnostics.part.csv")) >= at + 2
    });
    child.kill().unwrap();
    assert!(!child.wait().unwrap().success());
    assert_all_files_open(&kill, true);
    resume_and_compare(&kill);
}

#[test]
fn test_flume_outputs_are_bitwise_identical_on_one_and_two_threads() {
    // The flume's own paths: the piston paddle's moving ghosts, δ-SPH, k-ε with the length
    // bound, the limiter and the log-law bed, one neighbour search per step, and the online
    // analysis (grids, time and phase means, the surface tracker, gauges, profiles, wave
    // gauges, the report), the quick start coarsened and shortened. Every output file of
    // the two runs is compared by its bits.
    use std::process::Command;
    let base = tempfile::tempdir().unwrap();
    let run = |threads: &str| {
        let out = base.path().join(format!("threads_{threads}"));
        let st = Command::new(env!("CARGO_BIN_EXE_sphflume"))
            .args(["-q", "--threads", threads, "run", "--out"])
            .arg(&out)
            .args([
                "--set",
                "fluid.spacing=0.08",
                "--set",
                "time.end=3",
                "--set",
                "output.interval=0.5",
                "--set",
                "output.hdf5=true",
                "--set",
                "analysis.average.start=1",
                "--set",
                "analysis.average.periods=1",
                "--set",
                "analysis.surface.detect_after=1",
            ])
            .status()
            .unwrap();
        assert!(st.success());
        out
    };
    let (one, two) = (run("1"), run("2"));
    assert!(
        one.join("report.md").exists(),
        "a flume run writes its report"
    );
    assert_same_outputs(&one, &two);
}
