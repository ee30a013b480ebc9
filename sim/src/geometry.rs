//! Plane geometry used by scenes and the solver: polygon checks, point location, closest points,
//! and the triangulation of boundary polygons (constrained Delaunay, by `spade`).

use nalgebra::{Point2, Vector2};

/// A point in the plane.
pub type P2 = Point2<f64>;
/// A vector in the plane.
pub type V2 = Vector2<f64>;

/// Twice the signed area of the triangle `(a, b, c)` (positive counter-clockwise).
pub fn orient(a: P2, b: P2, c: P2) -> f64 {
    (b - a).perp(&(c - a))
}

/// Twice the signed area of a closed ring (positive counter-clockwise).
pub fn ring_area2(ring: &[P2]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| ring[i].coords.perp(&ring[(i + 1) % n].coords))
        .sum()
}

/// Even-odd point-in-polygon test for a closed ring (last vertex not repeated).
pub fn point_in_ring(p: P2, ring: &[P2]) -> bool {
    let n = ring.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (ring[i], ring[j]);
        if (a.y > p.y) != (b.y > p.y) {
            let t = (p.y - a.y) / (b.y - a.y);
            if p.x < a.x + t * (b.x - a.x) {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Closest point to `p` on the segment `[a, b]` (`a` when `a = b`): the `integrals` library's
/// one point–segment projection (`integrals::mesh::closest_on_segment`, which its own
/// distances use), for the penetration fix-up and the scene checks.
pub use integrals::mesh::closest_on_segment;

/// Distance from `p` to the segment `[a, b]`.
pub fn segment_distance(p: P2, a: P2, b: P2) -> f64 {
    (p - closest_on_segment(p, a, b)).norm()
}

/// Whether `p` lies in the closed triangle `(a, b, c)` (either orientation; edges included).
pub fn point_in_triangle(p: P2, t: &[P2; 3]) -> bool {
    let d0 = orient(t[0], t[1], p);
    let d1 = orient(t[1], t[2], p);
    let d2 = orient(t[2], t[0], p);
    let has_neg = d0 < 0.0 || d1 < 0.0 || d2 < 0.0;
    let has_pos = d0 > 0.0 || d1 > 0.0 || d2 > 0.0;
    !(has_neg && has_pos)
}

/// Closest point to `p` on the closed triangle `t` (`p` itself when it is inside).
pub fn closest_on_triangle(p: P2, t: &[P2; 3]) -> P2 {
    if point_in_triangle(p, t) {
        return p;
    }
    let mut best = t[0];
    let mut best_d = f64::INFINITY;
    for i in 0..3 {
        let q = closest_on_segment(p, t[i], t[(i + 1) % 3]);
        let d = (q - p).norm_squared();
        if d < best_d {
            best_d = d;
            best = q;
        }
    }
    best
}

/// Distance from `p` to the closed triangle `t` (zero inside).
pub fn triangle_distance(p: P2, t: &[P2; 3]) -> f64 {
    (closest_on_triangle(p, t) - p).norm()
}

/// Whether the closed segments `[a, b]` and `[c, d]` share at least one point.
pub fn segments_intersect(a: P2, b: P2, c: P2, d: P2) -> bool {
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: P2, q: P2, r: P2| {
        // r collinear with [p, q] and within its bounding box.
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// Whether the closed segments `[a, b]` and `[c, d]` cross at a point interior to both.
pub fn segments_cross_properly(a: P2, b: P2, c: P2, d: P2) -> bool {
    let d1 = orient(c, d, a);
    let d2 = orient(c, d, b);
    let d3 = orient(a, b, c);
    let d4 = orient(a, b, d);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Why a ring is not a simple polygon.
#[derive(Debug, Clone, PartialEq)]
pub enum RingProblem {
    /// Fewer than three distinct vertices.
    TooFewVertices(usize),
    /// A coordinate is NaN or infinite.
    NotFinite(usize),
    /// Two consecutive vertices coincide.
    RepeatedVertex(usize),
    /// Two edges intersect (edges `i` and `j`, from vertex `i` to `i + 1`).
    SelfIntersection(usize, usize, P2),
    /// The enclosed area is zero.
    ZeroArea,
}

impl std::fmt::Display for RingProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RingProblem::TooFewVertices(n) => {
                write!(f, "a polygon needs at least 3 distinct vertices, got {n}")
            }
            RingProblem::NotFinite(i) => write!(f, "vertex {i} is not a finite point"),
            RingProblem::RepeatedVertex(i) => write!(
                f,
                "vertices {i} and {} coincide (zero-length edge)",
                i + 1
            ),
            RingProblem::SelfIntersection(i, j, p) => write!(
                f,
                "the polygon intersects itself: edge {i} (vertex {i} to {}) meets edge {j} (vertex {j} to {}) near ({:.6}, {:.6})",
                i + 1,
                j + 1,
                p.x,
                p.y
            ),
            RingProblem::ZeroArea => write!(f, "the polygon encloses no area"),
        }
    }
}

/// Checks that a closed ring (last vertex not repeated) is a simple polygon.
pub fn check_simple_ring(ring: &[P2]) -> Result<(), RingProblem> {
    let n = ring.len();
    if let Some(i) = ring
        .iter()
        .position(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        return Err(RingProblem::NotFinite(i));
    }
    if n < 3 {
        return Err(RingProblem::TooFewVertices(n));
    }
    for i in 0..n {
        if ring[i] == ring[(i + 1) % n] {
            return Err(RingProblem::RepeatedVertex(i));
        }
    }
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        for j in (i + 1)..n {
            let (c, d) = (ring[j], ring[(j + 1) % n]);
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                // Adjacent edges share one vertex; they must not fold back over each other.
                let (shared, p, q) = if j == i + 1 { (b, a, d) } else { (a, b, c) };
                if orient(p, shared, q) == 0.0 && (p - shared).dot(&(q - shared)) > 0.0 {
                    return Err(RingProblem::SelfIntersection(i, j, shared));
                }
                continue;
            }
            if segments_intersect(a, b, c, d) {
                let p = crossing_point(a, b, c, d);
                return Err(RingProblem::SelfIntersection(i, j, p));
            }
        }
    }
    if ring_area2(ring).abs() <= f64::EPSILON * bbox_extent2(ring) {
        return Err(RingProblem::ZeroArea);
    }
    Ok(())
}

fn bbox_extent2(ring: &[P2]) -> f64 {
    let (lo, hi) = bbox(ring);
    let e = hi - lo;
    e.x.max(e.y).powi(2)
}

/// Axis-aligned bounding box of a set of points.
pub fn bbox(points: &[P2]) -> (P2, P2) {
    let mut lo = P2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = P2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in points {
        lo.x = lo.x.min(p.x);
        lo.y = lo.y.min(p.y);
        hi.x = hi.x.max(p.x);
        hi.y = hi.y.max(p.y);
    }
    (lo, hi)
}

/// An (approximate) intersection point of two segments that are known to meet.
fn crossing_point(a: P2, b: P2, c: P2, d: P2) -> P2 {
    let r = b - a;
    let s = d - c;
    let den = r.perp(&s);
    if den == 0.0 {
        // Collinear overlap: report the first endpoint that lies on the other segment.
        for p in [c, d] {
            if segment_distance(p, a, b) == 0.0 {
                return p;
            }
        }
        return a;
    }
    let t = ((c - a).perp(&s) / den).clamp(0.0, 1.0);
    a + r * t
}

/// Triangulates a simple polygon (closed ring, last vertex not repeated) by a constrained
/// Delaunay triangulation; with `max_edge`, refines it (Ruppert/Chew, 25° minimum angle) until
/// no triangle is larger than an equilateral triangle of that edge length.
///
/// Returns triangles as vertex triples, counter-clockwise.
pub fn triangulate_ring(ring: &[P2], max_edge: Option<f64>) -> Result<Vec<[P2; 3]>, String> {
    use spade::{
        AngleLimit, ConstrainedDelaunayTriangulation, Point2 as SP, RefinementParameters,
        Triangulation,
    };
    let mut cdt = ConstrainedDelaunayTriangulation::<SP<f64>>::new();
    let mut handles = Vec::with_capacity(ring.len());
    for p in ring {
        let h = cdt
            .insert(SP::new(p.x, p.y))
            .map_err(|e| format!("cannot triangulate vertex ({}, {}): {e:?}", p.x, p.y))?;
        handles.push(h);
    }
    let n = handles.len();
    for i in 0..n {
        let (a, b) = (handles[i], handles[(i + 1) % n]);
        if a != b && !cdt.can_add_constraint(a, b) {
            return Err("polygon edges intersect (cannot add constraint edge)".into());
        }
        cdt.add_constraint(a, b);
    }
    if let Some(edge) = max_edge {
        let area = edge * edge * 3f64.sqrt() / 4.0;
        let (lo, hi) = bbox(ring);
        let budget = (((hi.x - lo.x) * (hi.y - lo.y)) / area * 4.0).clamp(1000.0, 5.0e6) as usize;
        let result = cdt.refine(
            RefinementParameters::<f64>::new()
                .exclude_outer_faces(true)
                .with_max_allowed_area(area)
                .with_angle_limit(AngleLimit::from_deg(25.0))
                .with_max_additional_vertices(budget),
        );
        if !result.refinement_complete {
            return Err(format!(
                "refinement to max_edge = {edge} needs more than {budget} extra vertices; use a larger max_edge"
            ));
        }
    }
    let mut out = Vec::new();
    for face in cdt.inner_faces() {
        let v = face.vertices().map(|v| {
            let p = v.position();
            P2::new(p.x, p.y)
        });
        let c = P2::from((v[0].coords + v[1].coords + v[2].coords) / 3.0);
        if !point_in_ring(c, ring) {
            continue;
        }
        let tri = if orient(v[0], v[1], v[2]) < 0.0 {
            [v[0], v[2], v[1]]
        } else {
            v
        };
        if orient(tri[0], tri[1], tri[2]) > 0.0 {
            out.push(tri);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> P2 {
        P2::new(x, y)
    }

    #[test]
    fn square_triangulates_to_its_area() {
        let ring = [p(0.0, 0.0), p(2.0, 0.0), p(2.0, 1.0), p(0.0, 1.0)];
        for max_edge in [None, Some(0.25)] {
            let tris = triangulate_ring(&ring, max_edge).unwrap();
            let area: f64 = tris.iter().map(|t| orient(t[0], t[1], t[2]) / 2.0).sum();
            assert!((area - 2.0).abs() < 1e-12, "{area}");
            if max_edge.is_some() {
                assert!(tris.len() > 30);
            }
        }
    }

    #[test]
    fn u_shape_keeps_the_notch_empty() {
        let ring = [
            p(0.0, 0.0),
            p(3.0, 0.0),
            p(3.0, 2.0),
            p(2.0, 2.0),
            p(2.0, 1.0),
            p(1.0, 1.0),
            p(1.0, 2.0),
            p(0.0, 2.0),
        ];
        let tris = triangulate_ring(&ring, None).unwrap();
        let area: f64 = tris.iter().map(|t| orient(t[0], t[1], t[2]) / 2.0).sum();
        assert!((area - 5.0).abs() < 1e-12);
        assert!(!tris.iter().any(|t| point_in_triangle(p(1.5, 1.5), t)));
    }

    #[test]
    fn bow_tie_is_self_intersecting() {
        let ring = [p(0.0, 0.0), p(1.0, 1.0), p(1.0, 0.0), p(0.0, 1.0)];
        assert!(matches!(
            check_simple_ring(&ring),
            Err(RingProblem::SelfIntersection(..))
        ));
        let ok = [p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)];
        assert_eq!(check_simple_ring(&ok), Ok(()));
    }

    #[test]
    fn closest_points() {
        let t = [p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0)];
        assert_eq!(closest_on_triangle(p(0.5, -1.0), &t), p(0.5, 0.0));
        assert_eq!(closest_on_triangle(p(0.2, 0.2), &t), p(0.2, 0.2));
        assert!((triangle_distance(p(1.0, 1.0), &t) - 0.5f64.sqrt()).abs() < 1e-15);
    }
}
