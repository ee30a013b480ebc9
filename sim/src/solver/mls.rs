//! The MLS boundary pressures (Band et al. 2018): the linear fits of the fluid pressures around
//! each particle's closest wall point (mls-contact) or at the wall vertices near the fluid
//! (mls-barycentric).

use integrals::Kernel;
use rayon::prelude::*;

use crate::boundary::{mls_plane, MlsPlaneTerm, MlsTerm};
use crate::geometry::{P2, V2};
use crate::scene::BoundaryModel;

use super::{kernel_w, Sim, Solid, BLOCK};

/// The wall vertices some contact's triangle uses (mls-barycentric): their MLS terms, and the
/// pressure of each in the current iterate.
#[derive(Debug)]
pub(super) struct Vertices {
    /// `(solid, vertex)` of each active slot.
    pub active: Vec<(u32, u32)>,
    /// Per solid and vertex: its slot in `active`, or `u32::MAX`.
    pub slot: Vec<Vec<u32>>,
    /// The MLS terms of slot `s`: `mls[off[s]..off[s + 1]]`.
    pub off: Vec<u32>,
    pub mls: Vec<MlsTerm>,
    /// The MLS pressure of each slot.
    pub p: Vec<f64>,
}

impl Vertices {
    /// No active vertex among those of `solids`.
    pub fn new(solids: &[Solid]) -> Vertices {
        Vertices {
            active: Vec::new(),
            slot: solids
                .iter()
                .map(|s| vec![u32::MAX; s.mesh.vertices.len()])
                .collect(),
            off: Vec::new(),
            mls: Vec::new(),
            p: Vec::new(),
        }
    }
}

impl<K: Kernel> Sim<K> {
    /// The boundary pressure at each point, as the walls see it: the linear MLS extrapolation
    /// (Band et al. 2018) of the density solver's fluid pressures within `h`, clamped at zero.
    pub fn mls_pressure(&self, points: &[P2]) -> Vec<f64> {
        let press = self.fluid.pressure();
        let (mut samples, mut plane, mut terms) = (Vec::new(), Vec::new(), Vec::new());
        points
            .iter()
            .map(|&xb| {
                self.mls_at(xb, &mut samples, &mut plane, &mut terms);
                terms
                    .iter()
                    .map(|t| t.c * press[t.j as usize])
                    .sum::<f64>()
                    .max(0.0)
            })
            .collect()
    }

    /// MLS extrapolation weights of the pressure at `xb` (fluid particles within `h`).
    fn mls_at(
        &self,
        xb: P2,
        samples: &mut Vec<(u32, V2, f64)>,
        plane: &mut Vec<MlsPlaneTerm>,
        out: &mut Vec<MlsTerm>,
    ) {
        self.mls_samples(xb, samples);
        mls_plane(samples, self.h, plane);
        out.clear();
        out.extend(plane.iter().map(|t| MlsTerm { j: t.j, c: t.c[0] }));
    }

    /// The samples of an MLS fit around `xb`: fluid particles within `h`, weighted by
    /// `W(|x_j − xb|) m_j/ρ_j`.
    fn mls_samples(&self, xb: P2, samples: &mut Vec<(u32, V2, f64)>) {
        let inv_h = 1.0 / self.h;
        let h2 = self.h * self.h;
        let f = &self.fluid;
        samples.clear();
        for (k, shift) in self.periodic.images(xb, self.h).iter().enumerate() {
            let xs = if k == 0 { xb } else { xb + shift };
            for range in self.grid.rows(xs) {
                for j in range {
                    let d = f.x[j] - xs;
                    let r2 = d.norm_squared();
                    if r2 < h2 {
                        let w = kernel_w::<K>(r2.sqrt(), inv_h) * f.mass[j] / f.rho[j];
                        samples.push((j as u32, d, w));
                    }
                }
            }
        }
    }

    /// MLS weights at the contact points (mls-contact) or at the active vertices
    /// (mls-barycentric).
    pub(super) fn mls_weights(&mut self) {
        match self.model {
            BoundaryModel::Mirror => {}
            BoundaryModel::MlsContact => {
                // One linear MLS fit per particle, around its closest wall point `x_b`, gives
                // the pressure at the closest point of each of its triangles (all within 2h of
                // `x_b`); exact for a linear pressure field, like one fit per contact, at a
                // fraction of the cost.
                let mut bc = std::mem::take(&mut self.contacts);
                let inv_h = 1.0 / self.h;
                bc.par_iter_mut().enumerate().for_each(|(b, blk)| {
                    blk.plane_off.clear();
                    blk.plane.clear();
                    blk.dq.clear();
                    let mut samples = Vec::new();
                    let mut terms = Vec::new();
                    for l in 0..blk.off.len() - 1 {
                        blk.plane_off.push(blk.plane.len() as u32);
                        let r = blk.range(l);
                        if r.is_empty() {
                            continue;
                        }
                        let i = b * BLOCK + l;
                        let xb = self.fluid.x[i] + self.wall.dir[i] * self.wall.dist[i];
                        self.mls_samples(xb, &mut samples);
                        mls_plane(&samples, self.h, &mut terms);
                        blk.plane.extend_from_slice(&terms);
                        for c in r {
                            blk.dq.push((blk.closest[c] - xb) * inv_h);
                        }
                    }
                    blk.plane_off.push(blk.plane.len() as u32);
                });
                self.contacts = bc;
            }
            BoundaryModel::MlsBarycentric => {
                let vx = &mut self.vertices;
                for &(s, v) in &vx.active {
                    vx.slot[s as usize][v as usize] = u32::MAX;
                }
                vx.active.clear();
                for blk in &mut self.contacts {
                    blk.vslot.clear();
                    for (&s, &t) in blk.solid.iter().zip(&blk.tri) {
                        let slot = &mut vx.slot[s as usize];
                        let tri = &self.solids[s as usize].mesh.tris[t as usize];
                        blk.vslot.push(tri.map(|v| {
                            if slot[v as usize] == u32::MAX {
                                slot[v as usize] = vx.active.len() as u32;
                                vx.active.push((s, v));
                            }
                            slot[v as usize]
                        }));
                    }
                }
                let vx = &self.vertices;
                let lists: Vec<Vec<MlsTerm>> = vx
                    .active
                    .par_iter()
                    .map_init(
                        || (Vec::new(), Vec::new(), Vec::new()),
                        |(samples, plane, terms), &(s, v)| {
                            let solid = &self.solids[s as usize];
                            let xb = solid.to_world(solid.mesh.vertices[v as usize]);
                            self.mls_at(xb, samples, plane, terms);
                            terms.clone()
                        },
                    )
                    .collect();
                let vx = &mut self.vertices;
                vx.off.clear();
                vx.mls.clear();
                for l in lists {
                    vx.off.push(vx.mls.len() as u32);
                    vx.mls.extend(l);
                }
                vx.off.push(vx.mls.len() as u32);
                vx.p.clear();
                vx.p.resize(vx.active.len(), 0.0);
            }
        }
    }
}
