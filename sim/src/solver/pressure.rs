//! The two pressure solvers of DFSPH, the density solve and the divergence solve, as one
//! relaxed Jacobi loop parameterised by what differs ([`Solve`]): the pressures they update,
//! their source term, tolerance and step scale, the density solve's warm start and momentum.

use integrals::Kernel;
use rayon::prelude::*;

use crate::geometry::V2;
use crate::scene::{BoundaryModel, SolverParams};

use super::contacts::ContactBlock;
use super::neighbours::NbBlock;
use super::{Sim, BLOCK};

/// Relaxation of the pressure updates of particles that see a wall: the wall's pressure
/// response to a particle's own pressure is invisible to the Jacobi diagonal, and a full step
/// there oscillates.
const WALL_RELAXATION: f64 = 0.5;
/// Minimum number of density-solver iterations (each one pressure update).
const MIN_DENSITY_ITERATIONS: usize = 1;
/// The largest existing compression `(ρ − ρ₀)/ρ₀` one step corrects. A larger one (from the
/// initial lattice next to a wall, or after an iteration cap) is removed over several steps
/// instead of with one huge velocity.
const STATIC_CORRECTION_CAP: f64 = 5e-3;

/// The existing density error the density solver corrects in this step.
#[inline]
fn static_error(rho: f64, rho0: f64) -> f64 {
    (rho - rho0).min(STATIC_CORRECTION_CAP * rho0)
}

/// The solvers' settings and the state they keep across steps.
#[derive(Debug, Clone)]
pub struct PressureSolver {
    /// The scene's solver settings.
    pub params: SolverParams,
    /// Factor on the scene's relaxation `ω` (and momentum `β`): halved each time a solve
    /// diverges, for the rest of the run.
    pub relax_scale: f64,
    /// How often a diverging solve restarted with half the relaxation.
    pub relaxation_cuts: usize,
}

impl PressureSolver {
    /// The scene's settings, at full relaxation.
    pub fn new(params: SolverParams) -> PressureSolver {
        PressureSolver {
            params,
            relax_scale: 1.0,
            relaxation_cuts: 0,
        }
    }

    /// Whether a solve diverges: its residual `err` grew to ten times that of its first
    /// iterate `err0` and to ten times the tolerance `tol` (or is not finite). Jacobi with
    /// relaxation `ω` diverges once `ω` exceeds `2/λ_max` of the (diagonally scaled) system,
    /// which shrinks as the neighbour count grows:
    /// with `ω = 0.7` the dam break at `h = 4 Δx` blew up in its first solve. Then the
    /// relaxation (and the momentum) are halved for the rest of the run, and the caller
    /// restarts the solve. Never for a converging solve.
    fn diverging(&mut self, err: f64, err0: f64, tol: f64) -> bool {
        let grew = !err.is_finite() || (err0.is_finite() && err > 10.0 * err0.max(tol));
        if grew && self.relax_scale > 1e-3 {
            self.relax_scale *= 0.5;
            self.relaxation_cuts += 1;
            true
        } else {
            false
        }
    }
}

/// What a pressure solve is after.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Solve {
    /// Pressures `κ` that bring the predicted density to `ρ₀`, warm-started with the previous
    /// step's; `static_share = min(1, Δt/Δt_cfl)`: a step shorter than the CFL step (one that
    /// lands on an output time) corrects only that share of the existing density error, so the
    /// velocity it takes stays that of a full step.
    Density { static_share: f64 },
    /// Pressures `κ_v` that make `Dρ/Dt` vanish where the fluid is compressed (started from
    /// zero every step).
    Divergence,
}

impl<K: Kernel> Sim<K> {
    /// Density solver (see [`Solve::Density`]).
    pub(super) fn solve_density(&mut self, dt: f64, static_share: f64) -> (usize, bool) {
        self.jacobi(dt, Solve::Density { static_share })
    }

    /// Divergence solver (see [`Solve::Divergence`]).
    pub(super) fn solve_divergence(&mut self, dt: f64) -> (usize, bool) {
        self.jacobi(dt, Solve::Divergence)
    }

