//! Multi-hour runs: a checkpoint is never lost to a mistyped command, a damaged or foreign
//! one is refused, one process per directory, progress a batch log can read, a full disk
//! ends cleanly and resumes, and a scene too large for the machine is refused up front.
//! Through the binary where the behaviour is the CLI's.
use super::restart::{
    assert_all_files_open, assert_same_outputs, run_stopped_at, wait_for, ANALYSIS, DAM, SETS,
};
use sphflume::job::{lock::LOCK, CHECKPOINT};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sphflume"))
}

/// The analysis dam break of the restart tests as a scene file in `dir`.
fn scene_file(dir: &Path) -> PathBuf {
    let p = dir.join("dam_analysis.toml");
    std::fs::write(&p, format!("{DAM}\n{ANALYSIS}")).unwrap();
    p
}

/// `sphflume run SCENE --out OUT` with the restart tests' settings and `extra` arguments.
fn run_cmd(scene: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.arg("run").arg(scene).arg("--out").arg(out);
    for s in SETS {
        c.args(["--set", s]);
    }
    c.args(extra);
    c
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Run `cmd`, require success and a line of its output holding every needle; its text.
fn succeeds_with_line(mut cmd: Command, needles: &[&str]) -> String {
    let o = cmd.output().unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.lines().any(|l| needles.iter().all(|n| l.contains(n))),
        "no line with {needles:?}: {t}"
    );
    t
}

/// Every file under `dir` with its bytes (to show a refusal changed nothing).
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    sphflume::verify::outputs::walk(dir)
        .into_iter()
        .map(|p| {
            let b = std::fs::read(&p).unwrap();
            (p, b)
        })
        .collect()
}

#[test]
fn test_run_into_an_interrupted_runs_directory_is_refused_and_force_keeps_the_checkpoint() {
    let base = tempfile::tempdir().unwrap();
    let scene = scene_file(base.path());
    let dir = base.path().join("run");
    let stopped = run_stopped_at(&dir, SETS, 6, None);
    assert!(stopped.summary.interrupted);
    let before = snapshot(&dir);
    let ck = std::fs::read(dir.join(CHECKPOINT)).unwrap();

    // `run` typed for `run --resume`: exit 2, both ways on named, nothing touched.
    let o = run_cmd(&scene, &dir, &[]).output().unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    for says in [CHECKPOINT, "--resume", "--force"] {
        assert!(t.contains(says), "the refusal does not say {says}: {t}");
    }
    assert_eq!(
        snapshot(&dir),
        before,
        "a refused run changed the directory"
    );

    // --force starts afresh and keeps the old checkpoint under a new name.
    let o = run_cmd(&scene, &dir, &["--force"]).output().unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("checkpoint.superseded-1.bin"), "{t}");
    assert_eq!(
        std::fs::read(dir.join("checkpoint.superseded-1.bin")).unwrap(),
        ck
    );
    assert!(!dir.join(CHECKPOINT).exists(), "the new run completed");

    // A finished run's outputs are replaced by a new run, and the log says so.
    let o = run_cmd(&scene, &dir, &[]).output().unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("are replaced"), "{t}");
    assert!(!dir.join(LOCK).exists(), "the lock is released at the end");
}

