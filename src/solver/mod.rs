//! The simulation: state, the two-stage step, the stability guard and the run driver.

pub mod checkpoint;
pub mod counters;
mod passes;
mod run;

pub use checkpoint::{scene_hash, Checkpoint, Schedule, SolverState};
pub use counters::{Counters, Pass};
pub use passes::{correction_matrices, velocity_gradient, Workspace};
pub use run::{run, run_with, CheckpointFn, Control, FrameSink, RunSummary};

use crate::boundary::{Ghosts, WallSet, WallState};
use crate::kernel::Kernel;
use crate::neighbours::{CellList, NeighbourList};
use crate::particles::FluidParticles;
use crate::physics::diffusion::{DensityTerm, NoDiffusion};
use crate::physics::viscosity::{Eddy, Inviscid, ViscosityModel};
use crate::physics::PhysicsSet;
use crate::real::{add, dot, max_or_nan, min_or_nan, norm, scale, sub, Real, Vec2};
use crate::scene::{geometry, Integrator, Resolved};
use crate::with_kernel;
use rayon::prelude::*;

/// Why a run stopped early.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
    /// The state left the physically meaningful range.
    #[error(
        "unstable at step {step}, t = {t:.6} s: particle id {id} at ({x:.4}, {z:.4}) m: {field} = {value:.6e} (allowed {allowed}); last good frame kept on disk"
    )]
    Unphysical {
        /// Step number.
        step: u64,
        /// Time (s).
        t: Real,
        /// Stable particle id.
        id: u32,
        /// Position x (m).
        x: Real,
        /// Position z (m).
        z: Real,
        /// Offending quantity.
        field: &'static str,
        /// Its value.
        value: Real,
        /// The allowed range.
        allowed: String,
    },
    /// Writing output failed.
    #[error("output: {0}")]
    Output(String),
}

/// A running simulation.
pub struct Simulation {
    /// The scene it runs.
    pub resolved: Resolved,
    /// Terms switched on.
    pub set: PhysicsSet,
    /// Fluid particles.
    pub fluid: FluidParticles,
    /// Walls.
    pub walls: WallSet,
    /// Ghosts of the current stage.
    pub ghosts: Ghosts,
    /// Combined per-stage arrays and rates.
    pub ws: Workspace,
    cells: CellList,
    nbrs: NeighbourList,
    /// Time (s).
    pub t: Real,
    /// Steps taken.
    pub step: u64,
    /// Last time step (s).
    pub dt: Real,
    /// Largest |a| of the last force pass (m/s²).
    pub acc_max: Real,
    /// Wall penetrations corrected so far.
    pub penetrations: u64,
    /// Timing and work counters.
    pub counters: Counters,
    /// Whether `ws.drho`/`ws.vx` hold the last second-half-drift rates (leapfrog reuse).
    rates_valid: bool,
    /// Shifting scratch (concentration gradient, kernel sum); empty when shifting is off.
    shift_grad: Vec<Vec2>,
    shift_sum: Vec<Real>,
}

/// Whole-system diagnostics at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub struct Diagnostics {
    /// Time (s).
    pub t: Real,
    /// Last Δt (s).
    pub dt: Real,
    /// Steps so far.
    pub step: u64,
    /// max |v| / c.
    pub max_mach: Real,
    /// Σ m (kg/m).
    pub total_mass: Real,
    /// Σ ½ m |v|² (J/m).
    pub kinetic: Real,
    /// −Σ m g·x (J/m).
    pub potential: Real,
    /// Wall penetrations corrected so far.
    pub penetrations: u64,
    /// Ghosts in the last stage.
    pub n_ghosts: usize,
    /// max ρ/ρ0 − 1 and min ρ/ρ0 − 1.
    pub rho_range: [Real; 2],
}

