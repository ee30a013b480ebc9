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
//! viscosity           aᵢ = 2(d+2) ν Σⱼ (m/ρⱼ) (vᵢⱼ·xᵢⱼ)/(|xᵢⱼ|² + 0.01h²) ∇Wᵢⱼ   (eq. 57)
//! wall friction       aᵢ = −2(d+2) ν_w |nᵢ| / √(dᵢ² + 0.01h²) · (vᵢ − (vᵢ·n̂ᵢ)n̂ᵢ),  nᵢ = Σ_T G0  (eq. 54)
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

use std::marker::PhantomData;

use integrals::{Kernel, Precision, Triangle};
use rayon::prelude::*;

use crate::boundary::{mls_plane, BoundaryMesh, MlsPlaneTerm, MlsTerm};
use crate::geometry::{self, P2, V2};
use crate::grid::{Cells, ParticleGrid, TriangleGrid};
use crate::scene::{BoundaryModel, Scene, SolverParams};

/// Particles per block: the unit of parallel work and of neighbour storage.
const BLOCK: usize = 256;
/// `2(d + 2)` in two dimensions (paper eq. 56).
const LAPLACE: f64 = 8.0;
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

/// Neighbours of the particles of one block (compressed rows).
#[derive(Debug, Default, Clone)]
struct NbBlock {
    off: Vec<u32>,
    j: Vec<u32>,
    /// `m_j ∇Wᵢⱼ`.
    mg: Vec<V2>,
}

impl NbBlock {
    #[inline]
    fn range(&self, local: usize) -> std::ops::Range<usize> {
        self.off[local] as usize..self.off[local + 1] as usize
    }
}

/// Boundary contacts of the particles of one block (compressed rows), for the MLS models.
#[derive(Debug, Default, Clone)]
struct BcBlock {
    off: Vec<u32>,
    tri: Vec<u32>,
    g0: Vec<V2>,
    closest: Vec<P2>,
    /// Barycentric gradient weights (mls-barycentric only).
    gk: Vec<[V2; 3]>,
    /// mls-contact: the MLS plane fitted around each particle's closest wall point,
    /// `plane[plane_off[l]..plane_off[l + 1]]`, and the offset `(q − x_b)/h` of each contact's
    /// closest point `q` from that fit centre `x_b`.
    plane_off: Vec<u32>,
    plane: Vec<MlsPlaneTerm>,
    dq: Vec<V2>,
    /// Scratch of `boundary_contacts`: the block's (particle, triangle) pairs within `h`, in
    /// order, with each one's particle (index in the block), triangle and closest point, and
    /// the batch entry points' results.
    pairs: Vec<integrals::Pair>,
    contact: Vec<(u32, u32, P2)>,
    vg: Vec<Result<integrals::ValueGradient, integrals::IntegralError>>,
    full: Vec<Result<integrals::TriangleIntegrals, integrals::IntegralError>>,
}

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
            "simulation blew up at t = {:.6} s (step {}): {}",
            self.time, self.step, self.reason
        )
    }
}

impl std::error::Error for BlowUp {}

/// The simulator state for kernel `K`.
#[derive(Debug)]
pub struct Sim<K: Kernel> {
    /// Support radius `h`.
    pub h: f64,
    /// Particle spacing.
    pub dx: f64,
    /// Rest density.
    pub rho0: f64,
    /// Particle masses (equal, from the lattice, except next to walls: see [`Sim::new`]).
    pub mass: Vec<f64>,
    /// The lattice mass `ρ₀ / Σ W` of the square lattice of spacing `Δx`.
    pub nominal_mass: f64,
    gravity: V2,
    nu: f64,
    nu_wall: f64,
    /// Boundary pressure model.
    pub model: BoundaryModel,
    /// How the boundary integrals are evaluated.
    pub precision: Precision,
    params: SolverParams,
    /// Velocity scale `√(2 g H)` used to detect a CFL collapse.
    pub v_ref: f64,
    /// Velocities are damped for `t < settle_time` (see [`Scene::settle_time`]).
    settle_time: f64,

    /// Positions (sorted by cell).
    pub x: Vec<P2>,
    /// Velocities.
    pub v: Vec<V2>,
    /// Original particle index of each slot.
    pub id: Vec<u32>,
    /// Densities.
    pub rho: Vec<f64>,
    /// Pressures `p = κ ρ²` of the density solver.
    pub kappa: Vec<f64>,
    kappa_v: Vec<f64>,
    /// The previous density-solver iterate (for the momentum term).
    kappa_prev: Vec<f64>,
    /// The density solver's warm start of this step (restored when a solve diverges).
    kappa_start: Vec<f64>,
    /// Factor on the scene's relaxation `ω` (and momentum `β`): halved each time a solve
    /// diverges, for the rest of the run ([`Sim::relaxation_cuts`]).
    relax_scale: f64,
    /// How often a diverging solve restarted with half the relaxation.
    pub relaxation_cuts: usize,
    alpha: Vec<f64>,
    /// `ρ₀ Σ_T G0`: the boundary normal times ρ₀ (paper eq. 54).
    pub gb: Vec<V2>,
    /// `Σ_T M0`: the part of the support covered by walls.
    pub m0b: Vec<f64>,
    /// Distance to the closest boundary point (∞ when no wall is within `h`).
    pub wall_dist: Vec<f64>,
    /// Fluid neighbour count.
    pub neighbours: Vec<u32>,
    v_adv: Vec<V2>,
    acc: Vec<V2>,
    src: Vec<f64>,
    press: Vec<f64>,

