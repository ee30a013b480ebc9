//! Boundary contacts: the particle–triangle pairs within `h`, their integrals, and each
//! particle's sums over the walls; the contact condition and the penetration fix-up.

use integrals::{Kernel, Triangle};
use rayon::prelude::*;

use crate::boundary::MlsPlaneTerm;
use crate::geometry::{self, P2, V2};
use crate::scene::BoundaryModel;

use super::wall_forces::{no_loads, react, sum_loads, SolidLoads};
use super::{forces, solid, Sim, BLOCK};

/// Each particle's sums over the walls (all solids together).
#[derive(Debug, Clone)]
pub struct WallSums {
    /// `ρ₀ Σ_T G0`: the boundary normal times ρ₀ (paper eq. 54).
    pub gb: Vec<V2>,
    /// `Σ_T M0`: the part of the support covered by walls.
    pub m0b: Vec<f64>,
    /// Distance to the closest boundary point (∞ when no wall is within `h`).
    pub dist: Vec<f64>,
    /// Unit vector from each particle to its closest boundary point (zero without a wall).
    pub dir: Vec<V2>,
    /// The solid of that closest point (0 without a wall).
    pub solid: Vec<u32>,
    /// `ρ₀ Σ_T ∫_T v_b·∇W`: the walls' surface velocities in the continuity equation (zero
    /// where every wall is at rest), exact for the rigid-motion velocities, which are linear
    /// over each triangle (`ρ₀ Σ_T Σₖ Gₖ·v_b(xₖ)`, or `ρ₀ G0·V` for a constant one).
    pub vb: Vec<f64>,
}

impl WallSums {
    /// The surface velocity of the wall at particle `i`'s closest wall point (`xi` its
    /// position): what the friction and the contact condition take its velocity relative to.
    /// Zero without a wall, or where that wall is at rest.
    #[inline]
    pub fn velocity_at(&self, solids: &[super::Solid], i: usize, xi: P2) -> V2 {
        closest_velocity(solids, self.solid[i], xi, self.dist[i], self.dir[i])
    }

    /// No wall near any of `n` particles.
    pub fn new(n: usize) -> WallSums {
        WallSums {
            gb: vec![V2::zeros(); n],
            m0b: vec![0.0; n],
            dist: vec![f64::INFINITY; n],
            dir: vec![V2::zeros(); n],
            solid: vec![0; n],
            vb: vec![0.0; n],
        }
    }
}

/// The surface velocity of the solid `solid` at the closest wall point `xi + dist·dir` of a
/// particle at `xi` ([`WallSums::velocity_at`]): zero without a wall (`dist` infinite) or
/// where that wall is at rest.
#[inline]
fn closest_velocity(solids: &[super::Solid], solid: u32, xi: P2, dist: f64, dir: V2) -> V2 {
    if !dist.is_finite() {
        return V2::zeros();
    }
    let surface = &solids[solid as usize].velocity;
    if surface.moving() {
        surface.at(xi + dir * dist)
    } else {
        V2::zeros()
    }
}

/// Boundary contacts of the particles of one block (compressed rows), for the MLS models:
/// contact `c` of particle `l` (`off[l]..off[l + 1]`) is triangle `tri[c]` of solid
/// `solid[c]`.
#[derive(Debug, Default, Clone)]
pub(super) struct ContactBlock {
    pub off: Vec<u32>,
    pub solid: Vec<u32>,
    pub tri: Vec<u32>,
    pub g0: Vec<V2>,
    pub closest: Vec<P2>,
    /// Barycentric gradient weights (mls-barycentric only).
    pub gk: Vec<[V2; 3]>,
    /// The slots (in the active vertices, `mls.rs`) of the triangle's vertices
    /// (mls-barycentric only).
    pub vslot: Vec<[u32; 3]>,
    /// mls-contact: the MLS plane fitted around each particle's closest wall point,
    /// `plane[plane_off[l]..plane_off[l + 1]]`, and the offset `(q − x_b)/h` of each contact's
    /// closest point `q` from that fit centre `x_b`.
    pub plane_off: Vec<u32>,
    pub plane: Vec<MlsPlaneTerm>,
    pub dq: Vec<V2>,
    /// No-slip walls (`forces/no_slip.rs`): each stored contact's wall sums `(κ, A)` and each
    /// particle's totals (empty otherwise).
    pub visc: Vec<(f64, V2)>,
    pub visc_sums: Vec<(f64, V2)>,
    /// Scratch of `boundary_contacts`: the block's (particle, triangle) pairs within `h`, in
    /// order, with each one's particle (index in the block), solid, triangle, closest point (in
    /// the particle's frame) and the shift to the periodic image that saw it (zero: the
    /// particle itself),
    /// and the batch entry points' results.
    pairs: Vec<integrals::Pair>,
    contact: Vec<(u32, u32, u32, P2, V2)>,
    vg: Vec<Result<integrals::ValueGradient, integrals::IntegralError>>,
    full: Vec<Result<integrals::TriangleIntegrals, integrals::IntegralError>>,
    twin: Vec<Result<integrals::TriangleIntegrals, integrals::IntegralError>>,
}