    /// The relaxed Jacobi iteration of both solves: the velocities from the current pressures,
    /// the residual, then `κᵢ ← max(0, κᵢ + ω source αᵢ scale [+ β (κᵢ − κᵢ⁻)])`, until the
    /// residual is within the tolerance or the iteration cap is hit; a diverging solve starts
    /// over with half the relaxation. Returns the iterations and whether the cap stopped it
    /// short of the tolerance.
    fn jacobi(&mut self, dt: f64, solve: Solve) -> (usize, bool) {
        self.scratch.v_adv.copy_from_slice(&self.fluid.v);
        let params = self.pressure.params;
        let cap = params.max_iterations;
        let (tol, min_iterations, scale) = match solve {
            Solve::Density { .. } => {
                self.scratch.kappa_prev.resize(self.fluid.kappa.len(), 0.0);
                self.scratch.kappa_start.clone_from(&self.fluid.kappa);
                (
                    params.density_tolerance,
                    MIN_DENSITY_ITERATIONS,
                    1.0 / (dt * dt),
                )
            }
            Solve::Divergence => {
                self.fluid.kappa_v.par_iter_mut().for_each(|k| *k = 0.0);
                (params.divergence_tolerance, 0, 1.0 / dt)
            }
        };
        let mut it = 0;
        let mut err0 = f64::NAN;
        loop {
            let omega = params.relaxation * self.pressure.relax_scale;
            let momentum = params.momentum * self.pressure.relax_scale;
            let density = matches!(solve, Solve::Density { .. });
            if density || it > 0 {
                self.apply_pressure(density, dt);
            }
            let err = self.residual(solve, dt);
            if it == 0 {
                err0 = err;
            } else if self.pressure.diverging(err, err0, tol) {
                // Start over from the warm start with half the relaxation.
                match solve {
                    Solve::Density { .. } => {
                        self.fluid.kappa.clone_from(&self.scratch.kappa_start);
                    }
                    Solve::Divergence => {
                        self.fluid.kappa_v.par_iter_mut().for_each(|k| *k = 0.0);
                        self.fluid.v.copy_from_slice(&self.scratch.v_adv);
                    }
                }
                it = 0;
                continue;
            }
            if (it >= min_iterations && err <= tol) || it >= cap {
                return (it, it >= cap && err > tol);
            }
            let (fluid_omega, wall_omega) = (omega, omega.min(WALL_RELAXATION));
            let relax = |m0: f64| if m0 > 0.0 { wall_omega } else { fluid_omega };
            let (src, alpha, m0b) = (&self.scratch.src, &self.scratch.alpha, &self.wall.m0b);
            match solve {
                Solve::Density { .. } => {
                    let beta = if it == 0 { 0.0 } else { momentum };
                    self.fluid
                        .kappa
                        .par_iter_mut()
                        .zip(self.scratch.kappa_prev.par_iter_mut())
                        .zip(src.par_iter().zip(alpha.par_iter().zip(m0b.par_iter())))
                        .for_each(|((k, kp), (s, (a, m0)))| {
                            let w = relax(*m0);
                            let new = (*k + s * a * scale * w + beta * (*k - *kp)).max(0.0);
                            *kp = *k;
                            *k = new;
                        });
                }
                Solve::Divergence => {
                    self.fluid
                        .kappa_v
                        .par_iter_mut()
                        .zip(src.par_iter().zip(alpha.par_iter().zip(m0b.par_iter())))
                        .for_each(|(k, (s, (a, m0)))| {
                            let w = relax(*m0);
                            *k = (*k + s * a * scale * w).max(0.0)
                        });
                }
            }
            it += 1;
        }
    }

    /// The source term of every particle for the current velocities into the scratch `src`,
    /// and the solve's residual (relative to `ρ₀`):
    /// - density: `ρᵢ* − ρ₀ = static_error(ρᵢ) · static_share + Δt Dρᵢ/Dt`;
    /// - divergence: under-dense particles (free surface, splashes) may compress up to rest
    ///   density within the step, `Dρᵢ/Dt − max(ρ₀ − ρᵢ, 0)/Δt`, times `Δt`.
    fn residual(&mut self, solve: Solve, dt: f64) -> f64 {
        let rho0 = self.rho0;
        let f = &self.fluid;
        let rho = &f.rho;
        let (v, nb, src) = (&f.v, &self.nb, &mut self.scratch.src);
        let walls = (&self.wall.gb[..], &self.wall.vb[..]);
        match solve {
            Solve::Density { static_share } => {
                density_rate(v, walls, nb, &f.kappa, src, |i, d| {
                    static_error(rho[i], rho0) * static_share + dt * d
                }) / rho0
            }
            Solve::Divergence => {
                let inv_dt = 1.0 / dt;
                density_rate(v, walls, nb, &f.kappa_v, src, |i, d| {
                    d - (rho0 - rho[i]).max(0.0) * inv_dt
                }) * dt
                    / rho0
            }
        }
    }

