//! The analysis pipeline end to end: online (inside the run) and offline (over stored
//! snapshots) give the same fields; readers of other codes' files; outputs that real
//! readers open.
use super::common::scene;
use sphflume::analysis::cloud::{self, ColumnMap, ReadError, VolumeRule};
use sphflume::analysis::driver::{analyze_file, OnlineAnalysis};
use sphflume::snapshot::Hdf5Writer;
use sphflume::solver::{self, Simulation};
use std::path::Path;

const DAM: &str = include_str!("../../pipelines/dam_break.toml");

/// The `[analysis]` table used on the coarse dam break: a grid over the tank, a gauge and a
/// profile, averages over 2 "periods" of 0.2 s with 4 phase bins, sampled with the output.
const ANALYSIS: &str = r#"
interval = 0.05
coverage_min = 0.1
vtk_series = true
[analysis.average]
period = 0.2
start = 0.1
periods = 2
phase_bins = 4
[analysis.surface]
detect_after = 0.0
[[analysis.grids]]
name = "tank"
x = [0.0, 4.0]
z = [0.0, 2.2]
spacing = 0.05
[[analysis.gauges]]
name = "g1"
x = 0.5
z = 0.3
[[analysis.profiles]]
name = "p1"
x = 1.0
z_range = [0.05, 0.6]
dz = 0.05
"#;

fn read_var(path: &Path, name: &str) -> Vec<f64> {
    let f = netcdf::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let v = f
        .variable(name)
        .unwrap_or_else(|| panic!("{}: no {name}", path.display()));
    v.get_values::<f64, _>(..).unwrap()
}

fn same(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

/// The same frames through the same Analyzer: bitwise equal means, phase means, gauges.
#[test]
fn online_and_offline_analysis_give_the_same_fields() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!("{DAM}\n[analysis]\n{ANALYSIS}");
    let r = scene(
        &text,
        &["fluid.spacing=0.1", "time.end=0.5", "output.interval=0.05"],
    );
    let spec = r.scene.analysis.clone().expect("analysis table");
    let online = dir.path().join("online");
    std::fs::create_dir_all(&online).unwrap();
    let mut sim = Simulation::new(&r);
    let mut h5 = Hdf5Writer::create(&online.join("particles.h5"), &r.to_toml()).unwrap();
    let mut an = OnlineAnalysis::new(&r, &spec, &online.join("analysis")).unwrap();
    solver::run(&mut sim, &mut [&mut h5, &mut an], &mut |_| {}).unwrap();
    let on_sum = an.summary.clone().expect("finished");
    let file = format!(
        "out = \"offline\"\n[input]\npath = \"online/particles.h5\"\n[analysis]\n{ANALYSIS}"
    );
    let afile = dir.path().join("analysis.toml");
    std::fs::write(&afile, file).unwrap();
    let off_sum = analyze_file(&afile, None, None).unwrap();
    assert_eq!(on_sum.frames, 11, "t = 0 … 0.5 every 0.05");
    assert_eq!(on_sum.frames, off_sum.frames);
    assert_eq!(on_sum.averaged_frames, 8, "[0.1, 0.5) holds 8 samples");
    assert_eq!(on_sum.averaged_frames, off_sum.averaged_frames);
    let on = online.join("analysis");
    let off = dir.path().join("offline");
    for (file, vars) in [
        (
            "mean_tank.nc",
            &[
                "u",
                "w",
                "p",
                "omega",
                "omega_mean",
                "coverage",
                "u_rms",
                "wet_fraction",
            ][..],
        ),
        ("phase_tank.nc", &["u", "w", "omega", "u_rms", "counts"][..]),
        ("gauges.nc", &["u", "w", "p", "coverage"][..]),
        ("profile_p1.nc", &["u", "w"][..]),
        ("grid_tank.nc", &["u", "omega_kernel", "us_map"][..]),
        ("surface.nc", &["x", "z", "us", "conv"][..]),
    ] {
        for v in vars {
            let (a, b) = (read_var(&on.join(file), v), read_var(&off.join(file), v));
            assert!(
                !a.is_empty() && a.iter().any(|x| x.is_finite()),
                "{file}:{v} empty or all NaN"
            );
            assert!(
                same(&a, &b),
                "{file}:{v} differs between online and offline"
            );
        }
    }
    // Dry nodes are NaN: the top rows of the tank grid are above the collapsing column.
    let u = read_var(&on.join("mean_tank.nc"), "u");
    assert!(u.iter().any(|x| x.is_nan()) && u.iter().any(|x| x.is_finite()));
    // The time axis is the unlimited dimension and holds every sample.
    assert_eq!(read_var(&on.join("grid_tank.nc"), "time").len(), 11);
    for f in [
        "mean_tank.vti",
        "phase_tank.pvd",
        "grid_tank.pvd",
        "surface.pvd",
        "summary.json",
    ] {
        assert!(on.join(f).exists(), "{f} missing");
    }
    assert!(!std::fs::read_dir(&on).unwrap().any(|e| e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .contains(".part")));
}

