//! k-ε turbulence by itself (KE-1, the decay, is the verification case `k_epsilon_decay`):
//! production from exact linear velocity fields,
//! the diffusion operator on a quadratic field, and a scene without turbulence paying nothing.
use super::common::{scene, FREE_BLOCK};
use sphflume::solver::Simulation;

const TURB: &str = "physics.turbulence={ model = \"k-epsilon\", k0 = 0.01, eps0 = 0.01 }";

/// Interior particles: at least `d` from the block [0, 2]² edges (full kernel support).
fn interior(sim: &Simulation, d: f64) -> Vec<usize> {
    (0..sim.fluid.len())
        .filter(|&i| {
            let x = sim.fluid.pos[i];
            x[0] > d && x[0] < 2.0 - d && x[1] > d && x[1] < 2.0 - d
        })
        .collect()
}

// KE-1 (decaying homogeneous turbulence) is the verification case `k_epsilon_decay`,
// run in `cargo test` by verification_quick.rs.

fn solver_run(sim: &mut Simulation, f: &mut dyn FnMut(&Simulation)) {
    sphflume::solver::run(sim, &mut [], f).unwrap();
}

#[test]
fn test_production_from_linear_velocity_fields_is_exact() {
    // The renormalised gradient is exact for linear fields, so on interior particles
    // P = 2 ν_T S:S to round-off: simple shear u = S z gives ν_T S², pure strain
    // (S x, −S z) gives 4 ν_T S²; the vorticity option gives ν_T ω²: S² and 0. An isotropic
    // dilatation (S x, S z), the weakly compressible part of a gradient, produces nothing.
    let s_rate = 0.7;
    for (production, field, strain_p, vort_p) in [
        ("strain", 0, 1.0, 1.0),
        ("strain", 1, 4.0, 0.0),
        ("vorticity", 0, 1.0, 1.0),
        ("vorticity", 1, 4.0, 0.0),
        ("strain", 2, 0.0, 0.0),
    ] {
        let set = format!(
            "physics.turbulence={{ model = \"k-epsilon\", k0 = 0.02, eps0 = 0.03, production = \"{production}\" }}"
        );
        let r = scene(
            FREE_BLOCK,
            &[&set, "physics.renormalisation={ min_eigenvalue = 0.5 }"],
        );
        let mut sim = Simulation::new(&r);
        for i in 0..sim.fluid.len() {
            let x = sim.fluid.pos[i];
            sim.fluid.vel[i] = match field {
                0 => [s_rate * x[1], 0.0],
                1 => [s_rate * x[0], -s_rate * x[1]],
                _ => [s_rate * x[0], s_rate * x[1]],
            };
        }
        sim.compute_rates();
        let nu_t = 0.09 * 0.02 * 0.02 / 0.03;
        let expect = nu_t
            * s_rate
            * s_rate
            * if production == "strain" {
                strain_p
            } else {
                vort_p
            };
        let idx = interior(&sim, 2.0 * r.derived.support_radius);
        assert!(idx.len() > 20);
        for &i in &idx {
            let p = sim.ws.prod[i];
            assert!(
                (p - expect).abs() <= 1e-9 * nu_t * s_rate * s_rate,
                "{production}, field {field}: P = {p}, expected {expect}"
            );
        }
    }
}

#[test]
fn test_diffusion_of_a_quadratic_field() {
    // At rest, k = a + b x² with ε = C_μ k²/ν0 (so ν_T = ν0 everywhere): the diffusion rate
    // is (ν + ν0/σ_k) ∂²k/∂x² = 2b (ν + ν0). With the renormalised gradient the lattice sum
    // of Morris' Laplacian is exact for a quadratic field; what remains is the 0.01 h²
    // regularisation of 1/r², which lowers the weight of the nearest neighbours (r = Σ,
    // h = 1.5 Σ) by η²/(Σ² + η²) = 2.2 %: the bound used here is 2.5 %.
    let r = scene(
        FREE_BLOCK,
        &[TURB, "physics.renormalisation={ min_eigenvalue = 0.5 }"],
    );
    let mut sim = Simulation::new(&r);
    let (a, b, nu0) = (0.01, 0.003, 2e-3);
    let nu = r.scene.fluid.kinematic_viscosity;
    {
        let t = sim.fluid.turb.as_mut().unwrap();
        for i in 0..t.k.len() {
            let x = sim.fluid.pos[i][0];
            t.k[i] = a + b * x * x;
            t.eps[i] = 0.09 * t.k[i] * t.k[i] / nu0;
            // ν_T is state (set with k and ε by each step), so it is set here too.
            t.nut[i] = nu0;
        }
    }
    sim.compute_rates();
    let expect = 2.0 * b * (nu + nu0);
    let idx = interior(&sim, 2.0 * r.derived.support_radius);
    let worst = idx
        .iter()
        .map(|&i| (sim.ws.diff_k[i] / expect - 1.0).abs())
        .fold(0.0, f64::max);
    println!(
        "diffusion of k = a + b x²: worst relative error {worst:.2e} on {} particles",
        idx.len()
    );
    assert!(worst < 0.025, "{worst}");
    // The error has the sign of the regularisation: the operator under-estimates.
    assert!(idx.iter().all(|&i| sim.ws.diff_k[i] < expect));
}

