//! The boundary solids: one [`Solid`] per `[[boundaries]]` entry of the scene, each with its
//! triangles in its own frame, its own triangle grid and its [`Pose`].
//!
//! The walls are static today: every pose is the identity, so a solid's frame is the world
//! frame and the solver looks particles up in each solid's grid directly. A moving body will
//! map the particle into the body frame with its pose (not the mesh into the world), so the
//! mesh, its grid and the closest-point tests stay as they are.
//!
//! Each solid holds the force and torque the fluid exerted on it over the last step (summed
//! from the contacts, each of which records its solid, with the very terms the particles feel:
//! `pressure.rs`, `forces/`), and its surface velocity (a lid, a rotating cylinder: the
//! geometry stays where it is), which the divergence and friction terms see.

use crate::boundary::BoundaryMesh;
use crate::geometry::{self, P2, V2};
use crate::grid::{Cells, TriangleGrid};
use crate::scene::{Scene, SurfaceVelocity};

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
    /// Where it is (the identity: the walls are static).
    pub pose: Pose,
    /// The point about which [`Solid::torque`] is taken (the scene's `reference`).
    pub reference: P2,
    /// The force the fluid exerted on it, averaged over the last step (its impulse over the
    /// step's `Δt`): pressure (both solves) and wall friction (per unit depth).
    pub force: V2,
    /// The torque of that force about [`Solid::reference`], the force on each particle–solid
    /// pair acting at the particle.
    pub torque: f64,
    /// The velocity of its surface (zero: a wall at rest).
    pub velocity: SurfaceVelocity,
}

impl Solid {
    /// The largest speed of its surface: `|V| + |ω| max |x − c|` over its vertices.
    pub fn surface_speed(&self) -> f64 {
        let v = &self.velocity;
        if !v.moving() {
            return 0.0;
        }
        let reach = self
            .mesh
            .corners
            .iter()
            .flatten()
            .map(|p| (p - v.centre).norm())
            .fold(0.0, f64::max);
        v.v.norm() + v.omega.abs() * reach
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
                let grid = TriangleGrid::new(cells, &mesh.corners, h);
                Solid {
                    name: spec.name.clone(),
                    mesh,
                    grid,
                    pose: Pose::IDENTITY,
                    reference: spec.reference,
                    velocity: spec.velocity,
                    force: V2::zeros(),
                    torque: 0.0,
                }
            })
            .collect()
    }
}

/// Whether `p` lies inside a triangle of any solid within reach.
#[inline]
pub(super) fn inside(solids: &[Solid], p: P2) -> bool {
    solids.iter().any(|s| {
        s.grid
            .near(p)
            .iter()
            .any(|&t| geometry::point_in_triangle(p, &s.mesh.corners[t as usize]))
    })
}

/// The closest point on the surface of the walls among the surface edges of the triangles
/// near `p` (those of all solids when none of them has a surface edge), with the outward unit
/// normal there; ties go to the first solid in order.
pub(super) fn closest_surface_point(solids: &[Solid], p: P2) -> Option<(P2, V2)> {
    let mut best = None;
    let mut found = false;
    for s in solids {
        for &t in s.grid.near(p) {
            found |= s.mesh.closer_surface_edge(p, t as usize, &mut best);
        }
    }
    if !found {
        for s in solids {
            for t in 0..s.mesh.tris.len() {
                s.mesh.closer_surface_edge(p, t, &mut best);
            }
        }
    }
    best.map(|(_, q, n)| (q, n))
}
