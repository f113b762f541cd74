//! Ghost particles: fluid particles within the support radius of a wall, mirrored across it.
//!
//! Ghost velocity gives the Dirichlet condition, ghost pressure the Neumann condition
//! ∂p/∂n = ρ (g − a_wall)·n, so that a fluid at rest under gravity sees the hydrostatic
//! pressure continued into the wall and no spurious wall force.
//!
//! Two ghost velocities are kept: `vel_cont` mirrors only the normal component (used in the
//! continuity equation and XSPH, where a no-slip mirror would make the first fluid row
//! "see" a shear that compresses it), `vel_visc` applies the wall's own condition
//! (used in the viscous/turbulent stress term, where the no-slip condition belongs).

use super::walls::{WallSet, WallState};
use crate::particles::FluidParticles;
use crate::physics::eos::LinearEos;
use crate::real::{add, dot, scale, sub, Real, Vec2};
use crate::scene::WallCondition;
use rayon::prelude::*;

/// Ghost particle arrays (rebuilt each stage).
#[derive(Debug, Clone, Default)]
pub struct Ghosts {
    /// Position (m).
    pub pos: Vec<Vec2>,
    /// Velocity seen by continuity and XSPH (normal component mirrored).
    pub vel_cont: Vec<Vec2>,
    /// Velocity seen by the viscous term (the wall's condition).
    pub vel_visc: Vec<Vec2>,
    /// Density from the ghost pressure through the state equation.
    pub rho: Vec<Real>,
    /// Pressure with the hydrostatic (and wall-acceleration) correction.
    pub p: Vec<Real>,
    /// Mass (that of the source particle).
    pub mass: Vec<Real>,
    /// Index of the source fluid particle.
    pub source: Vec<u32>,
    /// How it was made: segment index, or `n_segments + corner index` for point reflections.
    pub xform: Vec<u32>,
}

impl Ghosts {
    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Rebuild the ghosts of `fluid` for walls at state `st`: positions, then properties.
    pub fn generate(
        &mut self,
        walls: &WallSet,
        st: &WallState,
        fluid: &FluidParticles,
        radius: Real,
        eos: &LinearEos,
        gravity: Vec2,
    ) {
        const GEN_CHUNK: usize = 1024;
        let nseg = walls.segments.len();
        let parts: Vec<Vec<(Vec2, u32, u32)>> = fluid
            .pos
            .par_chunks(GEN_CHUNK)
            .enumerate()
            .map(|(c, xs)| {
                let mut out = Vec::new();
                for (k, &x) in xs.iter().enumerate() {
                    let i = (c * GEN_CHUNK + k) as u32;
                    for s in 0..nseg {
                        let (d, _) = walls.signed_distance(s, st, x);
                        if d > 0.0 && d < radius {
                            let g = sub(x, scale(walls.segments[s].normal, 2.0 * d));
                            if walls.in_zone(s, st, g) {
                                out.push((g, i, s as u32));
                            }
                        }
                    }
                    for (ci, corner) in walls.corners.iter().enumerate() {
                        let off = st.kin[corner.moves_with].displacement;
                        let v = add(corner.vertex, off);
                        let r = sub(x, v);
                        if dot(r, r) < radius * radius {
                            let g = sub(v, r);
                            let gi = sub(g, v);
                            if dot(gi, walls.segments[corner.seg_in].tangent) > 0.0
                                && dot(gi, walls.segments[corner.seg_out].tangent) < 0.0
                            {
                                out.push((g, i, (nseg + ci) as u32));
                            }
                        }
                    }
                }
                out
            })
            .collect();
        let n: usize = parts.iter().map(Vec::len).sum();
        self.pos.clear();
        self.source.clear();
        self.xform.clear();
        self.pos.reserve(n);
        for part in parts {
            for (g, i, x) in part {
                self.pos.push(g);
                self.source.push(i);
                self.xform.push(x);
            }
        }
        self.mass.clear();
        self.mass
            .extend(self.source.iter().map(|&i| fluid.mass[i as usize]));
        self.update_state(walls, st, fluid, eos, gravity);
    }

    /// Recompute velocities, pressures and densities from the (updated) fluid state,
    /// keeping positions. Used after the velocity kick, when positions have not moved.
    pub fn update_state(
        &mut self,
        walls: &WallSet,
        st: &WallState,
        fluid: &FluidParticles,
        eos: &LinearEos,
        gravity: Vec2,
    ) {
        let n = self.pos.len();
        self.vel_cont.resize(n, [0.0; 2]);
        self.vel_visc.resize(n, [0.0; 2]);
        self.p.resize(n, 0.0);
        self.rho.resize(n, 0.0);
        let nseg = walls.segments.len();
        (
            &mut self.vel_cont[..],
            &mut self.vel_visc[..],
            &mut self.p[..],
            &mut self.rho[..],
        )
            .into_par_iter()
            .zip(self.pos.par_iter())
            .zip(self.source.par_iter().zip(self.xform.par_iter()))
            .for_each(|(((vc, vv, p, rho), &g), (&src, &xf))| {
                let i = src as usize;
                let xf = xf as usize;
                let (wall, normal) = if xf < nseg {
                    (walls.segments[xf].wall, Some(walls.segments[xf].normal))
                } else {
                    (walls.corners[xf - nseg].moves_with, None)
                };
                let kin = &st.kin[wall];
                let rel = sub(fluid.vel[i], kin.velocity);
                match normal {
                    Some(nrm) => {
                        let mirrored = sub(rel, scale(nrm, 2.0 * dot(rel, nrm)));
                        *vc = add(kin.velocity, mirrored);
                        *vv = match walls.segments[xf].condition {
                            WallCondition::NoSlip => sub(kin.velocity, rel),
                            WallCondition::FreeSlip => *vc,
                        };
                    }
                    None => {
                        *vc = sub(kin.velocity, rel);
                        *vv = *vc;
                    }
                }
                let dx = sub(g, fluid.pos[i]);
                *p = fluid.p[i] + fluid.rho[i] * dot(sub(gravity, kin.acceleration), dx);
                *rho = eos.density(*p);
            });
    }
}