/// DualSPHysics' PartVTK CSV (`;`, units in brackets, 3-D columns) reads without a mapping;
/// a mapping reads renamed columns; a bad number names its line and column.
#[test]
fn csv_reader_takes_other_codes_files_and_names_bad_lines() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("PartFluid_0001.csv");
    std::fs::write(
        &p,
        "Pos.x [m];Pos.y [m];Pos.z [m];Idp;Vel.x [m/s];Vel.y [m/s];Vel.z [m/s];Rhop [kg/m^3];Mass [kg];Press [Pa]\n\
         0.1;0.0;0.2;0;1.0;0.0;-0.5;1000.0;0.4;12.5\n\
         0.3;0.0;0.4;1;2.0;0.0;0.5;1000.0;0.4;11.0\n",
    )
    .unwrap();
    let c = cloud::read_csv(&p, &ColumnMap::default(), VolumeRule::default()).unwrap();
    assert_eq!(c.pos, vec![[0.1, 0.2], [0.3, 0.4]]);
    assert_eq!(c.vel, vec![[1.0, -0.5], [2.0, 0.5]]);
    assert_eq!(c.vol, vec![0.4 / 1000.0; 2]);
    assert_eq!(c.scalar("p").unwrap(), &[12.5, 11.0]);

    let q = dir.path().join("mapped.csv");
    std::fs::write(&q, "X,Y,U,V\n0,1,2,3\n").unwrap();
    let m = ColumnMap::parse("x=X,z=Y,u=U,w=V").unwrap();
    let c = cloud::read_csv(
        &q,
        &m,
        VolumeRule {
            spacing: Some(0.02),
        },
    )
    .unwrap();
    assert_eq!(
        (c.pos[0], c.vel[0], c.vol[0]),
        ([0.0, 1.0], [2.0, 3.0], 0.02 * 0.02)
    );
    // Without mass/rho and without --spacing: an error that says how to fix it.
    let e = cloud::read_csv(&q, &m, VolumeRule::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("mapped.csv") && e.contains("--spacing"), "{e}");

    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "x,z,u,w\n0,0,0,0\n1,zz,0,0\n").unwrap();
    let e = cloud::read_csv(
        &bad,
        &ColumnMap::default(),
        VolumeRule { spacing: Some(0.1) },
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ReadError::Format { .. }));
    assert!(
        msg.contains("bad.csv")
            && msg.contains("line 3")
            && msg.contains("'z'")
            && msg.contains("'zz'"),
        "{msg}"
    );
    let nan = dir.path().join("nan.csv");
    std::fs::write(&nan, "x,z,u,w\n0,0,NaN,0\n").unwrap();
    let msg = cloud::read_csv(
        &nan,
        &ColumnMap::default(),
        VolumeRule { spacing: Some(0.1) },
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("particle 0, u") && msg.contains("finite"),
        "{msg}"
    );
    let missing = dir.path().join("missing.csv");
    std::fs::write(&missing, "x,u,w\n0,0,0\n").unwrap();
    let msg = cloud::read_csv(
        &missing,
        &ColumnMap::default(),
        VolumeRule { spacing: Some(0.1) },
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("a column for z") && msg.contains("--columns"),
        "{msg}"
    );
}

/// sphflume's own `.vtu` frames read back as the particles written.
#[test]
fn vtu_reader_reads_particle_frames() {
    let dir = tempfile::tempdir().unwrap();
    let r = scene(DAM, &["time.max_steps=3", "output.interval=1.0"]);
    let mut sim = Simulation::new(&r);
    let mut v = sphflume::output::VtuSeries::create(dir.path(), "scene").unwrap();
    solver::run(&mut sim, &mut [&mut v], &mut |_| {}).unwrap();
    let c = cloud::read_vtu(
        &dir.path().join("vtk/frame_000001.vtu"),
        VolumeRule::default(),
    )
    .unwrap();
    let f = sphflume::snapshot::Frame::from_sim(&sim);
    let expect = sphflume::analysis::cloud::Cloud::from_frame(&f);
    assert_eq!(c.pos, expect.pos);
    assert_eq!(c.vel, expect.vel);
    assert_eq!(c.vol, expect.vol);
    let e = cloud::read_vtu(&dir.path().join("particles.pvd"), VolumeRule::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("particles.pvd"), "{e}");
}