impl ContactBlock {
    /// The contacts of particle `l` of the block.
    #[inline]
    pub fn range(&self, l: usize) -> std::ops::Range<usize> {
        self.off[l] as usize..self.off[l + 1] as usize
    }
}

impl<K: Kernel> Sim<K> {
    /// Boundary integrals of every particle against the triangles within `h`: only the terms the
    /// model needs (`value_and_gradient` for mirror and mls-contact, `integrate` for
    /// mls-barycentric).
    pub(super) fn boundary_contacts(&mut self) {
        let h = self.h;
        let rho0 = self.rho0;
        let model = self.model;
        let precision = self.precision;
        let x = &self.fluid.x;
        let solids = &self.solids;
        let rotating = solids.iter().any(|s| s.turns());
        let no_slip = self.forces.no_slip;
        let floor = 0.5 * self.dx;
        let periodic = self.periodic;
        let wall = &mut self.wall;
        self.contacts
            .par_iter_mut()
            .zip(wall.gb.par_chunks_mut(BLOCK))
            .zip(wall.m0b.par_chunks_mut(BLOCK))
            .zip(wall.dist.par_chunks_mut(BLOCK))
            .zip(wall.dir.par_chunks_mut(BLOCK))
            .zip(wall.solid.par_chunks_mut(BLOCK))
            .zip(wall.vb.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, ((((((bc, gb), m0b), wd), wdir), wsolid), wvb))| {
                bc.off.clear();
                bc.solid.clear();
                bc.tri.clear();
                bc.g0.clear();
                bc.closest.clear();
                bc.gk.clear();
                bc.visc.clear();
                bc.visc_sums.clear();
                bc.pairs.clear();
                bc.contact.clear();
                let start = b * BLOCK;
                // The block's pairs within `h`, and each particle's closest wall point.
                let closest = wd.iter_mut().zip(wdir.iter_mut()).zip(wsolid.iter_mut());
                for (l, ((wd, wdir), wsolid)) in closest.enumerate() {
                    let xi = x[start + l];
                    let mut dmin = f64::INFINITY;
                    let mut dir = V2::zeros();
                    let mut near = 0;
                    // (Across a periodic seam the particle's image sees the walls there: the
                    // integrals are taken at the image, the closest point kept in the
                    // particle's own frame.)
                    for (k, shift) in periodic.images(xi, h).iter().enumerate() {
                        let xs = if k == 0 { xi } else { xi + shift };
                        for (s, solid) in solids.iter().enumerate() {
                            let mesh = &solid.mesh;
                            // (A moving solid sees the particle in its own frame: the
                            // integrals are taken there, the closest point turned back.)
                            let xo = solid.to_solid(xs);
                            for &t in solid.grid.near(xo) {
                                if !mesh.bbox_within(t as usize, xo, h) {
                                    continue;
                                }
                                let corners = &mesh.corners[t as usize];
                                let q = geometry::closest_on_triangle(xo, corners);
                                let d = (q - xo).norm();
                                if d >= h {
                                    continue;
                                }
                                let q = solid.to_world(q);
                                if d < dmin {
                                    dmin = d;
                                    dir = if d > 0.0 { (q - xs) / d } else { V2::zeros() };
                                    near = s as u32;
                                }
                                let tri = Triangle::new(corners[0], corners[1], corners[2]);
                                bc.pairs.push(integrals::Pair::new(tri, xo, h));
                                let q = if k == 0 { q } else { q - shift };
                                bc.contact.push((l as u32, s as u32, t, q, shift));
                            }
                        }
                    }
                    *wd = dmin;
                    *wdir = dir;
                    *wsolid = near;
                }
                // Their integrals at once (four pairs in the SIMD lanes where the kernel and
                // precision allow; the same numbers as pair by pair): only the terms the model
                // needs.
                // (A rotating wall's velocity term needs the barycentric gradients too.)
                let barycentric = model == BoundaryModel::MlsBarycentric || rotating;
                if barycentric {
                    integrals::integrate_many::<K>(&bc.pairs, precision, &mut bc.full);
                } else {
                    integrals::value_and_gradient_many::<K>(&bc.pairs, precision, &mut bc.vg);
                }
                // No-slip walls: the Laplacian twin's integrals of the same pairs.
                if let Some(ns) = &no_slip {
                    ns.lap.integrate_many(&bc.pairs, precision, &mut bc.twin);
                }
                let mut c = 0;
                let sums = gb.iter_mut().zip(m0b.iter_mut()).zip(wvb.iter_mut());
                for (l, ((gb, m0b), wvb)) in sums.enumerate() {
                    bc.off.push(bc.tri.len() as u32);
                    let mut m0 = 0.0;
                    let mut g0 = V2::zeros();
                    let mut vb = 0.0;
                    let mut visc = (0.0, V2::zeros());
                    // The particle's closest wall point, and the wall's velocity there.
                    let (xi, dist, dir) = (x[start + l], wd[l], wdir[l]);
                    let vws = if no_slip.is_some() {
                        closest_velocity(solids, wsolid[l], xi, dist, dir)
                    } else {
                        V2::zeros()
                    };
                    while c < bc.contact.len() && bc.contact[c].0 as usize == l {
                        let (_, s, t, q, shift) = bc.contact[c];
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
                        let twin = match &no_slip {
                            Some(_) => bc.twin[c].as_ref().ok().map(|t| t.value_weights()),
                            None => None,
                        };
                        c += 1;
                        let Some((tm0, tg0, gk)) = r else {
                            continue;
                        };
                        let solid = &solids[s as usize];
                        // (A moving solid's gradients, taken in its frame, in the world.)
                        let (tg0, gk) = if solid.moves() {
                            (solid.turn(tg0), gk.map(|g| g.map(|g| solid.turn(g))))
                        } else {
                            (tg0, gk)
                        };
                        m0 += tm0;
                        g0 += tg0;
                        let surface = &solid.velocity;
                        match gk {
                            Some(gk) if surface.rotating() => {
                                let corners = solid.world_corners(t as usize);
                                for k in 0..3 {
                                    vb += gk[k].dot(&surface.at(corners[k]));
                                }
                            }
                            _ if surface.moving() => vb += tg0.dot(&surface.v),
                            _ => {}
                        }
                        // (Every model: the wall forces split the pressure terms by solid.)
                        bc.solid.push(s);
                        bc.tri.push(t);
                        bc.g0.push(tg0);
                        bc.closest.push(q);
                        if let (Some(gk), BoundaryModel::MlsBarycentric) = (gk, model) {
                            bc.gk.push(gk);
                        }
                        if no_slip.is_some() {
                            let corners = solid.world_corners(t as usize);
                            let one = match twin {
                                Some(vk) => forces::NoSlip::contact_sums(
                                    vk,
                                    &corners,
                                    |p| surface.at(p),
                                    // (At the image that saw the triangle.)
                                    xi + shift,
                                    dist,
                                    dir,
                                    vws,
                                    floor,
                                ),
                                None => (0.0, V2::zeros()),
                            };
                            visc.0 += one.0;
                            visc.1 += one.1;
                            bc.visc.push(one);
                        }
                    }
                    if no_slip.is_some() {
                        bc.visc_sums.push(visc);
                    }
                    *gb = g0 * rho0;
                    *m0b = m0;
                    *wvb = vb * rho0;
                }
                bc.off.push(bc.tri.len() as u32);
            });
    }

    /// Boundary contacts (particle-triangle pairs within `h`) of the current state, and the
    /// particles that have at least one.
    pub fn contact_count(&self) -> (usize, usize) {
        let pairs = self.contacts.iter().map(|b| b.tri.len()).sum();
        let particles = self.wall.dist.iter().filter(|d| d.is_finite()).count();
        (pairs, particles)
    }

    /// The contact condition: no particle moves closer than a quarter spacing to a wall within
    /// the step (the part of its velocity towards the closest wall point is reduced). Pressure
    /// keeps particles away from walls wherever the fluid is at rest density; this catches the
    /// under-dense ones (spray, a thin front) that pressure cannot hold. Returns how many
    /// particles it slowed, and the loads on the solids of their closest wall points: what a
    /// particle loses, its wall receives (a free body must, or the step's momentum is out by
    /// it).
    pub(super) fn contact_condition(&mut self, dt: f64) -> (usize, SolidLoads) {
        let d_min = 0.25 * self.dx;
        let n = self.solids.len();
        let refs = self.references();
        let f = &mut self.fluid;
        let (x, mass, wall, solids) = (&f.x, &f.mass, &self.wall, &self.solids);
        f.v.par_chunks_mut(BLOCK)
            .enumerate()
            .map(|(b, v)| {
                let mut tally = Tally::default();
                for (l, v) in v.iter_mut().enumerate() {
                    let i = b * BLOCK + l;
                    let (d, dir) = (&wall.dist[i], &wall.dir[i]);
                    if !d.is_finite() || *d == 0.0 {
                        continue;
                    }
                    // (Relative to a moving wall; `v − 0` for one at rest.)
                    let vn = (*v - wall.velocity_at(solids, i, x[i])).dot(dir);
                    let allowed = ((d - d_min) / dt).max(0.0);
                    if vn > allowed {
                        let dv = dir * (vn - allowed);
                        *v -= dv;
                        let s = wall.solid[i] as usize;
                        tally.count += 1;
                        react(tally.load(n, s), -dv / dt, mass[i], x[i], refs[s]);
                    }
                }
                tally
            })
            .reduce(Tally::default, Tally::add)
            .into_parts(n)
    }

    /// Moves particles that ended up inside a wall back to the closest surface point (a quarter
    /// spacing out) and removes their velocity into the wall, relative to it. Returns how many
    /// there were, and the loads of those velocity changes in a step of `dt` on the solids
    /// concerned (acting where the particle is put; the move itself is no impulse).
    pub(super) fn resolve_penetrations(&mut self, dt: f64) -> (usize, SolidLoads) {
        let solids = &self.solids;
        let n = solids.len();
        let refs = self.references();
        let offset = 0.25 * self.dx;
        let f = &mut self.fluid;
        f.x.par_chunks_mut(BLOCK)
            .zip(f.v.par_chunks_mut(BLOCK))
            .zip(f.mass.par_chunks(BLOCK))
            .map(|((x, v), mass)| {
                let mut tally = Tally::default();
                for ((x, v), m) in x.iter_mut().zip(v).zip(mass) {
                    if !solid::inside(solids, *x) {
                        continue;
                    }
                    tally.count += 1;
                    let Some((q, dir, s)) = solid::closest_surface_point(solids, *x) else {
                        continue;
                    };
                    *x = q + dir * offset;
                    // (Relative to a moving wall's surface there.)
                    let surface = &solids[s].velocity;
                    let vw = if surface.moving() {
                        surface.at(q)
                    } else {
                        V2::zeros()
                    };
                    let vn = (*v - vw).dot(&dir);
                    if vn < 0.0 {
                        let dv = dir * vn;
                        *v -= dv;
                        react(tally.load(n, s), -dv / dt, *m, *x, refs[s]);
                    }
                }
                tally
            })
            .reduce(Tally::default, Tally::add)
            .into_parts(n)
    }
}

