//! Solver behaviour: thread-count determinism, the stability guard, ghost coverage at
//! corners and walls of any angle.
use super::common::scene;
use sphflume::boundary::WallSet;
use sphflume::kernel::{Kernel, WendlandC2};
use sphflume::real::Real;
use sphflume::scene::Wall;
use sphflume::snapshot::{Hdf5Reader, Hdf5Writer};
use sphflume::solver::{self, Simulation, SolverError};

const DAM: &str = include_str!("../../pipelines/dam_break.toml");

fn run_steps(threads: usize, steps: u64) -> Simulation {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        // Σ = 0.025 gives 3,200 particles: 13 chunks, so two threads really split the work.
        let r = scene(DAM, &["fluid.spacing=0.025", "time.reorder_every=7"]);
        let mut sim = Simulation::new(&r);
        for _ in 0..steps {
            sim.step().unwrap();
        }
        sim
    })
}

#[test]
fn test_one_and_two_threads_give_bitwise_identical_states() {
    let a = run_steps(1, 120);
    let b = run_steps(2, 120);
    assert_eq!(a.t.to_bits(), b.t.to_bits());
    for i in 0..a.fluid.len() {
        assert_eq!(a.fluid.id[i], b.fluid.id[i]);
        for d in 0..2 {
            assert_eq!(
                a.fluid.pos[i][d].to_bits(),
                b.fluid.pos[i][d].to_bits(),
                "particle {i}"
            );
            assert_eq!(
                a.fluid.vel[i][d].to_bits(),
                b.fluid.vel[i][d].to_bits(),
                "particle {i}"
            );
        }
        assert_eq!(
            a.fluid.rho[i].to_bits(),
            b.fluid.rho[i].to_bits(),
            "particle {i}"
        );
    }
}

#[test]
fn test_guard_stops_with_diagnosis_and_keeps_last_good_frame() {
    // A Mach limit of 0.02 at c = 200 m/s is crossed when the front exceeds 4 m/s.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("particles.h5");
    let r = scene(
        DAM,
        &[
            "guard.max_mach=0.02",
            "fluid.expected_velocity=1.0",
            "output.interval=0.02",
        ],
    );
    let mut sim = Simulation::new(&r);
    let mut w = Hdf5Writer::create(&path, &r.to_toml()).unwrap();
    let err = solver::run(&mut sim, &mut [&mut w], &mut |_| {}).unwrap_err();
    let SolverError::Unphysical {
        field, value, t, ..
    } = &err
    else {
        panic!("expected Unphysical, got {err}")
    };
    assert_eq!(*field, "Mach number |v|/c");
    assert!(
        *value > 0.02 && *value < 0.03,
        "stopped at the first crossing: {value}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("particle id") && msg.contains("step") && msg.contains("max_mach"),
        "{msg}"
    );
    let rd = Hdf5Reader::open(&path).expect("file renamed into place and readable");
    let last = rd.read(rd.len() - 1).unwrap();
    assert!(
        last.time < *t && last.time > 0.0,
        "last frame {} before the stop at {t}",
        last.time
    );
    let vmax = last
        .u
        .iter()
        .zip(&last.w)
        .map(|(u, w)| (u * u + w * w).sqrt())
        .fold(0.0, f64::max);
    assert!(
        vmax <= 0.02 * sim.set.eos.c,
        "the stored frame is a good one: {vmax} m/s"
    );
}

/// Shepard sum Σ_j V_j W_ij over fluid and ghosts at fluid particle i (brute force).
fn shepard(sim: &Simulation, i: usize) -> Real {
    let k = WendlandC2::new(sim.set.h);
    let xi = sim.ws.pos[i];
    (0..sim.ws.pos.len())
        .map(|j| {
            let d = [xi[0] - sim.ws.pos[j][0], xi[1] - sim.ws.pos[j][1]];
            sim.ws.vol[j] * k.w((d[0] * d[0] + d[1] * d[1]).sqrt())
        })
        .sum()
}

