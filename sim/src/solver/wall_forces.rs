//! The force and torque the fluid exerts on each solid: the wall terms the particles feel
//! (the pressure terms of both solves, `pressure.rs`'s [`WallTerms`], and the wall friction,
//! `forces/wall_friction.rs`), each contact's part attributed to its solid, with the opposite
//! sign, at the particle (per unit depth).
//!
//! The pressure solves leave every particle's velocity at `v_adv + Δt aᵖ(κ)` for the final
//! pressures `κ` (the MLS pressures with them): evaluating the wall terms again with those
//! `κ` after a solve gives exactly the wall part of what the fluid received. The fluid's own
//! pressure terms are antisymmetric in each pair, so the fluid's momentum change in a solve
//! is `Δt Σᵢ mᵢ aᵢᵖ = −Δt Σ_s F_s` to round-off (tested).

use integrals::Kernel;
use rayon::prelude::*;

use crate::geometry::{P2, V2};

use super::pressure::{BySolid, WallTerms};
use super::{Sim, BLOCK};

/// Per solid: force and torque (about its reference point).
pub(super) type SolidLoads = Vec<(V2, f64)>;

/// Adds to `load` (one solid's, torque about `reference`) the reaction to the acceleration `a`
/// that a particle of mass `m` at `x` receives from it: `−m a`, acting at the particle.
#[inline]
fn react(load: &mut (V2, f64), a: V2, m: f64, x: P2, reference: P2) {
    let fs = -(a * m);
    load.0 += fs;
    load.1 += (x - reference).perp(&fs);
}

/// `Σ` of per-block loads, solid by solid.
fn sum_loads(a: SolidLoads, b: SolidLoads) -> SolidLoads {
    a.into_iter()
        .zip(b)
        .map(|((fa, ta), (fb, tb))| (fa + fb, ta + tb))
        .collect()
}

impl<K: Kernel> Sim<K> {
    /// The loads of the pressure terms of the current pressures (the density solve's when
    /// `kappa_is_density`, else the divergence solve's), on each solid. (The MLS pressures are
    /// those of the same `κ`: as the solve's last velocity update had them, or zero where the
    /// solve made none.)
    pub(super) fn pressure_loads(&mut self, kappa_is_density: bool) -> SolidLoads {
        self.mls_pressures(kappa_is_density);
        let n = self.solids.len();
        let f = &self.fluid;
        let kappa = if kappa_is_density {
            &f.kappa
        } else {
            &f.kappa_v
        };
        let wall = WallTerms {
            model: self.model,
            rho0: self.rho0,
            press: &self.scratch.press,
            vert_p: &self.vertices.p,
        };
        let (x, mass, rho, gb) = (&f.x, &f.mass, &f.rho, &self.wall.gb);
        let refs: Vec<_> = self.solids.iter().map(|s| s.reference).collect();
        self.contacts
            .par_iter()
            .enumerate()
            .map(|(b, bc)| {
                let mut loads = vec![(V2::zeros(), 0.0); n];
                let mut each = vec![V2::zeros(); n];
                for l in 0..bc.off.len().saturating_sub(1) {
                    if bc.range(l).is_empty() {
                        continue;
                    }
                    let i = b * BLOCK + l;
                    each.iter_mut().for_each(|a| *a = V2::zeros());
                    let mut a = V2::zeros();
                    wall.add(
                        &mut a,
                        &mut BySolid(&mut each),
                        bc,
                        l,
                        gb[i],
                        kappa[i],
                        rho[i],
                    );
                    for (s, (ai, load)) in each.iter().zip(loads.iter_mut()).enumerate() {
                        // The particle receives `mᵢ aᵢ`; the solid the opposite, at the particle.
                        react(load, *ai, mass[i], x[i], refs[s]);
                    }
                }
                loads
            })
            .reduce(|| vec![(V2::zeros(), 0.0); n], sum_loads)
    }

    /// The loads of the wall friction in a step of `Δt` at the current velocities (before
    /// the step's update, as [`Sim::non_pressure`] applies it), on each particle's closest
    /// solid.
    pub(super) fn friction_loads(&self, dt: f64) -> SolidLoads {
        if self.forces.no_slip.is_some() {
            return self.no_slip_loads(dt);
        }
        let n = self.solids.len();
        let friction = self.forces.wall_friction;
        if !friction.active() {
            return vec![(V2::zeros(), 0.0); n];
        }
        let h2 = self.h * self.h;
        let f = &self.fluid;
        let w = &self.wall;
        let refs: Vec<_> = self.solids.iter().map(|s| s.reference).collect();
        (0..f.x.len())
            .into_par_iter()
            .fold(
                || vec![(V2::zeros(), 0.0); n],
                |mut loads, i| {
                    if w.dist[i].is_finite() {
                        let mut a = V2::zeros();
                        let slip = f.v[i] - w.velocity_at(&self.solids, i, f.x[i]);
                        friction.add(&mut a, slip, w.gb[i] / self.rho0, w.dist[i], h2, dt);
                        let s = w.solid[i] as usize;
                        react(&mut loads[s], a, f.mass[i], f.x[i], refs[s]);
                    }
                    loads
                },
            )
            .reduce(|| vec![(V2::zeros(), 0.0); n], sum_loads)
    }