/// k and ε, when the particles carry them (a CSV column here; the k-ε model's datasets later),
/// are interpolated onto the grid like u and w: a uniform k stays uniform on wet nodes.
#[test]
fn k_and_epsilon_reach_the_grid_when_present() {
    use sphflume::analysis::grid::Grid;
    use sphflume::analysis::interp::{Backend, Interpolator, Method, Settings};
    use sphflume::analysis::pipeline::{cloud_fields, grid_frame, Written, GRID_FIELDS};
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ke.csv");
    let mut text = String::from("x;z;u;w;k;eps\n");
    for j in 0..10 {
        for i in 0..10 {
            text += &format!(
                "{};{};0;0;0.02;0.003\n",
                0.1 * i as f64 + 0.05,
                0.1 * j as f64 + 0.05
            );
        }
    }
    std::fs::write(&p, text).unwrap();
    let c = cloud::read_csv(&p, &ColumnMap::default(), VolumeRule { spacing: Some(0.1) }).unwrap();
    let (u, w): (Vec<f64>, Vec<f64>) = c.vel.iter().map(|v| (v[0], v[1])).unzip();
    let (fields, slots) = cloud_fields(&c, &u, &w);
    assert_eq!(slots, vec![0, 1, 7, 8]);
    let set = Settings {
        kernel: sphflume::kernel::KernelKind::WendlandC2,
        h: 0.15,
        method: Method::Shepard,
        coverage_min: 0.1,
        gradients: true,
    };
    let it = Interpolator::new(set, &c.pos, &c.vol, None, &fields, false);
    let g = Grid::new("g", [0.2, 0.8], [0.2, 0.8], 0.05, 0.05);
    let f = grid_frame(&it, &g, &slots, Backend::Auto, Written::run(true));
    let k_slot = GRID_FIELDS.iter().position(|x| x.0 == "k").unwrap();
    let e_slot = GRID_FIELDS.iter().position(|x| x.0 == "eps").unwrap();
    assert!(f.fields[k_slot].iter().all(|v| (v - 0.02).abs() < 1e-12));
    assert!(f.fields[e_slot].iter().all(|v| (v - 0.003).abs() < 1e-12));
    assert!(
        f.fields[2].iter().all(|v| v.is_nan()),
        "no pressure column: p is NaN"
    );
}

