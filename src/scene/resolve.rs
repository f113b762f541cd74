//! The quantities a checked scene implies (h, the particle mass, the step bounds), derived in
//! one place from the scene and what checking it found.
use super::validate::Facts;
use super::{Derived, Scene, Viscosity};
use crate::real::{norm, Real};

/// The derived quantities of a scene that [`super::validate::validate`] accepted.
pub fn derive(s: &Scene, facts: Facts) -> Derived {
    let (f, t) = (&s.fluid, &s.time);
    let g = norm(f.gravity);
    let h = s.physics.hdx * f.spacing;
    let nu = match s.physics.viscosity {
        Some(Viscosity::Laminar) => f.kinematic_viscosity,
        _ => 0.0,
    };
    let reference_level = s
        .physics
        .pressure_smoothing
        .as_ref()
        .and_then(|p| p.reference_level)
        .unwrap_or(facts.top);
    Derived {
        h,
        support_radius: 2.0 * h,
        particle_mass: f.rho0 * f.spacing * f.spacing,
        n_fluid: facts.n_fluid,
        dt_acoustic: t.cfl * h / f.sound_speed,
        dt_viscous: if nu > 0.0 {
            t.viscous_coefficient * h * h / nu
        } else {
            Real::INFINITY
        },
        dt_force: if g > 0.0 {
            t.force_coefficient * (h / g).sqrt()
        } else {
            Real::INFINITY
        },
        expected_mach: facts.expected_mach,
        reference_level,
    }
}