impl Simulation {
    /// Set up particles and walls from a resolved scene.
    pub fn new(resolved: &Resolved) -> Self {
        let set = PhysicsSet::new(resolved);
        let s = &resolved.scene;
        let mut fluid = FluidParticles::default();
        let walls = WallSet::new(&s.walls);
        let spacing = s.fluid.spacing;
        let g = norm(s.fluid.gravity);
        for block in &s.fluid.blocks {
            let area = spacing * spacing;
            for x in geometry::fluid_points(block, spacing, &walls) {
                let p = if block.hydrostatic {
                    set.eos.p0 + s.fluid.rho0 * g * (block.max[1] - x[1])
                } else {
                    set.eos.p0
                };
                let (v, p_dyn) = match &s.fluid.initial {
                    Some(f) => f.eval(x, g),
                    None => ([0.0; 2], 0.0),
                };
                let p = p + s.fluid.rho0 * p_dyn;
                let rho = set.eos.density(p);
                fluid.id.push(fluid.pos.len() as u32);
                fluid.pos.push(x);
                fluid.vel.push(v);
                fluid.rho.push(rho);
                fluid.p.push(p);
                // The lattice volume at the initial (compressed) density: the lattice is the rest state.
                fluid.mass.push(rho * area);
            }
        }
        if let Some(m) = &set.turbulence {
            let n = fluid.len();
            fluid.turb = Some(crate::particles::TurbulenceFields {
                k: vec![m.k0; n],
                eps: vec![m.eps0; n],
                nut: vec![m.nu_t(m.k0, m.eps0); n],
            });
        }
        let ghosts = Ghosts {
            periodic: crate::boundary::Periodic::new(&s.domain),
            ..Default::default()
        };
        Self {
            walls,
            resolved: resolved.clone(),
            set,
            fluid,
            ghosts,
            ws: Workspace::default(),
            cells: CellList::default(),
            nbrs: NeighbourList::default(),
            t: 0.0,
            step: 0,
            dt: 0.0,
            acc_max: g,
            penetrations: 0,
            counters: Counters::default(),
            rates_valid: false,
            shift_grad: Vec::new(),
            shift_sum: Vec::new(),
        }
    }

    /// Stable time step from the current state:
    /// Δt = min(C h/(c + |v|max), C_ν h²/ν, C_f √(h/|a|max)).
    pub fn time_step(&self) -> Real {
        let tm = &self.resolved.scene.time;
        let h = self.set.h;
        let vmax = self.max_speed();
        let mut dt = tm.cfl * h / (self.set.eos.c + vmax);
        let mut nu = self.set.viscosity.nu();
        if let (Some(m), Some(t)) = (&self.set.turbulence, &self.fluid.turb) {
            // The eddy viscosity limits Δt like a molecular one (Morris et al. 1997).
            let nut_max = t.nut.par_iter().copied().reduce(|| 0.0, Real::max);
            nu = m.nu + nut_max;
        }
        if nu > 0.0 {
            dt = dt.min(tm.viscous_coefficient * h * h / nu);
        }
        if self.acc_max > 0.0 {
            dt = dt.min(tm.force_coefficient * (h / self.acc_max).sqrt());
        }
        dt
    }

    fn max_speed(&self) -> Real {
        self.fluid
            .vel
            .par_iter()
            .map(|v| dot(*v, *v))
            .reduce(|| 0.0, Real::max)
            .sqrt()
    }

    /// Ghosts, cell list and neighbour list for the current fluid positions at time `t`,
    /// searched within the kernel's support plus `skin` (0: the support alone).
    fn prepare_stage<K: Kernel>(&mut self, k: &K, st: &WallState, skin: Real) {
        let radius = k.support_radius() + skin;
        let c = &mut self.counters;
        c.timed(Pass::Ghosts, || {
            self.ghosts.generate(
                &self.walls,
                st,
                &self.fluid,
                radius,
                &self.set.eos,
                self.set.gravity,
            );
            self.ws.assemble(&self.fluid, &self.ghosts);
        });
        c.timed(Pass::CellList, || self.cells.build(&self.ws.pos, radius));
        c.timed(Pass::NeighbourList, || {
            self.nbrs
                .build_within(k, &self.cells, &self.ws.pos, self.fluid.len(), radius)
        });
    }

