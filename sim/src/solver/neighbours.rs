//! Fluid neighbours with cached kernel gradients; densities and DFSPH factors.

use integrals::Kernel;
use rayon::prelude::*;

use crate::geometry::V2;
use crate::scene::BoundaryModel;

use super::{Sim, BLOCK};

/// Neighbours of the particles of one block (compressed rows).
#[derive(Debug, Default, Clone)]
pub(super) struct NbBlock {
    pub off: Vec<u32>,
    pub j: Vec<u32>,
    /// `m_j ∇Wᵢⱼ`.
    pub mg: Vec<V2>,
}

impl NbBlock {
    /// The neighbours of particle `local` of the block.
    #[inline]
    pub fn range(&self, local: usize) -> std::ops::Range<usize> {
        self.off[local] as usize..self.off[local + 1] as usize
    }
}

impl<K: Kernel> Sim<K> {
    /// Fluid neighbours with cached kernel gradients; densities and DFSPH factors.
    pub(super) fn fluid_neighbours(&mut self) {
        let h = self.h;
        let inv_h = 1.0 / h;
        let h2 = h * h;
        let fluid = &mut self.fluid;
        let mass = &fluid.mass;
        let rho0 = self.rho0;
        let beta_mirror = self.model == BoundaryModel::Mirror;
        let w0 = K::w(0.0) * inv_h * inv_h;
        let scale = fluid.nominal_mass * fluid.nominal_mass * inv_h.powi(6);
        let x = &fluid.x;
        let grid = &self.grid;
        let gb_all = &self.wall.gb;
        let periodic = self.periodic;
        let m0b_all = &self.wall.m0b;
        self.nb
            .par_iter_mut()
            .zip(fluid.rho.par_chunks_mut(BLOCK))
            .zip(self.scratch.alpha.par_chunks_mut(BLOCK))
            .zip(fluid.neighbours.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, (((nb, rho), alpha), count))| {
                nb.off.clear();
                nb.j.clear();
                nb.mg.clear();
                let start = b * BLOCK;
                for l in 0..rho.len() {
                    let i = start + l;
                    nb.off.push(nb.j.len() as u32);
                    let xi = x[i];
                    let mi = mass[i];
                    let mut wsum = mi * w0;
                    let mut gsum = V2::zeros();
                    let mut g2 = 0.0;
                    // (The particle's images across a periodic seam: the first is itself.)
                    for (k, shift) in periodic.images(xi, h).iter().enumerate() {
                        let xs = if k == 0 { xi } else { xi + shift };
                        for range in grid.rows(xs) {
                            for j in range {
                                let d = xs - x[j];
                                let r2 = d.norm_squared();
                                if r2 >= h2 || j == i {
                                    continue;
                                }
                                let r = r2.sqrt();
                                let q = r * inv_h;
                                let mj = mass[j];
                                wsum += mj * K::w(q) * inv_h * inv_h;
                                let grad = if r > 0.0 {
                                    d * (K::dw(q) * inv_h * inv_h * inv_h / r)
                                } else {
                                    V2::zeros()
                                };
                                let mg = grad * mj;
                                gsum += mg;
                                g2 += mj * grad.norm_squared();
                                nb.j.push(j as u32);
                                nb.mg.push(mg);
                            }
                        }
                    }
                    count[l] = nb.j.len() as u32 - nb.off[l];
                    let rho_i = wsum + rho0 * m0b_all[i];
                    rho[l] = rho_i;
                    let gb = gb_all[i];
                    let s = gsum + gb;
                    let mut denom = s.norm_squared() + mi * g2;
                    if beta_mirror {
                        // The mirrored boundary pressure doubles the wall's response to κᵢ.
                        denom += (rho_i * rho_i / (rho0 * rho0)) * s.dot(&gb).max(0.0);
                    }
                    alpha[l] = if denom > 1e-12 * scale {
                        1.0 / denom
                    } else {
                        0.0
                    };
                }
                nb.off.push(nb.j.len() as u32);
            });
    }
}