#[test]
fn test_without_turbulence_nothing_is_allocated() {
    let r = scene(FREE_BLOCK, &["time.max_steps=3"]);
    let mut sim = Simulation::new(&r);
    solver_run(&mut sim, &mut |_| {});
    assert!(sim.fluid.turb.is_none());
    assert!(sim.ws.k.is_empty() && sim.ws.nut.is_empty() && sim.ws.prod.is_empty());
    assert!(sphflume::snapshot::Frame::from_sim(&sim).k.is_empty());
}

#[test]
fn test_filtered_strain_is_exact_for_linear_fields_and_removes_particle_noise() {
    // `strain = "filtered"` averages each particle's velocity gradient over its fluid
    // neighbours with the kernel's weights (Shepard-normalised). A linear field has the same
    // gradient everywhere, so the filtered production is the exact one wherever the particle
    // and all its neighbours have full support (2 supports from the edges). A particle-scale
    // velocity noise (independent per particle, 5 % of the shear velocity across a support)
    // gives each particle's gradient an error; the filtered one is a convex combination of
    // the neighbours' errors, so its rms is at most theirs and strictly smaller unless the
    // errors are fully correlated (neighbouring gradients share noise values, so the
    // reduction is well short of 1/√N: 0.124 → 0.051 here). A filter 1.5 supports wide
    // (`filter_width`: round(1.5²) = 2 averages) is still exact for the linear field and,
    // averaging over a wider area, lowers the error further.
    let s_rate = 0.7;
    let nu_t = 0.09 * 0.02 * 0.02 / 0.03;
    let exact = nu_t * s_rate * s_rate;
    let mut rms = Vec::new();
    for (strain, wide) in [("particle", false), ("filtered", false), ("filtered", true)] {
        // Σ = 0.05 m: the widest filter needs 3 supports of margin inside the 2 m block.
        let fine = "fluid.spacing=0.05";
        let support = scene(FREE_BLOCK, &[fine]).derived.support_radius;
        let width = if wide {
            format!(", filter_width = {}", 1.5 * support)
        } else {
            String::new()
        };
        let set = format!(
            "physics.turbulence={{ model = \"k-epsilon\", k0 = 0.02, eps0 = 0.03, strain = \"{strain}\"{width} }}"
        );
        let r = scene(
            FREE_BLOCK,
            &[
                &set,
                fine,
                "physics.renormalisation={ min_eigenvalue = 0.5 }",
            ],
        );
        let idx = {
            let mut sim = Simulation::new(&r);
            for i in 0..sim.fluid.len() {
                let x = sim.fluid.pos[i];
                sim.fluid.vel[i] = [s_rate * x[1], 0.0];
            }
            sim.compute_rates();
            // Exact where every particle the filter reaches (2 supports for the wide one)
            // has full support: the same particles for all three.
            let idx = interior(&sim, 3.0 * support);
            assert!(idx.len() > 20);
            for &i in &idx {
                let p = sim.ws.prod[i];
                assert!(
                    (p - exact).abs() <= 1e-9 * exact,
                    "{strain}, simple shear: P = {p}, expected {exact}"
                );
            }
            idx
        };
        let mut sim = Simulation::new(&r);
        let amp = 0.05 * s_rate * support;
        for i in 0..sim.fluid.len() {
            let x = sim.fluid.pos[i];
            // A fixed pseudo-random sequence (Knuth's multiplicative hash) in [−1, 1].
            let u = |salt: u64| {
                let hsh = (i as u64 * 2 + salt).wrapping_mul(2_654_435_761) % 1_000_003;
                2.0 * hsh as f64 / 1_000_003.0 - 1.0
            };
            sim.fluid.vel[i] = [s_rate * x[1] + amp * u(0), amp * u(1)];
        }
        sim.compute_rates();
        let e2: f64 = idx
            .iter()
            .map(|&i| (sim.ws.prod[i] / exact - 1.0).powi(2))
            .sum::<f64>()
            / idx.len() as f64;
        rms.push(e2.sqrt());
    }
    println!(
        "production error under particle noise, rms: particle {:.3}, filtered {:.3}, filtered over 2 supports {:.3}",
        rms[0], rms[1], rms[2]
    );
    assert!(
        rms[0] > 0.05,
        "the noise must show in the particle gradient: {}",
        rms[0]
    );
    assert!(rms[1] < rms[0], "{rms:?}");
    assert!(rms[2] < rms[1], "{rms:?}");
}