    grid: ParticleGrid,
    /// Boundary mesh.
    pub mesh: BoundaryMesh,
    tgrid: TriangleGrid,
    nb: Vec<NbBlock>,
    bc: Vec<BcBlock>,
    /// Active vertices (mls-barycentric): MLS terms, and pressure per vertex.
    vert_active: Vec<u32>,
    vert_slot: Vec<u32>,
    vert_off: Vec<u32>,
    vert_mls: Vec<MlsTerm>,
    vert_p: Vec<f64>,

    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub steps: usize,
    /// Total penetrations so far (particle-steps inside a boundary triangle).
    pub penetrations: usize,
    /// Particle-steps in which the contact condition had to slow a particle down.
    pub contact_corrections: usize,
    /// Seconds spent in: density solver, rebuild (neighbours, integrals, MLS), divergence
    /// solver, position update.
    pub timing: [f64; 4],
    /// Seconds of the rebuild spent in: sorting, boundary integrals, fluid neighbours, MLS.
    pub rebuild_timing: [f64; 4],
    /// Unit vector from each particle to its closest boundary point (zero without a wall).
    pub wall_dir: Vec<V2>,
    scratch: Scratch,
    _kernel: PhantomData<K>,
}

/// Buffers of the per-step reordering.
#[derive(Debug, Default)]
struct Scratch {
    order: Vec<u32>,
    p2: Vec<P2>,
    v2: Vec<V2>,
    u32: Vec<u32>,
    f64: Vec<f64>,
}

#[inline]
fn kernel_w<K: Kernel>(r: f64, inv_h: f64) -> f64 {
    K::w(r * inv_h) * inv_h * inv_h
}

impl<K: Kernel> Sim<K> {
    /// Sets up the simulation of a validated scene (no step taken yet).
    pub fn new(scene: &Scene) -> Sim<K> {
        let h = scene.h();
        let dx = scene.spacing;
        let rho0 = scene.rest_density;
        // The mass that gives a particle of the infinite square lattice exactly ρ₀.
        let inv_h = 1.0 / h;
        let reach = (scene.support_factor.ceil() as i64) + 1;
        let mut lattice = 0.0;
        for a in -reach..=reach {
            for b in -reach..=reach {
                let r = ((a * a + b * b) as f64).sqrt() * dx;
                lattice += kernel_w::<K>(r, inv_h);
            }
        }
        let nominal_mass = rho0 / lattice;
        let n = scene.particles.len();
        let (lo, hi) = (scene.domain_min, scene.domain_max);
        let cells = Cells::new(lo, hi, h);
        let mesh = BoundaryMesh::new(&scene.triangles);
        let tgrid = TriangleGrid::new(cells, &mesh.corners, h);
        let g = scene.gravity.norm();
        let (plo, phi) = geometry::bbox(&scene.particles);
        let height = (phi.y - plo.y).max(phi.x - plo.x).max(dx);
        let v_ref = (2.0 * g * height)
            .sqrt()
            .max(scene.solver.cfl * dx / scene.solver.max_dt);
        let nv = mesh.vertices.len();
        let mut sim = Sim {
            h,
            dx,
            rho0,
            mass: vec![nominal_mass; n],
            nominal_mass,
            gravity: scene.gravity,
            nu: scene.viscosity,
            nu_wall: scene.wall_friction,
            model: scene.model,
            precision: if scene.exact_integrals {
                Precision::Exact
            } else {
                Precision::Fast
            },
            params: scene.solver,
            v_ref,
            settle_time: scene.settle_time,
            x: scene.particles.clone(),
            v: vec![V2::zeros(); n],
            id: (0..n as u32).collect(),
            rho: vec![rho0; n],
            kappa: vec![0.0; n],
            kappa_v: vec![0.0; n],
            kappa_prev: vec![0.0; n],
            kappa_start: Vec::new(),
            relax_scale: 1.0,
            relaxation_cuts: 0,
            alpha: vec![0.0; n],
            gb: vec![V2::zeros(); n],
            m0b: vec![0.0; n],
            wall_dist: vec![f64::INFINITY; n],
            neighbours: vec![0; n],
            v_adv: vec![V2::zeros(); n],
            acc: vec![V2::zeros(); n],
            src: vec![0.0; n],
            press: vec![0.0; n],
            grid: ParticleGrid::new(Cells::new(lo, hi, h / ParticleGrid::REACH as f64)),
            mesh,
            tgrid,
            nb: vec![NbBlock::default(); n.div_ceil(BLOCK)],
            bc: vec![BcBlock::default(); n.div_ceil(BLOCK)],
            vert_active: Vec::new(),
            vert_slot: vec![u32::MAX; nv],
            vert_off: Vec::new(),
            vert_mls: Vec::new(),
            vert_p: Vec::new(),
            time: 0.0,
            steps: 0,
            penetrations: 0,
            contact_corrections: 0,
            timing: [0.0; 4],
            rebuild_timing: [0.0; 4],
            wall_dir: vec![V2::zeros(); n],
            scratch: Scratch::default(),
            _kernel: PhantomData,
        };
        sim.rebuild();
        sim.calibrate_masses();
        sim.hydrostatic_start();
        sim
    }

