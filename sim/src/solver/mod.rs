//! Divergence-free SPH (Bender & Koschier 2015) with boundaries given as exact triangle integrals.
//!
//! # Formula
//! ```text
//! ρᵢ      = Σⱼ m Wᵢⱼ + ρ₀ Σ_T M0(T)                                     (docs/design.md §4)
//! Dρᵢ/Dt  = Σⱼ m (vᵢ − vⱼ)·∇Wᵢⱼ + ρ₀ Σ_T G0(T)·vᵢ                        (static walls)
//! aᵢᵖ     = −Σⱼ m (κᵢ + κⱼ) ∇Wᵢⱼ − ρ₀ Σ_T (p_b/ρ₀² + κᵢ) G0(T),  κ = p/ρ²   (paper eqs. 48–53)
//!   mls-contact:     p_b = MLS pressure at the particle's closest point of T     (eq. 53),
//!                    from one linear MLS fit per particle around its closest wall point
//!   mls-barycentric: ρ₀ Σ_T Σₖ (p_k/ρ₀²) Gₖ(T), p_k = MLS pressure at vertex k  (eq. 52)
//!   mirror:          p_b = pᵢ
//! αᵢ      = 1 / (|sᵢ|² + m² Σⱼ |∇Wᵢⱼ|²),  sᵢ = Σⱼ m ∇Wᵢⱼ + ρ₀ Σ_T G0(T)
//! density solver:     κᵢ ← max(0, κᵢ + ω (ρᵢ* − ρ₀) αᵢ / Δt² + β (κᵢ − κᵢ⁻)),
//!                     ρᵢ* − ρ₀ = min(ρᵢ − ρ₀, 0.005 ρ₀) min(1, Δt/Δt_cfl) + Δt Dρᵢ/Dt
//!                     (κᵢ⁻ the previous iterate, β the momentum, 0 unless the scene sets it)
//! divergence solver:  κᵢ ← max(0, κᵢ + (Dρᵢ/Dt − max(ρ₀ − ρᵢ, 0)/Δt) αᵢ / Δt)
//! viscosity           aᵢ = 2(d+2) ν Σⱼ (2m/(ρᵢ+ρⱼ)) (vᵢⱼ·xᵢⱼ)/(|xᵢⱼ|² + 0.01h²) ∇Wᵢⱼ   (eq. 57)
//! wall friction       aᵢ = −2(d+2) ν_w |nᵢ| / √(dᵢ² + 0.01h²) · (vᵢ − (vᵢ·n̂ᵢ)n̂ᵢ),  nᵢ = Σ_T G0  (eq. 54)
//! no-slip walls       aᵢ = 2ν Σⱼ (2mⱼ/(ρᵢ+ρⱼ)) (vⱼ − vᵢ) Fᵢⱼ + 2ν Σ_T ∫_T (v_ext − vᵢ) F   (instead of
//!                     the two above; F = −w'(q)/(q h⁴), exact wall integrals: forces/no_slip.rs)
//! ```
//! Each solver iteration recomputes the velocity from the accumulated pressures,
//! `v = v_adv + Δt aᵖ(κ)`, so the non-negativity of `κ` and of the MLS pressures is exact.
//! `dᵢ` is the distance to the closest boundary point.
//!
//! # References
//! J. Bender, D. Koschier, "Divergence-free smoothed particle hydrodynamics", SCA 2015.
//! S. Band, C. Gissler, A. Peer, M. Teschner, "MLS pressure boundaries for divergence-free and
//! viscous SPH fluids", Computers & Graphics 76 (2018).
//! R. Winchenbach, A. Kolb, N. Thuerey, "Fully Analytic Higher-Order Boundary Integrals for
//! Two-Dimensional SPH", §VI.

//!
//! # Layout
//! The state by responsibility: [`Fluid`] (the particles), [`Solid`] (one per boundary solid:
//! its mesh in its own frame, its [`Pose`], the force and torque it receives, `wall_forces.rs`), [`WallSums`] (each particle's sums over the walls),
//! the contacts (`contacts.rs`: the particle–triangle pairs within `h`, each with the solid it
//! belongs to), the fluid neighbours (`neighbours.rs`), the MLS boundary pressures (`mls.rs`),
//! the non-pressure forces ([`forces`]), the two pressure solvers sharing one Jacobi loop
//! (`pressure.rs`), the set-up (`init.rs`) and the solver scratch (`scratch.rs`).

use std::marker::PhantomData;

use integrals::{Kernel, Precision};
use rayon::prelude::*;

use crate::geometry;
use crate::grid::{Cells, ParticleGrid};
use crate::scene::{BoundaryModel, Scene};

mod contacts;
mod fluid;
pub mod forces;
mod init;
mod mls;
mod neighbours;
mod pressure;
mod scratch;
mod solid;
mod wall_forces;

