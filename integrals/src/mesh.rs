//! A whole wall against one particle: the summed boundary density and constant-field gradient
//! of a set of triangles, evaluated as one region.
//!
//! # Formula
//! For triangles `T` of a [`Mesh`] (either orientation), `Σ_T M0(T)` and `Σ_T G0(T)` are the
//! integrals over the region they cover (with multiplicity), so by the edge reduction of
//! docs/design.md §2 they are a sum over the region's *boundary*: an edge shared by two triangles
//! is traversed once each way and cancels, exactly, before anything is evaluated. With
//! `Ψ = Φ − Φ(1)` the remaining constant part sums over the closed boundary to the particle's
//! winding number `W` times the whole support disc (`M0 = 1`, `G0 = 0`):
//! ```text
//! Σ_T M0(T) = W + Σ_{boundary edges reaching the support} ∫ (d/ρ²) Ψ_M0 ds
//! Σ_T G0(T) =     Σ_{boundary edges reaching the support} ∫ (d/ρ²) û Ψ_G0 ds   (÷ h)
//! ```
//! so a particle next to a wall of many triangles pays for the few wall-surface edges within
//! its support, not for every triangle. This is what the boundary density `ρ₀ Σ_T M0` and a
//! pressure that is the same on every triangle (`mirror`, paper eq. 53 with `p_b = pᵢ`) need.
//!
//! `Precision::Fast` evaluates the region this way (`crate::fast`); `Precision::Exact` sums
//! the triangles' own double-double results. A particle on (within 1e-140 h of) a boundary
//! edge's line across its support, or on a triangle's boundary, falls back to the sum of the
//! triangles' `Fast` results.
//!
//! # References
//! R. Winchenbach, A. Kolb, N. Thuerey, "Fully Analytic Higher-Order Boundary Integrals for
//! Two-Dimensional SPH", §IV (edge reduction), §VI (boundary density and pressure terms).

use crate::error::IntegralError;
use crate::frame::U_LIMIT;
use crate::geometry::Triangle;
use crate::integrate::value_and_gradient_with;
use crate::kernel::Kernel;
use crate::math::{Point, Real, Vector};
use crate::results::{Precision, ValueGradient};
use crate::scalar::{cross, V2};
use crate::{fast, reject};
use std::cell::RefCell;

pub use crate::geometry::closest_on_segment;
use std::collections::HashMap;
use std::fmt;

/// Per-thread buffers of [`region_fast`], reused from call to call (no allocation per
/// particle once they have grown).
struct Scratch {
    /// The net orientation of every edge (all zero between calls).
    net: Vec<i32>,
    /// The edges whose `net` this call touched, in the order first touched; an edge appears
    /// again each time its `net` came back to zero and was touched anew (a triangle named
    /// again after a neighbour that cancelled the edge, a third triangle on the edge), and
    /// only its first entry counts.
    touched: Vec<u32>,
    /// The boundary edges left after cancellation, in normalised coordinates.
    edges: Vec<[V2<Real>; 2]>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = const {
        RefCell::new(Scratch { net: Vec::new(), touched: Vec::new(), edges: Vec::new() })
    };
}

/// A triangle mesh with shared vertices: the boundary geometry of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    vertices: Vec<Point>,
    triangles: Vec<[u32; 3]>,
    /// Per triangle, per edge `i` (from vertex `i` to `i + 1`): its index in `edges`.
    tri_edges: Vec<[u32; 3]>,
    /// Undirected edges `[a, b]` with `a < b`.
    edges: Vec<[u32; 2]>,
}

/// Why a [`Mesh`] could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshError {
    /// A vertex coordinate is NaN or infinite.
    NonFiniteVertex {
        /// The vertex index.
        vertex: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    VertexOutOfRange {
        /// The triangle index.
        triangle: usize,
        /// The vertex index it names.
        vertex: u32,
        /// The number of vertices.
        vertices: usize,
    },
    /// A triangle names the same vertex twice.
    RepeatedVertex {
        /// The triangle index.
        triangle: usize,
    },
    /// More vertices or triangles than `u32` indices address.
    TooLarge,
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::NonFiniteVertex { vertex } => {
                write!(f, "vertex {vertex} has a coordinate that is not finite")
            }
            MeshError::VertexOutOfRange {
                triangle,
                vertex,
                vertices,
            } => write!(
                f,
                "triangle {triangle} names vertex {vertex}, but the mesh has {vertices} vertices"
            ),
            MeshError::RepeatedVertex { triangle } => {
                write!(f, "triangle {triangle} names the same vertex twice")
            }
            MeshError::TooLarge => write!(f, "more than u32::MAX vertices or triangles"),
        }
    }
}

