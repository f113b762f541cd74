//! SK-1, the soak: the quick-start flume at Σ = 0.08 m (paddle, δ-SPH, k-ε with the wall
//! function, the online analysis, HDF5 and VTK frames) run once straight through and once
//! killed with SIGKILL at five random moments, each after a new checkpoint, and resumed with
//! `run --resume` each time. The two directories must hold the same files, bit for bit
//! ([`super::outputs::differences`]). It runs the `sphflume` binary, since only another
//! process can be killed without warning.
use super::{case_file, CaseDef, CaseRun, Ctx};
use crate::real::Real;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

/// The case: resolution = the number of kills.
pub const CASE: CaseDef = CaseDef {
    name: "soak",
    spec: case_file!("soak", "case.toml"),
    scenes: &[("pipelines/quickstart.toml", crate::scene::DEFAULT_SCENE)],
    run,
};

/// The quick start shortened and coarsened so that one run takes seconds, with every
/// output on (HDF5 too) and the averaging window inside the run.
const SETS: &[&str] = &[
    "fluid.spacing=0.08",
    "time.end=10",
    "output.interval=0.5",
    "output.hdf5=true",
    "analysis.average.start=4",
    "analysis.average.periods=3",
    "analysis.surface.detect_after=4",
];

/// Simulated seconds between checkpoints.
const CHECKPOINT_EVERY: &str = "0.5";

fn run(kills: Real, ctx: &Ctx) -> CaseRun {
    let mut out = CaseRun::new(kills, format!("{kills} kills"));
    let started = Instant::now();
    match soak(kills as usize, ctx) {
        Ok((differing, survived, steps)) => {
            out.push(
                "SK-1 output files differing from the uninterrupted run",
                differing.len() as Real,
                "files",
            );
            out.push("SK-1 SIGKILLs survived", survived as Real, "kills");
            let mut note = format!("killed at steps {steps:?}");
            if !differing.is_empty() {
                note.push_str(&format!("; differing: {}", differing.join("; ")));
            }
            out.note = Some(note);
        }
        Err(e) => out.error = Some(e),
    }
    out.wall_seconds = started.elapsed().as_secs_f64();
    out
}

/// The `sphflume` binary: this process, or (under `cargo test`) the one cargo builds beside
/// the test executables.
fn binary() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    if exe.file_stem().is_some_and(|s| s == "sphflume") {
        return Ok(exe);
    }
    let beside = exe
        .parent()
        .and_then(Path::parent)
        .map(|d| d.join("sphflume"))
        .filter(|p| p.exists());
    beside.ok_or_else(|| {
        format!(
            "the soak case runs the sphflume binary: none found beside {}",
            exe.display()
        )
    })
}

/// (files that differ, kills survived, the step each kill hit).
fn soak(kills: usize, ctx: &Ctx) -> Result<(Vec<String>, usize, Vec<u64>), String> {
    let bin = binary()?;
    let base = std::env::temp_dir().join(format!("sphflume-soak-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).map_err(|e| format!("{}: {e}", base.display()))?;
    let result = soak_in(&bin, &base, kills, ctx);
    let _ = std::fs::remove_dir_all(&base);
    result
}

fn soak_in(
    bin: &Path,
    base: &Path,
    kills: usize,
    ctx: &Ctx,
) -> Result<(Vec<String>, usize, Vec<u64>), String> {
    let scene = base.join("soak.toml");
    // The quick start merged with the scene it extends: a file that stands alone.
    let quick = crate::scene::from_str(
        crate::scene::DEFAULT_SCENE_NAME,
        crate::scene::DEFAULT_SCENE,
        &[],
    )
    .map_err(|e| e.to_string())?;
    let text = toml::to_string(&quick.scene).map_err(|e| e.to_string())?;
    std::fs::write(&scene, text).map_err(|e| e.to_string())?;
    let fresh = |out: &Path| {
        let mut c = Command::new(bin);
        c.args(["-q", "run"]).arg(&scene).arg("--out").arg(out);
        c.args(["--checkpoint-every", CHECKPOINT_EVERY]);
        for s in SETS
            .iter()
            .copied()
            .chain(ctx.sets.iter().map(String::as_str))
        {
            c.args(["--set", s]);
        }
        if ctx.smoke {
            c.args(["--set", "time.max_steps=1"]);
        }
        c
    };
    let resume = |out: &Path| {
        let mut c = Command::new(bin);
        c.args(["-q", "run", "--resume"]).arg(out);
        c.args(["--checkpoint-every", CHECKPOINT_EVERY]);
        c
    };
    let reference = base.join("straight");
    finish(fresh(&reference))?;
    let dir = base.join("killed");
    let kills = if ctx.smoke { 0 } else { kills };
    let mut rng = seed();
    let mut steps = Vec::new();
    for k in 0..kills {
        let cmd = if k == 0 { fresh(&dir) } else { resume(&dir) };
        let ck = dir.join(crate::job::CHECKPOINT);
        let before = modified(&ck);
        let mut child = spawn(cmd)?;
        // A new checkpoint first, so that every segment moves the run on; then a random
        // further 0–1.5 s of wall time, so the kill falls at an arbitrary step.
        wait(&mut child, || {
            modified(&ck) != before && modified(&ck).is_some()
        })?;
        std::thread::sleep(Duration::from_secs_f64(1.5 * next(&mut rng)));
        if child.try_wait().map_err(|e| e.to_string())?.is_some() {
            return Err(format!(
                "the run ended before kill {} (make the run longer)",
                k + 1
            ));
        }
        steps.push(last_step(&dir));
        child.kill().map_err(|e| e.to_string())?;
        let _ = child.wait();
    }
    let last = if kills == 0 {
        fresh(&dir)
    } else {
        resume(&dir)
    };
    finish(last)?;
    Ok((
        super::outputs::differences(&reference, &dir),
        steps.len(),
        steps,
    ))
}

fn spawn(mut cmd: Command) -> Result<Child, String> {
    cmd.stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| e.to_string())
}

fn finish(mut cmd: Command) -> Result<(), String> {
    let out = cmd.output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(format!(
            "{:?} failed: {}",
            cmd,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(())
}

/// Poll `cond` while `child` runs (ten minutes at most).
fn wait(child: &mut Child, mut cond: impl FnMut() -> bool) -> Result<(), String> {
    let t0 = Instant::now();
    while !cond() {
        if let Some(st) = child.try_wait().map_err(|e| e.to_string())? {
            return Err(format!("the run ended ({st}) before writing a checkpoint"));
        }
        if t0.elapsed() > Duration::from_secs(600) {
            return Err("no checkpoint within 10 minutes".into());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(())
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// The step of the last diagnostics row written so far (where the kill fell, to within a
/// frame).
fn last_step(dir: &Path) -> u64 {
    let text = std::fs::read_to_string(dir.join("diagnostics.part.csv")).unwrap_or_default();
    text.lines()
        .rev()
        .find_map(|l| l.split(',').nth(2).and_then(|s| s.trim().parse().ok()))
        .unwrap_or(0)
}

/// A xorshift generator seeded from the clock: each soak kills at other steps.
fn seed() -> u64 {
    let t = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(1, |d| d.as_nanos() as u64);
    t | 1
}

fn next(s: &mut u64) -> Real {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    (*s >> 11) as Real / (1u64 << 53) as Real
}
