//! No-slip walls by the exact viscous wall term (`physics.viscous_walls = "no-slip"`): the SPH
//! Laplacian of Brookshaw for the fluid, and its wall part as exact triangle integrals of the
//! kernel's Laplacian twin, with the fluid's velocity extended linearly into the walls.
//!
//! # Formula
//! ```text
//! ν∇²vᵢ ≈ 2ν Σⱼ (2mⱼ/(ρᵢ + ρⱼ)) (vⱼ − vᵢ) Fᵢⱼ + 2ν Σ_T ∫_T (v_ext(x') − vᵢ) F(|xᵢ − x'|) dx'
//! F(r)   = −(x − x')·∇W / r² = −w'(q)/(q h⁴) = S/h² · W_ψ(r, h)      (S = C/C_ψ, integrals::Laplacian)
//! ∫_T λₖ F = S/h² · Vₖ_ψ                                               (the twin's closed forms)
//! v_ext(x') = v_w(x' − δ n̂) + r (v_w(x_s) − vᵢ),   δ = (x' − xᵢ)·n̂ − dᵢ,   r = max(0, δ / max(dᵢ, Δx/2))
//! ```
//! `x_s = xᵢ + dᵢ n̂` is the particle's closest wall point, `v_w` the walls' surface velocity
//! (linear over a triangle): the field is extrapolated linearly across the wall so that it
//! takes the wall's velocity on the tangent line at `x_s` (Morris, Fox & Zhu 1997, §3.2, for
//! boundary particles; here in the continuum, per triangle vertex, which is exact over each
//! triangle where `r ≥ 0`: `r` is linear in `x'`). With the vertex values
//! `vₖ − vᵢ = [v_w(xₖ − δₖ n̂) + rₖ v_w(x_s)] − (1 + rₖ) vᵢ` (the wall's velocity at the foot
//! of `xₖ` on the tangent line: the surface's, not the rigid field's inside the solid), the
//! wall part is `2ν S/h² (Aᵢ − κᵢ vᵢ)`, `κᵢ = Σ_T Σₖ (1 + rₖ) Vₖ_ψ`,
//! `Aᵢ = Σ_T Σₖ (v_w(xₖ − δₖ n̂) + rₖ v_w(x_s)) Vₖ_ψ`,
//! taken implicitly in the step (`a = c(A − κ v)/(1 + Δt c κ)`, `c = 2νS/h²`): stable however
//! close a particle comes to the wall. The fluid part is explicit: its rate is at most
//! `2ν ∫F = 2ν S/h²` (the twin integrates to 1 over its support), so the step is at most
//! `h²/(4νS)` ([`NoSlip::max_dt`]).
//!
//! # References
//! L. Brookshaw (1985); P. W. Cleary, J. J. Monaghan, J. Comput. Phys. 148 (1999);
//! J. P. Morris, P. J. Fox, Y. Zhu, "Modeling low Reynolds number incompressible flows using
//! SPH", J. Comput. Phys. 136 (1997).

use integrals::kernels::LaplacianWeights;

use crate::geometry::{P2, V2};

use super::super::neighbours::NbBlock;

/// The no-slip viscous term: kinematic viscosity `ν` and the kernel's Laplacian weight.
#[derive(Debug, Clone, Copy)]
pub struct NoSlip {
    /// Kinematic viscosity `ν`.
    pub nu: f64,
    /// `F` and its triangle integrals (the kernel's Laplacian twin).
    pub lap: LaplacianWeights,
}

impl PartialEq for NoSlip {
    /// Same viscosity and weight (a kernel's twin is its scale and shape; the scale tells
    /// the built-ins' twins apart).
    fn eq(&self, other: &Self) -> bool {
        self.nu == other.nu && self.lap.scale == other.lap.scale
    }
}

impl NoSlip {
    /// `2ν S/h²`: the wall sums' factor.
    #[inline]
    pub fn wall_factor(&self, h: f64) -> f64 {
        2.0 * self.nu * self.lap.scale / (h * h)
    }

    /// The largest step for the explicit fluid part: half of `1/(2ν ∫F)`, `∫F = S/h²`.
    pub fn max_dt(&self, h: f64) -> f64 {
        0.5 / self.wall_factor(h)
    }