    /// The pressure accelerations of the pressures `κ` (the density solver's when
    /// `kappa_is_density`, else the divergence solver's), and the velocities
    /// `v = v_adv + Δt a` (the MLS boundary pressures are clamped at zero).
    fn apply_pressure(&mut self, kappa_is_density: bool, dt: f64) {
        self.mls_pressures(kappa_is_density);
        let f = &mut self.fluid;
        let kappa = if kappa_is_density {
            &f.kappa
        } else {
            &f.kappa_v
        };
        let rho0 = self.rho0;
        let model = self.model;
        let press = &self.scratch.press;
        let (rho, gb, nb) = (&f.rho, &self.wall.gb, &self.nb);
        let vert_p = &self.vertices.p;
        let v_adv = &self.scratch.v_adv;
        self.contacts
            .par_iter_mut()
            .zip(f.v.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, (bc, vel))| {
                let blk = &nb[b];
                for (l, vel) in vel.iter_mut().enumerate() {
                    let i = b * BLOCK + l;
                    let ki = kappa[i];
                    let r = blk.range(l);
                    let mut a = V2::zeros();
                    for (&j, mg) in blk.j[r.clone()].iter().zip(&blk.mg[r]) {
                        a -= mg * (ki + kappa[j as usize]);
                    }
                    let wall = WallTerms {
                        model,
                        rho0,
                        press,
                        vert_p,
                    };
                    wall.add(&mut a, &mut NoSplit, bc, l, gb[i], ki, rho[i]);
                    *vel = v_adv[i] + a * dt;
                }
            });
    }

    /// The pressures the MLS boundary models fit, `p = κ ρ²` (into the scratch `press`), and
    /// for mls-barycentric the wall vertices' MLS pressures (clamped at zero), of the pressures
    /// `κ` (the density solver's when `kappa_is_density`, else the divergence solver's).
    pub(super) fn mls_pressures(&mut self, kappa_is_density: bool) {
        let f = &self.fluid;
        let kappa = if kappa_is_density {
            &f.kappa
        } else {
            &f.kappa_v
        };
        if self.model != BoundaryModel::Mirror {
            self.scratch
                .press
                .par_iter_mut()
                .zip(kappa.par_iter().zip(f.rho.par_iter()))
                .for_each(|(p, (k, r))| *p = k * r * r);
        }
        let press = &self.scratch.press;
        let vx = &mut self.vertices;
        if self.model == BoundaryModel::MlsBarycentric {
            let (off, mls) = (&vx.off, &vx.mls);
            vx.p.par_iter_mut().enumerate().for_each(|(s, p)| {
                let terms = &mls[off[s] as usize..off[s + 1] as usize];
                *p = terms
                    .iter()
                    .map(|t| t.c * press[t.j as usize])
                    .sum::<f64>()
                    .max(0.0);
            });
        }
    }

    /// Replaces the density solver's warm start by its Shepard average over the fluid
    /// neighbours, `κᵢ ← Σⱼ Vⱼ Wᵢⱼ κⱼ / Σⱼ Vⱼ Wᵢⱼ` (self included). The symmetric pressure force
    /// cannot see a pressure that alternates from one particle row to the next (a null mode),
    /// so once excited it would stay; the average removes it, the solver restores the rest.
    pub(super) fn smooth_pressure(&mut self) {
        let inv_h = 1.0 / self.h;
        let f = &mut self.fluid;
        let (x, mass, rho, kappa, nb) = (&f.x, &f.mass, &f.rho, &f.kappa, &self.nb);
        let periodic = self.periodic;
        let w0 = K::w(0.0);
        self.scratch
            .kappa_prev
            .par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, out)| {
                let blk = &nb[b];
                for (l, o) in out.iter_mut().enumerate() {
                    let i = b * BLOCK + l;
                    let vi = mass[i] / rho[i];
                    let (mut num, mut den) = (vi * w0 * kappa[i], vi * w0);
                    for &j in &blk.j[blk.range(l)] {
                        let j = j as usize;
                        let w = K::w(periodic.wrap(x[i] - x[j]).norm() * inv_h) * mass[j] / rho[j];
                        num += w * kappa[j];
                        den += w;
                    }
                    *o = num / den;
                }
            });
        std::mem::swap(&mut f.kappa, &mut self.scratch.kappa_prev);
    }
}

/// Where the wall terms of a particle go, besides its acceleration: nowhere in the solves
/// ([`NoSplit`]), to each contact's solid for the wall forces ([`BySolid`]).
pub(super) trait Split {
    /// Whether to split the term of the particle's own pressure (`ρ₀ Σ_T G0` times `κᵢ`) by
    /// contact; the solves take it as one product.
    const SPLIT: bool;
    /// The acceleration `a` that contact `c` (of solid `solid`) gives the particle.
    fn add(&mut self, solid: u32, a: V2);
}

/// The solves: the wall terms only accelerate the particle.
pub(super) struct NoSplit;

impl Split for NoSplit {
    const SPLIT: bool = false;
    #[inline(always)]
    fn add(&mut self, _: u32, _: V2) {}
}

