//! The particle's frame: the input validated and moved to `u = (x' − x)/h` with unit support
//! (docs/design.md §1, paper eq. 13) in double-double, and the range the runtime accepts. The
//! layer below the edge reduction, the direct forms and the fast path (ARCHITECTURE.md).

use crate::dd::DD;
use crate::error::IntegralError;
use crate::geometry::Triangle;
use crate::math::{Point, Real};
use crate::reject;

/// The triangle in the particle's frame with unit support, validated.
pub(crate) struct Normalized {
    /// `(vᵢ − x)/h`, rounded to `f64` (for classification).
    pub u: [Point; 3],
    /// `(vᵢ − x)/h` in double-double: the shift is exact, the division correctly rounded to
    /// about 106 bits, so a tiny triangle keeps its shape.
    pub u_dd: [[DD; 2]; 3],
    /// Edge vectors `(vᵢ₊₁ − vᵢ)/h` in double-double, from the input coordinates.
    pub w_dd: [[DD; 2]; 3],
}

/// Largest normalised coordinate `|(v − x)/h|` accepted (beyond it, squares overflow).
pub(crate) const U_LIMIT: f64 = 1e150;

/// `Ok(None)` for an exactly degenerate triangle (every integral is exactly zero).
pub(crate) fn normalize(
    tri: &Triangle,
    x: Point,
    h: Real,
) -> Result<Option<Normalized>, IntegralError> {
    const NAMES: [&str; 3] = ["tri[0]", "tri[1]", "tri[2]"];
    for (c, what) in [(x.x, "x"), (x.y, "x")] {
        if !c.is_finite() {
            return Err(IntegralError::NonFiniteCoordinate { what, value: c });
        }
    }
    for (v, what) in tri.vertices.iter().zip(NAMES) {
        for c in [v.x, v.y] {
            if !c.is_finite() {
                return Err(IntegralError::NonFiniteCoordinate { what, value: c });
            }
        }
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(IntegralError::BadSupport { h });
    }
    // Quick reject (a few ns): the triangle's bounding box, in plain f64 with a margin far
    // above the rounding of (v − x)/h, lies beyond the support square.
    let ux = tri.vertices.map(|v| (v.x - x.x) / h);
    let uy = tri.vertices.map(|v| (v.y - x.y) / h);
    if reject::box_beyond(&ux, &uy, reject::REJECT_MARGIN) {
        return Ok(None);
    }
    if tri.is_degenerate() {
        return Ok(None);
    }
    // (v − x)/h is invariant under a common power-of-two scale of v, x and h: choose it so
    // that h is near 1 (or the coordinates as large as they can safely be), keeping the
    // double-double shift and division away from subnormal numbers.
    let m = tri
        .vertices
        .iter()
        .flat_map(|v| [v.x.abs(), v.y.abs()])
        .chain([x.x.abs(), x.y.abs()])
        .fold(0.0, f64::max);
    let k_h = -(h.log2().round() as i32);
    let k = if m > 0.0 {
        k_h.min(1000 - m.log2().ceil() as i32)
    } else {
        k_h
    };
    let scale = |c: f64| c * 2f64.powi(k / 2) * 2f64.powi(k - k / 2);
    let (x, h) = (Point::new(scale(x.x), scale(x.y)), scale(h));
    let tri = &Triangle {
        vertices: tri.vertices.map(|v| Point::new(scale(v.x), scale(v.y))),
    };
    let mut u = [Point::origin(); 3];
    let mut u_dd = [[DD::ZERO; 2]; 3];
    for ((ui, ud), v) in u.iter_mut().zip(u_dd.iter_mut()).zip(&tri.vertices) {
        // Shift first (exactly, as a double-double), then scale once.
        *ud = [DD::diff(v.x, x.x).div_f64(h), DD::diff(v.y, x.y).div_f64(h)];
        *ui = Point::new(ud[0].to_f64(), ud[1].to_f64());
        if !(ui.x.is_finite() && ui.y.is_finite() && ud[0].lo.is_finite() && ud[1].lo.is_finite()) {
            return Err(IntegralError::Overflow);
        }
        // Squared distances (classification, edge frames) must not overflow: a triangle
        // reaching beyond 1e150 support radii is out of range (rather than a wrong answer).
        if ui.x.abs() > U_LIMIT || ui.y.abs() > U_LIMIT {
            return Err(IntegralError::Overflow);
        }
    }
    let v = &tri.vertices;
    let w_dd = [0, 1, 2].map(|i| {
        let (a, b) = (v[i], v[(i + 1) % 3]);
        [DD::diff(b.x, a.x).div_f64(h), DD::diff(b.y, a.y).div_f64(h)]
    });
    Ok(Some(Normalized { u, u_dd, w_dd }))
}
