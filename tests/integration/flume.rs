//! The wave-flume pieces: the plunging-breaker scene (its particle count against the paper's),
//! blocks clipped under the beach, and the flume report on synthetic gauge records whose
//! answers are known (linear waves shoaling by energy flux, a known break point).
use sphflume::scene;

const PB: &str = include_str!("../../pipelines/plunging_breaker.toml");

#[test]
fn test_plunging_breaker_scene_matches_the_papers_particle_counts() {
    // De Padova et al. (2018) §4: "from about 1500 to 24,000" particles for Σ = 0.08–0.02 m.
    // The water is 8 m × 0.8 m flat plus the 8 m × 0.8 m triangle over the beach, 9.6 m²:
    // 1500 and 24,000 lattice cells; clipping Σ/2 from the bed and beach removes a row.
    for (sigma, paper) in [(0.08, 1500.0), (0.04, 6000.0), (0.02, 24000.0)] {
        let r = scene::from_str("pb.toml", PB, &[format!("fluid.spacing={sigma}")]).unwrap();
        let n = r.derived.n_fluid as f64;
        assert!((n / paper - 1.0).abs() < 0.04, "Σ = {sigma}: {n} particles");
        // Clipped: no particle behind the beach or within Σ/2 of it.
        let sim = sphflume::solver::Simulation::new(&r);
        assert_eq!(sim.fluid.len(), r.derived.n_fluid);
        for x in &sim.fluid.pos {
            if x[0] > 8.0 {
                let bed = -0.8 + (x[0] - 8.0) / 10.0;
                let dist = (x[1] - bed) / (1.0f64 + 0.01).sqrt();
                assert!(dist >= 0.5 * sigma - 1e-9, "{x:?} at {dist} from the beach");
            }
        }
    }
}

