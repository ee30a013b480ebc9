//! Geometry in the particle's frame (particle at the origin, unit support): triangles, the
//! classification of a triangle against the support disc, and segment distances.

mod triangle;

pub use triangle::Triangle;

use crate::math::{Point, Real};

/// How a (normalised) triangle sits against the unit support disc `|u| < 1`.
///
/// The runtime only needs to tell apart the cases with a shortcut; everything else goes through
/// the edge reduction, which has no vertex-count cases (docs/design.md §2). The finer per-edge
/// situations are [`EdgeSituation`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Situation {
    /// Zero area (collinear or repeated vertices): every integral is exactly zero.
    /// ```text
    ///   o----o-----o        (support disc anywhere)
    /// ```
    Degenerate,
    /// The triangle does not reach into the support: every integral is exactly zero.
    /// ```text
    ///    .---.        /\
    ///   (  x  )      /  \
    ///    '---'      /____\
    /// ```
    Outside,
    /// The triangle contains the whole support disc: closed-form constants
    /// (`M0 = 1`, `M1 = 0`, `G0 = 0`, `G1 = π Φ_G1(1) I`).
    /// ```text
    ///        /\
    ///       /  \
    ///      / () \
    ///     /______\
    /// ```
    ContainsSupport,
    /// Any other case: some edge reaches into the support, with the particle inside, outside or
    /// on the boundary of the triangle. Evaluated edge by edge.
    /// ```text
    ///    .---.
    ///   (  x /\
    ///    '--/--\
    ///      /____\
    /// ```
    Crossing,
}

/// How one edge (a segment at signed distance `d` from the particle) meets the support circle
/// and the breakpoint circles of a piecewise kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeSituation {
    /// The segment has zero length: it contributes nothing.
    Empty,
    /// The whole segment lies outside the support (`ρ ≥ 1` along it): only the constant
    /// `Φ(1)` part contributes, an angle-type term.
    /// ```text
    ///    .---.   /
    ///   (  x  ) /
    ///    '---' /
    /// ```
    OutsideSupport,
    /// The segment reaches into the support: it is cut at every circle crossing
    /// (0, 1 or 2 per circle) and each piece is integrated with its zone's closed form.
    /// ```text
    ///    .-|-.
    ///   (  |x )
    ///    '-|-'
    /// ```
    Crossing,
}

/// Squared distance from the origin to the segment `[a, b]`.
pub fn segment_distance2(a: Point, b: Point) -> Real {
    dist2_to_segment([a.x, a.y], [b.x - a.x, b.y - a.y])
}

/// The `t ∈ [0, 1]` minimising `|p + t w|`: where the segment from `p` to `p + w` comes
/// closest to the origin (`0` for `w = 0`). The one point–segment projection of the
/// workspace: the runtime's distances ([`dist2_to_segment`]) and the closest points it
/// offers the simulator ([`closest_on_segment`]); the reference quadrature keeps its own,
/// `quadrature::direct`, by design.
#[inline(always)]
fn segment_parameter(p: [Real; 2], w: [Real; 2]) -> Real {
    let l2 = w[0] * w[0] + w[1] * w[1];
    if l2 > 0.0 {
        (-(p[0] * w[0] + p[1] * w[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// `|p + t w|²` minimised over `t ∈ [0, 1]`: the squared distance from the origin (the
/// particle) to the segment from `p` to `p + w` (`|p|²` for `w = 0`).
#[inline(always)]
pub(crate) fn dist2_to_segment(p: [Real; 2], w: [Real; 2]) -> Real {
    let t = segment_parameter(p, w);
    let (qx, qy) = (p[0] + t * w[0], p[1] + t * w[1]);
    qx * qx + qy * qy
}

/// The point of the closed segment `[a, b]` closest to `x` (`a` when `a = b`).
///
/// # Example
/// ```
/// use integrals::mesh::closest_on_segment;
/// use nalgebra::Point2;
/// let q = closest_on_segment(Point2::new(0.5, 2.0), Point2::new(0.0, 0.0), Point2::new(1.0, 0.0));
/// assert_eq!(q, Point2::new(0.5, 0.0));
/// ```
#[inline]
pub fn closest_on_segment(x: Point, a: Point, b: Point) -> Point {
    let w = [b.x - a.x, b.y - a.y];
    let t = segment_parameter([a.x - x.x, a.y - x.y], w);
    Point::new(a.x + w[0] * t, a.y + w[1] * t)
}

/// Classifies a normalised triangle against the unit support disc.
pub fn classify(u: &[Point; 3]) -> Situation {
    let area2 = (u[1] - u[0]).perp(&(u[2] - u[0]));
    if area2 == 0.0 {
        return Situation::Degenerate;
    }
    let near = (0..3).any(|i| segment_distance2(u[i], u[(i + 1) % 3]) < 1.0);
    if near {
        return Situation::Crossing;
    }
    // No edge reaches into the support: the disc is either wholly inside or wholly outside.
    let s = area2.signum();
    let inside = (0..3).all(|i| s * u[i].coords.perp(&u[(i + 1) % 3].coords) > 0.0);
    if inside {
        Situation::ContainsSupport
    } else {
        Situation::Outside
    }
}
