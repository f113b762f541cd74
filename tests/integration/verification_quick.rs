//! The verification suite inside `cargo test`: every case's one-step smoke run (set up, step
//! once, measure, write the report), the case files' consistency, and the cheap cases at
//! their quick-tier tolerances (kernel convergence, the coarsest dam-break column, still
//! water, k-ε decay). The full quick tier is `sphflume verify --tier quick` (CI).
use sphflume::verify::{self, spec::CaseSpec, Ctx, Tier};

#[test]
fn test_every_case_runs_one_step_and_writes_a_report() {
    let suite = verify::run_suite(Tier::Full, None, &[], true, &mut |_| {});
    for def in verify::CASES {
        let spec = CaseSpec::parse(def.name, def.spec);
        let runs = suite.results.iter().filter(|r| r.case == def.name).count();
        assert_eq!(
            runs,
            spec.tiers.full.len(),
            "{}: one result per full-tier resolution",
            def.name
        );
        assert_eq!(spec.case.name, def.name, "case.toml names its folder");
    }
    for r in &suite.results {
        assert!(
            r.error.is_none(),
            "{} {}: {:?}",
            r.case,
            r.resolution,
            r.error
        );
        assert!(!r.metrics.is_empty(), "{} measured nothing", r.case);
    }
    let dir = std::env::temp_dir().join(format!("sphflume-verify-smoke-{}", std::process::id()));
    verify::write_report(&dir, Tier::Full, &suite).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(
        json["results"].as_array().unwrap().len(),
        suite.results.len()
    );
    assert!(json["git_revision"].as_str().is_some_and(|s| !s.is_empty()));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("Scenes as shipped: no `--set` overrides."),
        "{md}"
    );
    for def in verify::CASES {
        assert!(
            md.contains(&format!("## {}", def.name)),
            "report.md lacks {}",
            def.name
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn test_every_check_names_a_value_its_case_measures() {
    // A check whose metric key no run produces would be reported as "not measured" and fail
    // only in the long tiers; the smoke run finds every key now.
    let suite = verify::run_suite(Tier::Full, None, &[], true, &mut |_| {});
    for r in &suite.results {
        for m in &r.metrics {
            assert!(
                !m.basis.starts_with("not measured"),
                "{}: check {} '{}' matches no measured value",
                r.case,
                m.id,
                m.name
            );
        }
    }
}

/// Every check passes, or fails where its case file marks it a known failure of the shipped
/// scheme (a mark that passes fails: `verify::gate`).
fn assert_case_passes(case: &str) {
    let suite = verify::run_suite(Tier::Quick, Some(case), &[], false, &mut |_| {});
    assert!(!suite.results.is_empty());
    for r in &suite.results {
        assert!(r.error.is_none(), "{case}: {:?}", r.error);
        for m in &r.metrics {
            assert!(
                m.acceptable(),
                "{case} {}: {} = {} not in {} ({})",
                r.resolution,
                m.name,
                m.value,
                m.allowed(),
                m.basis
            );
        }
    }
}

#[test]
fn test_kernel_convergence_passes_k1_to_k5() {
    assert_case_passes("kernel_convergence");
}

#[test]
fn test_k_epsilon_decay_passes_ke1() {
    assert_case_passes("k_epsilon_decay");
}

#[test]
fn test_still_water_gates_sw0() {
    assert_case_passes("still_water");
}

#[test]
fn test_dam_break_coarsest_column_matches_martin_moyce() {
    let spec = CaseSpec::parse("dam_break", verify::dam_break::CASE.spec);
    let ctx = Ctx {
        tier: Tier::Quick,
        sets: &[],
        smoke: false,
    };
    let (run, e, _) = verify::dam_break::column(20.0, &ctx, &[]);
    assert!(run.error.is_none(), "{:?}", run.error);
    let mut checked = 0;
    for c in spec.check.iter().filter(|c| {
        c.id.starts_with("DB-1") || c.id.starts_with("DB-2") || c.id.starts_with("DB-3")
    }) {
        let v = run
            .get(&c.metric)
            .unwrap_or_else(|| panic!("{} not measured", c.metric));
        let inside = c.min.is_none_or(|lo| v >= lo) && c.max.is_none_or(|hi| v <= hi);
        // A known failure of the shipped scheme at this resolution must still fail.
        match c.known_at(20.0) {
            None => assert!(inside, "{}: {v} ({})", c.metric, c.basis),
            Some(k) => assert!(
                !inside && k.holds(v, c),
                "{}: {v} passes (the mark is stale) or misses by more than its band ({})",
                c.metric,
                k.why
            ),
        }
        checked += 1;
    }
    assert_eq!(checked, 6, "DB-1 (2), DB-2 (3), DB-3 (1)");
    // The shift must be a real optimum inside the window, not its edge.
    assert!(e.shift > 0.0 && e.shift < 0.35, "shift {}", e.shift);
}

#[test]
fn test_every_case_gates_a_tolerance_in_the_quick_tier() {
    // CI runs the quick tier: each case must run there and gate at least one check with a
    // bound at a quick-tier resolution, so that no case is smoke in CI.
    for def in verify::CASES {
        let spec = CaseSpec::parse(def.name, def.spec);
        let finest = spec.tiers.full.iter().copied().fold(f64::MIN, f64::max);
        let gated = spec.tiers.quick.iter().any(|&n| {
            spec.check
                .iter()
                .any(|c| (c.min.is_some() || c.max.is_some()) && c.gates(n, finest))
        });
        assert!(gated, "{}: no check gated in the quick tier", def.name);
    }
}

#[test]
fn test_the_report_records_every_set_override() {
    // A suite run with `--set` does not verify the shipped scenes: the report says which
    // overrides it ran with, in report.md and report.json.
    let sets = [
        "time.cfl=0.3".to_string(),
        "fluid.sound_speed=40".to_string(),
    ];
    let suite = verify::run_suite(
        Tier::Quick,
        Some("kernel_convergence"),
        &sets,
        false,
        &mut |_| {},
    );
    let dir = std::env::temp_dir().join(format!("sphflume-verify-sets-{}", std::process::id()));
    verify::write_report(&dir, Tier::Quick, &suite).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("**Overrides**") && md.contains("`time.cfl=0.3`, `fluid.sound_speed=40`"),
        "{md}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["overrides"], serde_json::json!(sets));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn test_the_report_lists_what_a_tier_does_not_evaluate() {
    // The quick tier runs piston_waves at d/Σ = 10 only: its wavelength check (gated at the
    // full tier's finest, 20) and its trend cannot be evaluated, and the report says so
    // rather than passing in silence. Smoke mode: a few steps, the listing does not depend
    // on the values.
    let suite = verify::run_suite(Tier::Quick, Some("piston_waves"), &[], true, &mut |_| {});
    let dir = std::env::temp_dir().join(format!("sphflume-verify-skip-{}", std::process::id()));
    verify::write_report(&dir, Tier::Quick, &suite).unwrap();
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("Not evaluated in this tier"), "{md}");
    assert!(
        md.contains("WG-1 `WG-1 wavelength error (phase lag L → L + 1 m)`: gated at d/Σ = 20"),
        "{md}"
    );
    // H and T are gated at every resolution: not in the list.
    assert!(!md.contains("`WG-1 worst T error, 1L–3L`: gated"), "{md}");
    std::fs::remove_dir_all(&dir).ok();
}