    /// Stage 2 of `time.one_search`: the stage-1 ghosts moved with their sources and the
    /// walls to `st`, the kernel re-evaluated on the stage-1 pairs.
    fn refresh_stage<K: Kernel>(&mut self, k: &K, st: &WallState) {
        let c = &mut self.counters;
        c.timed(Pass::Ghosts, || {
            self.ghosts.reposition(
                &self.walls,
                st,
                &self.fluid,
                &self.set.eos,
                self.set.gravity,
            );
            self.ws.assemble(&self.fluid, &self.ghosts);
        });
        c.timed(Pass::NeighbourList, || self.nbrs.refresh(k, &self.ws.pos));
    }

    /// The skin that covers a half drift over `dt`: no pair comes closer by more than
    /// (max |v| + max wall speed) Δt (the XSPH velocity is a convex mix of fluid velocities,
    /// a penetration correction only folds a drift back, a ghost moves with its source's
    /// mirror image and twice its wall's displacement); 10 % margin.
    fn search_skin(&self, dt: Real, states: [&WallState; 2]) -> Real {
        let wall = states
            .iter()
            .flat_map(|s| s.kin.iter().map(|k| norm(k.velocity)))
            .fold(0.0, Real::max);
        1.1 * (self.max_speed() + wall) * dt
    }

    /// Kinematics pass (correction, continuity, XSPH, density diffusion) with the flags set
    /// at compile time.
    fn kinematics<K: Kernel, const NEW_L: bool, const RATES: bool>(&mut self, k: &K) {
        match self.set.diffusion {
            Some(d) => self.kinematics_with::<K, _, NEW_L, RATES>(k, &d),
            None => self.kinematics_with::<K, _, NEW_L, RATES>(k, &NoDiffusion),
        }
        self.counters.pair_visits += self.nbrs.num_pairs() as u64;
    }

    fn kinematics_with<K: Kernel, D: DensityTerm, const NEW_L: bool, const RATES: bool>(
        &mut self,
        k: &K,
        d: &D,
    ) {
        let min_eig = self.set.renorm_min_eig.unwrap_or(0.0);
        let phi = self.set.xsph_phi.unwrap_or(0.0);
        let (renorm, xsph) = (
            self.set.renorm_min_eig.is_some(),
            self.set.xsph_phi.is_some(),
        );
        let cont = self.set.renorm_continuity;
        let (nbrs, ws) = (&self.nbrs, &mut self.ws);
        self.counters
            .timed(Pass::Kinematics, || match (renorm, xsph) {
                (true, true) => passes::kinematics_pass::<K, D, true, NEW_L, RATES, true>(
                    k, d, nbrs, ws, min_eig, cont, phi,
                ),
                (true, false) => passes::kinematics_pass::<K, D, true, NEW_L, RATES, false>(
                    k, d, nbrs, ws, min_eig, cont, phi,
                ),
                (false, true) => passes::kinematics_pass::<K, D, false, NEW_L, RATES, true>(
                    k, d, nbrs, ws, min_eig, cont, phi,
                ),
                (false, false) => passes::kinematics_pass::<K, D, false, NEW_L, RATES, false>(
                    k, d, nbrs, ws, min_eig, cont, phi,
                ),
            });
    }

