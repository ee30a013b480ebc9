//! The non-pressure forces, one unit each: [`Gravity`], [`Viscosity`] (paper eq. 57) and
//! [`WallFriction`] (eq. 54), or for no-slip walls [`NoSlip`] (Brookshaw's Laplacian and the
//! exact viscous wall term) instead of the last two, summed per particle in that order into
//! the accelerations the step applies before the pressure solve.

use integrals::Kernel;
use rayon::prelude::*;

use crate::geometry::V2;
use crate::scene::Scene;

use super::{Sim, BLOCK};

mod no_slip;
mod viscosity;
mod wall_friction;

pub use no_slip::NoSlip;
pub use viscosity::Viscosity;
pub use wall_friction::WallFriction;

/// `2(d + 2)` in two dimensions (paper eq. 56).
const LAPLACE: f64 = 8.0;

/// A uniform gravity field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    /// The acceleration.
    pub g: V2,
    /// A body force (acceleration) added to it in the momentum equation only.
    pub body: V2,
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
    /// No-slip walls: the fluid's viscosity by Brookshaw's Laplacian and the exact viscous wall
    /// term (instead of `viscosity` and `wall_friction`, then inactive).
    pub no_slip: Option<NoSlip>,
}

impl Forces {
    /// The scene's gravity, viscosity and wall friction.
    pub fn new(scene: &Scene) -> Forces {
        // (The scene checked that the kernel has a Laplacian twin.)
        let lap = match scene.kernel {
            integrals::kernels::KernelChoice::Compact(k) => k.laplacian(),
            integrals::kernels::KernelChoice::Gaussian(_) => None,
        };
        let no_slip = match (scene.no_slip, lap) {
            (true, Some(lap)) => Some(NoSlip {
                nu: scene.viscosity,
                lap,
            }),
            _ => None,
        };
        Forces {
            gravity: Gravity {
                g: scene.gravity,
                body: scene.body_force,
            },
            viscosity: Viscosity {
                nu: if no_slip.is_some() {
                    0.0
                } else {
                    scene.viscosity
                },
            },
            wall_friction: WallFriction {
                nu: scene.wall_friction,
            },
            no_slip,
        }
    }
}

impl<K: Kernel> Sim<K> {
    /// Non-pressure accelerations into the scratch `acc`: gravity, viscosity (eq. 57) and wall
    /// friction.
    pub(super) fn non_pressure(&mut self, dt: f64) {
        let h2 = self.h * self.h;
        let h = self.h;
        let Forces {
            gravity,
            viscosity,
            wall_friction,
            no_slip,
        } = self.forces;
        let f = &self.fluid;
        let (x, v, rho, mass) = (&f.x, &f.v, &f.rho, &f.mass);
        let contacts = &self.contacts;
        let periodic = &self.periodic;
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
                let bc = &contacts[b];
                for (l, a) in acc.iter_mut().enumerate() {
                    let i = b * BLOCK + l;
                    let mut ai = gravity.g;
                    if gravity.body != V2::zeros() {
                        ai += gravity.body;
                    }
                    if viscosity.active() {
                        ai += viscosity.accel(i, blk.range(l), blk, x, v, rho, h2, periodic);
                    }
                    if wall_friction.active() && wd[i].is_finite() {
                        let slip = v[i] - wall.velocity_at(solids, i, x[i]);
                        wall_friction.add(&mut ai, slip, gb[i] / rho0, wd[i], h2, dt);
                    }
                    if let Some(ns) = &no_slip {
                        ai += ns.fluid_accel(i, blk.range(l), blk, x, v, rho, mass, h, periodic);
                        let (kappa, sum) = bc.visc_sums[l];
                        if kappa != 0.0 {
                            ai += ns.wall_accel(kappa, sum, v[i], h, dt);
                        }
                    }
                    *a = ai;
                }
            });
    }
}
