//! The boundary solids: one [`Solid`] per `[[boundaries]]` entry of the scene, each with its
//! triangles in its own frame, its own triangle grid and its [`Pose`].
//!
//! A solid that stays put has the identity pose: its frame is the world frame and the solver
//! looks particles up in its grid directly. A moving one (a prescribed [`Motion`]) has its
//! pose at the current time: the solver maps the particle into the solid's frame with it (not
//! the mesh into the world), so the mesh, its grid and the closest-point tests stay as they
//! are, and the integrals' gradients, closest points and normals turn back into the world.
//!
//! Each solid holds the force and torque the fluid exerted on it over the last step (summed
//! from the contacts, each of which records its solid, with the very terms the particles feel:
//! `pressure.rs`, `forces/`, and the velocity the contact condition and the penetration fix-up
//! take from them: `contacts.rs`, `wall_forces.rs`), and its surface velocity (a lid, a
//! rotating cylinder: the geometry stays where it is), which the divergence and friction terms
//! see.

use crate::boundary::BoundaryMesh;
use crate::geometry::{self, P2, V2};
use crate::grid::{Cells, TriangleGrid};
use crate::scene::{BodySpec, Motion, Scene, SurfaceVelocity};

/// Where a solid is: `x_world = R(angle) x_solid + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation angle (radians, counter-clockwise).
    pub angle: f64,
    /// Translation.
    pub translation: V2,
}

impl Pose {
    /// The solid's frame is the world frame.
    pub const IDENTITY: Pose = Pose {
        angle: 0.0,
        translation: V2::new(0.0, 0.0),
    };

    /// Where a motion has the solid at time `t`: `x = R(θ)(x₀ − c) + c + D`, i.e.
    /// `R(θ) x₀ + (c + D − R(θ) c)`.
    pub fn of(m: &Motion, t: f64) -> Pose {
        let angle = m.angle(t);
        let c = m.centre.coords;
        Pose {
            angle,
            translation: c + m.displacement(t) - rotate(angle, c),
        }
    }

    /// A point of the solid's frame in the world.
    #[inline]
    pub fn to_world(&self, p: P2) -> P2 {
        P2::from(rotate(self.angle, p.coords) + self.translation)
    }

    /// A point of the world in the solid's frame.
    #[inline]
    pub fn to_solid(&self, p: P2) -> P2 {
        P2::from(rotate(-self.angle, p.coords - self.translation))
    }
}

/// A free rigid body's state (`[boundaries.body]`), per unit depth: moved by the force and
/// torque the fluid exerts on it (the step's own loads, [`Solid::force`]) and gravity,
/// explicitly (DFSPH's solves see its velocity at the start of the step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeBody {
    /// Mass (kg per unit depth).
    pub mass: f64,
    /// Moment of inertia about the centre of mass (exact for its triangles).
    pub inertia: f64,
    /// The centre of mass as declared (the solid's own frame).
    pub com_declared: P2,
    /// The centre of mass now.
    pub com: P2,
    /// The angle turned from the declared geometry.
    pub angle: f64,
    /// The velocity of the centre of mass.
    pub v: V2,
    /// The rotation rate.
    pub omega: f64,
    /// Its constraints (`rotates`, `vertical_only`).
    pub spec: BodySpec,
}

impl FreeBody {
    /// A body at rest where it is declared, of the triangles `tris` (counter-clockwise).
    pub fn new(spec: BodySpec, tris: &[[P2; 3]]) -> FreeBody {
        // Area, centroid and the polar second moment about the origin of each triangle:
        // `A/6 (|a|² + |b|² + |c|² + a·b + b·c + c·a)`.
        let (mut area, mut first, mut second) = (0.0, V2::zeros(), 0.0);
        for t in tris {
            let (a, b, c) = (t[0].coords, t[1].coords, t[2].coords);
            let at = 0.5 * geometry::orient(t[0], t[1], t[2]);
            area += at;
            first += (a + b + c) * (at / 3.0);
            second += at / 6.0
                * (a.norm_squared()
                    + b.norm_squared()
                    + c.norm_squared()
                    + a.dot(&b)
                    + b.dot(&c)
                    + c.dot(&a));
        }
        let com = P2::from(first / area);
        let density = spec
            .density
            .unwrap_or_else(|| spec.mass.unwrap_or(0.0) / area);
        FreeBody {
            mass: density * area,
            inertia: density * (second - area * com.coords.norm_squared()),
            com_declared: com,
            com,
            angle: 0.0,
            v: V2::zeros(),
            omega: 0.0,
            spec,
        }
    }

