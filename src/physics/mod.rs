//! Physics terms: small pieces with per-pair functions that the solver's passes combine.
//!
//! The scene builds a [`PhysicsSet`] once; the solver matches on it once per pass and calls
//! a loop monomorphised on the chosen terms, so a term that is off costs nothing per pair.

pub mod damping;
pub mod diffusion;
pub mod eos;
pub mod shifting;
pub mod smoothing;
pub mod turbulence;
pub mod viscosity;
pub mod wall_function;

use crate::kernel::{AnyKernel, Kernel};
use crate::real::{Real, Vec2};
use crate::scene::{self, Resolved};
use eos::LinearEos;
use viscosity::ViscosityModel;

/// The terms a scene switched on, with their constants precomputed.
#[derive(Debug, Clone)]
pub struct PhysicsSet {
    /// Smoothing kernel.
    pub kernel: AnyKernel,
    /// Smoothing length h (m).
    pub h: Real,
    /// State equation.
    pub eos: LinearEos,
    /// Gravity (m/s²).
    pub gravity: Vec2,
    /// Renormalisation threshold on the smallest eigenvalue of B; `None`: plain gradients.
    pub renorm_min_eig: Option<Real>,
    /// Renormalise the continuity equation's gradient as well (when renormalisation is on).
    pub renorm_continuity: bool,
    /// XSPH φ; `None`: off.
    pub xsph_phi: Option<Real>,
    /// Viscous term.
    pub viscosity: ViscosityModel,
    /// Pressure smoothing of p − p_h: (every N steps, reference level).
    pub smoothing: Option<smoothing::PressureSmoothing>,
    /// k-ε turbulence; `None`: off (no k, ε, ν_T arrays, no turbulence pass).
    pub turbulence: Option<turbulence::KEpsilon>,
    /// Particle shifting; `None`: off.
    pub shifting: Option<shifting::Shifting>,
    /// δ-SPH density diffusion; `None`: off (the paper's scheme).
    pub diffusion: Option<diffusion::DeltaSph>,
    /// Damping zones (empty: none).
    pub damping: Vec<damping::DampingZone>,
    /// The log law of walls with `friction`; `None` when no wall has it.
    pub wall_friction: Option<wall_function::LogLaw>,
}

impl PhysicsSet {
    /// Build from a resolved scene.
    pub fn new(r: &Resolved) -> Self {
        let s = &r.scene;
        let h = r.derived.h;
        let eos = LinearEos::new(
            s.fluid.rho0,
            s.fluid.sound_speed,
            s.fluid.background_pressure,
        );
        let viscosity = match &s.physics.viscosity {
            None => ViscosityModel::None,
            Some(scene::Viscosity::Laminar) => {
                ViscosityModel::Laminar(viscosity::Laminar::new(s.fluid.kinematic_viscosity, h))
            }
            Some(scene::Viscosity::Artificial {
                alpha,
                approaching_only,
            }) => ViscosityModel::Artificial(viscosity::Artificial::new(
                *alpha,
                s.fluid.sound_speed,
                h,
                *approaching_only,
            )),
        };
        Self {
            kernel: AnyKernel::new(s.physics.kernel, h),
            h,
            eos,
            gravity: s.fluid.gravity,
            renorm_min_eig: s.physics.renormalisation.as_ref().map(|r| r.min_eigenvalue),
            renorm_continuity: s.physics.renormalisation.as_ref().is_some_and(|r| r.continuity),
            xsph_phi: s.physics.xsph.as_ref().map(|x| x.phi),
            viscosity,
            smoothing: s.physics.pressure_smoothing.as_ref().map(|ps| {
                smoothing::PressureSmoothing {
                    every: ps.every,
                    rho0: s.fluid.rho0,
                    gravity: s.fluid.gravity,
                    reference_level: r.derived.reference_level,
                }
            }),
            turbulence: s
                .physics
                .turbulence
                .as_ref()
                .map(|t| {
                    turbulence::KEpsilon::new(t, s.fluid.kinematic_viscosity, h, s.fluid.spacing)
                }),
            shifting: s.physics.shifting.as_ref().map(|sh| shifting::Shifting {
                coefficient: sh.coefficient,
                min_kernel_sum: sh.min_kernel_sum,
                w_ref: crate::with_kernel!(AnyKernel::new(s.physics.kernel, h), k => k.w(s.fluid.spacing)),
            }),
            damping: s
                .physics
                .damping
                .iter()
                .map(|z| damping::DampingZone::new(z.start, z.end, z.rate))
                .collect(),
            wall_friction: s.walls.iter().any(|w| w.friction.is_some()).then(|| {
                wall_function::LogLaw::new(s.fluid.spacing, s.fluid.kinematic_viscosity)
            }),
            diffusion: s.physics.density_diffusion.as_ref().map(|d| {
                diffusion::DeltaSph::new(
                    d.delta,
                    h,
                    s.fluid.sound_speed,
                    s.fluid.rho0,
                    s.fluid.gravity,
                )
            }),
        }
    }

    /// Support radius of the kernel (m).
    pub fn support_radius(&self) -> Real {
        crate::with_kernel!(self.kernel, k => k.support_radius())
    }
}