#[test]
fn test_flume_report_on_synthetic_linear_waves() {
    // Shoaling by energy flux, K_s = √(c_g(d_ref)/c_g(d)), from the test's own dispersion
    // solve (bisection on ω² = g k tanh kd; c_g = ½(1 + 2kd/sinh 2kd) ω/k), not the
    // library's `shoaling` that the report uses.
    let cg = |d: f64| {
        let (w, g) = (std::f64::consts::PI, 9.81);
        let (mut lo, mut hi) = (1e-6, 100.0);
        for _ in 0..200 {
            let k = 0.5 * (lo + hi);
            if g * k * (k * d).tanh() > w * w {
                hi = k;
            } else {
                lo = k;
            }
        }
        let k = 0.5 * (lo + hi);
        0.5 * (1.0 + 2.0 * k * d / (2.0 * k * d).sinh()) * w / k
    };
    let shoaling = |_t: f64, d_ref: f64, d: f64, _g: f64| (cg(d_ref) / cg(d)).sqrt();
    let dir = tempfile::tempdir().unwrap();
    let r = scene::from_str("pb.toml", PB, &["fluid.spacing=0.08".to_string()]).unwrap();
    std::fs::write(dir.path().join("resolved.toml"), r.to_toml()).unwrap();
    let an = dir.path().join("analysis");
    std::fs::create_dir_all(&an).unwrap();
    // Gauges: linear waves of H = 0.1 m, T = 2 s on the flat bed, shoaling by energy flux on
    // the beach (depth 0.8 − (x − 8)/10), with a 2 % loss per 7 m along the flat bed.
    let xs = [
        1.0, 2.0, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 13.0, 14.0, 14.5,
    ];
    let depth = |x: f64| 0.8 - ((x - 8.0) / 10.0).max(0.0);
    let height = |x: f64| {
        let flat = 0.1 * (1.0 - 0.02 * (x.min(8.0) - 1.0) / 7.0);
        flat * shoaling(2.0, 0.8, depth(x), 9.81)
    };
    // The phase ∫k dx of the local wavenumber (WKB), so that a gauge pair sees no reflection.
    let phase = |x: f64| {
        let n = 2000;
        let dx = x / n as f64;
        (0..n)
            .map(|i| {
                let d = depth((i as f64 + 0.5) * dx);
                sphflume::boundary::wavemaker::wavenumber(2.0, d, 9.81) * dx
            })
            .sum::<f64>()
    };
    let t: Vec<f64> = (0..16000).map(|i| i as f64 * 0.005).collect();
    let mut eta = Vec::with_capacity(t.len() * xs.len());
    let phases: Vec<f64> = xs.iter().map(|&x| phase(x)).collect();
    for &tt in &t {
        for (&x, &ph) in xs.iter().zip(&phases) {
            eta.push(0.5 * height(x) * (std::f64::consts::PI * tt - ph).sin());
        }
    }
    let mut nc = netcdf::create(an.join("wave_gauges.nc")).unwrap();
    nc.add_dimension("time", t.len()).unwrap();
    nc.add_dimension("station", xs.len()).unwrap();
    nc.add_variable::<f64>("time", &["time"])
        .unwrap()
        .put_values(&t, ..)
        .unwrap();
    nc.add_variable::<f64>("x", &["station"])
        .unwrap()
        .put_values(&xs, ..)
        .unwrap();
    nc.add_variable::<f64>("eta", &["time", "station"])
        .unwrap()
        .put_values(&eta, ..)
        .unwrap();
    drop(nc);
    std::fs::write(
        an.join("summary.json"),
        r#"{"breaking": {"x_break": 14.55, "z_break": 0.0, "t_break": 30.0}}"#,
    )
    .unwrap();
    let rep = sphflume::analysis::flume_report::build(dir.path()).unwrap();
    // (a) the gauges at 3, 3.5, 4 m: H = 0.1 (1 − 0.02·(x − 1)/7), mean 0.09943; T = 2 s.
    let [h, p, _, ep] = rep.paddle.unwrap();
    assert!((h - 0.099429).abs() < 2e-4, "{h}");
    assert!(ep.abs() < 1e-3, "{p}");
    // (b) the 2 % loss over 1–7 m... measured over the flat gauges 1–8 m: 2 %.
    assert!(
        (rep.flat_loss.unwrap() - 0.02).abs() < 2e-3,
        "{:?}",
        rep.flat_loss
    );
    // (c) the slope follows shoaling (sampling at T/400: heights within 0.1 %).
    assert!(rep.shoaling.len() >= 4);
    for [x, _, h, hs, hi, kr] in &rep.shoaling {
        assert!((h / hs - 1.0).abs() < 2e-3, "x = {x}: {h} vs {hs}");
        // No reflection in the record: the split, which shoals the waves between the
        // gauges and takes the phase as ∫k dx, must give the whole wave as incident. Left:
        // Simpson's rule for ∫k dx over 0.5–2 m and the projection of a record sampled at
        // T/400 over whole periods, far below the 0.1 % asserted.
        assert!((hi / h - 1.0).abs() < 1e-3, "x = {x}: incident {hi} vs {h}");
        assert!(*kr < 1e-3, "x = {x}: K_r {kr}");
    }
    // (d) break point 14.55 m: depth 0.145 m, H_b at the 14.5 m gauge, ξ = 0.1/√(H_b/L0).
    let b = rep.breaker.clone().unwrap();
    assert_eq!(b.x, 14.55);
    assert!((b.depth - 0.145).abs() < 1e-9, "{}", b.depth);
    assert!((b.height - height(14.5)).abs() < 2e-3 * b.height);
    let l0 = 9.81 * 4.0 / (2.0 * std::f64::consts::PI);
    assert!((b.iribarren - 0.1 / (b.height / l0).sqrt()).abs() < 1e-3 * b.iribarren);
    assert_eq!(b.kind, "plunging");
    // The sections and the reach are the scene's `[report]`.
    assert_eq!(rep.sections, [14.6, 14.5, 13.66, 12.46]);
    assert_eq!(rep.reach, Some([14.0, 15.5]));
    // (f) no splash-down frames nor mean surface written: no surface rows.
    assert!(rep.surface.is_empty());
    write_surface_files(&an);
    let rep = sphflume::analysis::flume_report::build(dir.path()).unwrap();
    // (f) the peaks placed in the synthetic lines, found on the 1 cm line to its spacing; the
    // larger ones outside the reach 14.0–15.5 m are not taken.
    assert_eq!(rep.surface.len(), 2, "{:?}", rep.surface);
    for (r, label) in rep.surface.iter().zip(["before splash-down", "time mean"]) {
        assert_eq!(r.label, label);
        let [x, v] = r.us_max.unwrap();
        assert!((x - 14.57).abs() < 6e-3 && (v - 1.5).abs() < 1e-2, "{r:?}");
        let [x, v] = r.us_min.unwrap();
        assert!((x - 14.70).abs() < 6e-3 && (v - 0.4).abs() < 1e-2, "{r:?}");
        let [x, v] = r.decel.unwrap();
        assert!((x - 14.60).abs() < 6e-3 && (v + 2.0).abs() < 1e-2, "{r:?}");
        // ω: +7 at x = 14.9 and −4 at 14.2 inside the reach (−9 outside it, and +20 at a
        // node whose coverage is below 1/2).
        assert_eq!(r.omega.unwrap(), [-4.0, 7.0], "{r:?}");
    }
    assert_eq!(rep.surface[0].time, Some(30.5));
    let md = sphflume::analysis::flume_report::write(dir.path(), &[]).unwrap();
    let text = std::fs::read_to_string(md).unwrap();
    assert!(text.contains("(a) Waves") && text.contains("pass"));
    assert!(
        text.contains("| before splash-down | 30.50 | 14.570, 1.500 |"),
        "{text}"
    );
    assert!(dir.path().join("report_waves.nc").exists());
    // No breaker: (d) says how far the waves got, the largest H/d on the slope (here the last
    // gauge, 14.5 m, d = 0.15 m, where shoaling makes H largest and d least).
    std::fs::write(an.join("summary.json"), r#"{"breaking": null}"#).unwrap();
    let text =
        std::fs::read_to_string(sphflume::analysis::flume_report::write(dir.path(), &[]).unwrap())
            .unwrap();
    let want = format!(
        "no breaking event detected in the analysis window; the largest H/d at the slope gauges is {:.2} (H = {:.4} m at x = 14.50 m",
        height(14.5) / 0.15,
        height(14.5)
    );
    assert!(text.contains(&want), "{want}\n{text}");
}

/// A splash-down frame (`breaking.nc`) and a time mean (`mean_g.nc`) with the same synthetic
/// surface line on x = 13.5–16 m (1 cm): Uₛ peaks at 14.57 m (1.5 m/s) and is least at
/// 14.70 m (0.4), Uₛ∂Uₛ/∂s is −2 m/s² at 14.60 m; outside the reach, at 15.8 m, Uₛ is 3 and
/// Uₛ∂Uₛ/∂s −5. The ω grid (x = 13.5–16 m by 0.1, two rows) has +7 at 14.9 and −4 at 14.2 m,
/// −9 at 13.6 m (outside the reach) and +20 where the coverage is 0.3.
fn write_surface_files(an: &std::path::Path) {
    let bump = |x: f64, c: f64, w: f64| (-((x - c) / w).powi(2)).exp();
    let sx: Vec<f64> = (0..=250).map(|i| 13.5 + 0.01 * i as f64).collect();
    let us: Vec<f64> = sx
        .iter()
        .map(|&x| {
            1.0 + 0.5 * bump(x, 14.57, 0.02) - 0.6 * bump(x, 14.70, 0.02)
                + 2.0 * bump(x, 15.8, 0.05)
        })
        .collect();
    let conv: Vec<f64> = sx
        .iter()
        .map(|&x| -2.0 * bump(x, 14.60, 0.02) - 5.0 * bump(x, 15.8, 0.05))
        .collect();
    let gx: Vec<f64> = (0..=25).map(|i| 13.5 + 0.1 * i as f64).collect();
    let nx = gx.len();
    let mut om = vec![0.0; 2 * nx];
    let mut cov = vec![1.0; 2 * nx];
    let at = |x: f64| gx.iter().position(|g| (g - x).abs() < 1e-9).unwrap();
    om[at(14.9)] = 7.0;
    om[nx + at(14.2)] = -4.0;
    om[at(13.6)] = -9.0;
    om[nx + at(15.0)] = 20.0;
    cov[nx + at(15.0)] = 0.3;
    for (file, line_file, frame) in [
        ("breaking.nc", "surface_breaking.nc", true),
        ("mean_g.nc", "surface_mean_g.nc", false),
    ] {
        let mut nc = netcdf::create(an.join(file)).unwrap();
        let mut nl = netcdf::create(an.join(line_file)).unwrap();
        nc.add_dimension("x", nx).unwrap();
        nc.add_dimension("z", 2).unwrap();
        nl.add_dimension("point", sx.len()).unwrap();
        nc.add_variable::<f64>("x", &["x"])
            .unwrap()
            .put_values(&gx, ..)
            .unwrap();
        let (grid, line): (&[&str], &[&str]) = if frame {
            for f in [&mut nc, &mut nl] {
                f.add_dimension("event_frame", 1).unwrap();
                f.add_variable::<f64>("time", &["event_frame"])
                    .unwrap()
                    .put_values(&[30.5], ..)
                    .unwrap();
            }
            (&["event_frame", "z", "x"], &["event_frame", "point"])
        } else {
            (&["z", "x"], &["point"])
        };
        for (name, v) in [("omega", &om), ("coverage", &cov)] {
            nc.add_variable::<f64>(name, grid)
                .unwrap()
                .put_values(v, ..)
                .unwrap();
        }
        for (name, v) in [("x", &sx), ("us", &us), ("conv", &conv)] {
            nl.add_variable::<f64>(name, line)
                .unwrap()
                .put_values(v, ..)
                .unwrap();
        }
    }
}