    /// Warm start of the first density solve: the hydrostatic pressure `ρ₀ |g| d` of the depth
    /// `d` of each particle below the top of the fluid above it (columns one spacing wide, the
    /// top half a spacing above the highest particle). The fluid starts at rest, so this is the
    /// pressure it is about to need; without it the first steps (and a deep column's slowest
    /// Jacobi mode) take many iterations to build it up.
    fn hydrostatic_start(&mut self) {
        let g = self.gravity.norm();
        if g == 0.0 || self.x.is_empty() {
            return;
        }
        let up = -self.gravity / g;
        let side = V2::new(up.y, -up.x);
        let bin = |p: &P2| (side.dot(&p.coords) / self.dx).round() as i64;
        let mut top: std::collections::HashMap<i64, f64> = std::collections::HashMap::new();
        for p in &self.x {
            let s = up.dot(&p.coords);
            let t = top.entry(bin(p)).or_insert(f64::NEG_INFINITY);
            *t = t.max(s);
        }
        for (i, p) in self.x.iter().enumerate() {
            let depth = top[&bin(p)] + 0.5 * self.dx - up.dot(&p.coords);
            let r = self.rho[i];
            self.kappa[i] = self.rho0 * g * depth.max(0.0) / (r * r);
        }
    }

    /// Makes the initial state exactly incompressible where the support is full: a lattice next
    /// to a wall has a slightly different kernel sum than the exact wall integral expects (the
    /// first row is about 3.5 % too dense with wendland4, h = 2.5 Δx), so the masses of the
    /// particles whose support is covered by fluid and walls are adjusted (fixed point
    /// `mᵢ ← mᵢ ρ₀/ρᵢ`) until `ρᵢ = ρ₀`. Particles near a free surface keep the lattice mass.
    fn calibrate_masses(&mut self) {
        let rho0 = self.rho0;
        let full: Vec<bool> = self.rho.iter().map(|r| *r >= rho0 * (1.0 - 1e-6)).collect();
        let nominal = self.nominal_mass;
        let inv_h = 1.0 / self.h;
        // The particles do not move here: the neighbour lists and the kernel values stay.
        let x = &self.x;
        let w: Vec<Vec<f64>> = self
            .nb
            .par_iter()
            .enumerate()
            .map(|(b, blk)| {
                (0..blk.off.len() - 1)
                    .flat_map(|l| {
                        let xi = x[b * BLOCK + l];
                        blk.j[blk.range(l)]
                            .iter()
                            .map(move |&j| kernel_w::<K>((xi - x[j as usize]).norm(), inv_h))
                    })
                    .collect()
            })
            .collect();
        let w0 = kernel_w::<K>(0.0, inv_h);
        for _ in 0..60 {
            let mut change: f64 = 0.0;
            for ((m, r), f) in self.mass.iter_mut().zip(&self.rho).zip(&full) {
                if *f {
                    let new = (*m * rho0 / r).clamp(0.8 * nominal, 1.2 * nominal);
                    change = change.max((new - *m).abs() / nominal);
                    *m = new;
                }
            }
            let (mass, m0b, nb) = (&self.mass, &self.m0b, &self.nb);
            self.rho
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

    /// Boundary contacts (particle-triangle pairs within `h`) of the current state, and the
    /// particles that have at least one.
    pub fn contact_count(&self) -> (usize, usize) {
        let pairs = self.bc.iter().map(|b| b.tri.len()).sum();
        let particles = self.wall_dist.iter().filter(|d| d.is_finite()).count();
        (pairs, particles)
    }

    /// The boundary pressure at each point, as the walls see it: the linear MLS extrapolation
    /// (Band et al. 2018) of the density solver's fluid pressures within `h`, clamped at zero.
    pub fn mls_pressure(&self, points: &[P2]) -> Vec<f64> {
        let press: Vec<f64> = self
            .kappa
            .iter()
            .zip(&self.rho)
            .map(|(k, r)| k * r * r)
            .collect();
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

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Pressure of each particle (`κ ρ²` of the density solver).
    pub fn pressure(&self) -> Vec<f64> {
        self.kappa
            .iter()
            .zip(&self.rho)
            .map(|(k, r)| k * r * r)
            .collect()
    }

    /// Sorts the particles by cell and recomputes neighbours, boundary contacts, densities,
    /// DFSPH factors and MLS weights for the current positions.
    fn rebuild(&mut self) {
        let t0 = std::time::Instant::now();
        self.reorder();
        let t1 = std::time::Instant::now();
        self.boundary_contacts();
        let t2 = std::time::Instant::now();
        self.fluid_neighbours();
        let t3 = std::time::Instant::now();
        self.mls_weights();
        let t4 = std::time::Instant::now();
        for (k, d) in [t1 - t0, t2 - t1, t3 - t2, t4 - t3].iter().enumerate() {
            self.rebuild_timing[k] += d.as_secs_f64();
        }
    }

    fn reorder(&mut self) {
        let mut order = std::mem::take(&mut self.scratch.order);
        self.grid.sort(&self.x, &mut order);
        /// `a ← a[order]` through a buffer of the same type (swapped: no allocation per step).
        fn permute<T: Copy + Send + Sync + Default>(
            a: &mut Vec<T>,
            order: &[u32],
            buf: &mut Vec<T>,
        ) {
            buf.resize(a.len(), T::default());
            buf.par_iter_mut()
                .zip(order.par_iter())
                .for_each(|(o, &i)| *o = a[i as usize]);
            std::mem::swap(a, buf);
        }
        let sc = &mut self.scratch;
        permute(&mut self.x, &order, &mut sc.p2);
        permute(&mut self.v, &order, &mut sc.v2);
        permute(&mut self.id, &order, &mut sc.u32);
        permute(&mut self.kappa, &order, &mut sc.f64);
        permute(&mut self.kappa_v, &order, &mut sc.f64);
        permute(&mut self.mass, &order, &mut sc.f64);
        self.scratch.order = order;
    }

    /// Boundary integrals of every particle against the triangles within `h`: only the terms the
    /// model needs (`value_and_gradient` for mirror and mls-contact, `integrate` for
    /// mls-barycentric).
    fn boundary_contacts(&mut self) {
        let h = self.h;
        let rho0 = self.rho0;
        let model = self.model;
        let precision = self.precision;
        let x = &self.x;
        let tgrid = &self.tgrid;
        let mesh = &self.mesh;
        self.bc
            .par_iter_mut()
            .zip(self.gb.par_chunks_mut(BLOCK))
            .zip(self.m0b.par_chunks_mut(BLOCK))
            .zip(self.wall_dist.par_chunks_mut(BLOCK))
            .zip(self.wall_dir.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, ((((bc, gb), m0b), wd), wdir))| {
                bc.off.clear();
                bc.tri.clear();
                bc.g0.clear();
                bc.closest.clear();
                bc.gk.clear();
                bc.pairs.clear();
                bc.contact.clear();
                let start = b * BLOCK;
                // The block's pairs within `h`, and each particle's closest wall point.
                for (l, (wd, wdir)) in wd.iter_mut().zip(wdir.iter_mut()).enumerate() {
                    let xi = x[start + l];
                    let mut dmin = f64::INFINITY;
                    let mut dir = V2::zeros();
                    for &t in tgrid.near(xi) {
                        if !mesh.bbox_within(t as usize, xi, h) {
                            continue;
                        }
                        let corners = &mesh.corners[t as usize];
                        let q = geometry::closest_on_triangle(xi, corners);
                        let d = (q - xi).norm();
                        if d >= h {
                            continue;
                        }
                        if d < dmin {
                            dmin = d;
                            dir = if d > 0.0 { (q - xi) / d } else { V2::zeros() };
                        }
                        let tri = Triangle::new(corners[0], corners[1], corners[2]);
                        bc.pairs.push(integrals::Pair::new(tri, xi, h));
                        bc.contact.push((l as u32, t, q));
                    }
                    *wd = dmin;
                    *wdir = dir;
                }
                // Their integrals at once (four pairs in the SIMD lanes where the kernel and
                // precision allow; the same numbers as pair by pair): only the terms the model
                // needs.
                let barycentric = model == BoundaryModel::MlsBarycentric;
                if barycentric {
                    integrals::integrate_many::<K>(&bc.pairs, precision, &mut bc.full);
                } else {
                    integrals::value_and_gradient_many::<K>(&bc.pairs, precision, &mut bc.vg);
                }
                let mut c = 0;
                for (l, (gb, m0b)) in gb.iter_mut().zip(m0b.iter_mut()).enumerate() {
                    bc.off.push(bc.tri.len() as u32);
                    let mut m0 = 0.0;
                    let mut g0 = V2::zeros();
                    while c < bc.contact.len() && bc.contact[c].0 as usize == l {
                        let (_, t, q) = bc.contact[c];
                        // Errors only come from non-finite input, which the step checks
                        // catch; such a triangle contributes nothing.
                        let r = if barycentric {
                            bc.full[c]
                                .as_ref()
                                .ok()
                                .map(|r| (r.value(), r.gradient(), Some(r.gradient_weights())))
                        } else {
                            bc.vg[c].as_ref().ok().map(|r| (r.value, r.gradient, None))
                        };
                        c += 1;
                        let Some((tm0, tg0, gk)) = r else {
                            continue;
                        };
                        m0 += tm0;
                        g0 += tg0;
                        if model != BoundaryModel::Mirror {
                            bc.tri.push(t);
                            bc.g0.push(tg0);
                            bc.closest.push(q);
                            if let Some(gk) = gk {
                                bc.gk.push(gk);
                            }
                        }
                    }
                    *gb = g0 * rho0;
                    *m0b = m0;
                }
                bc.off.push(bc.tri.len() as u32);
            });
    }

    /// Fluid neighbours with cached kernel gradients; densities and DFSPH factors.
    fn fluid_neighbours(&mut self) {
        let h = self.h;
        let inv_h = 1.0 / h;
        let h2 = h * h;
        let mass = &self.mass;
        let rho0 = self.rho0;
        let beta_mirror = self.model == BoundaryModel::Mirror;
        let w0 = K::w(0.0) * inv_h * inv_h;
        let scale = self.nominal_mass * self.nominal_mass * inv_h.powi(6);
        let x = &self.x;
        let grid = &self.grid;
        let gb_all = &self.gb;
        let m0b_all = &self.m0b;
        self.nb
            .par_iter_mut()
            .zip(self.rho.par_chunks_mut(BLOCK))
            .zip(self.alpha.par_chunks_mut(BLOCK))
            .zip(self.neighbours.par_chunks_mut(BLOCK))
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
                    for range in grid.rows(xi) {
                        for j in range {
                            let d = xi - x[j];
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
        samples.clear();
        for range in self.grid.rows(xb) {
            for j in range {
                let d = self.x[j] - xb;
                let r2 = d.norm_squared();
                if r2 < h2 {
                    let w = kernel_w::<K>(r2.sqrt(), inv_h) * self.mass[j] / self.rho[j];
                    samples.push((j as u32, d, w));
                }
            }
        }
    }

    /// MLS weights at the contact points (mls-contact) or at the active vertices
    /// (mls-barycentric).
    fn mls_weights(&mut self) {
        match self.model {
            BoundaryModel::Mirror => {}
            BoundaryModel::MlsContact => {
                // One linear MLS fit per particle, around its closest wall point `x_b`, gives
                // the pressure at the closest point of each of its triangles (all within 2h of
                // `x_b`); exact for a linear pressure field, like one fit per contact, at a
                // fraction of the cost.
                let mut bc = std::mem::take(&mut self.bc);
                let inv_h = 1.0 / self.h;
                bc.par_iter_mut().enumerate().for_each(|(b, blk)| {
                    blk.plane_off.clear();
                    blk.plane.clear();
                    blk.dq.clear();
                    let mut samples = Vec::new();
                    let mut terms = Vec::new();
                    for l in 0..blk.off.len() - 1 {
                        blk.plane_off.push(blk.plane.len() as u32);
                        let r = blk.off[l] as usize..blk.off[l + 1] as usize;
                        if r.is_empty() {
                            continue;
                        }
                        let i = b * BLOCK + l;
                        let xb = self.x[i] + self.wall_dir[i] * self.wall_dist[i];
                        self.mls_samples(xb, &mut samples);
                        mls_plane(&samples, self.h, &mut terms);
                        blk.plane.extend_from_slice(&terms);
                        for c in r {
                            blk.dq.push((blk.closest[c] - xb) * inv_h);
                        }
                    }
                    blk.plane_off.push(blk.plane.len() as u32);
                });
                self.bc = bc;
            }
            BoundaryModel::MlsBarycentric => {
                for &v in &self.vert_active {
                    self.vert_slot[v as usize] = u32::MAX;
                }
                self.vert_active.clear();
                for blk in &mut self.bc {
                    for &t in &blk.tri {
                        for &v in &self.mesh.tris[t as usize] {
                            if self.vert_slot[v as usize] == u32::MAX {
                                self.vert_slot[v as usize] = self.vert_active.len() as u32;
                                self.vert_active.push(v);
                            }
                        }
                    }
                }
                let lists: Vec<Vec<MlsTerm>> = self
                    .vert_active
                    .par_iter()
                    .map_init(
                        || (Vec::new(), Vec::new(), Vec::new()),
                        |(samples, plane, terms), &v| {
                            self.mls_at(self.mesh.vertices[v as usize], samples, plane, terms);
                            terms.clone()
                        },
                    )
                    .collect();
                self.vert_off.clear();
                self.vert_mls.clear();
                for l in lists {
                    self.vert_off.push(self.vert_mls.len() as u32);
                    self.vert_mls.extend(l);
                }
                self.vert_off.push(self.vert_mls.len() as u32);
                self.vert_p.clear();
                self.vert_p.resize(self.vert_active.len(), 0.0);
            }
        }
    }

    /// Non-pressure accelerations: gravity, viscosity (eq. 57) and wall friction.
    fn non_pressure(&mut self, dt: f64) {
        let h2 = self.h * self.h;
        let nu = self.nu;
        let nu_w = self.nu_wall;
        let g = self.gravity;
        let (x, v, rho, gb, wd) = (&self.x, &self.v, &self.rho, &self.gb, &self.wall_dist);
        let rho0 = self.rho0;
        let nb = &self.nb;
        self.acc
            .par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(b, acc)| {
                let blk = &nb[b];
                for (l, a) in acc.iter_mut().enumerate() {
                    let i = b * BLOCK + l;
                    let mut ai = g;
                    if nu > 0.0 {
                        let mut s = V2::zeros();
                        for k in blk.range(l) {
                            let j = blk.j[k] as usize;
                            let xij = x[i] - x[j];
                            let vij = v[i] - v[j];
                            s += blk.mg[k]
                                * (vij.dot(&xij) / (rho[j] * (xij.norm_squared() + 0.01 * h2)));
                        }
                        ai += s * (LAPLACE * nu);
                    }
                    if nu_w > 0.0 && wd[i].is_finite() {
                        let n = gb[i] / rho0;
                        let nn = n.norm();
                        if nn > 0.0 {
                            let nh = n / nn;
                            let vt = v[i] - nh * v[i].dot(&nh);
                            let coef = LAPLACE * nu_w * nn / (wd[i] * wd[i] + 0.01 * h2).sqrt();
                            // Never more than stops the tangential motion within the step.
                            let coef = coef.min(1.0 / dt);
                            ai -= vt * coef;
                        }
                    }
                    *a = ai;
                }
            });
    }

    /// The pressure accelerations of the pressures `κ` into `self.acc`, and the velocities
    /// `v = v_adv + Δt a` (the MLS boundary pressures are clamped at zero).
    fn apply_pressure(&mut self, kappa_is_density: bool, dt: f64) {
        let kappa = if kappa_is_density {
            &self.kappa
        } else {
            &self.kappa_v
        };
        let rho0 = self.rho0;
        let model = self.model;
        // Pressures for the MLS fits.
        if model != BoundaryModel::Mirror {
            self.press
                .par_iter_mut()
                .zip(kappa.par_iter().zip(self.rho.par_iter()))
                .for_each(|(p, (k, r))| *p = k * r * r);
        }
        let press = &self.press;
        if model == BoundaryModel::MlsBarycentric {
            let (off, mls) = (&self.vert_off, &self.vert_mls);
            self.vert_p.par_iter_mut().enumerate().for_each(|(s, p)| {
                let terms = &mls[off[s] as usize..off[s + 1] as usize];
                *p = terms
                    .iter()
                    .map(|t| t.c * press[t.j as usize])
                    .sum::<f64>()
                    .max(0.0);
            });
        }
        let (rho, gb, nb) = (&self.rho, &self.gb, &self.nb);
        let (vert_p, vert_slot, tris) = (&self.vert_p, &self.vert_slot, &self.mesh.tris);
        let v_adv = &self.v_adv;
        self.bc
            .par_iter_mut()
            .zip(self.v.par_chunks_mut(BLOCK))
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
                    match model {
                        BoundaryModel::Mirror => {
                            let ri = rho[i];
                            a -= gb[i] * (ki * (1.0 + ri * ri / (rho0 * rho0)));
                        }
                        BoundaryModel::MlsContact => {
                            a -= gb[i] * ki;
                            let r = bc.off[l] as usize..bc.off[l + 1] as usize;
                            if !r.is_empty() {
                                let terms = &bc.plane
                                    [bc.plane_off[l] as usize..bc.plane_off[l + 1] as usize];
                                let mut plane = [0.0; 3];
                                for t in terms {
                                    let p = press[t.j as usize];
                                    plane[0] += t.c[0] * p;
                                    plane[1] += t.c[1] * p;
                                    plane[2] += t.c[2] * p;
                                }
                                let inv_rho0 = 1.0 / rho0;
                                for (g0, d) in bc.g0[r.clone()].iter().zip(&bc.dq[r]) {
                                    let pb = (plane[0] + plane[1] * d.x + plane[2] * d.y).max(0.0);
                                    a -= g0 * (pb * inv_rho0);
                                }
                            }
                        }
                        BoundaryModel::MlsBarycentric => {
                            a -= gb[i] * ki;
                            for c in bc.off[l] as usize..bc.off[l + 1] as usize {
                                let t = &tris[bc.tri[c] as usize];
                                let gk = &bc.gk[c];
                                for q in 0..3 {
                                    let pv = vert_p[vert_slot[t[q] as usize] as usize];
                                    a -= gk[q] * (pv / rho0);
                                }
                            }
                        }
                    }
                    *vel = v_adv[i] + a * dt;
                }
            });
    }