#[test]
fn test_damaged_foreign_and_old_checkpoints_are_refused_in_one_line_and_nothing_is_touched() {
    let base = tempfile::tempdir().unwrap();
    let dir = base.path().join("run");
    run_stopped_at(&dir, SETS, 6, None);
    let good = std::fs::read(dir.join(CHECKPOINT)).unwrap();
    // A checkpoint of the same dam break at another spacing: another scene.
    let other = base.path().join("other");
    let mut other_sets = SETS.to_vec();
    other_sets[0] = "fluid.spacing=0.2";
    run_stopped_at(&other, &other_sets, 3, None);
    let foreign = std::fs::read(other.join(CHECKPOINT)).unwrap();

    let mut flipped = good.clone();
    let k = flipped.len() / 2;
    flipped[k] ^= 0x10;
    let mut old_format = good.clone();
    old_format[..16].copy_from_slice(b"sphflume-ckpt-1\n");
    let cases: [(&str, Vec<u8>, &str); 4] = [
        ("a flipped bit", flipped, "CRC-32"),
        (
            "a torn write",
            good[..good.len() - 100].to_vec(),
            "torn write",
        ),
        ("format 1", old_format, "format"),
        ("another run's", foreign, "another scene"),
    ];
    for (what, bytes, says) in cases {
        std::fs::write(dir.join(CHECKPOINT), &bytes).unwrap();
        let before = snapshot(&dir);
        let o = bin().args(["run", "--resume"]).arg(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        let line = err
            .lines()
            .find(|l| l.starts_with("error:"))
            .unwrap_or_else(|| panic!("{what}: no error line: {err}"));
        assert!(line.contains(says), "{what}: {line}");
        assert!(line.contains(CHECKPOINT), "{what}: {line}");
        assert_eq!(snapshot(&dir), before, "{what}: the refusal touched files");
    }
    // The intact checkpoint still resumes.
    std::fs::write(dir.join(CHECKPOINT), &good).unwrap();
    let o = bin()
        .args(["-q", "run", "--resume"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn test_one_process_per_directory_and_a_stale_lock_is_taken_over() {
    let base = tempfile::tempdir().unwrap();
    let scene = scene_file(base.path());
    let dir = base.path().join("run");
    // Long enough to be caught running.
    let mut first = run_cmd(&scene, &dir, &["-q", "--set", "time.end=20"])
        .spawn()
        .unwrap();
    wait_for("the first run's lock", || {
        std::fs::read_to_string(dir.join(LOCK)).is_ok_and(|s| s.trim() == first.id().to_string())
    });
    let o = run_cmd(&scene, &dir, &["--set", "time.max_steps=1"])
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains(&format!("in use by sphflume process {}", first.id())),
        "{t}"
    );
    // Killed without a chance to clean up: its lock file stays, unlocked by the kernel.
    let pid = first.id();
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(dir.join(LOCK).exists());
    let o = run_cmd(&scene, &dir, &["--set", "time.max_steps=1"])
        .output()
        .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains(&format!("stale lock of process {pid}")),
        "no warning: {t}"
    );
    assert!(!dir.join(LOCK).exists());
}

#[test]
fn test_progress_lines_off_a_terminal_and_quiet_prints_only_errors() {
    let base = tempfile::tempdir().unwrap();
    let scene = scene_file(base.path());
    // stderr is a pipe here, as in a batch job: timed log lines, no bar.
    let o = run_cmd(
        &scene,
        &base.path().join("a"),
        &["--progress-every", "0.05", "--set", "output.hdf5=true"],
    )
    .output()
    .unwrap();
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let lines: Vec<&str> = t.lines().filter(|l| l.contains("run progress:")).collect();
    assert!(!lines.is_empty(), "no progress line: {t}");
    for l in &lines {
        for says in ["% done", "t = ", "particle-steps/s", "ETA"] {
            assert!(l.contains(says), "{l}");
        }
    }
    // -q: a successful run prints nothing at all.
    let o = run_cmd(&scene, &base.path().join("b"), &["-q"])
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(o.stderr.is_empty() && o.stdout.is_empty(), "{}", text(&o));
    // -q with an error: the error only.
    let o = run_cmd(
        &scene,
        &base.path().join("c"),
        &["-q", "--set", "fluid.spacing=-1"],
    )
    .output()
    .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.starts_with("error:"), "{err}");
    // analyze: frames.
    let afile = base.path().join("offline.toml");
    std::fs::write(
        &afile,
        format!("out = \"offline\"\n[input]\npath = \"a/particles.h5\"\n{ANALYSIS}"),
    )
    .unwrap();
    let mut c = bin();
    c.args(["--progress-every", "0.0001", "analyze"])
        .arg(&afile);
    succeeds_with_line(c, &["analyze progress:", "frame ", "ETA"]);
    // verify: runs counted; -q prints no table when everything passes.
    let mut c = bin();
    c.args(["verify", "--case", "kernel_convergence", "--report"])
        .arg(base.path().join("v"));
    let t = succeeds_with_line(c, &["verify progress:", "run 1 of", "ETA"]);
    assert!(t.contains("pass "), "{t}");
    let o = bin()
        .args(["-q", "verify", "--case", "kernel_convergence", "--report"])
        .arg(base.path().join("vq"))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", text(&o));
}

#[test]
fn test_a_scene_beyond_the_machines_memory_is_refused_with_the_estimate_and_the_setting() {
    let base = tempfile::tempdir().unwrap();
    let dir = base.path().join("run");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("keep.txt"), "x").unwrap();
    // 10,000 phase bins on the quick start's two grids: about 24 GB of accumulators and
    // 40 GB while a checkpoint is written.
    let o = bin()
        .args(["run", "--out"])
        .arg(&dir)
        .args(["--set", "analysis.average.phase_bins=10000"])
        .output()
        .unwrap();
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    for says in [
        "quickstart.toml",
        "would need about",
        "GB",
        "this machine has",
        "analysis.average.phase_bins",
    ] {
        assert!(t.contains(says), "{says}: {t}");
    }
    assert_eq!(
        snapshot(&dir).len(),
        1,
        "the refusal wrote into {}",
        dir.display()
    );
    // `check` prints the estimate of the shipped scene.
    let o = bin().arg("check").output().unwrap();
    let t = text(&o);
    assert!(t.contains("# estimated peak memory"), "{t}");
}