    /// The fluid part of `ν∇²vᵢ` for particle `i`, whose neighbours are `range` of `blk`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(in crate::solver) fn fluid_accel(
        &self,
        i: usize,
        range: std::ops::Range<usize>,
        blk: &NbBlock,
        x: &[P2],
        v: &[V2],
        rho: &[f64],
        mass: &[f64],
        h: f64,
        periodic: &crate::periodic::Periodic,
    ) -> V2 {
        let mut s = V2::zeros();
        for k in range {
            let j = blk.j[k] as usize;
            let r = periodic.wrap(x[i] - x[j]).norm();
            let f = self.lap.weight(r, h);
            s += (v[j] - v[i]) * (2.0 * mass[j] / (rho[i] + rho[j]) * f);
        }
        s * (2.0 * self.nu)
    }

    /// One contact's wall sums `(κ, A)` (before the factor `2νS/h²`): the twin's value weights
    /// `vk` of a triangle with vertices `xk` of a wall whose surface velocity field is `vw`, for
    /// a particle at `xi` whose closest wall point is `dist` away along `dir`, where the wall
    /// moves at `vws`. The wall velocity of a point is taken at its foot on the tangent line
    /// (`x' − depth·n̂`: the surface's velocity, not the rigid field's value inside the solid,
    /// which is slower inside a turning cylinder), linear in `x'` like the depth.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn contact_sums(
        vk: [f64; 3],
        xk: &[P2; 3],
        vw: impl Fn(P2) -> V2,
        xi: P2,
        dist: f64,
        dir: V2,
        vws: V2,
        floor: f64,
    ) -> (f64, V2) {
        let mut kappa = 0.0;
        let mut a = V2::zeros();
        for k in 0..3 {
            let depth = (xk[k] - xi).dot(&dir) - dist;
            let r = (depth / dist.max(floor)).max(0.0);
            kappa += (1.0 + r) * vk[k];
            a += (vw(xk[k] - dir * depth) + vws * r) * vk[k];
        }
        (kappa, a)
    }

    /// `c/(1 + Δt c κ)` (`c = 2νS/h²`) for a particle whose wall sums total `κ`: the factor
    /// of the implicit step on its wall sums, in the step and in the walls' loads (each
    /// contact's `(κ, A)` share of the particle's acceleration).
    #[inline]
    pub fn implicit_factor(&self, kappa: f64, h: f64, dt: f64) -> f64 {
        let c = self.wall_factor(h);
        c / (1.0 + dt * c * kappa)
    }

    /// The wall part of the acceleration, implicit in the particle's velocity `v` over the
    /// step `dt`: `c (A − κ v)/(1 + Δt c κ)` for the particle's total sums `(κ, A)`.
    #[inline]
    pub fn wall_accel(&self, kappa: f64, a: V2, v: V2, h: f64, dt: f64) -> V2 {
        (a - v * kappa) * self.implicit_factor(kappa, h, dt)
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::V2;
    use crate::scene::{Overrides, Scene};
    use crate::solver::Sim;
    use integrals::kernels::Wendland4;

    /// Fluid on a floor at `y = 0` between side walls far from the middle; no gravity.
    const CHANNEL: &str = r#"
name = "channel"
[domain]
min = [-0.3, -0.3]
max = [2.3, 1.0]
[fluid]
spacing = 0.02
rest_density = 1000.0
[[fluid.blocks]]
min = [0.0, 0.0]
max = [2.0, 0.4]
[[boundaries]]
name = "floor"
polygon = [[-0.2, 0.8], [-0.2, -0.2], [2.2, -0.2], [2.2, 0.8], [2.0, 0.8], [2.0, 0.0], [0.0, 0.0], [0.0, 0.8], [-0.2, 0.8]]
velocity = [VX, 0.0]
[physics]
kernel = "wendland4"
support = 3.0
gravity = [0.0, 0.0]
viscosity = 0.01
viscous_walls = "no-slip"
boundary_model = "mls-contact"
[run]
end_time = 0.1
output_interval = 0.05
"#;

    fn channel(vx: f64) -> Sim<Wendland4> {
        let text = CHANNEL.replace("VX", &format!("{vx:?}"));
        let scene = Scene::parse(&text, "channel.toml", &Overrides::default()).unwrap();
        Sim::<Wendland4>::new(&scene)
    }

    /// Couette flow over a no-slip floor, `u = U + γ y` (the floor sliding at `U`): the
    /// field is linear, so `ν∇²u = 0`, and the walls' part must cancel the one-sidedness of
    /// the fluid's part near the floor. Measured on the particles within `h` of the floor and
    /// far from the side walls: the sum is within 6 % of the wall part's size (it would be
    /// about 100 % with the wall's velocity not extended into it: the fluid would be
    /// pushed along), for a floor at rest and a sliding one. Measured: the largest `|ν∇²u|`
    /// is 4 % of the largest wall part (the first layer's); the lattice's own error in the
    /// fluid part sets that floor. And the floor's drag on the fluid is the shear stress
    /// `ρ₀νγ` times the length, to 6 %.
    #[test]
    fn the_wall_term_keeps_a_linear_shear_flow_free_of_viscous_force() {
        for u_wall in [0.0, 0.3] {
            let mut sim = channel(u_wall);
            let gamma = 2.0;
            for (x, v) in sim.fluid.x.iter().zip(sim.fluid.v.iter_mut()) {
                *v = V2::new(u_wall + gamma * x.y, 0.0);
            }
            // The wall sums for these velocities (they depend on the wall's, not the fluid's).
            let dt = 1e-4;
            sim.non_pressure(dt);
            let ns = sim.forces.no_slip.unwrap();
            let (h, mut checked, mut worst, mut largest) = (sim.h, 0, 0.0f64, 0.0f64);
            for b in 0..sim.contacts.len() {
                let bc = &sim.contacts[b];
                for (l, &(kappa, a)) in bc.visc_sums.iter().enumerate() {
                    let i = b * super::super::super::BLOCK + l;
                    let x = sim.fluid.x[i];
                    if !(0.6..=1.4).contains(&x.x) || x.y > h || kappa == 0.0 {
                        continue;
                    }
                    let wall = ns.wall_accel(kappa, a, sim.fluid.v[i], h, dt);
                    let total = sim.scratch.acc[i];
                    worst = worst.max(total.norm());
                    largest = largest.max(wall.norm());
                    checked += 1;
                }
            }
            assert!(checked >= 100, "{checked} particles near the floor");
            let mut fx = 0.0;
            for b in 0..sim.contacts.len() {
                let bc = &sim.contacts[b];
                for (l, &(kappa, a)) in bc.visc_sums.iter().enumerate() {
                    let i = b * super::super::super::BLOCK + l;
                    let x = sim.fluid.x[i];
                    if (0.6..1.4).contains(&x.x) && kappa != 0.0 {
                        fx += sim.fluid.mass[i] * ns.wall_accel(kappa, a, sim.fluid.v[i], h, dt).x;
                    }
                }
            }
            // The floor's drag on the strip 0.6 ≤ x < 1.4 is the shear stress ρ₀νγ times its
            // length (measured: 15.33 against 16, 4 % low, the first layer's share).
            let want = -1000.0 * 0.01 * gamma * 0.8;
            assert!(
                (fx - want).abs() <= 0.06 * want.abs(),
                "floor at {u_wall}: drag {fx} vs −ρ₀νγL = {want}"
            );
            let ratio = worst / largest;
            assert!(
                ratio <= 0.06,
                "floor at {u_wall}: max |ν∇²u| = {worst}, {ratio} of the largest wall part"
            );
        }
    }

    /// What the fluid receives from the no-slip walls in a step is what the walls receive
    /// from it, reversed, to round-off: `Σᵢ mᵢ aᵢ = −Σ_s F_s` (the fluid's own part is
    /// antisymmetric in each pair; no gravity), for a sliding floor dragging fluid at rest.
    #[test]
    fn the_walls_receive_what_the_fluid_loses() {
        let mut sim = channel(0.5);
        let dt = 1e-4;
        for (x, v) in sim.fluid.x.iter().zip(sim.fluid.v.iter_mut()) {
            *v = V2::new(0.1 * x.y.sin(), 0.05 * x.x.cos());
        }
        let loads = sim.no_slip_loads(dt);
        sim.non_pressure(dt);
        let f = &sim.fluid;
        let (mut p, mut scale) = (V2::zeros(), 0.0);
        for (m, a) in f.mass.iter().zip(&sim.scratch.acc) {
            p += a * *m;
            scale += (a * *m).norm();
        }
        let force: V2 = loads.iter().map(|l| l.0).sum();
        // Not vacuous: the floor drags the fluid along +x.
        assert!(p.x > 1e-3 * scale, "{p:?} {scale}");
        assert!((p + force).norm() <= 1e-12 * scale, "{p:?} vs {force:?}");
    }
}