pub use contacts::WallSums;
pub use fluid::Fluid;
pub use pressure::PressureSolver;
pub use solid::{Pose, Solid};

use contacts::ContactBlock;
use forces::Forces;
use mls::Vertices;
use neighbours::NbBlock;
use scratch::Scratch;
use wall_forces::sum_loads;

/// Particles per block: the unit of parallel work and of neighbour storage.
const BLOCK: usize = 256;

/// Per-step solver statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    /// Time step used.
    pub dt: f64,
    /// Density-solver iterations.
    pub density_iterations: usize,
    /// Divergence-solver iterations.
    pub divergence_iterations: usize,
    /// Whether a solver stopped at its iteration cap.
    pub hit_iteration_cap: bool,
    /// Particles found inside a boundary triangle after the position update.
    pub penetrations: usize,
}

/// A stop for a clear reason: the simulation is no longer meaningful.
#[derive(Debug, Clone, PartialEq)]
pub struct BlowUp {
    /// Simulated time at which it was detected.
    pub time: f64,
    /// Step number.
    pub step: usize,
    /// What happened.
    pub reason: String,
}

impl std::fmt::Display for BlowUp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "simulation stopped at t = {:.6} s (step {}): {}",
            self.time, self.step, self.reason
        )
    }
}

impl std::error::Error for BlowUp {}

/// Seconds spent in the parts of the steps so far.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timing {
    /// The density solver.
    pub density: f64,
    /// The rebuild (neighbours, boundary integrals, MLS); see [`RebuildTiming`].
    pub rebuild: f64,
    /// The divergence solver.
    pub divergence: f64,
    /// The contact condition and the position update.
    pub advance: f64,
}

impl Timing {
    /// `[density, rebuild, divergence, advance]`, the order of `summary.json`'s `solver_time_s`.
    pub fn as_array(&self) -> [f64; 4] {
        [self.density, self.rebuild, self.divergence, self.advance]
    }
}

/// Seconds of the rebuilds so far spent in their parts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RebuildTiming {
    /// Sorting the particles by cell.
    pub sort: f64,
    /// The boundary integrals.
    pub boundary: f64,
    /// The fluid neighbours, densities and DFSPH factors.
    pub neighbours: f64,
    /// The MLS weights.
    pub mls: f64,
}

impl RebuildTiming {
    /// `[sort, boundary, neighbours, mls]`, the order of `summary.json`'s `rebuild_time_s`.
    pub fn as_array(&self) -> [f64; 4] {
        [self.sort, self.boundary, self.neighbours, self.mls]
    }
}

/// The simulator state for kernel `K`.
#[derive(Debug)]
pub struct Sim<K: Kernel> {
    /// Support radius `h`.
    pub h: f64,
    /// Particle spacing.
    pub dx: f64,
    /// Rest density.
    pub rho0: f64,
    /// The fluid particles.
    pub fluid: Fluid,
    /// The boundary solids (static: each at its identity pose).
    pub solids: Vec<Solid>,
    /// Each particle's sums over the walls (all solids together).
    pub wall: WallSums,
    /// Boundary pressure model.
    pub model: BoundaryModel,
    /// How the boundary integrals are evaluated.
    pub precision: Precision,
    /// Gravity, viscosity and wall friction.
    pub forces: Forces,
    /// The density and divergence solvers' settings and state.
    pub pressure: PressureSolver,
    /// Velocity scale used to detect a CFL collapse: `√(2 g H)` (gravity and any body force),
    /// or the walls' surface speed.
    pub v_ref: f64,
    /// The largest surface speed of the walls ([`Solid::surface_speed`]).
    pub wall_speed: f64,
    /// Velocities are damped for `t < settle_time` (see [`Scene::settle_time`]).
    settle_time: f64,
    /// The domain's periodic axes (none: every difference of positions as it is).
    pub periodic: crate::periodic::Periodic,

    grid: ParticleGrid,
    nb: Vec<NbBlock>,
    contacts: Vec<ContactBlock>,
    /// Active vertices (mls-barycentric): MLS terms, and pressure per vertex.
    vertices: Vertices,
    scratch: Scratch,

    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub steps: usize,
    /// Total penetrations so far (particle-steps inside a boundary triangle).
    pub penetrations: usize,
    /// Particle-steps in which the contact condition had to slow a particle down.
    pub contact_corrections: usize,
    /// Seconds spent in the parts of the steps.
    pub timing: Timing,
    /// Seconds of the rebuild spent in its parts.
    pub rebuild_timing: RebuildTiming,
    _kernel: PhantomData<K>,
}