/// The Analyzer keeps the paper's three frames around the first splash-down (§5): the one
/// T/4 before, the splash-down frame, and the first one T/10 after. Synthetic frames every
/// 0.05 s (T = 2 s): flat water, an overhanging lip at t = 0.60 s, the lip closing an air
/// pocket at 0.65 s, flat again after. Expected: 0.15 s (0.65 − 0.5), 0.65 s, 0.85 s (0.65 + 0.2).
#[test]
fn analyzer_keeps_the_frames_before_during_and_after_splash_down() {
    use super::analysis::lattice;
    use sphflume::analysis::cloud::Cloud;
    use sphflume::analysis::pipeline::{Analyzer, Context};
    let dir = tempfile::tempdir().unwrap();
    let spec: sphflume::analysis::spec::AnalysisSpec = toml::from_str(
        "figures = true\ninstantaneous_every = 0\n[wave_gauges]\nx = [0.1, 0.9]\nz_range = [-0.1, 0.35]\n[average]\nperiod = 2.0\nperiods = 1\n[surface]\ndetect_after = 0.1\n[[grids]]\nname = \"g\"\nx = [0.0, 1.0]\nz = [-0.1, 0.4]\nspacing = 0.01\n",
    )
    .unwrap();
    let ctx = Context {
        kernel: sphflume::kernel::KernelKind::WendlandC2,
        h: 0.015,
        spacing: 0.01,
        out: dir.path().to_path_buf(),
        meta: Default::default(),
        turbulence: false,
        sample_interval: None,
        beds: Vec::new(),
    };
    let mut an = Analyzer::new(spec, ctx).unwrap();
    let flat = |_x: f64, z: f64| z < 0.0;
    let lip = |x: f64, z: f64| {
        z < 0.0
            || ((0.3..0.5).contains(&x) && z < 0.3)
            || ((0.5..0.7).contains(&x) && (0.2..0.3).contains(&z))
    };
    let closed = |x: f64, z: f64| {
        lip(x, z)
            || ((0.5..0.8).contains(&x) && (0.2..0.3).contains(&z))
            || ((0.7..0.8).contains(&x) && z < 0.3)
    };
    for k in 0..=20 {
        let t = 0.05 * k as f64;
        let (pos, vol) = match k {
            12 => lattice([0.0, -0.2], [1.0, 0.4], 0.01, 0.0, 4, lip),
            13 => lattice([0.0, -0.2], [1.0, 0.4], 0.01, 0.0, 4, closed),
            _ => lattice([0.0, -0.2], [1.0, 0.4], 0.01, 0.0, 4, flat),
        };
        let n = pos.len();
        let cloud = Cloud {
            time: t,
            vel: vec![[0.1, 0.0]; n],
            pos,
            vol,
            h: None,
            scalars: vec![],
        };
        an.process(&cloud).unwrap();
    }
    let s = an.finish().unwrap();
    let e = s.breaking.expect("breaking seen");
    assert!(
        (e.t_break - 0.60).abs() < 1e-9 && (e.t_splash.unwrap() - 0.65).abs() < 1e-9,
        "{e:?}"
    );
    let expect = [0.15, 0.65, 0.85];
    assert_eq!(s.breaking_frames.len(), 3, "{:?}", s.breaking_frames);
    for (a, b) in s.breaking_frames.iter().zip(expect) {
        assert!((a - b).abs() < 1e-9, "{:?}", s.breaking_frames);
    }
    assert!(dir.path().join("breaking.nc").exists());
    let t = read_var(&dir.path().join("breaking.nc"), "time");
    assert_eq!(t.len(), 3);
    // Fig. 8: an ω map of each kept frame (figures need the DejaVu font `make deps` installs).
    if std::path::Path::new("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf").exists() {
        for tag in ["before", "during", "after"] {
            for ext in ["png", "svg"] {
                let f = format!("fig8_vorticity_{tag}_splash_down.{ext}");
                assert!(dir.path().join(&f).exists() && s.files.contains(&f), "{f}");
            }
        }
        // `sphflume plot` draws the run's figures again from the NetCDF files alone, the same
        // bytes (the files keep the f64 fields the run drew from), and the figures only it
        // draws: Fig. 9's Uₛ∂Uₛ/∂s maps and η(t) at the gauges.
        let ran: Vec<String> = s
            .files
            .iter()
            .filter(|f| f.starts_with("fig") && f.ends_with(".png"))
            .cloned()
            .collect();
        assert!(ran.len() >= 5, "{ran:?}");
        let bytes = |f: &str| std::fs::read(dir.path().join(f)).unwrap();
        let before: Vec<Vec<u8>> = ran.iter().map(|f| bytes(f)).collect();
        for f in &ran {
            std::fs::remove_file(dir.path().join(f)).unwrap();
        }
        let drawn = sphflume::analysis::plots::redraw(dir.path()).unwrap();
        for (f, b) in ran.iter().zip(&before) {
            assert!(bytes(f) == *b, "{f} redrawn differently");
        }
        for stem in [
            "fig9_convective_acceleration_during_splash_down",
            "fig_eta_gauges",
        ] {
            assert!(
                drawn.iter().any(|p| p.ends_with(stem)),
                "{stem} not drawn: {drawn:?}"
            );
            assert!(dir.path().join(format!("{stem}.png")).exists(), "{stem}");
        }
    }
    // The time-mean surface line (Fig. 11) is in the mean file: the flat water's surface at
    // z = 0 within Σ/2 away from the lattice's ends (where the kernel sum falls off).
    let sx = read_var(&dir.path().join("surface_mean_g.nc"), "x");
    let sz = read_var(&dir.path().join("surface_mean_g.nc"), "z");
    let inner: Vec<f64> = sx
        .iter()
        .zip(&sz)
        .filter(|(x, _)| (0.1..0.9).contains(*x))
        .map(|(_, z)| *z)
        .collect();
    assert!(
        inner.len() > 50 && inner.iter().all(|z| z.abs() < 0.005),
        "{sz:?}"
    );
    // Elevation gauges: a time series per station, every sample; η of the flat water (the
    // particles' edge at z = 0) within Σ/2.
    let eta = read_var(&dir.path().join("wave_gauges.nc"), "eta");
    assert_eq!(eta.len(), 21 * 2);
    assert!(eta[..2].iter().all(|e| e.abs() < 0.005), "{:?}", &eta[..2]);
}
