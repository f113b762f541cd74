//! The binary: exit codes, messages and the files a run leaves (smoke tests of every pipeline).
use std::process::Command;

fn sphflume() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sphflume"))
}

/// Run `scene` for one step with `sets`, check that `files` exist, return the directory.
fn one_step(scene: &str, sets: &[&str], files: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mut cmd = sphflume();
    cmd.args(["-q", "run", scene, "--out"])
        .arg(dir.path())
        .args(["--set", "time.max_steps=1"]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{scene}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in files {
        assert!(dir.path().join(f).exists(), "{scene}: {f} missing");
    }
    dir
}

#[test]
fn test_every_pipeline_runs_one_step_and_writes_its_outputs() {
    for scene in ["pipelines/dam_break.toml", "pipelines/still_water.toml"] {
        let dir = one_step(
            scene,
            &[],
            &[
                "resolved.toml",
                "particles.h5",
                "particles.pvd",
                "diagnostics.csv",
                "vtk/frame_000000.vtu",
            ],
        );
        let diag = std::fs::read_to_string(dir.path().join("diagnostics.csv")).unwrap();
        assert_eq!(
            diag.lines().count(),
            4,
            "comment, header, t = 0 and the last step"
        );
        assert!(!dir.path().join("particles.part.h5").exists());
    }
}

#[test]
fn test_flume_pipelines_run_one_step() {
    // The wave-flume scenes (no HDF5 snapshots, online analysis): set up, step, close.
    for scene in [
        "pipelines/plunging_breaker.toml",
        "pipelines/quickstart.toml",
    ] {
        one_step(
            scene,
            &["fluid.spacing=0.08"],
            &[
                "resolved.toml",
                "diagnostics.csv",
                "run.json",
                "analysis/wave_gauges.nc",
            ],
        );
    }
}

#[test]
fn test_bad_scene_exits_2_naming_file_field_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    let text = std::fs::read_to_string("pipelines/dam_break.toml")
        .unwrap()
        .replace("spacing = 0.05", "spacing = -0.05");
    std::fs::write(&path, text).unwrap();
    let out = sphflume().arg("check").arg(&path).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("fluid.spacing = -0.05") && err.contains("> 0"),
        "{err}"
    );
    let missing = sphflume()
        .args(["check", "no/such/scene.toml"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("no/such/scene.toml"));
    // A new end time belongs to a resumed run only.
    let end = sphflume().args(["run", "--end", "5"]).output().unwrap();
    assert_eq!(end.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&end.stderr).contains("--resume"));
}

/// The README's main job: `sphflume run` without a scene runs the embedded flume quick start.
#[test]
fn test_default_scene_is_the_flume_quickstart() {
    let out = sphflume().arg("check").output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(
        s.contains("name = \"quickstart\"") && s.contains("law = \"piston\""),
        "{s}"
    );
}

#[test]
fn test_guard_stop_exits_1_and_keeps_readable_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = sphflume()
        .args(["-q", "run", "pipelines/dam_break.toml", "--out"])
        .arg(dir.path())
        .args([
            "--set",
            "guard.max_mach=0.01",
            "--set",
            "fluid.expected_velocity=1.0",
            "--set",
            "output.interval=0.02",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("Mach number") && err.contains("last good frame"),
        "{err}"
    );
    assert!(dir.path().join("particles.h5").exists());
    sphflume::snapshot::Hdf5Reader::open(&dir.path().join("particles.h5")).unwrap();
}

#[test]
fn test_version_names_the_git_revision() {
    let out = sphflume().arg("--version").output().unwrap();
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.starts_with("sphflume 0.1.0 ("), "{s}");
    // The revision is the checkout's own (10 hex digits, "-dirty" when modified).
    let rev = s
        .trim()
        .trim_start_matches("sphflume 0.1.0 (")
        .trim_end_matches(')');
    let hex = rev.trim_end_matches("-dirty");
    assert!(
        rev == "unknown" || (hex.len() == 10 && hex.chars().all(|c| c.is_ascii_hexdigit())),
        "{s}"
    );
}

