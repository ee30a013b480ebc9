//! The subdivision identity: a triangle's barycentric weights are linear combinations of the
//! weights of any triangles that tile it, with the parent's barycentric coordinates of each
//! child's vertices as coefficients (`λᵢ` of the parent is linear, so on a child it is
//! `Σⱼ λᵢ(cⱼ) μⱼ` with `μⱼ` the child's coordinates). Children see the support and breakpoint
//! circles, the particle and the edges at other places, so this checks an evaluation against
//! itself on different geometry; with coordinates on a coarse binary grid the children tile
//! the parent exactly.

use integrals::kernels::BuiltIn;
use integrals::{with_builtin, Triangle, TriangleIntegrals};
use nalgebra::{Point2, Vector2};

/// The closed forms (with their locally accurate forms) for one configuration.
pub fn eval(k: BuiltIn, tri: [[f64; 2]; 3], x: [f64; 2], h: f64) -> TriangleIntegrals {
    let t = Triangle::from(tri);
    let p = Point2::new(x[0], x[1]);
    with_builtin!(k, K => integrals::integrate::<K>(&t, p, h)).expect("valid input")
}

/// A child triangle with the parent's barycentric coordinates of its three vertices.
pub type Child = ([[f64; 2]; 3], [[f64; 3]; 3]);

/// The four midpoint children of `tri` (exact when the midpoints are).
pub fn midpoint_children(tri: [[f64; 2]; 3]) -> Vec<Child> {
    let mid = |a: [f64; 2], b: [f64; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let [a, b, c] = tri;
    let (ab, bc, ca) = (mid(a, b), mid(b, c), mid(c, a));
    let (e0, e1, e2) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let (m01, m12, m20) = ([0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]);
    vec![
        ([a, ab, ca], [e0, m01, m20]),
        ([ab, b, bc], [m01, e1, m12]),
        ([ca, bc, c], [m20, m12, e2]),
        ([ab, bc, ca], [m01, m12, m20]),
    ]
}

/// The two children of `tri` split at the midpoint of edge `i` (from vertex `i` to `i + 1`).
pub fn bisect(tri: [[f64; 2]; 3], i: usize) -> Vec<Child> {
    let (a, b, c) = (tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]);
    let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let unit = |j: usize| {
        let mut l = [0.0; 3];
        l[j] = 1.0;
        l
    };
    let mut lm = [0.0; 3];
    lm[i] = 0.5;
    lm[(i + 1) % 3] = 0.5;
    let (la, lb, lc) = (unit(i), unit((i + 1) % 3), unit((i + 2) % 3));
    vec![([a, m, c], [la, lm, lc]), ([m, b, c], [lm, lb, lc])]
}

/// The parent's `(Vᵢ, Gᵢ)` recombined from its children.
pub fn recombine(
    k: BuiltIn,
    children: &[Child],
    x: [f64; 2],
    h: f64,
) -> ([f64; 3], [Vector2<f64>; 3]) {
    let mut v = [0.0; 3];
    let mut g = [Vector2::zeros(); 3];
    for (child, lam) in children {
        let r = eval(k, *child, x, h);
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

/// The largest disagreement between the parent and its recombined children, relative to the
/// scales of docs/design.md §3 floored at 1e-20 (`Σ|Vᵢ|`, `h Σ|Gᵢ|`: the kernels are non-negative):
/// `(value, gradient)`.
pub fn disagreement(
    k: BuiltIn,
    tri: [[f64; 2]; 3],
    children: &[Child],
    x: [f64; 2],
    h: f64,
) -> (f64, f64) {
    let r = eval(k, tri, x, h);
    let (v, g) = recombine(k, children, x, h);
    let sv = r
        .value_weights()
        .iter()
        .map(|a| a.abs())
        .sum::<f64>()
        .max(1e-20);
    let sg = (h * r.gradient_weights().iter().map(|a| a.norm()).sum::<f64>()).max(1e-20);
    let mut worst: (f64, f64) = (0.0, 0.0);
    for i in 0..3 {
        worst.0 = worst.0.max((r.value_weights()[i] - v[i]).abs() / sv);
        worst.1 = worst
            .1
            .max(h * (r.gradient_weights()[i] - g[i]).norm() / sg);
    }
    worst
}

/// Asserts that `tri` (particle at the origin) agrees with its halves split at each edge in
/// turn, within `tol` ([`disagreement`]); `what` names the case in the message.
pub fn assert_bisections_agree(k: BuiltIn, tri: [[f64; 2]; 3], h: f64, tol: f64, what: &str) {
    for edge in 0..3 {
        let (dv, dg) = disagreement(k, tri, &bisect(tri, edge), [0.0, 0.0], h);
        assert!(
            dv <= tol && dg <= tol,
            "{} {what} {tri:?} h={h}, split at edge {edge}: ΔV {dv:e}, ΔG {dg:e}",
            k.info().name
        );
    }
}

/// `c` rounded to a multiple of `q` (a power of two): sums and halves of such coordinates
/// are exact while they stay below `2^53 q`.
pub fn snap(c: f64, q: f64) -> f64 {
    (c / q).round() * q
}