    fn forces(&mut self, st: &WallState) {
        let (nbrs, ws, g) = (&self.nbrs, &mut self.ws, self.set.gravity);
        let renorm = self.set.renorm_min_eig.is_some();
        let visc = self.set.viscosity;
        let turb = self.set.turbulence;
        let min_eig = self.set.renorm_min_eig.unwrap_or(0.0);
        let w0 = with_kernel!(self.set.kernel, k => k.w(0.0));
        self.counters
            .timed(Pass::Forces, || match (turb, visc, renorm) {
                (Some(m), _, true) => {
                    let e = Eddy::new(m.nu, self.set.h);
                    passes::force_turbulence_pass::<_, true>(nbrs, ws, &e, g, min_eig, &m)
                }
                (Some(m), _, false) => {
                    let e = Eddy::new(m.nu, self.set.h);
                    passes::force_turbulence_pass::<_, false>(nbrs, ws, &e, g, min_eig, &m)
                }
                (None, ViscosityModel::None, true) => {
                    passes::force_pass::<_, false, true>(nbrs, ws, &Inviscid, g, min_eig)
                }
                (None, ViscosityModel::None, false) => {
                    passes::force_pass::<_, false, false>(nbrs, ws, &Inviscid, g, min_eig)
                }
                (None, ViscosityModel::Laminar(v), true) => {
                    passes::force_pass::<_, true, true>(nbrs, ws, &v, g, min_eig)
                }
                (None, ViscosityModel::Laminar(v), false) => {
                    passes::force_pass::<_, false, false>(nbrs, ws, &v, g, min_eig)
                }
                (None, ViscosityModel::Artificial(v), true) => {
                    passes::force_pass::<_, false, true>(nbrs, ws, &v, g, min_eig)
                }
                (None, ViscosityModel::Artificial(v), false) => {
                    passes::force_pass::<_, false, false>(nbrs, ws, &v, g, min_eig)
                }
            });
        if let Some(m) = turb {
            self.counters.timed(Pass::Turbulence, || {
                passes::turbulence_production(nbrs, ws, &m, w0)
            });
        }
        self.wall_friction(st);
        self.acc_max = self
            .ws
            .acc
            .par_iter()
            .map(|a| dot(*a, *a))
            .reduce(|| 0.0, Real::max)
            .sqrt();
        self.counters.pair_visits += self.nbrs.num_pairs() as u64;
        self.counters.force_evals += self.fluid.len() as u64;
    }

    /// Log-law friction of walls with `friction` on their first particle row (off unless a
    /// wall has it): u_τ from the row particle's tangential velocity relative to the wall,
    /// a deceleration u_τ²/Σ along the wall ([`crate::physics::wall_function`]). Positions
    /// and velocities are the force pass's (the stage-2 midpoint).
    fn wall_friction(&mut self, st: &WallState) {
        let Some(law) = self.set.wall_friction else {
            return;
        };
        let n = self.fluid.len();
        let walls = &self.walls;
        let Workspace {
            pos,
            vel_visc,
            acc,
            u_tau,
            ..
        } = &mut self.ws;
        u_tau.resize(n, -1.0);
        (&mut acc[..], &mut u_tau[..], &pos[..n], &vel_visc[..n])
            .into_par_iter()
            .for_each(|(a, ut_out, &x, &v)| {
                *ut_out = -1.0;
                let Some((s, _)) = walls.friction_row(st, x, law.row) else {
                    return;
                };
                let seg = &walls.segments[s];
                let ut = dot(sub(v, st.kin[seg.wall].velocity), seg.tangent);
                let tau = law.shear_velocity(ut, seg.friction.unwrap_or(0.0));
                *a = sub(*a, scale(seg.tangent, ut.signum() * tau * tau / law.row));
                *ut_out = tau;
            });
    }

