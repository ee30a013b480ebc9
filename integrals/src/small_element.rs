//! Locally accurate forms for small elements (docs/design.md §3, tiny triangles): a triangle whose
//! diameter is at most [`SMALL_ELEMENT`] of its distance from the particle is integrated
//! directly, in double-double, instead of through the edge reduction.
//!
//! Why: the edge reduction subtracts O(size) edge terms down to an O(size²) result and
//! recombines `αᵢ M0 + βᵢ·M1` with `βᵢ ~ 1/size`, losing about `3·log₁₀(1/size)` digits; a
//! direct rule whose weights are the barycentric coordinates themselves cancels nothing.
//!
//! Two situations, named by [`Form`]:
//! - **Within one zone** (no support or breakpoint circle crosses the triangle): the integrand
//!   is analytic over the triangle, its nearest singularity (the branch of `|u|` at the
//!   particle) at least 100 diameters away. A collapsed (Duffy) 12×12 Gauss–Legendre product
//!   rule converges like `100^(−24)`.
//! - **Across circles** (the triangle straddles the support circle or a breakpoint circle of a
//!   piecewise kernel, where the integrand has a kink): polar coordinates about the particle,
//!   a *fan* `p = t·q(s)`, `q(s) = P + s (Q − P)`, between consecutive *angular breakpoints*
//!   `P, Q` (the vertices and the points where an edge crosses a circle). Between them the
//!   ray enters and leaves the triangle through fixed edges and meets the circles in a fixed
//!   order, so the radial integrand is a polynomial in `t` on each zone's interval
//!   (Gauss–Legendre with 12 points is exact: degree ≤ 23) and the angular integrand is
//!   analytic in `s`, its nearest singularities (rays parallel to an edge) at least about
//!   `distance/diameter ≥ 100` piece widths away: 12 points again converge like `100^(−24)`.
//!   The Jacobian of `(s, t) ↦ p` is `t·(P × (Q − P))`. This is the paper's polar form of the
//!   triangle integral (paper §III, eq. 13) with the angular integral done numerically.
//!
//! Every quantity is formed from differences that are small when the triangle is small
//! (`p − uᵢ` for the barycentric coordinates, `t_out − t_in` for the ray's chord), so the
//! relative error is about `1e-32 · distance/diameter`: `1e-20` for a triangle `1e-12` wide.
//! The exception is the kernel itself next to the support circle, where its monomial form
//! cancels to ~1e-32 absolute (`w ~ (1 − q)^k` is far smaller): answers there (below ~1e-40)
//! are right to ~1e-32 times the triangle's area, within docs/design.md §3's 1e-32 floor.
//! The exactness of the radial rule (degree ≤ 23) holds for kernels of degree ≤ 21.

use crate::dd::DD;
use crate::edge::gauss_legendre_dd;
use crate::frame::Normalized;
use crate::kernel::Kernel;
use crate::scalar::{cross, dot, V2};

/// Largest ratio `diameter / distance` for which a triangle is integrated directly.
pub(crate) const SMALL_ELEMENT: f64 = 0.01;

/// `(Vᵢ, h·Gᵢ)` in double-double.
pub(crate) type Weights = ([DD; 3], [[DD; 2]; 3]);

/// Which direct form a small element gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// Within one zone: collapsed Gauss over the triangle.
    Collapsed {
        /// The zone (index into the kernel's breakpoints).
        zone: usize,
    },
    /// Crossing the support circle or a breakpoint circle: the polar fan.
    Fan,
}

