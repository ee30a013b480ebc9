//! The non-pressure forces, one unit each: [`Gravity`], [`Viscosity`] (paper eq. 57) and
//! [`WallFriction`] (eq. 54), summed per particle in that order into the accelerations the
//! step applies before the pressure solve.

use integrals::Kernel;
use rayon::prelude::*;

use crate::geometry::V2;
use crate::scene::Scene;

use super::{Sim, BLOCK};

mod viscosity;
mod wall_friction;

pub use viscosity::Viscosity;
pub use wall_friction::WallFriction;

/// `2(d + 2)` in two dimensions (paper eq. 56).
const LAPLACE: f64 = 8.0;

/// A uniform gravity field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    /// The acceleration.
    pub g: V2,
}

/// The non-pressure forces of a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// Gravity.
    pub gravity: Gravity,
    /// Fluid viscosity.
    pub viscosity: Viscosity,
    /// Friction at the walls.
    pub wall_friction: WallFriction,
}

impl Forces {
    /// The scene's gravity, viscosity and wall friction.
    pub fn new(scene: &Scene) -> Forces {
        Forces {
            gravity: Gravity { g: scene.gravity },
            viscosity: Viscosity {
                nu: scene.viscosity,
            },
            wall_friction: WallFriction {
                nu: scene.wall_friction,
            },
        }
    }
}

impl<K: Kernel> Sim<K> {
    /// Non-pressure accelerations into the scratch `acc`: gravity, viscosity (eq. 57) and wall
    /// friction.
    pub(super) fn non_pressure(&mut self, dt: f64) {
        let h2 = self.h * self.h;
        let Forces {
            gravity,
            viscosity,
            wall_friction,
        } = self.forces;
        let f = &self.fluid;
        let (x, v, rho) = (&f.x, &f.v, &f.rho);
        let (wall, solids) = (&self.wall, &self.solids);
        let (gb, wd) = (&wall.gb, &wall.dist);
        let rho0 = self.rho0;
        let nb = &self.nb;
        self.scratch
            .acc
            .par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, acc)| {
                let blk = &nb[b];
                for (l, a) in acc.iter_mut().enumerate() {
                    let i = b * BLOCK + l;
                    let mut ai = gravity.g;
                    if viscosity.active() {
                        ai += viscosity.accel(i, blk.range(l), blk, x, v, rho, h2);
                    }
                    if wall_friction.active() && wd[i].is_finite() {
                        let slip = v[i] - wall.velocity_at(solids, i, x[i]);
                        wall_friction.add(&mut ai, slip, gb[i] / rho0, wd[i], h2, dt);
                    }
                    *a = ai;
                }
            });
    }
}