    /// Half drift of positions and densities with the current transport velocity and Dρ/Dt;
    /// then penetration correction against the walls at `st`.
    fn drift(&mut self, half_dt: Real, st: &WallState) {
        let radius = self.set.support_radius();
        let (ws, eos, walls) = (&self.ws, &self.set.eos, &self.walls);
        let per = self.ghosts.periodic;
        // The walls' move over the half step, from their speed at its end with 10 % for a
        // paddle's acceleration (second order in Δt).
        let wall_move =
            1.1 * half_dt * st.kin.iter().map(|k| norm(k.velocity)).fold(0.0, Real::max);
        let f = &mut self.fluid;
        let corrected: u64 = self.counters.timed(Pass::Update, || {
            (&mut f.pos[..], &mut f.vel[..], &mut f.rho[..], &mut f.p[..])
                .into_par_iter()
                .zip((&ws.vx[..], &ws.drho[..]).into_par_iter())
                .map(|((x, v, rho, p), (vx, drho))| {
                    *x = add(*x, scale(*vx, half_dt));
                    per.wrap(x);
                    *rho += half_dt * drho;
                    *p = eos.pressure(*rho);
                    let depth = crossing_depth(norm(*vx) * half_dt + wall_move);
                    u64::from(walls.correct_penetration(st, radius, depth, x, v))
                })
                .sum()
        });
        self.penetrations += corrected;
    }

    /// One time step: the paper's two-stage scheme in drift–kick–drift form.
    ///
    /// Stage 1 at (xⁿ, ρⁿ, vⁿ): correction matrix, Dρ/Dt and the XSPH velocity; half drift of
    /// x and ρ. Stage 2 at the midpoint: correction matrix and forces; full velocity kick;
    /// Dρ/Dt and XSPH velocity with vⁿ⁺¹; second half drift. The (x, v) and (ρ, v) pairs are
    /// each advanced by a Störmer–Verlet step, so acoustic modes are neutrally stable for
    /// ω Δt < 2 instead of slowly amplified as in a midpoint predictor–corrector.
    pub fn step(&mut self) -> Result<(), SolverError> {
        with_kernel!(self.set.kernel, k => self.step_impl(&k))
    }

    fn step_impl<K: Kernel>(&mut self, k: &K) -> Result<(), SolverError> {
        let dt = self.time_step();
        let t0 = self.t;
        let reorder_every = self.resolved.scene.time.reorder_every.max(1) as u64;
        if self.step > 0 && self.step.is_multiple_of(reorder_every) {
            self.reorder();
        }
        let leapfrog =
            self.resolved.scene.time.integrator == Integrator::Leapfrog && self.rates_valid;
        let smooth_now = self
            .set
            .smoothing
            .is_some_and(|ps| self.step.is_multiple_of(ps.every.max(1) as u64));
        let st_half = self.walls.state(t0 + 0.5 * dt);
        let one_search =
            self.resolved.scene.time.one_search && !leapfrog && !self.ghosts.periodic.any();
        // Stage 1 (the leapfrog reuses the last half-drift rates instead).
        if !leapfrog {
            let st0 = self.walls.state(t0);
            let skin = if one_search {
                self.search_skin(dt, [&st0, &st_half])
            } else {
                0.0
            };
            self.prepare_stage(k, &st0, skin);
            if smooth_now {
                self.smooth_pressure(k, &st0);
            }
            // Stage 1's correction matrix is read only by a renormalised continuity: stage 2
            // rebuilds it for the forces, so with the plain continuity it is not formed here.
            if self.set.renorm_continuity {
                self.kinematics::<K, true, true>(k);
            } else {
                self.kinematics::<K, false, true>(k);
            }
        }
        self.drift(0.5 * dt, &st_half);
        // Stage 2.
        if one_search {
            self.refresh_stage(k, &st_half);
        } else {
            self.prepare_stage(k, &st_half, 0.0);
        }
        if leapfrog && smooth_now {
            self.smooth_pressure(k, &st_half);
        }
        // With the renormalisation, the force pass forms the midpoint's correction matrices.
        self.forces(&st_half);
        {
            let acc = &self.ws.acc;
            let vel = &mut self.fluid.vel;
            self.counters.timed(Pass::Update, || {
                vel.par_iter_mut()
                    .zip(acc.par_iter())
                    .for_each(|(v, a)| *v = add(*v, scale(*a, dt)));
            });
        }
        self.damp(dt);
        self.counters.timed(Pass::Ghosts, || {
            self.ghosts.update_state(
                &self.walls,
                &st_half,
                &self.fluid,
                &self.set.eos,
                self.set.gravity,
            );
            self.ws.assemble_velocities(&self.fluid, &self.ghosts);
        });
        self.kinematics::<K, false, true>(k);
        self.rates_valid = true;
        let st1 = self.walls.state(t0 + dt);
        self.drift(0.5 * dt, &st1);
        self.shift(k, dt, &st1);
        self.advance_turbulence(dt, &st1);
        self.t = t0 + dt;
        self.dt = dt;
        self.step += 1;
        self.counters.steps += 1;
        let t0 = std::time::Instant::now();
        let r = self.check();
        self.counters.add(Pass::Guard, t0.elapsed());
        r
    }