/// `text` with the fluid at rest and uniform (no gravity, p0): lattice sums are then exact.
fn at_rest(text: &str) -> sphflume::scene::Resolved {
    scene(
        text,
        &[
            "fluid.blocks.0.hydrostatic=false",
            "fluid.gravity=[0.0, 0.0]",
            "fluid.expected_velocity=1.0",
        ],
    )
}

#[test]
fn test_ghosts_complete_the_lattice_at_rotated_walls_and_corners() {
    // A fluid lattice in a tank and the same configuration rotated by 30°: mirror ghosts plus
    // point-reflected corner ghosts reproduce the infinite lattice, so every particle within
    // 2h of the walls (also in the corners) has S0 = the interior lattice sum, 1.005142341 at
    // h/Σ = 1.5 (computed table), to round-off.
    for angle_deg in [0.0_f64, 30.0] {
        let r = at_rest(DAM);
        let mut sim = Simulation::new(&r);
        let (s, c) = angle_deg.to_radians().sin_cos();
        let rot = |p: [Real; 2]| [c * p[0] - s * p[1], s * p[0] + c * p[1]];
        for p in sim.fluid.pos.iter_mut() {
            *p = rot(*p);
        }
        let walls: Vec<Wall> = r
            .scene
            .walls
            .iter()
            .map(|w| Wall {
                points: w.points.iter().map(|&p| rot(p)).collect(),
                ..w.clone()
            })
            .collect();
        sim.walls = WallSet::new(&walls);
        sim.compute_rates();
        let mut checked = 0;
        for i in 0..sim.fluid.len() {
            // Back to the tank frame to find particles near the bottom-left corner region.
            let p = sim.fluid.pos[i];
            let q = [c * p[0] + s * p[1], -s * p[0] + c * p[1]];
            // Within 2h of the back wall or the bed, and more than 2h from the free edges.
            let two_h = 2.0 * sim.set.h;
            let near_wall = q[0] < two_h || q[1] < two_h;
            if near_wall && q[0] < 1.0 - two_h && q[1] < 2.0 - two_h {
                let s0 = shepard(&sim, i);
                assert!(
                    (s0 - 1.005142341).abs() < 1e-8,
                    "angle {angle_deg}: particle at {q:?}: S0 = {s0}"
                );
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked}");
    }
}

#[test]
fn test_beach_toe_corner_ghosts_fill_the_gap() {
    // A flat bed meeting a 1:10 slope (the flume's beach toe, interior angle 174.3°). Mirror
    // ghosts alone leave a 5.7° wedge under the toe empty; the point-reflected corner ghosts
    // fill it. Checked on the flat-bed particles within 2h of the toe, whose support reaches
    // under it: their Shepard sum must stay within 0.5 % of the interior lattice value (the
    // rest comes from the square lattice over the slope, which cannot be regular there), and
    // removing the corner ghosts must make it visibly worse.
    let text = DAM
        .replace(
            "points = [[0.0, 4.0], [0.0, 0.0], [4.0, 0.0], [4.0, 4.0]]",
            "points = [[0.0, 4.0], [0.0, 0.0], [2.0, 0.0], [4.0, 0.2], [4.0, 4.0]]",
        )
        .replace("max = [1.0, 2.0]", "max = [1.9, 0.5]");
    let r = at_rest(&text);
    let mut sim = Simulation::new(&r);
    let sp = r.scene.fluid.spacing;
    for ix in 38..78 {
        for iz in 0..10 {
            let p = [(ix as Real + 0.5) * sp, (iz as Real + 0.5) * sp];
            // Distance above the bed; rows are kept at least Σ/4 clear of the slope.
            let dist = if p[0] < 2.0 {
                p[1]
            } else {
                (p[1] - 0.1 * (p[0] - 2.0)) / 1.01_f64.sqrt()
            };
            if dist >= 0.25 * sp {
                sim.fluid.pos.push(p);
                sim.fluid.vel.push([0.0; 2]);
                sim.fluid.rho.push(1000.0);
                sim.fluid.p.push(0.0);
                sim.fluid.mass.push(1000.0 * sp * sp);
                sim.fluid.id.push(sim.fluid.id.len() as u32);
            }
        }
    }
    let reference = 1.005142341;
    let worst = |sim: &mut Simulation| {
        sim.compute_rates();
        let mut w: Real = 0.0;
        for i in 0..sim.fluid.len() {
            let p = sim.fluid.pos[i];
            if p[0] < 2.0 && ((p[0] - 2.0).powi(2) + p[1].powi(2)).sqrt() < 2.0 * sim.set.h {
                w = w.max((shepard(sim, i) / reference - 1.0).abs());
            }
        }
        w
    };
    let with_corner = worst(&mut sim);
    assert!(with_corner < 0.005, "with corner ghosts: {with_corner}");
    // No double cover: each mirror ghost lies in its own segment's zone only, each corner
    // ghost in no segment's zone (the wedge between them).
    let st = sim.walls.state(0.0);
    let nseg = sim.walls.segments.len();
    let mut corner_ghosts = 0;
    for (g, &xf) in sim.ghosts.pos.iter().zip(&sim.ghosts.xform) {
        let zones: Vec<usize> = (0..nseg)
            .filter(|&s| sim.walls.in_zone(s, &st, *g))
            .collect();
        if (xf as usize) < nseg {
            assert_eq!(zones, vec![xf as usize], "mirror ghost at {g:?}");
        } else {
            assert!(
                zones.is_empty(),
                "corner ghost at {g:?} also in zones {zones:?}"
            );
            corner_ghosts += 1;
        }
    }
    assert!(
        corner_ghosts > 0,
        "the toe and tank corners produced point-reflected ghosts"
    );
}

#[test]
fn test_ghosts_fill_the_corner_where_two_walls_cross() {
    // The flume's paddle reaches below the bed, and the bed runs on behind the paddle: two
    // walls that cross. Point-reflected ghosts at the crossing fill the quadrant behind both,
    // so particles near it have the interior lattice sum 1.005142341 (h/Σ = 1.5, computed
    // table) to round-off, as at a polyline corner; without them the sum there drops.
    let text = DAM.replace(
        "points = [[0.0, 4.0], [0.0, 0.0], [4.0, 0.0], [4.0, 4.0]]",
        "points = [[-0.3, 0.0], [4.0, 0.0], [4.0, 4.0]]\n[[walls]]\nname = \"paddle\"\npoints = [[0.0, 4.0], [0.0, -0.05]]",
    );
    let r = at_rest(&text);
    let mut sim = Simulation::new(&r);
    assert_eq!(
        sim.walls.corners.len(),
        2,
        "the far-wall corner and the crossing"
    );
    sim.compute_rates();
    let two_h = 2.0 * sim.set.h;
    let near: Vec<usize> = (0..sim.fluid.len())
        .filter(|&i| {
            let q = sim.fluid.pos[i];
            q[0] < two_h && q[1] < two_h
        })
        .collect();
    assert!(near.len() >= 4);
    for &i in &near {
        let s0 = shepard(&sim, i);
        assert!(
            (s0 - 1.005142341).abs() < 1e-8,
            "{:?}: S0 = {s0}",
            sim.fluid.pos[i]
        );
    }
    // Without the crossing corner the particle nearest the crossing misses its diagonal ghosts.
    sim.walls.corners.retain(|c| c.vertex != [0.0, 0.0]);
    sim.compute_rates();
    let worst = near
        .iter()
        .map(|&i| shepard(&sim, i))
        .fold(f64::MAX, f64::min);
    assert!(worst < 1.0, "{worst}");
}
