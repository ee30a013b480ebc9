//! Just enough double-double arithmetic (error-free transformations) to get the geometry of a
//! triangle from the exact input coordinates: offsets of edge lines from the particle and the
//! signed area, without the cancellation of forming them from rounded `(v − x)/h`.

use crate::math::{Point, Real};

/// A number `hi + lo` with `|lo| ≤ ulp(hi)/2` (roughly).
pub(super) type Dd = (Real, Real);

/// `a + b = s + e` exactly (Knuth).
fn two_sum(a: Real, b: Real) -> Dd {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `(v − o)/h` per coordinate, to about `1e-32` relative: the difference of two doubles is
/// exact as a double-double, and the division is corrected with one fused multiply-add.
pub(super) fn rel(v: Point, o: Point, h: Real) -> [Dd; 2] {
    let one = |a: Real, b: Real| {
        let (s, e) = two_sum(a, -b);
        let q1 = s / h;
        let rem = (-q1).mul_add(h, s) + e;
        (q1, rem / h)
    };
    [one(v.x, o.x), one(v.y, o.y)]
}

fn mul(a: Dd, b: Dd) -> Dd {
    let p = a.0 * b.0;
    let e = a.0.mul_add(b.0, -p);
    (p, e + (a.0 * b.1 + a.1 * b.0))
}

/// `a × b` from double-double coordinates, rounded once at the end.
pub(super) fn cross(a: [Dd; 2], b: [Dd; 2]) -> Real {
    let (p, pe) = mul(a[0], b[1]);
    let (q, qe) = mul(a[1], b[0]);
    let (s, se) = two_sum(p, -q);
    s + (se + (pe - qe))
}

/// The double nearest to `hi + lo`.
pub(super) fn round(a: Dd) -> Real {
    a.0 + a.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_of_far_points_keeps_the_small_offset() {
        // The line through (1e8, 1) and (−1e8, 1 + 2⁻²⁰) passes at distance ≈ 1 + 2⁻²¹ from
        // the origin; the naive cross product loses it entirely to rounding.
        let a = rel(Point::new(1e8, 1.0), Point::origin(), 1.0);
        let b = rel(Point::new(-1e8, 1.0 + 2f64.powi(-20)), Point::origin(), 1.0);
        let c = cross(a, b) / 2e8;
        assert!((c - (1.0 + 2f64.powi(-21))).abs() < 1e-15, "{c}");
    }

    #[test]
    fn rel_is_exact_for_representable_results() {
        let r = rel(Point::new(0.75, -3.0), Point::new(0.25, 1.0), 0.5);
        assert_eq!([round(r[0]), round(r[1])], [1.0, -8.0]);
        // 0.1 − 0.3 is not a double; hi + lo carries it to ~1e-32.
        let r = rel(Point::new(0.1, 0.0), Point::new(0.3, 0.0), 1.0);
        assert!((r[0].0 - (-0.2)).abs() <= 1e-16);
    }
}
