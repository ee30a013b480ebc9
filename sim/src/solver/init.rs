//! The set-up of a run: the lattice mass, the masses next to walls, and the hydrostatic warm
//! start of the first pressure solve.

use integrals::Kernel;
use rayon::prelude::*;

use crate::geometry::{P2, V2};
use crate::scene::Scene;

use super::{kernel_w, Sim, BLOCK};

/// The mass that gives a particle of the infinite square lattice of the scene's spacing
/// exactly `ρ₀`.
pub(super) fn lattice_mass<K: Kernel>(scene: &Scene) -> f64 {
    let h = scene.h();
    let dx = scene.spacing;
    let inv_h = 1.0 / h;
    let reach = (scene.support_factor.ceil() as i64) + 1;
    let mut lattice = 0.0;
    for a in -reach..=reach {
        for b in -reach..=reach {
            let r = ((a * a + b * b) as f64).sqrt() * dx;
            lattice += kernel_w::<K>(r, inv_h);
        }
    }
    scene.rest_density / lattice
}

impl<K: Kernel> Sim<K> {
    /// Warm start of the first density solve: the hydrostatic pressure `ρ₀ |g| d` of the depth
    /// `d` of each particle below the top of the fluid above it (columns one spacing wide, the
    /// top half a spacing above the highest particle). The fluid starts at rest, so this is the
    /// pressure it is about to need; without it the first steps (and a deep column's slowest
    /// Jacobi mode) take many iterations to build it up.
    pub(super) fn hydrostatic_start(&mut self) {
        let g = self.forces.gravity.g.norm();
        if g == 0.0 || self.fluid.is_empty() {
            return;
        }
        let up = -self.forces.gravity.g / g;
        let side = V2::new(up.y, -up.x);
        let bin = |p: &P2| (side.dot(&p.coords) / self.dx).round() as i64;
        let mut top: std::collections::HashMap<i64, f64> = std::collections::HashMap::new();
        for p in &self.fluid.x {
            let s = up.dot(&p.coords);
            let t = top.entry(bin(p)).or_insert(f64::NEG_INFINITY);
            *t = t.max(s);
        }
        for (i, p) in self.fluid.x.iter().enumerate() {
            let depth = top[&bin(p)] + 0.5 * self.dx - up.dot(&p.coords);
            let r = self.fluid.rho[i];
            self.fluid.kappa[i] = self.rho0 * g * depth.max(0.0) / (r * r);
        }
    }

    /// Makes the initial state exactly incompressible where the support is full: a lattice next
    /// to a wall has a slightly different kernel sum than the exact wall integral expects (the
    /// first row is about 3.5 % too dense with wendland4, h = 2.5 Δx), so the masses of the
    /// particles whose support is covered by fluid and walls are adjusted (fixed point
    /// `mᵢ ← mᵢ ρ₀/ρᵢ`) until `ρᵢ = ρ₀`. Particles near a free surface keep the lattice mass.
    pub(super) fn calibrate_masses(&mut self) {
        let rho0 = self.rho0;
        let full: Vec<bool> = self
            .fluid
            .rho
            .iter()
            .map(|r| *r >= rho0 * (1.0 - 1e-6))
            .collect();
        let nominal = self.fluid.nominal_mass;
        let inv_h = 1.0 / self.h;
        // The particles do not move here: the neighbour lists and the kernel values stay.
        let x = &self.fluid.x;
        let periodic = self.periodic;
        let w: Vec<Vec<f64>> = self
            .nb
            .par_iter()
            .enumerate()
            .map(|(b, blk)| {
                (0..blk.off.len() - 1)
                    .flat_map(|l| {
                        let xi = x[b * BLOCK + l];
                        blk.j[blk.range(l)].iter().map(move |&j| {
                            kernel_w::<K>(periodic.wrap(xi - x[j as usize]).norm(), inv_h)
                        })
                    })
                    .collect()
            })
            .collect();
        let w0 = kernel_w::<K>(0.0, inv_h);
        for _ in 0..60 {
            let mut change: f64 = 0.0;
            let fluid = &mut self.fluid;
            for ((m, r), f) in fluid.mass.iter_mut().zip(&fluid.rho).zip(&full) {
                if *f {
                    let new = (*m * rho0 / r).clamp(0.8 * nominal, 1.2 * nominal);
                    change = change.max((new - *m).abs() / nominal);
                    *m = new;
                }
            }
            let (mass, m0b, nb) = (&fluid.mass, &self.wall.m0b, &self.nb);
            fluid
                .rho
                .par_chunks_mut(BLOCK)
                .zip(w.par_iter())
                .enumerate()
                .for_each(|(b, (rho, wb))| {
                    let blk = &nb[b];
                    for (l, r) in rho.iter_mut().enumerate() {
                        let i = b * BLOCK + l;
                        let range = blk.range(l);
                        let sum: f64 = blk.j[range.clone()]
                            .iter()
                            .zip(&wb[range])
                            .map(|(&j, w)| mass[j as usize] * w)
                            .sum();
                        *r = mass[i] * w0 + sum + rho0 * m0b[i];
                    }
                });
            if change < 1e-9 {
                break;
            }
        }
        self.fluid_neighbours();
        self.mls_weights();
    }
}
