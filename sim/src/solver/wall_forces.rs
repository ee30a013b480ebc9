//! The force and torque the fluid exerts on each solid: every velocity change a wall causes
//! in the fluid, each contact's part attributed to its solid, with the opposite sign, at the
//! particle (per unit depth). These are the wall terms the particles feel (the pressure terms
//! of both solves, `pressure.rs`'s [`WallTerms`], and the wall friction or the no-slip walls,
//! `forces/`) and the velocity the contact condition and the penetration fix-up take from a
//! particle (`contacts.rs`): a free body receives all of it back in its kick
//! ([`Solid::kick`](super::Solid::kick)), so that in every step the fluid's and the free
//! bodies' momentum change together by gravity's impulse and that of the other solids (the
//! fixed walls and those of a prescribed motion), to round-off (tested). The fluid's own
//! forces are antisymmetric in each pair (pressure, viscosity) and change nothing.
//!
//! The pressure solves leave every particle's velocity at `v_adv + Δt aᵖ(κ)` for the final
//! pressures `κ` (the MLS pressures with them): evaluating the wall terms again with those
//! `κ` after a solve gives exactly the wall part of what the fluid received. The fluid's own
//! pressure terms are antisymmetric in each pair, so the fluid's momentum change in a solve
//! is `Δt Σᵢ mᵢ aᵢᵖ = −Δt Σ_s F_s` to round-off (tested).
//!
//! Each part's torque is taken about the solid's reference point where it is when the part is
//! taken; the parts taken before the solids move are carried to their reference points at
//! the step's end ([`Sim::carried`]) before they are summed.

use integrals::Kernel;
use rayon::prelude::*;

use crate::geometry::{P2, V2};

use super::pressure::{BySolid, WallTerms};
use super::{Sim, BLOCK};

/// Per solid: force and torque (about its reference point).
pub(super) type SolidLoads = Vec<(V2, f64)>;

/// Adds to `load` (one solid's, torque about `reference`) the reaction to the acceleration `a`
/// that a particle of mass `m` at `x` receives from it: `−m a`, acting at the particle.
/// (A velocity change `Δv` within a step of `Δt` is the acceleration `Δv/Δt`.)
#[inline]
pub(super) fn react(load: &mut (V2, f64), a: V2, m: f64, x: P2, reference: P2) {
    let fs = -(a * m);
    load.0 += fs;
    load.1 += (x - reference).perp(&fs);
}

/// No load on any of `n` solids.
pub(super) fn no_loads(n: usize) -> SolidLoads {
    vec![(V2::zeros(), 0.0); n]
}