/// The form for this normalised triangle, `None` when it is not a small element (or lies
/// wholly outside the support, where every integral is zero).
pub(crate) fn form<K: Kernel>(n: &Normalized, caps: bool) -> Option<Form> {
    let u = &n.u;
    let diam = n
        .w_dd
        .iter()
        .map(|w| w[0].to_f64().hypot(w[1].to_f64()))
        .fold(0.0, f64::max);
    let r_min = (0..3)
        .map(|i| crate::geometry::segment_distance2(u[i], u[(i + 1) % 3]).sqrt())
        .fold(f64::INFINITY, f64::min);
    let r_max = u.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
    if diam.is_nan() || r_min >= 1.0 {
        return None;
    }
    if diam <= SMALL_ELEMENT * r_min {
        let zone_of = |r: f64| K::BREAKPOINTS.iter().position(|&b| r < b);
        return match (zone_of(r_min), zone_of(r_max)) {
            (Some(a), Some(b)) if a == b => Some(Form::Collapsed { zone: a }),
            _ => Some(Form::Fan),
        };
    }
    // A grazing cap: the triangle (particle outside it) reaches into the support by less
    // than CAP_DEPTH. The part inside is then within acos(1 − CAP_DEPTH) = 18° of the normal
    // of the edges that cut it, and the edge–circle crossings bound the pieces where rays
    // reach the support.
    if caps && r_min >= 1.0 - CAP_DEPTH && !contains_particle(n) {
        return Some(Form::Fan);
    }
    None
}

/// Deepest reach into the support of a triangle that gets the fan as a grazing cap: its
/// answers are then below ~1e-6 (the kernels vanish like `(1 − q)^k`, `k ≥ 3`), the rays
/// that reach the support are within 18° of a cutting edge's normal, and the angular
/// integrand's nearest singularity (rays parallel to that edge) is 36 sub-pieces (of ≤ 2°)
/// away.
pub(crate) const CAP_DEPTH: f64 = 0.05;

/// Whether the particle (the origin) is inside the triangle or on its boundary.
fn contains_particle(n: &Normalized) -> bool {
    let sides: [f64; 3] =
        std::array::from_fn(|i| cross(n.w_dd[i], [-n.u_dd[i][0], -n.u_dd[i][1]]).hi);
    sides.iter().all(|&s| s >= 0.0) || sides.iter().all(|&s| s <= 0.0)
}

/// `(Vᵢ, h·Gᵢ)` by the direct form of a small element (or, with `caps`, of a grazing cap),
/// `None` if it is not one.
pub(crate) fn integrate<K: Kernel>(n: &Normalized, caps: bool) -> Option<Weights> {
    Some(match form::<K>(n, caps)? {
        Form::Collapsed { zone } => collapsed::<K>(n, zone),
        Form::Fan => fan::<K>(n),
    })
}

/// Adds the node `p` (at radius `rho`, in `zone`, with quadrature weight `weight`) to the
/// weights: `Vᵢ += weight·λᵢ·w`, `h·Gᵢ += weight·λᵢ·(−w'(ρ))·p/ρ` (`h∇ₓW = −w'(|u|) u/|u|`).
pub(crate) fn add_node<K: Kernel>(
    acc: &mut Weights,
    zone: usize,
    p: V2<DD>,
    rho: DD,
    weight: DD,
    lam: [DD; 3],
) {
    let [wv, dw] = K::shape(zone, rho);
    let fv = weight * wv;
    let fg = -(weight * dw) / rho;
    for (i, l) in lam.into_iter().enumerate() {
        acc.0[i] = acc.0[i] + fv * l;
        acc.1[i][0] = acc.1[i][0] + fg * l * p[0];
        acc.1[i][1] = acc.1[i][1] + fg * l * p[1];
    }
}

/// The collapsed 12×12 Gauss–Legendre rule over a triangle within one zone.
fn collapsed<K: Kernel>(n: &Normalized, zone: usize) -> Weights {
    let (u0, w) = (n.u_dd[0], n.w_dd);
    let e1 = w[0];
    let e2 = [-w[2][0], -w[2][1]];
    let area2 = cross(e1, e2).abs();
    let nodes = gauss_legendre_dd();
    let half = DD::from_f64(0.5);
    let mut acc: Weights = ([DD::ZERO; 3], [[DD::ZERO; 2]; 3]);
    for &(xa, wa) in nodes {
        let xi = (xa + DD::ONE) * half;
        for &(xb, wb) in nodes {
            let eta = (xb + DD::ONE) * half;
            let l1 = xi * (DD::ONE - eta);
            let l2 = xi * eta;
            let l0 = DD::ONE - xi;
            let p = [
                u0[0] + l1 * e1[0] + l2 * e2[0],
                u0[1] + l1 * e1[1] + l2 * e2[1],
            ];
            let rho = dot(p, p).sqrt();
            let weight = wa * wb * xi * area2 * DD::from_f64(0.25);
            add_node::<K>(&mut acc, zone, p, rho, weight, [l0, l1, l2]);
        }
    }
    acc
}