impl std::error::Error for MeshError {}

impl Mesh {
    /// A mesh from its vertices and triangles (vertex indices, either orientation).
    ///
    /// # Example
    /// ```
    /// use integrals::{mesh::Mesh, kernels::Wendland4, Precision};
    /// use nalgebra::Point2;
    /// // A unit square of two triangles; the particle sits 0.1 above its top edge.
    /// let v = vec![
    ///     Point2::new(0.0, 0.0), Point2::new(1.0, 0.0),
    ///     Point2::new(1.0, 1.0), Point2::new(0.0, 1.0),
    /// ];
    /// let mesh = Mesh::new(v, vec![[0, 1, 2], [0, 2, 3]])?;
    /// let x = Point2::new(0.5, 1.1);
    /// let wall = integrals::mesh::region_value_and_gradient_with::<Wendland4>(
    ///     &mesh, &[0, 1], x, 0.3, Precision::Fast)?;
    /// let each: f64 = (0..2)
    ///     .map(|t| integrals::value::<Wendland4>(&mesh.triangle(t), x, 0.3).unwrap())
    ///     .sum();
    /// assert!((wall.value - each).abs() < 1e-13);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(vertices: Vec<Point>, triangles: Vec<[u32; 3]>) -> Result<Mesh, MeshError> {
        if vertices.len() > u32::MAX as usize || triangles.len() > u32::MAX as usize {
            return Err(MeshError::TooLarge);
        }
        if let Some(vertex) = vertices
            .iter()
            .position(|v| !(v.x.is_finite() && v.y.is_finite()))
        {
            return Err(MeshError::NonFiniteVertex { vertex });
        }
        let mut ids: HashMap<[u32; 2], u32> = HashMap::new();
        let mut edges = Vec::new();
        let mut tri_edges = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&vertex) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::VertexOutOfRange {
                    triangle: t,
                    vertex,
                    vertices: vertices.len(),
                });
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(MeshError::RepeatedVertex { triangle: t });
            }
            tri_edges.push([0, 1, 2].map(|i| {
                let (a, b) = (tri[i], tri[(i + 1) % 3]);
                let key = [a.min(b), a.max(b)];
                *ids.entry(key).or_insert_with(|| {
                    edges.push(key);
                    (edges.len() - 1) as u32
                })
            }));
        }
        Ok(Mesh {
            vertices,
            triangles,
            tri_edges,
            edges,
        })
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point] {
        &self.vertices
    }

    /// The triangles (vertex indices).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Triangle `t` (panics if `t` is out of range, like slice indexing).
    pub fn triangle(&self, t: usize) -> Triangle {
        let [a, b, c] = self.triangles[t].map(|i| self.vertices[i as usize]);
        Triangle::new(a, b, c)
    }

    /// The number of distinct edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }
}

/// [`region_value_and_gradient_with`] in the default [`Precision::Exact`].
pub fn region_value_and_gradient<K: Kernel>(
    mesh: &Mesh,
    which: &[u32],
    x: Point,
    h: Real,
) -> Result<ValueGradient, IntegralError> {
    region_value_and_gradient_with::<K>(mesh, which, x, h, Precision::Exact)
}