    /// The loads of the no-slip walls' viscous term in a step of `Δt` at the current velocities
    /// (as [`Sim::non_pressure`] applies it, implicitly), each contact's part on its solid.
    pub(super) fn no_slip_loads(&self, dt: f64) -> SolidLoads {
        let n = self.solids.len();
        let Some(ns) = self.forces.no_slip else {
            return vec![(V2::zeros(), 0.0); n];
        };
        let h = self.h;
        let f = &self.fluid;
        let refs: Vec<_> = self.solids.iter().map(|s| s.reference).collect();
        self.contacts
            .par_iter()
            .enumerate()
            .map(|(b, bc)| {
                let mut loads = vec![(V2::zeros(), 0.0); n];
                for l in 0..bc.visc_sums.len() {
                    let i = b * BLOCK + l;
                    let kappa = bc.visc_sums[l].0;
                    if kappa == 0.0 {
                        continue;
                    }
                    let implicit = ns.implicit_factor(kappa, h, dt);
                    for k in bc.range(l) {
                        let (kc, ac) = bc.visc[k];
                        let a = (ac - f.v[i] * kc) * implicit;
                        let s = bc.solid[k] as usize;
                        react(&mut loads[s], a, f.mass[i], f.x[i], refs[s]);
                    }
                }
                loads
            })
            .reduce(|| vec![(V2::zeros(), 0.0); n], sum_loads)
    }

    /// Sets each solid's force and torque to the sum of `loads` (the step's parts).
    pub(super) fn set_loads(&mut self, parts: [SolidLoads; 3]) {
        let [a, b, c] = parts;
        let total = sum_loads(sum_loads(a, b), c);
        for (s, (f, t)) in self.solids.iter_mut().zip(total) {
            s.force = f;
            s.torque = t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::Sim;
    use crate::geometry::V2;
    use crate::scene::{self, BoundaryModel, Overrides};
    use integrals::kernels::Wendland4;

    /// A pressure solve changes the fluid's momentum by `−Δt Σ_s F_s` and its angular momentum
    /// (about the origin, every solid's reference here) by `−Δt Σ_s τ_s`, to round-off: the
    /// fluid's own pressure terms are antisymmetric and central in each pair, so what the
    /// fluid receives from the solve is what the walls give it. Measured on the fluid's
    /// velocities (not on the wall terms), for every boundary model, in a dam break under way.
    /// The same with a moving solid (`stirrer`: a paddle turning about its centre, its torque
    /// taken about its moving reference point, moved here to the origin's) and a free body
    /// (`floating-box`).
    #[test]
    fn the_solves_move_the_fluid_by_what_the_walls_receive() {
        balance("dam-break");
        balance("stirrer");
        balance("floating-box");
    }

    fn balance(name: &str) {
        for model in [
            BoundaryModel::Mirror,
            BoundaryModel::MlsContact,
            BoundaryModel::MlsBarycentric,
        ] {
            let ov = Overrides {
                quick: true,
                model: Some(model),
                ..Default::default()
            };
            let scene = scene::load(name, &ov).unwrap();
            let mut sim = Sim::<Wendland4>::new(&scene);
            for _ in 0..20 {
                sim.step(f64::INFINITY).unwrap();
            }
            let dt = sim.cfl_dt().0;
            for density in [true, false] {
                if density {
                    sim.solve_density(dt, 1.0);
                } else {
                    sim.solve_divergence(dt);
                }
                let loads = sim.pressure_loads(density);
                let f = &sim.fluid;
                let (mut dp, mut dl, mut scale, mut lscale) = (V2::zeros(), 0.0, 0.0, 0.0);
                for i in 0..f.x.len() {
                    let d = (f.v[i] - sim.scratch.v_adv[i]) * f.mass[i] / dt;
                    dp += d;
                    dl += f.x[i].coords.perp(&d);
                    scale += d.norm();
                    lscale += f.x[i].coords.norm() * d.norm();
                }
                let force: V2 = loads.iter().map(|l| l.0).sum();
                // (Each solid's torque about its reference point, about the origin.)
                let torque: f64 = loads
                    .iter()
                    .zip(&sim.solids)
                    .map(|(l, s)| l.1 + s.reference.coords.perp(&l.0))
                    .sum();
                assert!(sim.solids.iter().any(|s| s.moves()) == (name != "dam-break"));
                let what = format!(
                    "{name} {} {}",
                    model.name(),
                    if density { "density" } else { "divergence" }
                );
                if density {
                    // Not vacuous: the walls hold the fluid up (gravity is −y). (The divergence
                    // solve may find nothing to correct.)
                    assert!(force.y < -1e-3 * scale, "{what}: {force:?}");
                }
                assert!(
                    (dp + force).norm() <= 1e-10 * scale,
                    "{what}: {dp:?} vs {force:?}"
                );
                assert!(
                    (dl + torque).abs() <= 1e-10 * lscale,
                    "{what}: {dl} vs {torque}"
                );
            }
        }
    }
}