    /// Particle shifting after the step (off unless the scene asks for it): on the stage-2
    /// neighbour list, δr_i = −A h |v_i| Δt ∇C_i for particles away from the free surface.
    fn shift<K: Kernel>(&mut self, k: &K, dt: Real, st: &WallState) {
        let Some(sh) = self.set.shifting else { return };
        let (mut grad, mut sum) = (
            std::mem::take(&mut self.shift_grad),
            std::mem::take(&mut self.shift_sum),
        );
        passes::shifting_pass(k, &self.nbrs, &self.ws, &sh, &mut grad, &mut sum);
        let (h, radius, per, walls) = (
            self.set.h,
            self.set.support_radius(),
            self.ghosts.periodic,
            &self.walls,
        );
        let f = &mut self.fluid;
        let corrected: u64 = (&mut f.pos[..], &mut f.vel[..])
            .into_par_iter()
            .zip((&grad[..], &sum[..]).into_par_iter())
            .map(|((x, v), (g, &s))| {
                if s < sh.min_kernel_sum {
                    return 0;
                }
                let d = -sh.coefficient * h * norm(*v) * dt;
                *x = add(*x, scale(*g, d));
                per.wrap(x);
                let depth = crossing_depth(d.abs() * norm(*g));
                u64::from(walls.correct_penetration(st, radius, depth, x, v))
            })
            .sum();
        self.penetrations += corrected;
        (self.shift_grad, self.shift_sum) = (grad, sum);
    }

    /// Damping zones (none unless the scene lists them): relax velocities after the kick, at
    /// the midpoint positions the kick used.
    fn damp(&mut self, dt: Real) {
        if self.set.damping.is_empty() {
            return;
        }
        let (zones, pos) = (&self.set.damping, &self.ws.pos);
        self.counters.timed(Pass::Update, || {
            self.fluid
                .vel
                .par_iter_mut()
                .zip(pos.par_iter())
                .for_each(|(v, x)| {
                    let f: Real = zones.iter().map(|z| z.factor(*x, dt)).product();
                    *v = scale(*v, f);
                });
        });
    }

    /// k and ε over the step with the midpoint rates of the force pass; then the length-scale
    /// bound, if on, at the new positions (walls at `st`).
    fn advance_turbulence(&mut self, dt: Real, st: &WallState) {
        let (Some(m), Some(t)) = (&self.set.turbulence, &mut self.fluid.turb) else {
            return;
        };
        let (ws, walls, pos) = (&self.ws, &self.walls, &self.fluid.pos[..]);
        let law = self.set.wall_friction;
        self.counters.timed(Pass::Update, || {
            (&mut t.k[..], &mut t.eps[..], &mut t.nut[..])
                .into_par_iter()
                .zip((&ws.prod[..], &ws.diff_k[..], &ws.diff_eps[..]).into_par_iter())
                .zip((&ws.inv[..], pos).into_par_iter())
                .enumerate()
                .for_each(|(i, (((k, e, nut), (&p, &dk, &de)), (&inv, &x)))| {
                    [*k, *e] = m.advance(*k, *e, p, dk, de, dt);
                    if m.length_bound.is_some() {
                        *e = m.bounded_eps(*k, *e, walls.distance(st, x));
                    }
                    // A friction wall's first row: the log layer's k and ε (Dirichlet).
                    if let Some(law) = &law {
                        if ws.u_tau[i] >= 0.0 {
                            let [ke, ee] = law.equilibrium(ws.u_tau[i], m.c_mu);
                            *k = ke.max(m.k_min);
                            *e = ee.max(m.eps_min);
                        }
                    }
                    *nut = m.eddy_viscosity(*k, *e, inv);
                });
        });
    }