impl<K: Kernel> Sim<K> {
    /// Sets up the simulation of a validated scene (no step taken yet).
    pub fn new(scene: &Scene) -> Sim<K> {
        let h = scene.h();
        let dx = scene.spacing;
        let rho0 = scene.rest_density;
        let nominal_mass = init::lattice_mass::<K>(scene);
        let n = scene.particles.len();
        let (lo, hi) = (scene.domain_min, scene.domain_max);
        let cells = Cells::new(lo, hi, h);
        let solids = Solid::from_scene(scene, cells, h);
        // (A body force accelerates the fluid like gravity: its velocity scale too.)
        let g = scene
            .gravity
            .norm()
            .max((scene.gravity + scene.body_force).norm());
        let (plo, phi) = geometry::bbox(&scene.particles);
        let height = (phi.y - plo.y).max(phi.x - plo.x).max(dx);
        let wall_speed = solids.iter().map(Solid::surface_speed).fold(0.0, f64::max);
        let v_ref = (2.0 * g * height)
            .sqrt()
            .max(wall_speed)
            .max(scene.solver.cfl * dx / scene.solver.max_dt);
        let vertices = Vertices::new(&solids);
        let mut sim = Sim {
            h,
            dx,
            rho0,
            fluid: Fluid::new(&scene.particles, nominal_mass, rho0),
            solids,
            wall: WallSums::new(n),
            model: scene.model,
            precision: if scene.exact_integrals {
                Precision::Exact
            } else {
                Precision::Fast
            },
            forces: Forces::new(scene),
            pressure: PressureSolver::new(scene.solver),
            v_ref,
            wall_speed,
            settle_time: scene.settle_time,
            periodic: scene.periodicity(),
            grid: ParticleGrid::new(Cells::new(lo, hi, h / ParticleGrid::REACH as f64)),
            nb: vec![NbBlock::default(); n.div_ceil(BLOCK)],
            contacts: vec![ContactBlock::default(); n.div_ceil(BLOCK)],
            vertices,
            scratch: Scratch::new(n),
            time: 0.0,
            steps: 0,
            penetrations: 0,
            contact_corrections: 0,
            timing: Timing::default(),
            rebuild_timing: RebuildTiming::default(),
            _kernel: PhantomData,
        };
        sim.rebuild();
        sim.calibrate_masses();
        sim.hydrostatic_start();
        sim
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.fluid.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.fluid.is_empty()
    }

    /// Pressure of each particle (`κ ρ²` of the density solver).
    pub fn pressure(&self) -> Vec<f64> {
        self.fluid.pressure()
    }

    /// How often a diverging solve restarted with half the relaxation.
    pub fn relaxation_cuts(&self) -> usize {
        self.pressure.relaxation_cuts
    }

    /// Sorts the particles by cell and recomputes neighbours, boundary contacts, densities,
    /// DFSPH factors and MLS weights for the current positions.
    fn rebuild(&mut self) {
        let t0 = std::time::Instant::now();
        self.grid.sort(&self.fluid.x, &mut self.scratch.order);
        self.fluid
            .permute(&self.scratch.order, &mut self.scratch.reorder);
        let t1 = std::time::Instant::now();
        self.boundary_contacts();
        let t2 = std::time::Instant::now();
        self.fluid_neighbours();
        let t3 = std::time::Instant::now();
        self.mls_weights();
        let t4 = std::time::Instant::now();
        let r = &mut self.rebuild_timing;
        r.sort += (t1 - t0).as_secs_f64();
        r.boundary += (t2 - t1).as_secs_f64();
        r.neighbours += (t3 - t2).as_secs_f64();
        r.mls += (t4 - t3).as_secs_f64();
    }

    /// The CFL time step: `Δt = cfl · Δx / max|v|`, at most `max_dt`, with `max|v|` over the
    /// particles and the walls' surfaces (a lid drives the fluid at rest from the first step);
    /// and that largest speed.
    pub fn cfl_dt(&self) -> (f64, f64) {
        let vmax = self
            .fluid
            .v
            .par_iter()
            .map(|v| v.norm_squared())
            .reduce(|| 0.0, f64::max)
            .sqrt()
            .max(self.wall_speed);
        let params = &self.pressure.params;
        let mut dt = if vmax > 0.0 {
            (params.cfl * self.dx / vmax).min(params.max_dt)
        } else {
            params.max_dt
        };
        // No-slip walls: the explicit viscous step's limit too.
        if let Some(ns) = &self.forces.no_slip {
            dt = dt.min(ns.max_dt(self.h));
        }
        (dt, vmax)
    }

