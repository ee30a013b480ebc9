//! The rejections every entry point makes first: a triangle that does not reach into the
//! particle's support gives exact zeros, and deciding that must cost a few nanoseconds.
//!
//! Two tests, cheapest first:
//! - the triangle's bounding box lies beyond the square `[x − h, x + h]²` ([`box_beyond`]:
//!   six comparisons);
//! - the triangle lies outside the support disc, at a distance of at least `h` from the
//!   particle: most of what a neighbour grid hands a particle that the square does not
//!   reject (the `outside` category of the fixtures).
//!
//! [`outside_support`] makes both for one pair, [`outside_support4`] for four pairs at once,
//! in lanes, for the batch entry points.
//!
//! # The outside test
//! In the particle's frame (`aᵢ = vᵢ − x`), the closed triangle misses the open disc of radius
//! `h` when, with `T = h²(1 + τ)` a threshold just above `h²`,
//! - every vertex is outside, `|aᵢ|² ≥ T`;
//! - no edge's interior comes closer: for the edge `aᵢ → aⱼ` (`w = aⱼ − aᵢ`) either the foot
//!   of the perpendicular from the particle is not inside the edge (`aᵢ·w ≥ 0` or
//!   `aⱼ·w ≤ 0`, where the vertices decide) or the line is at least `h` away:
//!   `(aᵢ × w)² ≥ T |w|²` (Lagrange's identity `|aᵢ|²|w|² − (aᵢ·w)² = (aᵢ × w)²`: no
//!   division, and no cancellation of squares);
//! - the particle is not inside the triangle (the three `aᵢ × w` do not share one strict
//!   sign; a particle inside with every edge beyond the support is the whole disc, not zero).
//!
//! # Rounding (`ε = 2⁻⁵³`)
//! Each computed `aᵢ` is within `ε|aᵢ|` of the exact one, and `w` within `ε|w|` of the
//! difference of the computed vertices, so the computed quantities are the exact ones of a
//! segment moved by at most `4ε R` (`R = maxᵢ |aᵢ|`), which moves its distance from the
//! particle by as much; `aᵢ × w` (not `aᵢ × aⱼ`, whose rounding is `ε|aᵢ||aⱼ|`: amplified by
//! `1/|w|` for a short edge) and `|w|²` add `√2 ε|aᵢ| + 2ε·dist`. Near the circle that is at
//! most `(16 R/h + 8) ε h²` on the squared distance, with the roundings of the comparison and
//! of `T`, so `τ = 64ε (1 + 2 s/h)` (`s = maxᵢ ‖aᵢ‖_∞`, the box's largest coordinate, and
//! `R ≤ √2 s`) decides with a factor of three to spare: a triangle rejected here is at least
//! `h` from the particle, where every integral is exactly zero, and one farther than
//! `h √(1 + 2τ)` is rejected. The test is made where `s ≤` [`OUTSIDE_RANGE`]` · h` and `h` is
//! within `H_RANGE` (`[1e-60, 1e60]`: no square or product of squares overflows or loses
//! digits to underflow); beyond, the square's test and the full paths decide, which give
//! exact zeros there too.

use crate::geometry::Triangle;
use crate::lane::Lane;
use crate::math::{Point, Real, F4};

/// The margin of the support-square rejects, far above the rounding of `(v − x)/h`.
pub(crate) const REJECT_MARGIN: Real = 1.0 + 1e-9;

/// Largest coordinate `|(v − x)/h|` at which [`outside_support`] decides (module docs).
pub(crate) const OUTSIDE_RANGE: Real = 65536.0;

/// The support radii at which [`outside_support`] decides: the squares and the products of
/// squares in the test neither overflow nor lose digits to underflow (module docs).
const H_RANGE: (Real, Real) = (1e-60, 1e60);

/// `min` and `max` as one comparison each (`f64::min` and `max` also handle NaN, which costs
/// instructions; callers decide NaN input first): [`Lane::fast_min`] on one `f64`.
#[inline(always)]
pub(crate) fn lo(a: Real, b: Real) -> Real {
    a.fast_min(b)
}

/// See [`lo`].
#[inline(always)]
pub(crate) fn hi(a: Real, b: Real) -> Real {
    a.fast_max(b)
}