/// The polar fan over a small triangle that crosses circles (see the module docs).
fn fan<K: Kernel>(n: &Normalized) -> Weights {
    let (u, w) = (n.u_dd, n.w_dd);
    let area2 = cross(w[0], [-w[2][0], -w[2][1]]);
    let sign = DD::from_f64(area2.hi.signum());
    // Every circle of the kernel (the breakpoints, the last being the support circle).
    let circles: Vec<DD> = K::BREAKPOINTS
        .iter()
        .zip(K::BREAKPOINTS_LO)
        .map(|(&hi, &lo)| DD::from_f64(hi) + DD::from_f64(lo))
        .collect();
    // Angular breakpoints: the vertices and the edge–circle intersections.
    let mut points: Vec<V2<DD>> = u.to_vec();
    for i in 0..3 {
        let (a, e) = (u[i], w[i]);
        let qa = dot(e, e);
        let qb = dot(a, e);
        for &b in &circles {
            // |a + τ e|² = b²: qa τ² + 2 qb τ + (|a|² − b²) = 0, roots in the stable form.
            let qc = dot(a, a) - b * b;
            let disc = qb * qb - qa * qc;
            if disc.hi < 0.0 {
                continue;
            }
            let root = disc.sqrt();
            let m = if qb.hi >= 0.0 {
                -(qb + root)
            } else {
                root - qb
            };
            if m.hi == 0.0 {
                continue;
            }
            for tau in [m / qa, qc / m] {
                if tau.hi > 0.0 && tau.hi < 1.0 {
                    points.push([a[0] + e[0] * tau, a[1] + e[1] * tau]);
                }
            }
        }
    }
    // Sort by angle from the centroid's direction (the particle is outside the triangle,
    // which subtends less than π).
    let c = [u[0][0] + u[1][0] + u[2][0], u[0][1] + u[1][1] + u[2][1]];
    let key = |p: &V2<DD>| DD::atan2(cross(c, *p), dot(c, *p));
    points.sort_by(|a, b| {
        key(a)
            .hi
            .total_cmp(&key(b).hi)
            .then(key(a).lo.total_cmp(&key(b).lo))
    });
    // Pieces run between unit directions: `|q(s)|` then stays near 1 and its branch point
    // (q = 0) far from the piece. Between the points themselves (a vertex at twice the
    // distance of a circle crossing), the angular integrand of a grazing cap, small on the
    // piece but not on the complex plane around it, would need many more nodes.
    for p in points.iter_mut() {
        let n = dot(*p, *p).sqrt();
        *p = [p[0] / n, p[1] / n];
    }
    let nodes = gauss_legendre_dd();
    let half = DD::from_f64(0.5);
    let mut acc: Weights = ([DD::ZERO; 3], [[DD::ZERO; 2]; 3]);
    for pair in points.windows(2) {
        let (p, q) = (pair[0], pair[1]);
        let delta = [q[0] - p[0], q[1] - p[1]];
        let jac = cross(p, delta).abs();
        if jac.hi == 0.0 {
            continue;
        }
        // Sub-pieces of at most 2° (one for a small element): a cap's angular integrand is
        // small on the piece but larger off it in the complex plane; narrow pieces keep the
        // rule's ellipse of convergence close.
        let subs = (dot(delta, delta).sqrt().to_f64() / 0.035)
            .ceil()
            .clamp(1.0, 64.0) as usize;
        for (sub, &(xs, ws)) in (0..subs).flat_map(|k| nodes.iter().map(move |n| (k, n))) {
            let s = ((xs + DD::ONE) * half + DD::from_f64(sub as f64)).div_f64(subs as f64);
            let ws = ws.div_f64(subs as f64);
            let dir = [p[0] + delta[0] * s, p[1] + delta[1] * s];
            // The ray t·dir inside the triangle: sign·(wᵢ × (t·dir − uᵢ)) ≥ 0 for each edge.
            let (mut t_in, mut t_out) = (DD::ZERO, DD::from_f64(f64::INFINITY));
            for i in 0..3 {
                let slope = sign * cross(w[i], dir);
                let offset = sign * cross(w[i], u[i]);
                if slope.hi > 0.0 {
                    let t = offset / slope;
                    if t_in.lt(t) {
                        t_in = t;
                    }
                } else if slope.hi < 0.0 {
                    let t = offset / slope;
                    if t.lt(t_out) {
                        t_out = t;
                    }
                } else if offset.hi > 0.0 {
                    t_out = DD::ZERO; // parallel to the edge and outside it: misses
                }
            }
            if !t_in.lt(t_out) || !t_out.hi.is_finite() {
                continue;
            }
            // Cut the chord where it crosses the circles: t = b/|dir|.
            let len = dot(dir, dir).sqrt();
            if (t_in * len).hi >= 1.0 {
                continue; // the ray meets the triangle outside the support
            }
            let mut cuts = vec![t_in];
            for &b in &circles {
                let t = b / len;
                if t_in.lt(t) && t.lt(t_out) {
                    cuts.push(t);
                }
            }
            cuts.push(t_out);
            for sub in cuts.windows(2) {
                let (ta, tb) = (sub[0], sub[1]);
                let mid = ((ta + tb) * half * len).to_f64();
                let Some(zone) = K::BREAKPOINTS.iter().position(|&b| mid < b) else {
                    continue; // outside the support
                };
                let dt = tb - ta;
                for &(xt, wt) in nodes {
                    let t = ta + dt * ((xt + DD::ONE) * half);
                    let pt = [dir[0] * t, dir[1] * t];
                    let rho = t * len;
                    let weight = ws * wt * DD::from_f64(0.25) * dt * t * jac;
                    // λᵢ = (wᵢ₊₁ × (p − uᵢ₊₁)) / 2A: from the small difference p − uᵢ₊₁.
                    let lam = std::array::from_fn(|i| {
                        let (a, e) = (u[(i + 1) % 3], w[(i + 1) % 3]);
                        cross(e, [pt[0] - a[0], pt[1] - a[1]]) / area2
                    });
                    add_node::<K>(&mut acc, zone, pt, rho, weight, lam);
                }
            }
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::normalize;
    use crate::kernels::{Cubic, Wendland4, Wendland6};
    use crate::math::Point;
    use crate::Triangle;

    fn normalized(tri: [[f64; 2]; 3], x: [f64; 2]) -> Normalized {
        normalize(&Triangle::from(tri), Point::new(x[0], x[1]), 1.0)
            .unwrap()
            .unwrap()
    }

    /// Largest difference over the weights, relative to `Σ|Vᵢ|` resp. `Σ|h Gᵢ|`.
    fn relative_difference(a: &Weights, b: &Weights) -> f64 {
        let sv: f64 = a.0.iter().map(|v| v.to_f64().abs()).sum();
        let sg: f64 = a.1.iter().flatten().map(|v| v.to_f64().abs()).sum();
        let mut worst: f64 = 0.0;
        for i in 0..3 {
            worst = worst.max((a.0[i] - b.0[i]).to_f64().abs() / sv);
            for c in 0..2 {
                worst = worst.max((a.1[i][c] - b.1[i][c]).to_f64().abs() / sg);
            }
        }
        worst
    }

    /// Within one zone both forms apply: they agree to double-double rounding (relative to
    /// the triangle's own integral), over sizes from 1e-3 down to 1e-12 of the distance.
    #[test]
    fn fan_agrees_with_the_collapsed_rule_within_one_zone() {
        let shapes = [
            [[0.0, 0.0], [1.0, 0.1], [0.3, 0.8]],
            [[0.0, 0.0], [1.0, 0.0], [0.5, 1e-3]],
            [[0.2, -0.4], [-0.7, 0.3], [0.6, 0.9]],
        ];
        let centres = [[0.3, 0.2], [-0.61, 0.05], [0.1, -0.7]];
        let mut checked = 0;
        for size in [1e-3, 1e-6, 1e-9, 1e-12] {
            for shape in shapes {
                for c in centres {
                    let tri = shape.map(|p| [c[0] + size * p[0], c[1] + size * p[1]]);
                    let n = normalized(tri, [0.0, 0.0]);
                    // Rounding: ~1e-32 absolute in positions, against the smallest altitude.
                    let [a, b, c2] = shape.map(|p| Point::new(p[0], p[1]));
                    let area2 = (b - a).perp(&(c2 - a)).abs();
                    let longest = [(b - a).norm(), (c2 - b).norm(), (a - c2).norm()]
                        .into_iter()
                        .fold(0.0, f64::max);
                    let tol = 1e-31 / (size * area2 / longest);
                    if let Some(Form::Collapsed { zone }) = form::<Cubic>(&n, true) {
                        let d =
                            relative_difference(&collapsed::<Cubic>(&n, zone), &fan::<Cubic>(&n));
                        assert!(d < tol, "cubic, size {size}, {shape:?} at {c:?}: {d:e}");
                        checked += 1;
                    }
                    if let Some(Form::Collapsed { zone }) = form::<Wendland6>(&n, true) {
                        let d = relative_difference(
                            &collapsed::<Wendland6>(&n, zone),
                            &fan::<Wendland6>(&n),
                        );
                        assert!(d < tol, "wendland6, size {size}, {shape:?} at {c:?}: {d:e}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked >= 60, "{checked}");
    }

    /// Triangles across a circle take the fan; within one zone the collapsed rule; beyond the
    /// small-element ratio neither.
    #[test]
    fn forms_are_chosen_by_zone_and_size() {
        let at = |c: [f64; 2], s: f64| [c, [c[0] + s, c[1]], [c[0], c[1] + s]];
        // Across the cubic spline's breakpoint circle r = 1/2 and across the support circle.
        let n = normalized(at([0.5 - 3e-10, 0.0], 1e-9), [0.0, 0.0]);
        assert_eq!(form::<Cubic>(&n, true), Some(Form::Fan));
        assert_eq!(
            form::<Wendland4>(&n, true),
            Some(Form::Collapsed { zone: 0 })
        );
        let n = normalized(at([1.0 - 1e-10, 0.0], 1e-9), [0.0, 0.0]);
        assert_eq!(form::<Wendland4>(&n, true), Some(Form::Fan));
        // Not small against its distance, or wholly outside the support.
        let n = normalized(at([0.5, 0.0], 0.1), [0.0, 0.0]);
        assert_eq!(form::<Wendland4>(&n, true), None);
        let n = normalized(at([0.99, 0.99], 1e-6), [0.0, 0.0]);
        assert_eq!(form::<Wendland4>(&n, true), None);
        // A grazing cap (an edge 0.995 from the particle), only when caps are asked for; a
        // triangle reaching deeper is left to the closed forms.
        let n = normalized([[0.995, -0.5], [0.995, 0.5], [1.5, 0.0]], [0.0, 0.0]);
        assert_eq!(form::<Wendland4>(&n, true), Some(Form::Fan));
        assert_eq!(form::<Wendland4>(&n, false), None);
        let n = normalized([[0.9, -0.5], [0.9, 0.5], [1.5, 0.0]], [0.0, 0.0]);
        assert_eq!(form::<Wendland4>(&n, true), None);
    }
}