    /// Where the body is: `x = R(θ)(x₀ − c₀) + c`.
    pub fn pose(&self) -> Pose {
        Pose {
            angle: self.angle,
            translation: self.com.coords - rotate(self.angle, self.com_declared.coords),
        }
    }

    /// Its velocity field.
    pub fn velocity(&self) -> SurfaceVelocity {
        SurfaceVelocity {
            v: self.v,
            omega: self.omega,
            centre: self.com,
        }
    }

    /// The change of its velocity over `dt` under the force `f` and the torque `torque`
    /// (about its centre of mass) and gravity `g`, within its constraints.
    pub fn accelerate(&mut self, f: V2, torque: f64, g: V2, dt: f64) {
        let mut dv = (f / self.mass + g) * dt;
        if self.spec.vertical_only {
            dv.x = 0.0;
        }
        self.v += dv;
        if self.spec.rotates {
            self.omega += torque / self.inertia * dt;
        }
    }
}

/// `v` turned by `angle`.
#[inline]
fn rotate(angle: f64, v: V2) -> V2 {
    let (s, c) = angle.sin_cos();
    V2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// One boundary solid.
#[derive(Debug, Clone)]
pub struct Solid {
    /// Its name in the scene.
    pub name: String,
    /// Its triangles, in its own frame. `surface` marks the edges on the surface of the walls:
    /// an edge two touching solids share is inside the walls.
    pub mesh: BoundaryMesh,
    /// Its triangles by cell (in its own frame): each cell lists those within `h` of it.
    pub grid: TriangleGrid,
    /// Where it is (the identity for a solid that stays put).
    pub pose: Pose,
    /// Its prescribed motion (none: it stays put).
    pub motion: Option<Motion>,
    /// Or it is a free body.
    pub body: Option<FreeBody>,
    /// The point about which [`Solid::torque`] is taken (the scene's `reference`), where it is
    /// now (it moves with the solid).
    pub reference: P2,
    /// That point in the solid's own frame (as declared).
    pub reference_declared: P2,
    /// The force the fluid exerted on it, averaged over the last step (its impulse over the
    /// step's `Δt`): pressure (both solves), wall friction or the no-slip walls' viscous term,
    /// and the reactions to the velocity the contact condition and the penetration fix-up took
    /// from particles (per unit depth; `wall_forces.rs`).
    pub force: V2,
    /// The torque of that force about [`Solid::reference`] where it is at the step's end, the
    /// force on each particle–solid pair acting at the particle.
    pub torque: f64,
    /// The velocity of its surface (zero: a wall at rest), in the world frame: the rigid
    /// velocity field of its motion at the current time for a moving solid.
    pub velocity: SurfaceVelocity,
}

impl Solid {
    /// Whether its geometry moves.
    #[inline]
    pub fn moves(&self) -> bool {
        self.motion.is_some() || self.body.is_some()
    }

    /// Whether its velocity field turns (at any time, for a prescribed motion): its
    /// triangles' barycentric gradients are then needed for the walls' velocity term.
    #[inline]
    pub fn turns(&self) -> bool {
        self.velocity.rotating()
            || self
                .motion
                .is_some_and(|m| m.angular_velocity != 0.0 || m.angle_amplitude != 0.0)
    }

    /// A world point in the solid's frame (the point itself for a solid that stays put).
    #[inline]
    pub fn to_solid(&self, p: P2) -> P2 {
        if self.moves() {
            self.pose.to_solid(p)
        } else {
            p
        }
    }

    /// A point of the solid's frame in the world.
    #[inline]
    pub fn to_world(&self, p: P2) -> P2 {
        if self.moves() {
            self.pose.to_world(p)
        } else {
            p
        }
    }

    /// A vector of the solid's frame (a gradient, a normal) in the world.
    #[inline]
    pub fn turn(&self, v: V2) -> V2 {
        if self.moves() {
            rotate(self.pose.angle, v)
        } else {
            v
        }
    }

    /// Triangle `t`'s corners in the world.
    #[inline]
    pub fn world_corners(&self, t: usize) -> [P2; 3] {
        self.mesh.corners[t].map(|p| self.to_world(p))
    }

    /// Puts a moving solid where its motion has it at time `t`, with its velocity field then.
    pub fn move_to(&mut self, t: f64) {
        if let Some(m) = &self.motion {
            self.pose = Pose::of(m, t);
            self.velocity = m.surface_velocity(t);
            self.reference = self.pose.to_world(self.reference_declared);
        }
    }

    /// Moves a free body on by `dt` at its current velocity.
    pub fn drift(&mut self, dt: f64) {
        if let Some(b) = &mut self.body {
            b.com += b.v * dt;
            b.angle += b.omega * dt;
            self.pose = b.pose();
            self.velocity = b.velocity();
            self.reference = self.pose.to_world(self.reference_declared);
        }
    }

    /// Changes a free body's velocity by the step's loads (`force`, `torque` about the
    /// reference point, both where they are now, at the step's end) and gravity `g` over `dt`.
    ///
    /// The kick at the step's end and the drift at the velocity of the step's start keep the
    /// exchange with the fluid exact: the body gains `Δt F`, what the fluid lost to it, besides
    /// `m g Δt`; and its angular momentum about a fixed point `o`, `I ω + m (c − o) × v`, gains
    /// `Δt τ_o`, the torque about `o` of the loads where the particles were, besides gravity's
    /// `(c − o) × m g Δt`: the torque about the centre `c` now is `τ_o − (c − o) × F`, and the
    /// drift leaves `(c − o) × v` as it is. (A constrained body, `rotates = false` or
    /// `vertical_only`, drops the parts it may not take: its constraint is an outside impulse,
    /// as a wall's.)
    pub fn kick(&mut self, g: V2, dt: f64) {
        if let Some(b) = &mut self.body {
            let torque = self.torque + (self.reference - b.com).perp(&self.force);
            b.accelerate(self.force, torque, g, dt);
            self.velocity = b.velocity();
        }
    }

    /// The largest speed of its surface: `|V| + |ω| max |x − c|` over its vertices.
    /// For a moving solid, a bound over all times.
    pub fn surface_speed(&self) -> f64 {
        let v = &self.velocity;
        let centre = self.motion.as_ref().map_or(v.centre, |m| m.centre);
        let reach = || {
            self.mesh
                .corners
                .iter()
                .flatten()
                .map(|p| (p - centre).norm())
                .fold(0.0, f64::max)
        };
        if let Some(m) = &self.motion {
            return m.max_speed(reach());
        }
        if !v.moving() {
            return 0.0;
        }
        v.v.norm() + v.omega.abs() * reach()
    }

    /// The solids of a scene, in its order, over the cells `cells` of the particle domain.
    ///
    /// Each solid keeps the scene's order of its triangles, and the scene lists the solids' in
    /// turn, so visiting the solids in order and each one's triangles in order visits all of
    /// them in the scene's order: the wall sums add up in the same order as over one mesh.
    pub fn from_scene(scene: &Scene, cells: Cells, h: f64) -> Vec<Solid> {
        let all = BoundaryMesh::new(&scene.triangles);
        scene
            .solids
            .iter()
            .enumerate()
            .map(|(s, spec)| {
                let own: Vec<usize> = (0..scene.triangles.len())
                    .filter(|&t| scene.triangles[t].solid == s)
                    .collect();
                let tris: Vec<_> = own.iter().map(|&t| scene.triangles[t]).collect();
                let mut mesh = BoundaryMesh::new(&tris);
                mesh.surface = own.iter().map(|&t| all.surface[t]).collect();
                // (A moving solid's grid covers its own frame around it, with a margin of
                // two supports: particles farther away find nothing near.)
                let cells = if spec.motion.is_some() || spec.body.is_some() {
                    let (lo, hi) = geometry::bbox(&mesh.corners.concat());
                    let margin = V2::new(2.0 * h, 2.0 * h);
                    Cells::new(lo - margin, hi + margin, h)
                } else {
                    cells
                };
                let grid = TriangleGrid::new(cells, &mesh.corners, h);
                let body = spec.body.map(|b| FreeBody::new(b, &mesh.corners));
                let mut solid = Solid {
                    name: spec.name.clone(),
                    mesh,
                    grid,
                    pose: Pose::IDENTITY,
                    motion: spec.motion,
                    body,
                    reference: spec.reference,
                    reference_declared: spec.reference,
                    velocity: spec.velocity,
                    force: V2::zeros(),
                    torque: 0.0,
                };
                solid.move_to(0.0);
                solid
            })
            .collect()
    }
}

/// Whether `p` lies inside a triangle of any solid within reach.
#[inline]
pub(super) fn inside(solids: &[Solid], p: P2) -> bool {
    solids.iter().any(|s| {
        let p = s.to_solid(p);
        s.grid
            .near(p)
            .iter()
            .any(|&t| geometry::point_in_triangle(p, &s.mesh.corners[t as usize]))
    })
}

/// Whether a moving solid overlaps another one where they are now: a corner of one inside a
/// triangle of the other (either way round; corners on a boundary do not count, so solids
/// may touch). Contact between solids is not modelled: the message names both and the
/// corner.
pub(super) fn overlap(solids: &[Solid]) -> Option<String> {
    let strictly_inside = |s: &Solid, p: P2| {
        let p = s.to_solid(p);
        s.grid.near(p).iter().any(|&t| {
            let c = &s.mesh.corners[t as usize];
            let o = |a: P2, b: P2| geometry::orient(a, b, p);
            let (d0, d1, d2) = (o(c[0], c[1]), o(c[1], c[2]), o(c[2], c[0]));
            (d0 > 0.0 && d1 > 0.0 && d2 > 0.0) || (d0 < 0.0 && d1 < 0.0 && d2 < 0.0)
        })
    };
    let corners = |s: &Solid| -> Vec<P2> {
        (0..s.mesh.corners.len())
            .flat_map(|t| s.world_corners(t))
            .collect()
    };
    for (i, a) in solids.iter().enumerate().filter(|(_, s)| s.moves()) {
        let own = corners(a);
        // (Only corners within its box can be inside it.)
        let (lo, hi) = geometry::bbox(&own);
        let within = |p: &P2| p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y;
        for (j, b) in solids.iter().enumerate() {
            if i == j || (b.moves() && j < i) {
                continue;
            }
            let found = |x: &Solid, y: &Solid, p: P2| {
                format!(
                    "solids `{}` and `{}` overlap (a corner of `{}` at ({:.6}, {:.6}) is inside `{}`); contact between solids is not modelled",
                    a.name, b.name, x.name, p.x, p.y, y.name
                )
            };
            if let Some(&p) = own.iter().find(|&&p| strictly_inside(b, p)) {
                return Some(found(a, b, p));
            }
            let theirs = corners(b);
            if let Some(&p) = theirs
                .iter()
                .filter(|p| within(p))
                .find(|&&p| strictly_inside(a, p))
            {
                return Some(found(b, a, p));
            }
        }
    }
    None
}

/// The closest point on the surface of the walls among the surface edges of the triangles
/// near `p` (those of all solids when none of them has a surface edge), with the outward unit
/// normal there, and the index of its solid; ties go to the first solid in order.
pub(super) fn closest_surface_point(solids: &[Solid], p: P2) -> Option<(P2, V2, usize)> {
    // (Each solid's candidates in its own frame, its best point and normal back in the
    // world: distances are the same in both.)
    let mut best: Option<(f64, P2, V2)> = None;
    let mut which = 0;
    let mut found = false;
    let closer = |k: usize, t: usize, best: &mut Option<(f64, P2, V2)>, which: &mut usize| {
        let s = &solids[k];
        let mut own = *best;
        let hit = s.mesh.closer_surface_edge(s.to_solid(p), t, &mut own);
        if let Some((d, q, n)) = own {
            if best.is_none_or(|b| d < b.0) {
                *best = Some((d, s.to_world(q), s.turn(n)));
                *which = k;
            }
        }
        hit
    };
    for (k, s) in solids.iter().enumerate() {
        for &t in s.grid.near(s.to_solid(p)) {
            found |= closer(k, t as usize, &mut best, &mut which);
        }
    }
    if !found {
        for (k, s) in solids.iter().enumerate() {
            for t in 0..s.mesh.tris.len() {
                closer(k, t, &mut best, &mut which);
            }
        }
    }
    best.map(|(_, q, n)| (q, n, which))
}

#[cfg(test)]
mod tests {
    use super::{Pose, P2, V2};
    use crate::scene::Motion;

    fn motion() -> Motion {
        Motion {
            velocity: V2::new(0.3, -0.1),
            amplitude: V2::new(0.05, 0.02),
            angular_frequency: 2.5,
            phase: V2::new(0.4, -1.1),
            angular_velocity: 0.7,
            angle_amplitude: 0.2,
            angle_phase: 0.3,
            centre: P2::new(0.5, 0.25),
            start_time: 0.0,
        }
    }

    /// The pose puts every declared point at `R(θ)(x₀ − c) + c + D` (the motion's definition,
    /// written out independently), starts at the declared geometry, and `to_solid` undoes it.
    #[test]
    fn the_pose_is_the_motion_and_starts_at_the_declared_geometry() {
        let m = motion();
        let p0 = P2::new(0.9, -0.3);
        for t in [0.0, 0.1, 1.7, 12.0] {
            let pose = Pose::of(&m, t);
            let th = m.angle(t);
            let r = p0 - m.centre;
            let want = m.centre
                + V2::new(
                    th.cos() * r.x - th.sin() * r.y,
                    th.sin() * r.x + th.cos() * r.y,
                )
                + m.displacement(t);
            let got = pose.to_world(p0);
            assert!((got - want).norm() < 1e-14, "t = {t}: {got} vs {want}");
            assert!((pose.to_solid(got) - p0).norm() < 1e-14);
        }
        let start = Pose::of(&m, 0.0);
        assert_eq!(start.angle, 0.0);
        assert!((start.to_world(p0) - p0).norm() < 1e-15);
        assert_eq!(m.displacement(0.0), V2::zeros());
        // A motion that starts later is the same motion, shifted, and at rest before.
        let late = Motion {
            start_time: 0.8,
            ..m
        };
        for t in [0.0, 0.5, 0.79] {
            assert_eq!(Pose::of(&late, t), Pose::IDENTITY, "t = {t}");
            let v = late.surface_velocity(t);
            assert_eq!((v.v, v.omega), (V2::zeros(), 0.0), "t = {t}");
        }
        let (a, b) = (Pose::of(&late, 2.3), Pose::of(&m, 2.3 - 0.8));
        assert!((a.angle - b.angle).abs() < 1e-15);
        assert!((a.translation - b.translation).norm() < 1e-15);
        let (a, b) = (late.surface_velocity(2.3), m.surface_velocity(2.3 - 0.8));
        assert!((a.v - b.v).norm() < 1e-15 && (a.omega - b.omega).abs() < 1e-15);
        assert!((a.centre - b.centre).norm() < 1e-15);
    }

    /// The velocity field is the time derivative of the points' paths (central differences,
    /// step 1e-6: agreement to 1e-8 of the speed), for points away from the centre too.
    #[test]
    fn the_surface_velocity_is_the_derivative_of_the_path() {
        let m = motion();
        let e = 1e-6;
        for t in [0.05, 0.9, 3.3] {
            for p0 in [P2::new(0.9, -0.3), P2::new(0.5, 0.25), P2::new(-1.0, 2.0)] {
                let path = |t: f64| Pose::of(&m, t).to_world(p0);
                let fd = (path(t + e) - path(t - e)) / (2.0 * e);
                let v = m.surface_velocity(t).at(path(t));
                assert!(
                    (fd - v).norm() < 1e-8 * v.norm().max(1.0),
                    "{t}: {fd} vs {v}"
                );
                assert!(v.norm() <= m.max_speed((p0 - m.centre).norm()) + 1e-12);
            }
        }
    }

    /// A free body's mass, centre and moment of inertia from its triangles: a unit square of
    /// density 2 cut into two triangles and a rectangle cut into four have `m = ρ A`, the
    /// centroid, and `I = m (a² + b²)/12` about it (exact); its pose starts at the declared
    /// geometry; a push and gravity change its velocity within its constraints.
    #[test]
    fn a_free_body_has_the_mass_properties_of_its_polygon() {
        use super::FreeBody;
        use crate::scene::BodySpec;
        let spec = BodySpec {
            density: Some(2.0),
            mass: None,
            rotates: true,
            vertical_only: false,
        };
        let p = P2::new;
        let square = [
            [p(1.0, 1.0), p(2.0, 1.0), p(2.0, 2.0)],
            [p(1.0, 1.0), p(2.0, 2.0), p(1.0, 2.0)],
        ];
        let b = FreeBody::new(spec, &square);
        assert!((b.mass - 2.0).abs() < 1e-15);
        assert!((b.com - p(1.5, 1.5)).norm() < 1e-15);
        assert!(
            (b.inertia - 2.0 * 2.0 / 12.0).abs() < 1e-14,
            "{}",
            b.inertia
        );
        let c = p(0.5, -0.25);
        let (w, h) = (3.0, 0.5);
        let corners = [p(-1.5, -0.5), p(1.5, -0.5), p(1.5, 0.0), p(-1.5, 0.0)];
        let rect: Vec<[P2; 3]> = (0..4)
            .map(|k| [c, corners[k], corners[(k + 1) % 4]])
            .collect();
        let b = FreeBody::new(
            BodySpec {
                density: None,
                mass: Some(3.0),
                ..spec
            },
            &rect,
        );
        assert!((b.mass - 3.0).abs() < 1e-14);
        assert!((b.com - p(0.0, -0.25)).norm() < 1e-15);
        assert!(
            (b.inertia - 3.0 * (w * w + h * h) / 12.0).abs() < 1e-13,
            "{}",
            b.inertia
        );
        assert_eq!(b.pose(), Pose::IDENTITY);
        let mut free = b;
        free.accelerate(V2::new(3.0, 6.0), 0.5, V2::new(0.0, -1.0), 0.1);
        assert!((free.v - V2::new(0.1, 0.1)).norm() < 1e-15);
        assert!((free.omega - 0.5 / b.inertia * 0.1).abs() < 1e-15);
        let mut held = FreeBody::new(
            BodySpec {
                rotates: false,
                vertical_only: true,
                ..spec
            },
            &rect,
        );
        held.accelerate(V2::new(3.0, 6.0), 0.5, V2::new(0.0, -1.0), 0.1);
        assert_eq!((held.v.x, held.omega), (0.0, 0.0));
    }
}
