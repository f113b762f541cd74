//! Scene files: unknown keys, out-of-range values (all reported at once), --set overrides.
use sphflume::scene::{self, SceneError};

const DAM: &str = include_str!("../../pipelines/dam_break.toml");

fn sets(s: &[&str]) -> Vec<String> {
    s.iter().map(|x| x.to_string()).collect()
}

#[test]
fn test_unknown_key_is_rejected_with_its_name() {
    let text = DAM.replace("[physics]", "[physics]\nsmoothing_lenght = 1.0");
    let e = scene::from_str("bad.toml", &text, &[]).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SceneError::Parse { .. }));
    assert!(
        msg.contains("bad.toml") && msg.contains("smoothing_lenght"),
        "{msg}"
    );
}

#[test]
fn test_all_range_problems_are_reported_together() {
    let e = scene::from_str(
        "bad.toml",
        DAM,
        &sets(&[
            "fluid.spacing=-0.1",
            "physics.hdx=0.5",
            "physics.xsph.phi=2.0",
            "time.cfl=3.0",
        ]),
    )
    .unwrap_err();
    let SceneError::Invalid { path, problems } = &e else {
        panic!("expected Invalid, got {e}")
    };
    assert_eq!(path, "bad.toml");
    let fields: Vec<&str> = problems.iter().map(|p| p.field.as_str()).collect();
    for f in [
        "fluid.spacing",
        "physics.hdx",
        "physics.xsph.phi",
        "time.cfl",
    ] {
        assert!(fields.contains(&f), "{f} missing from {fields:?}");
    }
    let msg = e.to_string();
    assert!(
        msg.contains("physics.hdx = 0.5: allowed 1.2 to 3.0"),
        "{msg}"
    );
}

/// `[report]`: a reach run backwards and a section outside the domain are each named with
/// their field and the allowed range.
#[test]
fn test_report_places_are_checked_against_the_domain() {
    let text = format!("{DAM}\n[report]\nsections = [1.0, 99.0]\nreach = [2.0, 1.0]\n");
    let e = scene::from_str("bad.toml", &text, &[]).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("report.sections[1] = 99"), "{msg}");
    assert!(msg.contains("report.reach = [2, 1]"), "{msg}");
    assert!(!msg.contains("report.sections[0]"), "{msg}");
    let good = text
        .replace("[1.0, 99.0]", "[1.0]")
        .replace("[2.0, 1.0]", "[0.5, 2.0]");
    let r = scene::from_str("good.toml", &good, &[]).unwrap();
    assert_eq!(r.scene.report.unwrap().reach, [0.5, 2.0]);
}

#[test]
fn test_sound_speed_too_low_for_expected_velocity() {
    // √(2 g · 2 m) = 6.26 m/s; at Mach ≤ 0.1 c must be ≥ 62.6 m/s.
    let e = scene::from_str("dam.toml", DAM, &sets(&["fluid.sound_speed=30"])).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("fluid.sound_speed = 30") && msg.contains("≥ 62.6"),
        "{msg}"
    );
}

#[test]
fn test_fluid_behind_a_wall_is_rejected() {
    let e =
        scene::from_str("dam.toml", DAM, &sets(&["fluid.blocks.0.min=[-0.5, 0.0]"])).unwrap_err();
    assert!(
        e.to_string().contains("fluid.blocks[0]") && e.to_string().contains("behind"),
        "{e}"
    );
}

#[test]
fn test_set_overrides_values_tables_and_array_items() {
    let r = scene::from_str(
        "dam.toml",
        DAM,
        &sets(&[
            "fluid.spacing=0.025",
            "walls.0.condition=free-slip",
            "physics.viscosity={ model = \"artificial\", alpha = 0.05 }",
        ]),
    )
    .unwrap();
    assert_eq!(r.scene.fluid.spacing, 0.025);
    assert_eq!(r.derived.n_fluid, 40 * 80);
    assert!((r.derived.h - 1.5 * 0.025).abs() < 1e-15);
    assert_eq!(
        r.scene.walls[0].condition,
        sphflume::scene::WallCondition::FreeSlip
    );
    assert_eq!(
        r.scene.physics.viscosity,
        Some(sphflume::scene::Viscosity::Artificial {
            alpha: 0.05,
            approaching_only: true
        })
    );
    let bad =
        scene::from_str("dam.toml", DAM, &sets(&["walls.3.condition=free-slip"])).unwrap_err();
    assert!(bad.to_string().contains("index 3 out of range"), "{bad}");
}

#[test]
fn test_resolved_scene_round_trips_through_toml() {
    let r = scene::from_str("dam.toml", DAM, &[]).unwrap();
    let text = r.to_toml();
    let back: sphflume::scene::Resolved = toml::from_str(&text).unwrap();
    assert_eq!(back.derived.n_fluid, r.derived.n_fluid);
    assert_eq!(back.scene.fluid.spacing, r.scene.fluid.spacing);
}

/// A piston wavemaker wall: accepted with the flume's wave, refused with every problem named
/// when the wave is steeper than Miche's limit, the direction is not a unit vector, or the
/// scene's gravity differs from the 9.81 m/s² the transfer function assumes.
#[test]
fn test_piston_wavemaker_is_validated() {
    let flume = r#"
[scene]
name = "piston"
[fluid]
spacing = 0.05
sound_speed = 30.0
expected_velocity = 0.5
[[fluid.blocks]]
min = [0.0, 0.0]
max = [4.0, 0.8]
[[walls]]
name = "paddle"
points = [[0.0, 1.5], [0.0, -0.01]]
motion = { law = "piston", wave_height = 0.10, period = 2.0, depth = 0.8 }
[[walls]]
name = "tank"
points = [[-0.2, 0.0], [4.0, 0.0], [4.0, 1.5]]
[domain]
min = [-1.0, -0.5]
max = [5.0, 2.0]
[time]
end = 0.1
"#;
    let r = scene::from_str("piston", flume, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        matches!(r.scene.walls[0].motion, Some(scene::Motion::Piston { ramp_periods, .. }) if ramp_periods == 3.0)
    );
    let bad = flume
        .replace(
            "wave_height = 0.10",
            "wave_height = 0.6, direction = [1.0, 1.0]",
        )
        .replace(
            "expected_velocity = 0.5",
            "expected_velocity = 0.5\ngravity = [0.0, -9.0]",
        );
    let e = scene::from_str("piston", &bad, &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("walls[0].motion.wave_height = 0.6: allowed ≤"),
        "{e}"
    );
    assert!(e.contains("Miche"), "{e}");
    assert!(
        e.contains("walls[0].motion.direction") && e.contains("unit vector"),
        "{e}"
    );
    assert!(e.contains("fluid.gravity") && e.contains("9.81"), "{e}");
}