/// A block's count of particles the contact condition or the penetration fix-up changed, and
/// their loads on the solids (allocated at the first: most blocks have none, and a scene at
/// rest should not pay for them).
#[derive(Default)]
struct Tally {
    count: usize,
    loads: Option<SolidLoads>,
}

impl Tally {
    /// Solid `s`'s load (of `n` solids).
    #[inline]
    fn load(&mut self, n: usize, s: usize) -> &mut (V2, f64) {
        &mut self.loads.get_or_insert_with(|| no_loads(n))[s]
    }

    /// Two blocks' tallies together.
    fn add(self, other: Tally) -> Tally {
        let loads = match (self.loads, other.loads) {
            (Some(a), Some(b)) => Some(sum_loads(a, b)),
            (a, b) => a.or(b),
        };
        Tally {
            count: self.count + other.count,
            loads,
        }
    }

    /// The count and the loads on each of `n` solids.
    fn into_parts(self, n: usize) -> (usize, SolidLoads) {
        (self.count, self.loads.unwrap_or_else(|| no_loads(n)))
    }
}

#[cfg(test)]
mod tests {
    use super::super::Sim;
    use crate::scene::{Overrides, Scene};
    use integrals::kernels::Wendland4;

    /// Water around a square post that spins about its centre and slides, in a tank at rest.
    const SCENE: &str = r#"
name = "spinning post"
[domain]
min = [-0.15, -0.15]
max = [1.15, 1.25]
[fluid]
spacing = 0.05
rest_density = 1000.0
[[fluid.blocks]]
min = [0.0, 0.0]
max = [1.0, 0.35]
[[fluid.blocks]]
min = [0.0, 0.65]
max = [1.0, 1.0]
[[fluid.blocks]]
min = [0.0, 0.35]
max = [0.35, 0.65]
[[boundaries]]
name = "box"
polygon = [[-0.1, 1.1], [-0.1, -0.1], [1.1, -0.1], [1.1, 1.1], [1.0, 1.1], [1.0, 0.0], [0.0, 0.0], [0.0, 1.1], [-0.1, 1.1]]
[[boundaries]]
name = "post"
polygon = [[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6], [0.4, 0.4]]
velocity = [0.3, -0.1]
angular_velocity = 2.0
centre = [0.5, 0.5]
[physics]
kernel = "wendland4"
gravity = [0.0, 0.0]
boundary_model = "mls-contact"
[run]
end_time = 0.1
output_interval = 0.05
"#;