    /// Evaluate Dρ/Dt, the XSPH velocity, the correction matrices and the accelerations at the
    /// current state without advancing it (into [`Simulation::ws`]); for tests and probes.
    pub fn compute_rates(&mut self) {
        with_kernel!(self.set.kernel, k => {
            let st = self.walls.state(self.t);
            self.prepare_stage(&k, &st, 0.0);
            self.kinematics::<_, true, true>(&k);
            self.forces(&st);
        })
    }

    /// Smoothing of p − p_h on the current neighbour list; ghosts and workspace follow.
    fn smooth_pressure<K: Kernel>(&mut self, k: &K, st: &WallState) {
        let Some(ps) = self.set.smoothing else { return };
        let (nbrs, ws, eos) = (&self.nbrs, &self.ws, &self.set.eos);
        let fluid = &mut self.fluid;
        self.counters.timed(Pass::Smoothing, || {
            passes::smoothing_pass(k, nbrs, ws, &ps, eos, fluid)
        });
        self.ghosts.update_state(
            &self.walls,
            st,
            &self.fluid,
            &self.set.eos,
            self.set.gravity,
        );
        self.ws.assemble_pressure(&self.fluid, &self.ghosts);
    }

    /// Reorder fluid particles into cell order (memory locality of the pair loops). The order
    /// comes from the current positions, not the last stage's list, so that a run resumed from
    /// a checkpoint reorders exactly as an uninterrupted one.
    fn reorder(&mut self) {
        let n = self.fluid.len();
        if n == 0 {
            return;
        }
        self.cells.build(&self.fluid.pos, self.set.support_radius());
        let order = self.cells.cell_order().to_vec();
        debug_assert_eq!(order.len(), n);
        self.fluid.reorder(&order);
        // The leapfrog's stored rates are per particle: they follow the permutation.
        if self.ws.vx.len() == n {
            self.ws.vx = order.iter().map(|&o| self.ws.vx[o as usize]).collect();
            self.ws.drho = order.iter().map(|&o| self.ws.drho[o as usize]).collect();
        }
    }

    /// The stability guard: NaN/Inf, Mach number, density band, domain.
    pub fn check(&self) -> Result<(), SolverError> {
        let g = &self.resolved.scene.guard;
        let dom = &self.resolved.scene.domain;
        let c = self.set.eos.c;
        let rho0 = self.set.eos.rho0;
        let f = &self.fluid;
        // First offending particle by index, so the report is the same on any thread count.
        let bad = (0..f.len()).into_par_iter().find_first(|&i| {
            let (x, v, r) = (f.pos[i], f.vel[i], f.rho[i]);
            !(x[0].is_finite()
                && x[1].is_finite()
                && v[0].is_finite()
                && v[1].is_finite()
                && r.is_finite())
                || norm(v) > g.max_mach * c
                || r < g.density_band[0] * rho0
                || r > g.density_band[1] * rho0
                || x[0] < dom.min[0]
                || x[0] > dom.max[0]
                || x[1] < dom.min[1]
                || x[1] > dom.max[1]
        });
        let Some(i) = bad else {
            return self.check_turbulence();
        };
        let (x, v, r) = (f.pos[i], f.vel[i], f.rho[i]);
        let (field, value, allowed) = if !(x[0].is_finite() && x[1].is_finite()) {
            (
                "position",
                if x[0].is_finite() { x[1] } else { x[0] },
                "finite".to_string(),
            )
        } else if !(v[0].is_finite() && v[1].is_finite()) {
            (
                "velocity",
                if v[0].is_finite() { v[1] } else { v[0] },
                "finite".to_string(),
            )
        } else if !r.is_finite() {
            ("density", r, "finite".to_string())
        } else if norm(v) > g.max_mach * c {
            (
                "Mach number |v|/c",
                norm(v) / c,
                format!("≤ guard.max_mach = {}", g.max_mach),
            )
        } else if r < g.density_band[0] * rho0 || r > g.density_band[1] * rho0 {
            (
                "density ratio rho/rho0",
                r / rho0,
                format!(
                    "guard.density_band = [{}, {}]",
                    g.density_band[0], g.density_band[1]
                ),
            )
        } else {
            (
                "position (outside domain)",
                if x[0] < dom.min[0] || x[0] > dom.max[0] {
                    x[0]
                } else {
                    x[1]
                },
                format!(
                    "domain x ∈ [{}, {}], z ∈ [{}, {}]",
                    dom.min[0], dom.max[0], dom.min[1], dom.max[1]
                ),
            )
        };
        Err(SolverError::Unphysical {
            step: self.step,
            t: self.t,
            id: f.id[i],
            x: x[0],
            z: x[1],
            field,
            value,
            allowed,
        })
    }

