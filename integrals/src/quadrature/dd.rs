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

/// `a·b = p + e` exactly.
fn two_prod(a: Real, b: Real) -> Dd {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// Adds `t` to the nonoverlapping expansion `e` exactly (Shewchuk's Grow-Expansion).
fn grow(e: &mut Vec<Real>, t: Real) {
    let mut q = t;
    for x in e.iter_mut() {
        let (s, err) = two_sum(q, *x);
        *x = err;
        q = s;
    }
    e.push(q);
}

/// `(b − a) × (c − a)` of double coordinates, computed exactly and rounded once: zero exactly
/// when the three points are collinear (an exact orientation test).
pub(super) fn orient(a: Point, b: Point, c: Point) -> Real {
    let (bx, by) = (two_sum(b.x, -a.x), two_sum(b.y, -a.y));
    let (cx, cy) = (two_sum(c.x, -a.x), two_sum(c.y, -a.y));
    let mut e = Vec::with_capacity(24);
    for (x, y, sign) in [(bx, cy, 1.0), (by, cx, -1.0)] {
        for xi in [x.0, x.1] {
            for yi in [y.0, y.1] {
                let (p, err) = two_prod(xi, yi);
                grow(&mut e, sign * p);
                grow(&mut e, sign * err);
            }
        }
    }
    // Nonoverlapping and increasing in magnitude: summing from the small end is faithful.
    e.iter().fold(0.0, |s, &x| s + x)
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
    fn orientation_is_exact() {
        // Collinear dyadic points whose rounded cross product is not zero in general.
        let a = Point::new(0.6387939453125, 1.0572509765625);
        let b = Point::new(0.6116943359375, 1.10693359375);
        let c = Point::new(0.6849365234375, 0.97265625);
        assert_eq!(orient(a, b, c), 0.0);
        // A sliver of area 2⁻¹⁰⁰ next to coordinates of size 1.
        let d = Point::new(1.0, 1.0 + 2f64.powi(-52));
        let o = orient(Point::new(0.0, 0.0), Point::new(1.0, 1.0), d);
        assert_eq!(o, 2f64.powi(-52));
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