    /// Checks for NaN and runaway velocities.
    fn check(&self, vmax: f64, dt_cfl: f64) -> Result<(), BlowUp> {
        let bad = |reason: String| BlowUp {
            time: self.time,
            step: self.steps,
            reason,
        };
        let finite = |x: f64, y: f64| x.is_finite() && y.is_finite();
        if !vmax.is_finite()
            || self.fluid.x.par_iter().any(|p| !finite(p.x, p.y))
            || self.fluid.v.par_iter().any(|v| !finite(v.x, v.y))
        {
            return Err(bad("a position or velocity is NaN or infinite".into()));
        }
        if vmax > 50.0 * self.v_ref {
            return Err(bad(format!(
                "CFL collapse: max |v| = {vmax:.3e} m/s is more than 50 times the velocity scale {:.3e} m/s (time step {dt_cfl:.3e} s)",
                self.v_ref
            )));
        }
        Ok(())
    }

    /// One DFSPH step of at most `dt_limit`.
    pub fn step(&mut self, dt_limit: f64) -> Result<StepStats, BlowUp> {
        let (dt_cfl, vmax) = self.cfl_dt();
        self.check(vmax, dt_cfl)?;
        let dt = dt_cfl.min(dt_limit);
        let friction = self.friction_loads(dt);
        self.non_pressure(dt);
        let acc = &self.scratch.acc;
        self.fluid
            .v
            .par_iter_mut()
            .zip(acc.par_iter())
            .for_each(|(v, a)| *v += a * dt);
        if self.time < self.settle_time {
            self.smooth_pressure();
        }
        let t0 = std::time::Instant::now();
        let (density_iterations, cap1) = self.solve_density(dt, (dt / dt_cfl).min(1.0));
        let density = self.pressure_loads(true);
        let t1 = std::time::Instant::now();
        let (corrections, contact) = self.contact_condition(dt);
        self.contact_corrections += corrections;
        self.fluid
            .x
            .par_iter_mut()
            .zip(self.fluid.v.par_iter())
            .for_each(|(x, v)| *x += v * dt);
        // The loads so far, their torques about the solids' reference points now: carried
        // to where those are at the step's end when the solids move.
        let mut early = sum_loads(sum_loads(friction, density), contact);
        // Moving solids to where their motions have them at the step's end.
        let end = self.time + dt;
        if self.solids.iter().any(|s| s.moves()) {
            let before = self.references();
            for s in self.solids.iter_mut().filter(|s| s.moves()) {
                s.move_to(end);
                s.drift(dt);
            }
            early = self.carried(early, &before);
            if let Some(reason) = solid::overlap(&self.solids) {
                return Err(BlowUp {
                    time: end,
                    step: self.steps + 1,
                    reason,
                });
            }
        }
        let (penetrations, fixups) = self.resolve_penetrations(dt);
        self.penetrations += penetrations;
        if self.periodic.any() {
            let periodic = self.periodic;
            self.fluid
                .x
                .par_iter_mut()
                .for_each(|x| *x = periodic.wrap_point(*x));
        }
        let t2 = std::time::Instant::now();
        self.rebuild();
        let t3 = std::time::Instant::now();
        let (divergence_iterations, cap2) = self.solve_divergence(dt);
        let divergence = self.pressure_loads(false);
        self.set_loads(sum_loads(sum_loads(early, fixups), divergence));
        // Free bodies: the step's loads and gravity change their velocities (what the fluid
        // received from them, it gave them back).
        let g = self.forces.gravity.g;
        for s in self.solids.iter_mut().filter(|s| s.body.is_some()) {
            s.kick(g, dt);
        }
        if self.time < self.settle_time {
            let f = 1.0 / (1.0 + dt * 20.0 / self.settle_time);
            self.fluid.v.par_iter_mut().for_each(|v| *v *= f);
        }
        let t4 = std::time::Instant::now();
        self.timing.density += (t1 - t0).as_secs_f64();
        self.timing.rebuild += (t3 - t2).as_secs_f64();
        self.timing.divergence += (t4 - t3).as_secs_f64();
        self.timing.advance += (t2 - t1).as_secs_f64();
        self.time += dt;
        self.steps += 1;
        Ok(StepStats {
            dt,
            density_iterations,
            divergence_iterations,
            hit_iteration_cap: cap1 || cap2,
            penetrations,
        })
    }

    /// Mean and maximum density error `max(ρ − ρ₀, 0)/ρ₀` of the current state.
    pub fn density_error(&self) -> (f64, f64) {
        self.fluid.density_error(self.rho0)
    }

    /// Kinetic energy `Σ ½ m |v|²`.
    pub fn kinetic_energy(&self) -> f64 {
        self.fluid.kinetic_energy()
    }

    /// Potential energy `−Σ m g·x`.
    pub fn potential_energy(&self) -> f64 {
        self.fluid.potential_energy(self.forces.gravity.g)
    }
}

/// `W(r)` for the support radius `1/inv_h`.
#[inline]
fn kernel_w<K: Kernel>(r: f64, inv_h: f64) -> f64 {
    K::w(r * inv_h) * inv_h * inv_h
}