/// `Σ_T M0(T)` and `Σ_T G0(T)` over the triangles `which` of `mesh` (indices; a triangle
/// named twice counts twice): the wall's boundary density and the gradient of a field that
/// is the same on all of them. See the [module docs](self) for the formula. An index beyond
/// the mesh is [`IntegralError::TriangleIndex`].
pub fn region_value_and_gradient_with<K: Kernel>(
    mesh: &Mesh,
    which: &[u32],
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<ValueGradient, IntegralError> {
    if let Some(&index) = which.iter().find(|&&t| t as usize >= mesh.triangles.len()) {
        return Err(IntegralError::TriangleIndex {
            index,
            triangles: mesh.triangles.len(),
        });
    }
    for (c, what) in [(x.x, "x"), (x.y, "x")] {
        if !c.is_finite() {
            return Err(IntegralError::NonFiniteCoordinate { what, value: c });
        }
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(IntegralError::BadSupport { h });
    }
    if precision == Precision::Fast && crate::simd::lanes() {
        if let Some(r) = region_fast::<K>(mesh, which, x, h) {
            return Ok(r);
        }
    }
    let mut sum = ValueGradient {
        value: 0.0,
        gradient: Vector::zeros(),
    };
    for &t in which {
        let r = value_and_gradient_with::<K>(&mesh.triangle(t as usize), x, h, precision)?;
        sum.value += r.value;
        sum.gradient += r.gradient;
    }
    Ok(sum)
}

/// The region form in `f64`, or `None` for the triangle-by-triangle fallback.
fn region_fast<K: Kernel>(mesh: &Mesh, which: &[u32], x: Point, h: Real) -> Option<ValueGradient> {
    if h < 1e-150 {
        return None;
    }
    SCRATCH.with(|cell| {
        let scratch = &mut *cell.borrow_mut();
        if scratch.net.len() < mesh.edges.len() {
            scratch.net.resize(mesh.edges.len(), 0);
        }
        scratch.touched.clear();
        scratch.edges.clear();
        let r = region_in::<K>(mesh, which, x, h, scratch);
        // Leave `net` all zero for the next call, whatever happened (`region_in` may have
        // returned before taking every edge's net).
        for &e in &scratch.touched {
            scratch.net[e as usize] = 0;
        }
        r
    })
}

fn region_in<K: Kernel>(
    mesh: &Mesh,
    which: &[u32],
    x: Point,
    h: Real,
    scratch: &mut Scratch,
) -> Option<ValueGradient> {
    let Scratch {
        net,
        touched,
        edges,
    } = scratch;
    let inv = 1.0 / h;
    let norm = |i: u32| {
        let v = mesh.vertices[i as usize];
        [(v.x - x.x) * inv, (v.y - x.y) * inv]
    };
    let mut winding = 0i32;
    for &t in which {
        let tri = mesh.triangles[t as usize];
        let u = tri.map(norm);
        if u.iter().flatten().any(|c| c.is_nan() || c.abs() > U_LIMIT) {
            return None;
        }
        // Beyond the support square: the triangle adds nothing (its edges that it shares with
        // a nearer triangle do not reach the support either, and it cannot contain the
        // particle).
        let (ux, uy) = (u.map(|p| p[0]), u.map(|p| p[1]));
        if reject::box_beyond(&ux, &uy, reject::REJECT_MARGIN) {
            continue;
        }
        let w = |i: usize| [u[(i + 1) % 3][0] - u[i][0], u[(i + 1) % 3][1] - u[i][1]];
        let area2 = cross(w(0), w(1));
        if area2 == 0.0 {
            // Exactly collinear: every integral is zero; a rounded zero is left to the
            // triangle-by-triangle path.
            if mesh.triangle(t as usize).is_degenerate() {
                continue;
            }
            return None;
        }
        let sigma = if area2 > 0.0 { 1 } else { -1 };
        let sides = [0, 1, 2].map(|i| sigma as Real * cross(u[i], w(i)));
        if sides.iter().all(|&c| c > 0.0) {
            // Every triangle counts positively (its edges are taken counter-clockwise).
            winding += 1;
        } else if sides.iter().all(|&c| c >= 0.0) {
            // On the triangle's boundary.
            return None;
        }
        // Net orientation per edge: +1 along [a, b] (a < b), −1 against; shared edges cancel.
        for i in 0..3 {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            let e = mesh.tri_edges[t as usize][i];
            let slot = &mut net[e as usize];
            if *slot == 0 {
                touched.push(e);
            }
            *slot += sigma * if a < b { 1 } else { -1 };
        }
    }
    for &e in touched.iter() {
        // Taken once: a later entry of the same edge in `touched` (see `Scratch::touched`)
        // finds zero. The net is final here; emitting it again would count the edge twice.
        let c = std::mem::take(&mut net[e as usize]);
        if c == 0 {
            continue;
        }
        let [a, b] = mesh.edges[e as usize];
        let (from, to) = if c > 0 { (a, b) } else { (b, a) };
        let p = norm(from);
        // The edge vector from the input coordinates (not from two rounded end points).
        let (vf, vt) = (mesh.vertices[from as usize], mesh.vertices[to as usize]);
        let w = [(vt.x - vf.x) * inv, (vt.y - vf.y) * inv];
        for _ in 0..c.unsigned_abs() {
            edges.push([p, w]);
        }
    }
    // SAFETY: the CPU runs the lanes (the caller asked `simd::lanes`).
    #[allow(unsafe_code)]
    let (m0, g0) = unsafe { fast::region::<K>(edges, winding) }?;
    let r = ValueGradient {
        value: m0,
        gradient: Vector::new(g0[0], g0[1]) * inv,
    };
    (r.value.is_finite() && r.gradient.x.is_finite() && r.gradient.y.is_finite()).then_some(r)
}