/// A tmpfs of `size` at `at` (root only: CI and this suite's machines run as root).
fn mount_tmpfs(at: &Path, size: &str, remount: bool) -> bool {
    let opts = if remount {
        format!("remount,size={size}")
    } else {
        format!("size={size}")
    };
    Command::new("mount")
        .args(["-t", "tmpfs", "-o", &opts, "tmpfs"])
        .arg(at)
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn test_a_full_disk_ends_cleanly_keeps_the_last_checkpoint_and_resumes_once_space_is_back() {
    let base = tempfile::tempdir().unwrap();
    let scene = scene_file(base.path());
    // A coarse analysis grid keeps the checkpoint small beside the particle and analysis
    // files, so that the disk fills in several writers' files, not always the checkpoint.
    let sets = [
        "--checkpoint-every",
        "0.05",
        "--set",
        "output.hdf5=true",
        "--set",
        r#"analysis.grids=[{ name = "tank", x = [0.0, 4.0], z = [0.0, 2.2], spacing = 0.4 }]"#,
    ];
    let reference = base.path().join("ref");
    let o = run_cmd(&scene, &reference, &sets).output().unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let total: u64 = sphflume::verify::outputs::walk(&reference)
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().len())
        .sum();
    // Each size (a part of what the whole run writes) fills the disk at another moment, in
    // another writer's file: NetCDF, HDF5, the checkpoint, the figures.
    let mut failed_in = Vec::new();
    for (k, part) in [0.2, 0.35, 0.5, 0.7, 0.8].into_iter().enumerate() {
        let mnt = base.path().join(format!("small_disk_{k}"));
        std::fs::create_dir_all(&mnt).unwrap();
        let size = format!("{}k", (part * total as f64) as u64 / 1024);
        if !mount_tmpfs(&mnt, &size, false) {
            let uid = Command::new("id").arg("-u").output().unwrap().stdout;
            if String::from_utf8_lossy(&uid).trim() != "0" {
                eprintln!("skipped: mounting a size-limited tmpfs needs root");
                return;
            }
            panic!("could not mount a tmpfs at {}", mnt.display());
        }
        let _guard = Unmount(mnt.clone());
        let dir = mnt.join("run");
        let o = run_cmd(&scene, &dir, &sets).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(
            o.status.code(),
            Some(1),
            "{size}: the full disk went unnoticed: {err}"
        );
        let line = err.lines().find(|l| l.starts_with("error:")).unwrap();
        println!("{size}: {line}");
        let file = line
            .split_whitespace()
            .find(|w| w.contains(dir.to_str().unwrap()))
            .unwrap_or_else(|| panic!("no file named: {line}"));
        failed_in.push(file.trim_end_matches(':').to_string());
        assert!(line.contains("No space left on device"), "{line}");
        // Every file under its final name is whole, the checkpoint included.
        assert_all_files_open(&dir, true);
        assert!(mount_tmpfs(&mnt, &format!("{}k", 4 * total / 1024), true));
        let o = if dir.join(CHECKPOINT).exists() {
            assert!(line.contains("last good checkpoint"), "{line}");
            assert!(line.contains("--resume"), "{line}");
            // Space is back: the run resumes and ends as the one that never stopped.
            bin().args(["-q", "run", "--resume"]).arg(&dir).output()
        } else {
            // Full before the first checkpoint: said, and the run is simply run again.
            assert!(line.contains("no checkpoint to resume from"), "{line}");
            run_cmd(&scene, &dir, &["-q"]).args(sets).output()
        }
        .unwrap();
        assert!(o.status.success(), "{}", text(&o));
        assert_same_outputs(&reference, &dir);
    }
    failed_in.sort();
    failed_in.dedup();
    assert!(
        failed_in.len() >= 4,
        "the disk filled in too few writers: {failed_in:?}"
    );
}

struct Unmount(PathBuf);
impl Drop for Unmount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}
