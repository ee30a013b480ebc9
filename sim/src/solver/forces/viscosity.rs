//! Viscosity by the SPH Laplacian of paper eq. 57, with the pair's mean density.

use crate::geometry::{P2, V2};

use super::super::neighbours::NbBlock;
use super::LAPLACE;

/// `aᵢ = 2(d+2) ν Σⱼ (2mⱼ/(ρᵢ + ρⱼ)) (vᵢⱼ·xᵢⱼ)/(|xᵢⱼ|² + 0.01h²) ∇Wᵢⱼ` (paper eq. 57, its
/// `mⱼ/ρⱼ` with the pair's mean density, as the no-slip walls' Brookshaw form has it): the
/// force `mᵢ aᵢ` is then antisymmetric in each pair, and central, so the viscosity moves no
/// momentum, linear or angular, in or out of the fluid (with `1/ρⱼ` a particle at the free
/// surface, less dense than its neighbours inside, would push them harder than they push it:
/// the dam break's momentum would be off by up to 2e-3 of a step's impulse).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viscosity {
    /// Kinematic viscosity `ν`.
    pub nu: f64,
}

impl Viscosity {
    /// Whether there is any.
    #[inline]
    pub fn active(&self) -> bool {
        self.nu > 0.0
    }

    /// The acceleration of particle `i`, whose neighbours are `range` of `blk`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(in crate::solver) fn accel(
        &self,
        i: usize,
        range: std::ops::Range<usize>,
        blk: &NbBlock,
        x: &[P2],
        v: &[V2],
        rho: &[f64],
        h2: f64,
        periodic: &crate::periodic::Periodic,
    ) -> V2 {
        let mut s = V2::zeros();
        for k in range {
            let j = blk.j[k] as usize;
            let xij = periodic.wrap(x[i] - x[j]);
            let vij = v[i] - v[j];
            let rho_ij = rho[i] + rho[j];
            s += blk.mg[k] * (vij.dot(&xij) / (rho_ij * (xij.norm_squared() + 0.01 * h2)));
        }
        s * (2.0 * LAPLACE * self.nu)
    }
}