/// The box of the points `(dx[i], dy[i])`: `[x_min, x_max, y_min, y_max]`, lane by lane.
#[inline(always)]
fn bbox<L: Lane>(dx: &[L; 3], dy: &[L; 3]) -> [L; 4] {
    [
        dx[0].fast_min(dx[1]).fast_min(dx[2]),
        dx[0].fast_max(dx[1]).fast_max(dx[2]),
        dy[0].fast_min(dy[1]).fast_min(dy[2]),
        dy[0].fast_max(dy[1]).fast_max(dy[2]),
    ]
}

/// Whether the box of the points `(dx[i], dy[i])` lies beyond the square `[−m, m]²` (a side
/// of it beyond one of the square's), for one pair or four. Branch-free (which way a random
/// triangle falls is not predictable), with `min`/`max` as plain comparisons: one instruction
/// each, and they may drop a NaN, so callers decide NaN input first.
#[inline(always)]
pub(crate) fn box_beyond<L: Lane>(dx: &[L; 3], dy: &[L; 3], m: L) -> L::Mask {
    let [x0, x1, y0, y1] = bbox(dx, dy);
    x0.simd_gt(m) | x1.simd_lt(-m) | y0.simd_gt(m) | y1.simd_lt(-m)
}

/// `v − x` for the three vertices, by coordinate.
#[inline(always)]
pub(crate) fn differences(tri: &Triangle, x: Point) -> ([Real; 3], [Real; 3]) {
    let v = &tri.vertices;
    (
        [v[0].x - x.x, v[1].x - x.x, v[2].x - x.x],
        [v[0].y - x.y, v[1].y - x.y, v[2].y - x.y],
    )
}

/// Whether the input is valid for a reject: every difference finite (a NaN or infinite
/// vertex or particle, or an overflowing difference or sum, makes the sum non-finite) and
/// `0 < h < ∞`. Invalid input is never rejected, so that the entry points report it.
#[inline(always)]
pub(crate) fn valid<L: Lane>(dx: &[L; 3], dy: &[L; 3], h: L) -> L::Mask {
    let sum = ((dx[0] + dx[1]) + (dx[2] + dy[0])) + (dy[1] + dy[2]);
    sum.finite() & h.simd_gt(L::splat(0.0)) & h.simd_lt(L::splat(Real::INFINITY))
}

/// `64ε` (`ε = 2⁻⁵³`): the slope of the threshold `τ` (module docs, "Rounding").
const TAU: Real = 64.0 * Real::EPSILON / 2.0;

/// Whether the triangle lies outside the particle's support disc, at least `h` away (every
/// integral exactly zero), for valid input: the square's test, then the exact test of the
/// module docs ([`outside_support4`]'s, so that both decide alike). Invalid input (NaN, infinities, `h ≤ 0`) is never rejected,
/// so that the entry points report it.
#[inline(always)]
pub(crate) fn outside_support(tri: &Triangle, x: Point, h: Real) -> bool {
    let (dx, dy) = differences(tri, x);
    if !valid(&dx, &dy, h) {
        return false;
    }
    if box_beyond(&dx, &dy, h * REJECT_MARGIN) {
        return true;
    }
    // The exact test in lanes, one pair in all four: the very arithmetic of the batch
    // entry points, at the cost of scalar code. (Without the lanes, nothing more is
    // rejected: the general path finds the zeros.)
    // SAFETY: the CPU runs the lanes (`simd::lanes`).
    #[allow(unsafe_code)]
    let outside = crate::simd::lanes() && unsafe { exact_outside(dx, dy, h) };
    outside
}

/// [`outside_support`]'s exact test, one pair in all four lanes.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn exact_outside(dx: [Real; 3], dy: [Real; 3], h: Real) -> bool {
    let f = Frames4 {
        dx: dx.map(F4::splat),
        dy: dy.map(F4::splat),
        h: F4::splat(h),
    };
    outside_support4(&f) & 1 != 0
}

/// Four pairs' vertices minus particle, by coordinate, and `h`.
pub(crate) struct Frames4 {
    /// `vᵢ.x − x.x` per vertex.
    pub dx: [F4; 3],
    /// `vᵢ.y − x.y` per vertex.
    pub dy: [F4; 3],
    /// The support radii.
    pub h: F4,
}

