//! Tiny triangles (DESIGN.md §3): 1e-12 … 1e-4 of the support radius, anywhere, including
//! across the support circle and the breakpoint circles of the B-splines, must be right to
//! their own size.
//!
//! References: the fixtures' `tiny` category (`fixtures.rs`, independent 25-digit values) and,
//! here, on random triangles the fixtures do not have, an exact identity: a triangle is the
//! union of its four midpoint children, and the barycentric weights of the parent are linear
//! combinations of the children's (`λᵢ` of the parent at a child's vertices is 0, ½ or 1).
//! Each child sees the circles at other places (other angular breakpoints, other zones), so
//! the identity checks the small-element forms against themselves on different geometry.

use integrals::kernels::BuiltIn;
use integrals::{with_builtin, Triangle, TriangleIntegrals};
use nalgebra::{Point2, Vector2};
use tests::strategies::SplitMix64;

fn eval(k: BuiltIn, tri: [[f64; 2]; 3], x: [f64; 2], h: f64) -> TriangleIntegrals {
    let t = Triangle::from(tri);
    let x = Point2::new(x[0], x[1]);
    with_builtin!(k, K => integrals::integrate::<K>(&t, x, h)).expect("valid input")
}

/// The parent's weights from its four midpoint children.
fn from_children(
    k: BuiltIn,
    tri: [[f64; 2]; 3],
    x: [f64; 2],
    h: f64,
) -> ([f64; 3], [Vector2<f64>; 3]) {
    let mid = |a: [f64; 2], b: [f64; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let [a, b, c] = tri;
    let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
    // Each child with the parent's barycentric coordinates of its vertices.
    let e = |i: usize| {
        let mut l = [0.0; 3];
        l[i] = 1.0;
        l
    };
    let m = |i: usize, j: usize| {
        let mut l = [0.0; 3];
        l[i] = 0.5;
        l[j] = 0.5;
        l
    };
    let children = [
        ([a, ab, ca], [e(0), m(0, 1), m(2, 0)]),
        ([ab, b, bc], [m(0, 1), e(1), m(1, 2)]),
        ([ca, bc, c], [m(2, 0), m(1, 2), e(2)]),
        ([ab, bc, ca], [m(0, 1), m(1, 2), m(2, 0)]),
    ];
    let mut v = [0.0; 3];
    let mut g = [Vector2::zeros(); 3];
    for (child, lam) in children {
        let r = eval(k, child, x, h);
        let (cv, cg) = (r.value_weights(), r.gradient_weights());
        for j in 0..3 {
            for i in 0..3 {
                v[i] += lam[j][i] * cv[j];
                g[i] += cg[j] * lam[j][i];
            }
        }
    }
    (v, g)
}

/// Random tiny triangles straddling every circle of every kernel: the parent agrees with its
/// children to 1e-13 of its own integral, or to 1e-33 absolute for answers below 1e-20
/// (both sides are each right to ~1e-15 of that).
#[test]
fn tiny_triangles_across_the_support_and_breakpoint_circles() {
    let mut rng = SplitMix64(7);
    let mut checked = 0;
    for k in BuiltIn::ALL {
        let circles = with_builtin!(k, K => <K as integrals::Kernel>::BREAKPOINTS);
        for &b in circles {
            for _ in 0..12 {
                let [s1, s2, s3, s4, s5, s6, s7, s8] = rng.units();
                let size = 10f64.powf(-12.0 + 8.0 * s1);
                let h = 10f64.powf(-2.0 + 4.0 * s2);
                let angle = std::f64::consts::TAU * s3;
                // Centroid within a third of the size of the circle: it crosses.
                let r = b + size * (s4 - 0.5) / 1.5;
                let centre = [r * angle.cos() * h, r * angle.sin() * h];
                // Coordinates on a grid 2^-10 of the size: the midpoints are then exact and
                // the children tile the parent exactly.
                let q = 2f64.powi((size * h).log2().floor() as i32 - 10);
                let snap = |c: f64| (c / q).round() * q;
                let tri = [s5, s6, s7].map(|s| {
                    let a = std::f64::consts::TAU * (s + s8);
                    [
                        snap(centre[0] + size * h * a.cos()),
                        snap(centre[1] + size * h * a.sin()),
                    ]
                });
                let r = eval(k, tri, [0.0, 0.0], h);
                let (v, g) = from_children(k, tri, [0.0, 0.0], h);
                // The scales of DESIGN.md §3 (the kernels are non-negative, so Σ|Vᵢ| = ∫|W|
                // and Σ h|Gᵢ| ≥ ∫ h|∇W| up to the weights' overlap), floored at 1e-20: below
                // that an answer must be right to 1e-32 absolute.
                let sv: f64 = r
                    .value_weights()
                    .iter()
                    .map(|a| a.abs())
                    .sum::<f64>()
                    .max(1e-20);
                let sg: f64 = h * r.gradient_weights().iter().map(|a| a.norm()).sum::<f64>();
                let sg = sg.max(1e-20);
                for i in 0..3 {
                    let dv = (r.value_weights()[i] - v[i]).abs();
                    let dg = h * (r.gradient_weights()[i] - g[i]).norm();
                    assert!(
                        dv <= 1e-13 * sv && dg <= 1e-13 * sg,
                        "{} circle {b}, size {size:e}: ΔV {:e}, ΔG {:e} (relative)",
                        k.info().name,
                        dv / sv,
                        dg / sg
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "{checked} cases checked");
}