    /// k and ε finite (they are floored, so never negative).
    fn check_turbulence(&self) -> Result<(), SolverError> {
        let Some(t) = &self.fluid.turb else {
            return Ok(());
        };
        let bad = (0..t.k.len())
            .into_par_iter()
            .find_first(|&i| !(t.k[i].is_finite() && t.eps[i].is_finite()));
        let Some(i) = bad else { return Ok(()) };
        let (field, value) = if t.k[i].is_finite() {
            ("turbulence dissipation eps", t.eps[i])
        } else {
            ("turbulent kinetic energy k", t.k[i])
        };
        let x = self.fluid.pos[i];
        Err(SolverError::Unphysical {
            step: self.step,
            t: self.t,
            id: self.fluid.id[i],
            x: x[0],
            z: x[1],
            field,
            value,
            allowed: "finite".into(),
        })
    }

    /// Diagnostics of the current state (fixed-order sums: reproducible).
    pub fn diagnostics(&self) -> Diagnostics {
        let f = &self.fluid;
        let g: Vec2 = self.set.gravity;
        let (mut m, mut ke, mut pe, mut vmax, mut rmin, mut rmax) =
            (0.0, 0.0, 0.0, 0.0, Real::MAX, Real::MIN);
        for i in 0..f.len() {
            let (mi, v, x) = (f.mass[i], f.vel[i], f.pos[i]);
            m += mi;
            ke += 0.5 * mi * dot(v, v);
            pe -= mi * dot(g, x);
            // NaN-keeping folds: a NaN state must not read as a bounded one.
            vmax = max_or_nan(vmax, dot(v, v));
            rmin = min_or_nan(rmin, f.rho[i]);
            rmax = max_or_nan(rmax, f.rho[i]);
        }
        let rho0 = self.set.eos.rho0;
        Diagnostics {
            t: self.t,
            dt: self.dt,
            step: self.step,
            max_mach: vmax.sqrt() / self.set.eos.c,
            total_mass: m,
            kinetic: ke,
            potential: pe,
            penetrations: self.penetrations,
            n_ghosts: self.ghosts.len(),
            rho_range: [rmin / rho0 - 1.0, rmax / rho0 - 1.0],
        }
    }

    /// Pairs in the current neighbour list.
    pub fn num_pairs(&self) -> usize {
        self.nbrs.num_pairs()
    }
}

/// The deepest a particle can be behind a wall after a move of `step` (its own and the
/// wall's): the move itself, with a relative margin for the round-off of the mirror.
fn crossing_depth(step: Real) -> Real {
    step * (1.0 + 1e-9) + 1e-12
}