/// [`outside_support`] for four pairs, lane by lane, as a bit mask (bit `l` for lane `l`):
/// the square's test, then (unless every lane is beyond its square) the exact test of the
/// module docs, branch-free.
#[inline(always)]
pub(crate) fn outside_support4(f: &Frames4) -> u32 {
    let (dx, dy, h) = (&f.dx, &f.dy, f.h);
    let zero = F4::splat(0.0);
    let valid = valid(dx, dy, h);
    let beyond = box_beyond(dx, dy, h * F4::splat(REJECT_MARGIN)) & valid;
    let beyond_bits = beyond.to_bitmask();
    if beyond_bits == 0b1111 {
        return beyond_bits;
    }
    // The box's corners (as `box_beyond` has them: the compiler shares them) give
    // the largest coordinate.
    let [x0, x1, y0, y1] = bbox(dx, dy);
    let size = x1.fast_max(-x0).fast_max(y1.fast_max(-y0));
    let t = h * (h + F4::splat(TAU) * (h + F4::splat(2.0) * size));
    let mut ok = valid
        & h.simd_ge(F4::splat(H_RANGE.0))
        & h.simd_le(F4::splat(H_RANGE.1))
        & size.simd_le(F4::splat(OUTSIDE_RANGE) * h);
    let mut c = [zero; 3];
    for i in 0..3 {
        let j = if i == 2 { 0 } else { i + 1 };
        let (ax, ay) = (dx[i], dy[i]);
        let (wx, wy) = (dx[j] - ax, dy[j] - ay);
        let (aw, l2) = (ax * wx + ay * wy, wx * wx + wy * wy);
        c[i] = ax * wy - ay * wx;
        let near = aw.simd_lt(zero) & (aw + l2).simd_gt(zero) & (c[i] * c[i]).simd_lt(t * l2);
        ok &= (ax * ax + ay * ay).simd_ge(t) & !near;
    }
    let inside = c[0].fast_min(c[1]).fast_min(c[2]).simd_gt(zero)
        | c[0].fast_max(c[1]).fast_max(c[2]).simd_lt(zero);
    let outside = ok & !inside;
    beyond_bits | outside.to_bitmask()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance from the origin to the closed triangle, computed independently of the test:
    /// the clamped projection on each edge, and zero inside.
    fn distance(p: [[f64; 2]; 3]) -> f64 {
        let seg = |a: [f64; 2], b: [f64; 2]| {
            let w = [b[0] - a[0], b[1] - a[1]];
            let l2 = w[0] * w[0] + w[1] * w[1];
            let t = if l2 > 0.0 {
                (-(a[0] * w[0] + a[1] * w[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            ((a[0] + t * w[0]).powi(2) + (a[1] + t * w[1]).powi(2)).sqrt()
        };
        let c = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
        let cs = [c(p[0], p[1]), c(p[1], p[2]), c(p[2], p[0])];
        if cs.iter().all(|&v| v > 0.0) || cs.iter().all(|&v| v < 0.0) {
            return 0.0;
        }
        seg(p[0], p[1]).min(seg(p[1], p[2])).min(seg(p[2], p[0]))
    }

    fn tri(p: [[f64; 2]; 3], x: [f64; 2], h: f64) -> (Triangle, Point) {
        (
            Triangle::from(p.map(|v| [x[0] + h * v[0], x[1] + h * v[1]])),
            Point::new(x[0], x[1]),
        )
    }

    /// A deterministic stream of uniform numbers in `[0, 1)` (SplitMix64).
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Random triangles of three sizes about centres in `[−2, 2]²`, around particles
    /// anywhere (four support radii): a rejected
    /// one is at least `h` away (by an independent distance), and one at least `1.001 h` away
    /// is rejected; the lanes decide as the scalar test.
    #[test]
    fn rejects_exactly_the_triangles_outside_the_support() {
        let mut s = 7u64;
        let (mut rejected, mut kept) = (0, 0);
        for n in 0..40_000 {
            let c = [4.0 * uniform(&mut s) - 2.0, 4.0 * uniform(&mut s) - 2.0];
            let size = [0.05, 0.5, 2.0][n % 3];
            let p = [0, 1, 2].map(|_| {
                [
                    c[0] + size * (uniform(&mut s) - 0.5),
                    c[1] + size * (uniform(&mut s) - 0.5),
                ]
            });
            let h = [1.0, 0.37, 1e-6, 3e5][n % 4];
            let x = [1e3 * uniform(&mut s) - 500.0, 7.0 * uniform(&mut s)];
            let (t, xp) = tri(p, x, h);
            // The frame the test sees (the vertices rounded to where the triangle is).
            let q = t.vertices.map(|v| [(v.x - xp.x) / h, (v.y - xp.y) / h]);
            let d = distance(q);
            let out = outside_support(&t, xp, h);
            if out {
                rejected += 1;
                assert!(d >= 1.0 - 1e-12, "{p:?}: rejected at distance {d}");
            } else {
                kept += 1;
                assert!(d < 1.0 + 1e-12, "{p:?}: kept at distance {d}");
            }
            let (dx, dy) = differences(&t, xp);
            let lanes = Frames4 {
                dx: dx.map(F4::splat),
                dy: dy.map(F4::splat),
                h: F4::splat(h),
            };
            let bits = outside_support4(&lanes);
            assert_eq!(bits, if out { 0b1111 } else { 0 }, "{p:?}");
        }
        assert!(rejected > 5_000 && kept > 5_000, "{rejected} / {kept}");
    }

    /// Edges whose line passes just inside or just outside the unit circle, with the foot
    /// of the perpendicular inside the edge and both vertices outside: the edge interior
    /// decides.
    #[test]
    fn an_edge_grazing_the_support_decides() {
        for k in 0..360 {
            let a = k as f64 * std::f64::consts::PI / 180.0;
            let (n, e) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
            for (d, out) in [
                (0.999, false),
                (1.0 - 1e-12, false),
                (1.0 + 1e-12, true),
                (1.000001, true),
                (1.2, true),
            ] {
                // Two vertices on the line at distance d, the third farther out.
                let p = [
                    [d * n[0] - 2.0 * e[0], d * n[1] - 2.0 * e[1]],
                    [d * n[0] + 2.0 * e[0], d * n[1] + 2.0 * e[1]],
                    [3.0 * n[0], 3.0 * n[1]],
                ];
                let (t, x) = tri(p, [0.25, -3.0], 0.5);
                assert_eq!(outside_support(&t, x, 0.5), out, "angle {k}°, d = {d}");
            }
        }
    }

    /// A particle inside a triangle whose edges are all beyond the support is the whole
    /// disc, never rejected; degenerate, far and invalid input are not rejected here.
    #[test]
    fn the_disc_inside_far_and_invalid_input_are_not_rejected() {
        let big = [[-5.0, -5.0], [5.0, -5.0], [0.0, 5.0]];
        let (t, x) = tri(big, [0.0, 0.0], 1.0);
        assert!(!outside_support(&t, x, 1.0));
        // Clockwise too.
        let (t, x) = tri([big[0], big[2], big[1]], [0.0, 0.0], 1.0);
        assert!(!outside_support(&t, x, 1.0));
        // Beyond the range of the exact test (but inside the square): not decided here.
        let far = [[0.9, 0.9], [1e6, 0.9], [0.9, 1e6]];
        let (t, x) = tri(far, [0.0, 0.0], 1.0);
        assert!(!outside_support(&t, x, 1.0));
        // A zero-area triangle (a segment) outside the support is rejected.
        let seg = [[1.5, 0.0], [0.0, 1.5], [0.75, 0.75]];
        let (t, x) = tri(seg, [0.0, 0.0], 1.0);
        assert!(outside_support(&t, x, 1.0));
        let (t, x) = tri([[2.0, 0.0], [0.0, 2.0], [2.0, 2.0]], [0.0, 0.0], 1.0);
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(!outside_support(&t, x, h), "h = {h}");
        }
        let bad = Triangle::from([[f64::NAN, 0.0], [0.0, 2.0], [2.0, 2.0]]);
        assert!(!outside_support(&bad, x, 1.0));
    }
}