/// `Σ` of per-block loads, solid by solid.
pub(super) fn sum_loads(a: SolidLoads, b: SolidLoads) -> SolidLoads {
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
        let refs = self.references();
        self.contacts
            .par_iter()
            .enumerate()
            .map(|(b, bc)| {
                let mut loads = no_loads(n);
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
            .reduce(|| no_loads(n), sum_loads)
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
            return no_loads(n);
        }
        let h2 = self.h * self.h;
        let f = &self.fluid;
        let w = &self.wall;
        let refs = self.references();
        (0..f.x.len())
            .into_par_iter()
            .fold(
                || no_loads(n),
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
            .reduce(|| no_loads(n), sum_loads)
    }

    /// The loads of the no-slip walls' viscous term in a step of `Δt` at the current velocities
    /// (as [`Sim::non_pressure`] applies it, implicitly), each contact's part on its solid.
    pub(super) fn no_slip_loads(&self, dt: f64) -> SolidLoads {
        let n = self.solids.len();
        let Some(ns) = self.forces.no_slip else {
            return no_loads(n);
        };
        let h = self.h;
        let f = &self.fluid;
        let refs = self.references();
        self.contacts
            .par_iter()
            .enumerate()
            .map(|(b, bc)| {
                let mut loads = no_loads(n);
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
            .reduce(|| no_loads(n), sum_loads)
    }

    /// The solids' reference points now: where the torques of the loads taken now are about.
    pub(super) fn references(&self) -> Vec<P2> {
        self.solids.iter().map(|s| s.reference).collect()
    }

    /// `loads` with torques about the solids' reference points at `from` (before they moved)
    /// taken about their reference points now: `τ + (r_from − r_now) × F` (unchanged for a
    /// solid that stays put). A free body turns by its step's torque about its centre at the
    /// step's end ([`Solid::kick`](super::Solid::kick)): loads about points of different times
    /// would turn it by `Δt (Δr × F)` more or less than the fluid gave it.
    pub(super) fn carried(&self, loads: SolidLoads, from: &[P2]) -> SolidLoads {
        loads
            .into_iter()
            .zip(from.iter().zip(&self.solids))
            .map(|((f, t), (r, s))| (f, t + (r - s.reference).perp(&f)))
            .collect()
    }

    /// Sets each solid's force and torque to `loads`, the step's total (its parts summed with
    /// [`sum_loads`], the torques about the reference points now).
    pub(super) fn set_loads(&mut self, loads: SolidLoads) {
        for (s, (f, t)) in self.solids.iter_mut().zip(loads) {
            s.force = f;
            s.torque = t;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::Sim;
    use crate::geometry::{P2, V2};
    use crate::scene::{self, BoundaryModel, Overrides, Scene};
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

    /// The state the momentum balance looks at: each particle's position, velocity and mass
    /// by its original index (the steps sort the particles), and each free body's mass,
    /// moment of inertia, centre, velocity and rotation rate.
    struct Snapshot {
        x: Vec<P2>,
        v: Vec<V2>,
        m: Vec<f64>,
        bodies: Vec<(f64, f64, P2, V2, f64)>,
    }

    fn snapshot(sim: &Sim<Wendland4>) -> Snapshot {
        let f = &sim.fluid;
        let n = f.len();
        let (mut x, mut v, mut m) = (vec![P2::origin(); n], vec![V2::zeros(); n], vec![0.0; n]);
        for k in 0..n {
            let id = f.id[k] as usize;
            (x[id], v[id], m[id]) = (f.x[k], f.v[k], f.mass[k]);
        }
        let bodies = sim
            .solids
            .iter()
            .filter_map(|s| s.body)
            .map(|b| (b.mass, b.inertia, b.com, b.v, b.omega))
            .collect();
        Snapshot { x, v, m, bodies }
    }

    /// One step's momentum residuals, relative: linear, `|Δp − M g Δt − Σ_w J_w|` over the
    /// step's total impulse `Σ m |Δv|` (fluid and free bodies), and angular about the origin
    /// likewise over `Σ m |x| |Δv|` (and `Σ I |Δω|`; `None` in a step with a penetration:
    /// moving a particle out of a wall changes its angular momentum `x × m v` with no
    /// impulse). `Δp` is the particles' and the bodies' actual momentum change, `M` their
    /// mass, `J_w = −Δt F_w` the impulse of each of the other solids (fixed walls, prescribed
    /// motions) on the fluid from its booked load `F_w`.
    fn step_residuals(sim: &mut Sim<Wendland4>) -> (f64, Option<f64>) {
        let a = snapshot(sim);
        let stats = sim.step(f64::INFINITY).unwrap();
        let b = snapshot(sim);
        let dt = stats.dt;
        let g = sim.forces.gravity.g;
        let gf = g + sim.forces.gravity.body;
        let (mut dp, mut dl, mut scale, mut lscale) = (V2::zeros(), 0.0, 0.0, 0.0);
        let (mut jg, mut lg) = (V2::zeros(), 0.0);
        for i in 0..a.x.len() {
            let m = a.m[i];
            assert_eq!(m, b.m[i]);
            let dv = b.v[i] - a.v[i];
            dp += dv * m;
            dl += m * (b.x[i].coords.perp(&b.v[i]) - a.x[i].coords.perp(&a.v[i]));
            scale += m * dv.norm();
            lscale += m * a.x[i].coords.norm() * dv.norm();
            // (Gravity acts at the start of the step, where the particle is then.)
            jg += gf * (m * dt);
            lg += a.x[i].coords.perp(&(gf * (m * dt)));
        }
        for (p, q) in a.bodies.iter().zip(&b.bodies) {
            let (m, inertia) = (p.0, p.1);
            let dv = q.3 - p.3;
            dp += dv * m;
            dl += inertia * (q.4 - p.4) + m * (q.2.coords.perp(&q.3) - p.2.coords.perp(&p.3));
            scale += m * dv.norm();
            lscale += m * q.2.coords.norm() * dv.norm() + inertia * (q.4 - p.4).abs();
            // (Gravity acts on a body at its centre at the step's end, where it is kicked.)
            jg += g * (m * dt);
            lg += q.2.coords.perp(&(g * (m * dt)));
        }
        let (mut jw, mut lw) = (V2::zeros(), 0.0);
        for s in sim.solids.iter().filter(|s| s.body.is_none()) {
            jw -= s.force * dt;
            lw -= (s.torque + s.reference.coords.perp(&s.force)) * dt;
        }
        let linear = (dp - jg - jw).norm() / scale;
        let angular = (stats.penetrations == 0).then(|| (dl - lg - lw).abs() / lscale);
        (linear, angular)
    }

    /// The momentum balance of whole steps (issue 19): the fluid's momentum change plus the
    /// free bodies' is gravity's impulse plus what the other solids (the fixed walls, the
    /// prescribed motions) gave the fluid, the fluid's loads on them as booked
    /// (`wall_forces.csv`), to 1e-10 of the step's total impulse `Σ m |Δv|` in every step:
    /// every velocity change a wall causes is booked on it (pressure, friction, the contact
    /// condition, the penetration fix-up), the fluid's own forces are antisymmetric, and a
    /// free body receives what it gave. The angular momentum about the origin balances too
    /// (the fluid's own forces are central, each load's torque is taken where the particle
    /// is, and a free body turns by the step's torque about its centre at the kick), except
    /// in a step where a particle was moved out of a wall (none here).
    ///
    /// Measured on the particles' and the bodies' actual velocity changes (the expected
    /// values from gravity and the fixed walls' loads alone), the quick resolution, every step
    /// of a run's first 400: a free body (`floating-box`, released above its equilibrium), a
    /// turning paddle (`stirrer`), a piston (`wave-maker`, its paddle started at once) and a
    /// dam break. The balance does not hold while the velocities are damped (`settle_time`:
    /// that takes momentum out on purpose), so the wave maker runs without its settling,
    /// and the others have none. And not vacuous: the contact condition slows particles in
    /// every run, and the free body moves. Measured: the largest residual 8e-14 (wave-maker,
    /// linear), 1.5e-14 and below elsewhere; 1e-2 to 8e-2 without the contact condition's
    /// loads, up to 4e-6 (angular; the free body, and 5e-7 the piston) with the moving solids'
    /// loads about their reference points of the step's start and end summed as they were, up
    /// to 2e-3 with the viscosity's `mⱼ/ρⱼ`.
    #[test]
    fn every_step_balances_the_momentum() {
        let ov = Overrides {
            quick: true,
            ..Default::default()
        };
        for name in ["floating-box", "stirrer", "wave-maker", "dam-break"] {
            let mut scene = scene::load(name, &ov).unwrap();
            if name == "wave-maker" {
                start_at_once(&mut scene);
            }
            assert_eq!(scene.settle_time, 0.0, "{name}");
            let mut sim = Sim::<Wendland4>::new(&scene);
            let (mut linear, mut angular, mut checked) = (0.0f64, 0.0f64, 0);
            for step in 0..400 {
                let (l, a) = step_residuals(&mut sim);
                assert!(l <= 1e-10, "{name}, step {step}: linear residual {l:e}");
                if let Some(a) = a {
                    assert!(a <= 1e-10, "{name}, step {step}: angular residual {a:e}");
                    angular = angular.max(a);
                    checked += 1;
                }
                linear = linear.max(l);
            }
            eprintln!(
                "{name}: largest residual {linear:.2e} (linear), {angular:.2e} (angular, {checked} steps), {} contact corrections, {} penetrations, t = {:.3} s",
                sim.contact_corrections, sim.penetrations, sim.time
            );
            assert!(sim.contact_corrections > 0, "{name}");
            if let Some(b) = sim.solids.iter().find_map(|s| s.body) {
                assert!(b.v.norm() > 1e-3 && b.omega != 0.0, "{name}: {b:?}");
            }
        }
    }

    /// The penetration fix-up books what it takes from a particle on the solid it was in
    /// (none of the runs above has a penetration): particles put inside the free box, which
    /// is moving by then, and inside the tank's floor, moving every way, are moved out and
    /// lose their velocity into the wall relative to it. Each solid's load is then `−1/Δt`
    /// times the momentum change of the particles that were in it (measured on their
    /// velocities), and its torque (about the origin) that of their angular momentum change
    /// at the positions they are put at.
    #[test]
    fn the_penetration_fix_up_is_booked_on_the_solid() {
        let ov = Overrides {
            quick: true,
            ..Default::default()
        };
        let scene = scene::load("floating-box", &ov).unwrap();
        let mut sim = Sim::<Wendland4>::new(&scene);
        for _ in 0..50 {
            sim.step(f64::INFINITY).unwrap();
        }
        let body = sim.solids[1].body.unwrap();
        assert!(body.v.norm() > 1e-3 && body.omega != 0.0);
        let dt = sim.cfl_dt().0;
        let ways = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)].map(|(a, b)| V2::new(a, b));
        // Particles 0..4 into the box, 4..8 into the floor (y < 0), at 0.5 m/s.
        let places = |k: usize| match k {
            0..4 => body.com + V2::new(0.01, -0.02) + ways[k] * 0.005,
            _ => P2::new(0.3, -0.004) + ways[k - 4] * 0.002,
        };
        for k in 0..8 {
            sim.fluid.x[k] = places(k);
            sim.fluid.v[k] = ways[k % 4] * 0.5;
        }
        let before = sim.fluid.v.clone();
        let (count, loads) = sim.resolve_penetrations(dt);
        assert_eq!(count, 8);
        let f = &sim.fluid;
        for (s, range) in [(1, 0..4), (0, 4..8)] {
            let (mut dp, mut dl, mut scale) = (V2::zeros(), 0.0, 0.0);
            for k in range {
                assert!(!super::super::solid::inside(&sim.solids, f.x[k]));
                let d = (f.v[k] - before[k]) * f.mass[k];
                dp += d;
                dl += f.x[k].coords.perp(&d);
                scale += d.norm();
            }
            let (force, torque) = loads[s];
            let torque = torque + sim.solids[s].reference.coords.perp(&force);
            // Not vacuous: the walls stop some of them.
            assert!(scale > 0.1 * f.mass[0], "solid {s}: {scale}");
            assert!(
                (dp + force * dt).norm() <= 1e-12 * scale,
                "solid {s}: {dp} vs {force}"
            );
            assert!(
                (dl + torque * dt).abs() <= 1e-12 * scale,
                "solid {s}: {dl} vs {torque}"
            );
        }
    }

    /// The wave maker without its settling, its paddle moving from the start.
    fn start_at_once(scene: &mut Scene) {
        scene.settle_time = 0.0;
        for s in &mut scene.solids {
            if let Some(m) = &mut s.motion {
                m.start_time = 0.0;
            }
        }
    }
}