    /// Replaces the density solver's warm start by its Shepard average over the fluid
    /// neighbours, `κᵢ ← Σⱼ Vⱼ Wᵢⱼ κⱼ / Σⱼ Vⱼ Wᵢⱼ` (self included). The symmetric pressure force
    /// cannot see a pressure that alternates from one particle row to the next (a null mode),
    /// so once excited it would stay; the average removes it, the solver restores the rest.
    fn smooth_pressure(&mut self) {
        let inv_h = 1.0 / self.h;
        let (x, mass, rho, kappa, nb) = (&self.x, &self.mass, &self.rho, &self.kappa, &self.nb);
        let w0 = K::w(0.0);
        self.kappa_prev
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
                        let w = K::w((x[i] - x[j]).norm() * inv_h) * mass[j] / rho[j];
                        num += w * kappa[j];
                        den += w;
                    }
                    *o = num / den;
                }
            });
        std::mem::swap(&mut self.kappa, &mut self.kappa_prev);
    }

    /// `Dρ/Dt` of every particle for the current velocities, turned into the solver's source
    /// by `source(i, Dρᵢ/Dt)` into `self.src`; returns the mean residual of the complementarity
    /// problem with the pressures `kappa` (the density solver's, or the divergence solver's):
    /// `|source|` where `κ > 0`, `max(source, 0)` where `κ = 0`.
    fn density_rate(
        &mut self,
        divergence: bool,
        source: impl Fn(usize, f64) -> f64 + Sync + Send,
    ) -> f64 {
        let (v, gb, nb) = (&self.v, &self.gb, &self.nb);
        let kappa = if divergence {
            &self.kappa_v
        } else {
            &self.kappa
        };
        let sum: f64 = self
            .src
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
                    let src = source(i, d + gb[i].dot(&vi));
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
        sum / self.src.len().max(1) as f64
    }

    /// Density solver: pressures that bring the predicted density to `ρ₀` (warm-started with the
    /// previous step's pressures).
    ///
    /// `static_share = min(1, Δt/Δt_cfl)`: a step shorter than the CFL step (one that lands on
    /// an output time) corrects only that share of the existing density error, so the velocity
    /// it takes stays that of a full step.
    fn solve_density(&mut self, dt: f64, static_share: f64) -> (usize, bool) {
        self.v_adv.copy_from_slice(&self.v);
        let rho0 = self.rho0;
        let tol = self.params.density_tolerance;
        let cap = self.params.max_iterations;
        self.kappa_prev.resize(self.kappa.len(), 0.0);
        self.kappa_start.clone_from(&self.kappa);
        let mut it = 0;
        let mut err0 = f64::NAN;
        loop {
            let omega = self.params.relaxation * self.relax_scale;
            let momentum = self.params.momentum * self.relax_scale;
            self.apply_pressure(true, dt);
            // The source `ρ* − ρ₀` of each particle.
            let rho = std::mem::take(&mut self.rho);
            let err = self.density_rate(false, |i, d| {
                static_error(rho[i], rho0) * static_share + dt * d
            }) / rho0;
            self.rho = rho;
            if it == 0 {
                err0 = err;
            } else if self.diverging(err, err0, tol) {
                // Start over from the warm start with half the relaxation.
                self.kappa.clone_from(&self.kappa_start);
                it = 0;
                continue;
            }
            if (it >= MIN_DENSITY_ITERATIONS && err <= tol) || it >= cap {
                return (it, it >= cap && err > tol);
            }
            let scale = 1.0 / (dt * dt);
            let (fluid_omega, wall_omega) = (omega, omega.min(WALL_RELAXATION));
            let beta = if it == 0 { 0.0 } else { momentum };
            self.kappa
                .par_iter_mut()
                .zip(self.kappa_prev.par_iter_mut())
                .zip(
                    self.src
                        .par_iter()
                        .zip(self.alpha.par_iter().zip(self.m0b.par_iter())),
                )
                .for_each(|((k, kp), (s, (a, m0)))| {
                    let w = if *m0 > 0.0 { wall_omega } else { fluid_omega };
                    let new = (*k + s * a * scale * w + beta * (*k - *kp)).max(0.0);
                    *kp = *k;
                    *k = new;
                });
            it += 1;
        }
    }

    /// Divergence solver: pressures that make `Dρ/Dt` vanish where the fluid is compressed
    /// (started from zero every step).
    fn solve_divergence(&mut self, dt: f64) -> (usize, bool) {
        self.v_adv.copy_from_slice(&self.v);
        self.kappa_v.par_iter_mut().for_each(|k| *k = 0.0);
        let rho0 = self.rho0;
        let tol = self.params.divergence_tolerance;
        let cap = self.params.max_iterations;
        let mut it = 0;
        let mut err0 = f64::NAN;
        loop {
            let omega = self.params.relaxation * self.relax_scale;
            if it > 0 {
                self.apply_pressure(false, dt);
            }
            // Under-dense particles (free surface, splashes) may compress up to rest density
            // within the step: `source = Dρ/Dt − max(ρ₀ − ρ, 0)/Δt`.
            let inv_dt = 1.0 / dt;
            let rho = std::mem::take(&mut self.rho);
            let err =
                self.density_rate(true, |i, d| d - (rho0 - rho[i]).max(0.0) * inv_dt) * dt / rho0;
            self.rho = rho;
            if it == 0 {
                err0 = err;
            } else if self.diverging(err, err0, tol) {
                self.kappa_v.par_iter_mut().for_each(|k| *k = 0.0);
                self.v.copy_from_slice(&self.v_adv);
                it = 0;
                continue;
            }
            if err <= tol || it >= cap {
                return (it, it >= cap && err > tol);
            }
            let scale = 1.0 / dt;
            let (fluid_omega, wall_omega) = (omega, omega.min(WALL_RELAXATION));
            self.kappa_v
                .par_iter_mut()
                .zip(
                    self.src
                        .par_iter()
                        .zip(self.alpha.par_iter().zip(self.m0b.par_iter())),
                )
                .for_each(|(k, (s, (a, m0)))| {
                    let w = if *m0 > 0.0 { wall_omega } else { fluid_omega };
                    *k = (*k + s * a * scale * w).max(0.0)
                });
            it += 1;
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

    /// The CFL time step: `Δt = cfl · Δx / max|v|`, at most `max_dt`.
    pub fn cfl_dt(&self) -> (f64, f64) {
        let vmax = self
            .v
            .par_iter()
            .map(|v| v.norm_squared())
            .reduce(|| 0.0, f64::max)
            .sqrt();
        let dt = if vmax > 0.0 {
            (self.params.cfl * self.dx / vmax).min(self.params.max_dt)
        } else {
            self.params.max_dt
        };
        (dt, vmax)
    }

    /// The contact condition: no particle moves closer than a quarter spacing to a wall within
    /// the step (the part of its velocity towards the closest wall point is reduced). Pressure
    /// keeps particles away from walls wherever the fluid is at rest density; this catches the
    /// under-dense ones (spray, a thin front) that pressure cannot hold. Returns how many
    /// particles it slowed.
    fn contact_condition(&mut self, dt: f64) -> usize {
        let d_min = 0.25 * self.dx;
        self.v
            .par_iter_mut()
            .zip(self.wall_dist.par_iter().zip(self.wall_dir.par_iter()))
            .map(|(v, (d, n))| {
                if !d.is_finite() || *d == 0.0 {
                    return 0;
                }
                let vn = v.dot(n);
                let allowed = ((d - d_min) / dt).max(0.0);
                if vn > allowed {
                    *v -= n * (vn - allowed);
                    1
                } else {
                    0
                }
            })
            .sum()
    }

    /// Moves particles that ended up inside a wall back to the closest surface point (a quarter
    /// spacing out) and removes their velocity into the wall. Returns how many there were.
    fn resolve_penetrations(&mut self) -> usize {
        let (mesh, tgrid) = (&self.mesh, &self.tgrid);
        let offset = 0.25 * self.dx;
        self.x
            .par_iter_mut()
            .zip(self.v.par_iter_mut())
            .map(|(x, v)| {
                let cand = tgrid.near(*x);
                let inside = cand
                    .iter()
                    .any(|&t| geometry::point_in_triangle(*x, &mesh.corners[t as usize]));
                if !inside {
                    return 0;
                }
                if let Some((q, n)) = mesh.closest_surface_point(*x, cand) {
                    *x = q + n * offset;
                    let vn = v.dot(&n);
                    if vn < 0.0 {
                        *v -= n * vn;
                    }
                }
                1
            })
            .sum()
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
            || self.x.par_iter().any(|p| !finite(p.x, p.y))
            || self.v.par_iter().any(|v| !finite(v.x, v.y))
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
        self.non_pressure(dt);
        let acc = std::mem::take(&mut self.acc);
        self.v
            .par_iter_mut()
            .zip(acc.par_iter())
            .for_each(|(v, a)| *v += a * dt);
        self.acc = acc;
        if self.time < self.settle_time {
            self.smooth_pressure();
        }
        let t0 = std::time::Instant::now();
        let (density_iterations, cap1) = self.solve_density(dt, (dt / dt_cfl).min(1.0));
        let t1 = std::time::Instant::now();
        self.contact_corrections += self.contact_condition(dt);
        self.x
            .par_iter_mut()
            .zip(self.v.par_iter())
            .for_each(|(x, v)| *x += v * dt);
        let penetrations = self.resolve_penetrations();
        self.penetrations += penetrations;
        let t2 = std::time::Instant::now();
        self.rebuild();
        let t3 = std::time::Instant::now();
        let (divergence_iterations, cap2) = self.solve_divergence(dt);
        if self.time < self.settle_time {
            let f = 1.0 / (1.0 + dt * 20.0 / self.settle_time);
            self.v.par_iter_mut().for_each(|v| *v *= f);
        }
        let t4 = std::time::Instant::now();
        self.timing[0] += (t1 - t0).as_secs_f64();
        self.timing[1] += (t3 - t2).as_secs_f64();
        self.timing[2] += (t4 - t3).as_secs_f64();
        self.timing[3] += (t2 - t1).as_secs_f64();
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
        let rho0 = self.rho0;
        let (sum, max) = self
            .rho
            .par_iter()
            .map(|r| {
                let e = ((r - rho0) / rho0).max(0.0);
                (e, e)
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1.max(b.1)));
        (sum / self.len() as f64, max)
    }

    /// Kinetic energy `Σ ½ m |v|²`.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self
            .v
            .par_iter()
            .zip(self.mass.par_iter())
            .map(|(v, m)| m * v.norm_squared())
            .sum::<f64>()
    }

    /// Potential energy `−Σ m g·x`.
    pub fn potential_energy(&self) -> f64 {
        -self
            .x
            .par_iter()
            .zip(self.mass.par_iter())
            .map(|(x, m)| m * self.gravity.dot(&x.coords))
            .sum::<f64>()
    }
}