    /// The walls' velocity term `ρ₀ Σ_T ∫_T v_b·∇W` of every particle against an independent
    /// evaluation: the reference quadrature's barycentric gradient weights of each triangle of
    /// the spinning post, dotted with the post's velocity at the vertices (exact for a velocity
    /// linear in position), and zero from the box at rest.
    #[test]
    fn the_wall_velocity_term_is_the_integral_of_the_surface_velocity() {
        let scene = Scene::parse(SCENE, "post.toml", &Overrides::default()).unwrap();
        let sim = Sim::<Wendland4>::new(&scene);
        let post = &sim.solids[1];
        assert!(post.velocity.rotating());
        let mut checked = 0;
        for (i, x) in sim.fluid.x.iter().enumerate() {
            let mut want = 0.0;
            let mut scale = 0.0;
            for c in &post.mesh.corners {
                let tri = integrals::Triangle::new(c[0], c[1], c[2]);
                let r =
                    integrals::quadrature::integrate::<Wendland4>(&tri, *x, sim.h, 1e-12).unwrap();
                for (k, g) in r.gradient_weights().iter().enumerate() {
                    let term = g.dot(&post.velocity.at(c[k]));
                    want += term;
                    scale += term.abs();
                }
            }
            let (want, scale) = (want * sim.rho0, scale * sim.rho0);
            let got = sim.wall.vb[i];
            // (The simulator runs `Precision::Fast`, within about 1e-13 h·G of the exact values,
            // and the quadrature is converged to 1e-12: a wrong triangle, sign or factor would
            // be off by the term's own size.)
            assert!(
                (got - want).abs() <= 1e-6 * scale.max(1e-300),
                "particle {i} at {x:?}: {got} vs {want}"
            );
            checked += usize::from(scale > 0.0);
        }
        assert!(checked > 20, "{checked} particles near the post");
    }