/// The wall forces: each contact's part of the particle's wall acceleration, by solid.
pub(super) struct BySolid<'a>(pub &'a mut [V2]);

impl Split for BySolid<'_> {
    const SPLIT: bool = true;
    #[inline(always)]
    fn add(&mut self, solid: u32, a: V2) {
        self.0[solid as usize] += a;
    }
}

/// The pressure terms of the walls (module docs of [`super`], `aᵢᵖ`'s wall part), for each
/// boundary model: the one implementation the solves and the wall forces share.
pub(super) struct WallTerms<'a> {
    pub model: BoundaryModel,
    pub rho0: f64,
    /// The particles' pressures (the MLS fits', mls-contact).
    pub press: &'a [f64],
    /// The wall vertices' MLS pressures (mls-barycentric).
    pub vert_p: &'a [f64],
}

impl WallTerms<'_> {
    /// Subtracts the wall terms of particle `l` of the contact block `bc` from `a` (in the
    /// solves' order), each contact's part also to `split`: `gb = ρ₀ Σ_T G0`, `ki = κᵢ`,
    /// `ri = ρᵢ`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn add<S: Split>(
        &self,
        a: &mut V2,
        split: &mut S,
        bc: &ContactBlock,
        l: usize,
        gb: V2,
        ki: f64,
        ri: f64,
    ) {
        let rho0 = self.rho0;
        // The particle's own pressure: κᵢ, or the mirror's κᵢ(1 + ρᵢ²/ρ₀²).
        let own = match self.model {
            BoundaryModel::Mirror => ki * (1.0 + ri * ri / (rho0 * rho0)),
            _ => ki,
        };
        *a -= gb * own;
        let r = bc.range(l);
        if S::SPLIT {
            for c in r.clone() {
                split.add(bc.solid[c], -(bc.g0[c] * rho0) * own);
            }
        }
        match self.model {
            BoundaryModel::Mirror => {}
            BoundaryModel::MlsContact => {
                if !r.is_empty() {
                    let terms = &bc.plane[bc.plane_off[l] as usize..bc.plane_off[l + 1] as usize];
                    let mut plane = [0.0; 3];
                    for t in terms {
                        let p = self.press[t.j as usize];
                        plane[0] += t.c[0] * p;
                        plane[1] += t.c[1] * p;
                        plane[2] += t.c[2] * p;
                    }
                    let inv_rho0 = 1.0 / rho0;
                    for c in r {
                        let d = &bc.dq[c];
                        let pb = (plane[0] + plane[1] * d.x + plane[2] * d.y).max(0.0);
                        let t = bc.g0[c] * (pb * inv_rho0);
                        *a -= t;
                        split.add(bc.solid[c], -t);
                    }
                }
            }
            BoundaryModel::MlsBarycentric => {
                for c in r {
                    let (gk, slot) = (&bc.gk[c], &bc.vslot[c]);
                    for q in 0..3 {
                        let pv = self.vert_p[slot[q] as usize];
                        let t = gk[q] * (pv / rho0);
                        *a -= t;
                        split.add(bc.solid[c], -t);
                    }
                }
            }
        }
    }
}

/// `Dρ/Dt` of every particle for the velocities `v` (the walls' terms `ρ₀ Σ_T G0·vᵢ − ρ₀ Σ_T
/// ∫_T v_b·∇W` from `(gb, vb)`), turned into the solver's source by `source(i, Dρᵢ/Dt)` into
/// `src`; returns the mean residual of the complementarity problem with the pressures
/// `kappa`: `|source|` where `κ > 0`, `max(source, 0)` where `κ = 0`.
fn density_rate(
    v: &[V2],
    (gb, vb): (&[V2], &[f64]),
    nb: &[NbBlock],
    kappa: &[f64],
    src: &mut [f64],
    source: impl Fn(usize, f64) -> f64 + Sync + Send,
) -> f64 {
    let sum: f64 = src
        .par_chunks_mut(BLOCK)
        .enumerate()
        .map(|(b, src)| {
            let blk = &nb[b];
            let mut res = 0.0;
            for (l, s) in src.iter_mut().enumerate() {
                let i = b * BLOCK + l;
                let vi = v[i];
                let r = blk.range(l);
                let mut d = 0.0;
                for (&j, mg) in blk.j[r.clone()].iter().zip(&blk.mg[r]) {
                    d += (vi - v[j as usize]).dot(mg);
                }
                // (`− vb` is `− 0` for walls at rest: the same bits.)
                let src = source(i, d + gb[i].dot(&vi) - vb[i]);
                *s = src;
                res += if kappa[i] > 0.0 {
                    src.abs()
                } else {
                    src.max(0.0)
                };
            }
            res
        })
        .sum();
    sum / src.len().max(1) as f64
}