#[test]
fn test_check_prints_the_resolved_scene_and_runs_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = sphflume()
        .current_dir(dir.path())
        .arg("check")
        .arg(std::fs::canonicalize("pipelines/dam_break.toml").unwrap())
        .args(["--set", "fluid.spacing=0.1"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let resolved: toml::Table = toml::from_str(&String::from_utf8_lossy(&out.stdout)).unwrap();
    let d = &resolved["derived"];
    // a = 1 m, 2a high at Σ = 0.1 m: 10 × 20 particles; h = 1.5 Σ; m = ρ0 Σ².
    assert_eq!(d["n_fluid"].as_integer(), Some(200));
    assert!((d["h"].as_float().unwrap() - 0.15).abs() < 1e-12);
    assert!((d["particle_mass"].as_float().unwrap() - 10.0).abs() < 1e-9);
    assert_eq!(resolved["scene"]["fluid"]["spacing"].as_float(), Some(0.1));
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "check wrote files"
    );
}

/// `interpolate`, `compare` and `analyze` from the command line: outputs written, bad input
/// refused with exit code 2 and a message naming the argument and its allowed range.
#[test]
fn test_analysis_commands_and_their_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let csv = d.join("p.csv");
    let mut text = String::from("x,z,u,w\n");
    for j in 0..20 {
        for i in 0..20 {
            text += &format!(
                "{},{},{},0\n",
                0.05 * i as f64 + 0.025,
                0.05 * j as f64 + 0.025,
                0.05 * j as f64
            );
        }
    }
    std::fs::write(&csv, text).unwrap();
    let ok = sphflume()
        .args(["-q", "interpolate", "--input"])
        .arg(&csv)
        .args([
            "--grid",
            "0,1,0.05,0,1.2,0.05",
            "--spacing",
            "0.05",
            "--method",
            "first-order",
            "--timings",
            "--out",
        ])
        .arg(d.join("g.nc"))
        .arg("--vtk")
        .arg(d.join("g.vti"))
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let line = String::from_utf8_lossy(&ok.stdout);
    let j: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    assert_eq!(j["particles"], 400);
    assert!(j["query_s"].as_f64().unwrap() >= 0.0 && j["tree_build_s"].is_number());
    assert!(d.join("g.nc").exists() && d.join("g.vti").exists());
    // Every field the input allows, and only those: p, k, ε, ν_T are not in the CSV and the
    // surface maps are not interpolate's. U = z is linear and V = 0, so ω = ∂U/∂z − ∂V/∂x
    // = 1, which the first-order (MLS) interpolation reproduces exactly at an interior node.
    let vars = |f: &std::path::Path| -> Vec<String> {
        let nc = netcdf::open(f).unwrap();
        let mut v: Vec<String> = nc.variables().map(|v| v.name()).collect();
        v.sort();
        v
    };
    let fields = |f: &std::path::Path| -> Vec<String> {
        vars(f)
            .into_iter()
            .filter(|n| !["x", "z", "time", "time_actual"].contains(&n.as_str()))
            .filter(|n| !n.starts_with("run_") && !n.ends_with("_bnds") && !n.contains("crs"))
            .collect()
    };
    assert_eq!(
        fields(&d.join("g.nc")),
        ["coverage", "omega", "omega_kernel", "u", "w"],
        "{:?}",
        vars(&d.join("g.nc"))
    );
    let nc = netcdf::open(d.join("g.nc")).unwrap();
    // Node (x, z) = (0.5, 0.5): index 10 of x and of z on the 0.05 m grid.
    for name in ["omega", "omega_kernel"] {
        let v: Vec<f64> = nc.variable(name).unwrap().get_values(..).unwrap();
        let om = v[10 * 21 + 10];
        assert!((om - 1.0).abs() < 1e-9, "{name} = {om} at (0.5, 0.5)");
    }
    // --fields u,w: those and the coverage only; a field the input does not carry is refused
    // with the names it allows.
    let only = sphflume()
        .args(["-q", "interpolate", "--input"])
        .arg(&csv)
        .args(["--grid", "0,1,0.05,0,1.2,0.05", "--spacing", "0.05"])
        .args(["--fields", "u,w", "--deflate", "1", "--out"])
        .arg(d.join("uw.nc"))
        .output()
        .unwrap();
    assert!(
        only.status.success(),
        "{}",
        String::from_utf8_lossy(&only.stderr)
    );
    assert_eq!(fields(&d.join("uw.nc")), ["coverage", "u", "w"]);
    for (args, needle) in [
        (
            vec!["--grid", "0,1,0.05,0,1,0.05", "--fields", "u,p"],
            "'p' is not one this input gives; allowed u, w, omega, omega_kernel",
        ),
        (
            vec!["--grid", "0,1,0.05,0,1,0.05", "--deflate", "12"],
            "12 is not in 0..=9",
        ),
        (vec!["--grid", "0,1,0.05"], "expected six numbers"),
        (vec!["--grid", "1,0,0.05,0,1,0.05"], "x1 > x0"),
        (
            vec!["--grid", "0,1,0.05,0,1,0.05", "--method", "cubic"],
            "possible values: shepard, first-order",
        ),
        (
            vec!["--grid", "0,1,0.05,0,1,0.05", "--hdx", "0.5"],
            "[1.0, 4.0]",
        ),
    ] {
        let out = sphflume()
            .args(["-q", "interpolate", "--input"])
            .arg(&csv)
            .args(["--spacing", "0.05", "--out"])
            .arg(d.join("bad.nc"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!d.join("bad.nc").exists());
    }
    // Without --spacing a CSV without mass/rho cannot give volumes: the message says so.
    let out = sphflume()
        .args([
            "-q",
            "interpolate",
            "--grid",
            "0,1,0.05,0,1,0.05",
            "--input",
        ])
        .arg(&csv)
        .arg("--out")
        .arg(d.join("bad.nc"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--spacing"));

    // compare: a model series against measurements on other abscissae.
    std::fs::write(d.join("m.csv"), "t,u\n0,0\n1,1\n2,2\n").unwrap();
    std::fs::write(d.join("o.csv"), "t,u\n0.5,0.5\n1.5,1.6\n").unwrap();
    let out = sphflume()
        .args(["-q", "compare", "--model"])
        .arg(d.join("m.csv"))
        .arg("--measured")
        .arg(d.join("o.csv"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).unwrap();
    // P = [0.5, 1.5], O = [0.5, 1.6], Ō = 1.05: num = 0.01, den = (0.55+0.55)² + (0.45+0.55)² = 2.21.
    assert!(
        (j["willmott"].as_f64().unwrap() - (1.0 - 0.01 / 2.21)).abs() < 1e-12,
        "{j}"
    );
    std::fs::write(d.join("bad.csv"), "t,u\n0,x\n").unwrap();
    let out = sphflume()
        .args(["-q", "compare", "--model"])
        .arg(d.join("bad.csv"))
        .arg("--measured")
        .arg(d.join("o.csv"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 2, column 'u'"));

    // analyze: an out-of-range analysis file is refused before anything is written.
    let a = d.join("a.toml");
    std::fs::write(&a, "[input]\npath = \"p.csv\"\nspacing = 0.05\n[analysis]\ncoverage_min = 2.0\n[[analysis.grids]]\nname = \"g\"\nx = [0.0, 1.0]\nz = [1.0, 0.0]\n").unwrap();
    let out = sphflume().args(["-q", "analyze"]).arg(&a).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("analysis.coverage_min = 2: allowed (0, 1)")
            && err.contains("analysis.grids[0].z"),
        "{err}"
    );
    // A grid that misses the particles is bad input too.
    std::fs::write(&a, "[input]\npath = \"p.csv\"\nspacing = 0.05\n[analysis]\n[[analysis.grids]]\nname = \"far\"\nx = [5.0, 6.0]\nz = [0.0, 1.0]\n").unwrap();
    let out = sphflume().args(["-q", "analyze"]).arg(&a).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("'far'") && err.contains("holds no particle"),
        "{err}"
    );
    // A good one writes its outputs.
    std::fs::write(&a, "out = \"an\"\n[input]\npath = \"p.csv\"\nspacing = 0.05\n[analysis]\nmethod = \"first-order\"\n[[analysis.grids]]\nname = \"g\"\nx = [0.0, 1.0]\nz = [0.0, 1.2]\n").unwrap();
    let out = sphflume().args(["-q", "analyze"]).arg(&a).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(d.join("an/grid_g.nc").exists() && d.join("an/summary.json").exists());
}

/// A scratch git repository holding the release script and a Cargo.toml of `version`.
fn release_repo(version: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let git = |args: &[&str]| {
        let s = Command::new("git")
            .args(args)
            .current_dir(dir.path())
            .env("GIT_AUTHOR_NAME", "t")
            .env("GIT_AUTHOR_EMAIL", "t@t")
            .env("GIT_COMMITTER_NAME", "t")
            .env("GIT_COMMITTER_EMAIL", "t@t")
            .output()
            .unwrap();
        assert!(
            s.status.success(),
            "git {args:?}: {}",
            String::from_utf8_lossy(&s.stderr)
        );
    };
    git(&["init", "-q"]);
    std::fs::create_dir_all(dir.path().join("scripts")).unwrap();
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/release.sh"),
        dir.path().join("scripts/release.sh"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("Cargo.toml"),
        format!("[package]\nname = \"x\"\nversion = \"{version}\"\n"),
    )
    .unwrap();
    git(&["add", "."]);
    git(&["commit", "-q", "-m", "init"]);
    dir
}

fn release(dir: &std::path::Path, version: &str, verify_passes: bool) -> std::process::Output {
    // A stand-in for the binary: `verify` writes a report and passes or fails.
    let fake = dir.join("fake-sphflume");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\nwhile [ $# -gt 0 ]; do [ \"$1\" = --report ] && d=$2; shift; done\nmkdir -p \"$d\" && echo report > \"$d/report.md\"\nexit {}\n",
            if verify_passes { 0 } else { 1 }
        ),
    )
    .unwrap();
    Command::new("chmod").arg("+x").arg(&fake).status().unwrap();
    Command::new("bash")
        .arg("scripts/release.sh")
        .arg(version)
        .current_dir(dir)
        .env("SPHFLUME", &fake)
        .env("GIT_AUTHOR_NAME", "t")
        .env("GIT_AUTHOR_EMAIL", "t@t")
        .env("GIT_COMMITTER_NAME", "t")
        .env("GIT_COMMITTER_EMAIL", "t@t")
        .output()
        .unwrap()
}

fn tags(dir: &std::path::Path) -> String {
    let o = Command::new("git")
        .args(["tag"])
        .current_dir(dir)
        .output()
        .unwrap();
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn test_release_refuses_to_tag_when_the_full_tier_fails() {
    let repo = release_repo("1.2.3");
    let out = release(repo.path(), "1.2.3", false);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("refusing to tag v1.2.3") && err.contains("full verification tier failed"),
        "{err}"
    );
    assert_eq!(tags(repo.path()), "", "no tag after a failed tier");
    // A version that is not Cargo.toml's is refused before anything runs.
    let out = release(repo.path(), "9.9.9", true);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("Cargo.toml says"));
}

#[test]
fn test_release_tags_and_commits_the_report_when_the_full_tier_passes() {
    let repo = release_repo("1.2.3");
    // The failed attempt left its report behind, untracked: the tree is still clean.
    let _ = release(repo.path(), "1.2.3", false);
    let out = release(repo.path(), "1.2.3", true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(tags(repo.path()).trim(), "v1.2.3");
    let files = Command::new("git")
        .args(["ls-files", "verification/reports/1.2.3"])
        .current_dir(repo.path())
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&files.stdout).contains("report.md"));
    // And a second release of the same version is refused.
    let out = release(repo.path(), "1.2.3", true);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("exists"));
}