    /// A moving solid, seen in its own frame: at a time when its motion has turned and
    /// shifted it, every particle's wall sums (covered fraction `Σ M0`, `ρ₀ Σ G0`, the
    /// distance and direction to the closest wall point) equal those of a scene whose solid
    /// stays put where the moving one is then (its polygon moved by the same pose, written
    /// out here): rigid motions leave the integrals unchanged, turning their gradients.
    #[test]
    fn a_moving_solid_is_seen_where_it_is() {
        let post = |p: &str, motion: &str| {
            SCENE
                .replace(
                    "polygon = [[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6], [0.4, 0.4]]\nvelocity = [0.3, -0.1]\nangular_velocity = 2.0\ncentre = [0.5, 0.5]",
                    &format!("polygon = {p}\n{motion}"),
                )
                .replace("boundary_model = \"mls-contact\"", "boundary_model = \"mls-barycentric\"")
        };
        let declared = [[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.45, 0.6], [0.4, 0.4]];
        let ring = |ps: &[[f64; 2]]| {
            let items: Vec<String> = ps.iter().map(|p| format!("[{}, {}]", p[0], p[1])).collect();
            format!("[{}]", items.join(", "))
        };
        let motion = "[boundaries.motion]\nvelocity = [0.2, 0.05]\namplitude = [0.03, 0.0]\nangular_frequency = 3.0\nangular_velocity = 1.3\ncentre = [0.5, 0.5]";
        let moving = Scene::parse(
            &post(&ring(&declared), motion),
            "m.toml",
            &Overrides::default(),
        )
        .unwrap();
        let mut a = Sim::<Wendland4>::new(&moving);
        let t = 0.37;
        a.solids[1].move_to(t);
        let pose = a.solids[1].pose;
        assert!(pose.angle > 0.4 && pose.translation.norm() > 0.1);
        let moved: Vec<[f64; 2]> = declared
            .iter()
            .map(|p| {
                let q = pose.to_world(crate::geometry::P2::new(p[0], p[1]));
                [q.x, q.y]
            })
            .collect();
        let fixed =
            Scene::parse(&post(&ring(&moved), ""), "f.toml", &Overrides::default()).unwrap();
        let mut b = Sim::<Wendland4>::new(&fixed);
        // The same particles in both: a lattice around where the post is at `t`, outside it.
        let (n, mut pts) = (a.len().min(b.len()), Vec::new());
        let centre = pose.to_world(crate::geometry::P2::new(0.5, 0.5));
        for k in 0.. {
            if pts.len() == n {
                break;
            }
            let (i, j) = (k % 41, k / 41);
            let p = centre + crate::geometry::V2::new(i as f64 - 20.0, j as f64 - 20.0) * 0.009;
            let inside = |s: &Sim<Wendland4>| super::solid::inside(&s.solids, p);
            if !inside(&a) && !inside(&b) {
                pts.push(p);
            }
            assert!(k < 100_000);
        }
        for s in [&mut a, &mut b] {
            let len = s.len();
            s.fluid.x.clear();
            s.fluid.x.extend_from_slice(&pts);
            s.fluid.x.resize(len, crate::geometry::P2::new(0.9, 0.9));
            s.boundary_contacts();
        }
        let mut near = 0;
        for i in 0..n {
            let (wa, wb) = (&a.wall, &b.wall);
            assert!(
                (wa.m0b[i] - wb.m0b[i]).abs() <= 1e-12,
                "{i}: {} vs {}",
                wa.m0b[i],
                wb.m0b[i]
            );
            // (ρ₀ G0 on the scale ρ₀/h; both sims run `Precision::Fast`, near 1e-13 of it,
            // from coordinates that differ in their roundings.)
            let gs = a.rho0 / a.h;
            assert!(
                (wa.gb[i] - wb.gb[i]).norm() <= 1e-12 * gs,
                "{i}: {} vs {}",
                wa.gb[i],
                wb.gb[i]
            );
            assert_eq!(wa.dist[i].is_finite(), wb.dist[i].is_finite(), "{i}");
            if wb.dist[i].is_finite() {
                assert!((wa.dist[i] - wb.dist[i]).abs() <= 1e-13, "{i}");
                assert!((wa.dir[i] - wb.dir[i]).norm() <= 1e-9, "{i}");
                near += usize::from(wa.solid[i] == 1);
            }
        }
        assert!(near > 50, "{near} particles see the post");
    }

    /// A moving solid that runs into another one stops the run with an error naming both, the
    /// time and the corner (contact between solids is not modelled), and not before.
    #[test]
    fn solids_that_would_overlap_stop_the_run() {
        let src = SCENE.replace(
            "velocity = [0.3, -0.1]\nangular_velocity = 2.0\ncentre = [0.5, 0.5]",
            "[boundaries.motion]\nvelocity = [2.0, 0.0]",
        );
        let scene = Scene::parse(&src, "crash.toml", &Overrides::default()).unwrap();
        let mut sim = Sim::<Wendland4>::new(&scene);
        let err = loop {
            match sim.step(0.01) {
                Ok(_) => assert!(sim.time < 0.5, "no overlap by t = {}", sim.time),
                Err(e) => break e,
            }
        };
        // The post's right side (x = 0.6 + 2t) reaches the box's wall at x = 1 at t = 0.2.
        assert!(err.time > 0.2 - 1e-9 && err.time < 0.25, "{err}");
        let msg = err.to_string();
        assert!(msg.contains("solids `post` and `box` overlap"), "{msg}");
        assert!(
            msg.contains("contact between solids is not modelled"),
            "{msg}"
        );
    }
}
