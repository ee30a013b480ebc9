//! Reference quadrature for the Gaussian kernel ([`crate::kernels::Gaussian`]): the same
//! outputs as [`super::integrate`], by adaptive polar quadrature with no support cut-off.
//!
//! # Method
//! Normalised coordinates `u = (x' − x)/h`, `u = r (cos θ, sin θ)`, `w(r) = c²/π e^(−c²r²)`,
//! and every output integrated from its definition (nothing from the closed forms of the
//! kernel: no Owen's T, no `erf`, no barycentric algebra):
//! ```text
//! Vᵢ = ∫ dθ ∫ λᵢ(r e) w(r) r dr,      h Gᵢ = ∫ dθ ∫ λᵢ(r e) (−w'(r)) e r dr,   −w' = 2c² r w
//! ```
//! - **Rays.** Each ray is clipped to the triangle (its three half-planes, with edge offsets
//!   from exact differences as in [`super::integrate`]) and then where the Gaussian has
//!   underflowed: at `s = c r = √(s₀² + 92)` (`e^(−92) ≈ 1e-40` relative to the ray's nearest
//!   point `s₀`) and at most at `s = 27.5` (`e^(−756)` underflows). In `s` the ray is cut into
//!   pieces of length `≤ 1.5` over which `s²` grows by at most 16, each integrated by 16-point
//!   Gauss–Legendre (the integrand varies at most like `e^(−16)` over a piece: errors below
//!   `1e-25` relative to the piece).
//! - **Angles.** Panels are cut at the vertex directions; an edge whose line passes within
//!   `8/c` of the particle gets extra cuts graded geometrically towards the direction of the
//!   line (where the chord end `r = d/cos(θ − θₙ)` has its pole), as in the compact kernels'
//!   polar method. Gauss–Legendre of [`Options::theta_order`] points per segment with global
//!   adaptive bisection (QUADPACK's QAG strategy) until the summed disagreement between
//!   segments and their halves is below `tol·∫|W|` (resp. `tol·h∫|∇W|`), segments at rounding
//!   noise or below [`Options::abs_floor`] retired.
//!
//! # Example
//! ```
//! use integrals::{Triangle, kernels::Gaussian, quadrature};
//! use nalgebra::Point2;
//! let g = Gaussian { c: 2.0 };
//! let tri = Triangle::from([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
//! let x = Point2::new(0.2, 0.3);
//! let q = quadrature::gaussian::integrate(&g, &tri, x, 0.5, 1e-15)?;
//! let r = g.integrate(&tri, x, 0.5)?;
//! assert!(q.converged && (q.value() - r.value()).abs() < 1e-14);
//! # Ok::<(), integrals::IntegralError>(())
//! ```

use super::gauss_legendre::{self, Rule};
use super::{add, cross, deviation, normalize, Acc, Geometry, Options, Outcome, Reference};
use super::{IABSG, IABSV, IG, IG0, IM0, IV, MAX_STALLS, N, NOISE, STALL_RATIO};
use crate::error::IntegralError;
use crate::geometry::Triangle;
use crate::kernels::Gaussian;
use crate::math::{Point, Real, Vector};
use std::collections::BinaryHeap;

/// Points per radial piece.
const R_ORDER: usize = 16;
/// Largest length of a radial piece in `s = c r`.
const PIECE: Real = 1.5;
/// Largest growth of `s²` over a radial piece.
const PIECE_S2: Real = 16.0;
/// A ray is followed until `s² = s₀² + TAIL_S2` (`e^(−92) ≈ 1e-40`)...
const TAIL_S2: Real = 92.0;
/// ...and never beyond `s = S_MAX`, where `e^(−s²)` underflows.
const S_MAX: Real = 27.5;
/// A segment whose estimates are below this fraction of the targets is not worth splitting.
const NEGLIGIBLE: Real = 1e-3;

/// Adaptive reference quadrature of the Gaussian with relative tolerance `tol` (other options
/// default). Invalid input (including `c` not finite and positive) gives the same errors as
/// [`Gaussian::integrate`]; a zero-area triangle gives exact zeros.
pub fn integrate(
    g: &Gaussian,
    tri: &Triangle,
    x: Point,
    h: Real,
    tol: Real,
) -> Result<Reference, IntegralError> {
    integrate_with(
        g,
        tri,
        x,
        h,
        &Options {
            tol,
            ..Options::default()
        },
    )
}

/// Adaptive reference quadrature of the Gaussian with explicit [`Options`] (`theta_order`,
/// `tol`, `max_depth`, `max_rays`, `abs_floor` apply; the others concern compact kernels).
pub fn integrate_with(
    g: &Gaussian,
    tri: &Triangle,
    x: Point,
    h: Real,
    opts: &Options,
) -> Result<Reference, IntegralError> {
    let u = normalize(tri, x, h)?;
    if !(g.c.is_finite() && g.c > 0.0) {
        return Err(IntegralError::BadSupport { h: h / g.c });
    }
    let Some(geo) = Geometry::new(tri, x, h, u) else {
        return Ok(Reference::zero());
    };
    let p = GaussPolar {
        geo: &geo,
        c: g.c,
        theta: gauss_legendre::rule(opts.theta_order),
        r: gauss_legendre::rule(R_ORDER),
    };
    Ok(p.adaptive(opts).finish(h))
}

/// One angular panel: directions `base·cos φ + perp·sin φ` for `φ ∈ [0, delta]`.
#[derive(Debug, Clone, Copy)]
struct Panel {
    base: Vector,
    perp: Vector,
    delta: Real,
}

/// A piece `[f0, f1]` of a panel with its two halves integrated.
#[derive(Debug, Clone, Copy)]
struct Segment {
    panel: usize,
    f0: Real,
    f1: Real,
    depth: u32,
    left: Acc,
    right: Acc,
    value: Acc,
    err_v: Real,
    err_g: Real,
    priority: Real,
    stalls: u8,
}

impl PartialEq for Segment {
    fn eq(&self, other: &Self) -> bool {
        self.priority.total_cmp(&other.priority).is_eq()
    }
}
impl Eq for Segment {}
impl PartialOrd for Segment {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Segment {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.priority.total_cmp(&other.priority)
    }
}

struct GaussPolar<'a> {
    geo: &'a Geometry,
    c: Real,
    theta: &'static Rule,
    r: &'static Rule,
}

impl GaussPolar<'_> {
    fn segment(&self, panels: &[Panel], i: usize, f0: Real, f1: Real, whole: &Acc) -> Segment {
        let p = &panels[i];
        let mid = 0.5 * (f0 + f1);
        let left = self.panel(p, f0, mid);
        let right = self.panel(p, mid, f1);
        let mut value = left;
        add(&mut value, &right);
        let (err_v, err_g) = deviation(&value, whole);
        Segment {
            panel: i,
            f0,
            f1,
            depth: 0,
            left,
            right,
            value,
            err_v,
            err_g,
            priority: 0.0,
            stalls: 0,
        }
    }

    fn adaptive(&self, opts: &Options) -> Outcome {
        let panels = self.panels();
        let per_segment = 2 * self.theta.order();
        let mut segments: Vec<Segment> = Vec::with_capacity(panels.len());
        for (i, p) in panels.iter().enumerate() {
            let whole = self.panel(p, 0.0, p.delta);
            segments.push(self.segment(&panels, i, 0.0, p.delta, &whole));
        }
        let mut rays = panels.len() * (self.theta.order() + per_segment);
        let scale_v: Real = segments.iter().map(|s| s.value[IABSV]).sum();
        let scale_g: Real = segments.iter().map(|s| s.value[IABSG]).sum();
        let (target_v, target_g) = (opts.tol * scale_v, opts.tol * scale_g);
        let priority = |s: &Segment| {
            let pv = if scale_v > 0.0 {
                s.err_v / scale_v
            } else {
                0.0
            };
            let pg = if scale_g > 0.0 {
                s.err_g / scale_g
            } else {
                0.0
            };
            pv.max(pg)
        };
        let mut heap = BinaryHeap::with_capacity(2 * segments.len());
        for mut s in segments {
            s.priority = priority(&s);
            heap.push(s);
        }
        let mut done: Vec<Segment> = Vec::new();
        let mut converged = true;
        let active = |heap: &BinaryHeap<Segment>| {
            heap.iter()
                .fold((0.0, 0.0), |(v, g), s| (v + s.err_v, g + s.err_g))
        };
        let (mut total_v, mut total_g) = active(&heap);
        let floor = NOISE * self.geo.kappa;
        while total_v > target_v || total_g > target_g {
            let Some(s) = heap.pop() else { break };
            let at_noise = (s.err_v <= floor * s.value[IABSV] && s.err_g <= floor * s.value[IABSG])
                || s.stalls >= MAX_STALLS;
            let negligible = s.err_v <= (NEGLIGIBLE * target_v).max(opts.abs_floor)
                && s.err_g <= (NEGLIGIBLE * target_g).max(opts.abs_floor);
            let mid = 0.5 * (s.f0 + s.f1);
            let splittable = s.f0 < mid && mid < s.f1;
            let out_of_budget = rays >= opts.max_rays;
            if at_noise || negligible || !splittable || s.depth >= opts.max_depth || out_of_budget {
                converged &= at_noise || negligible;
                total_v -= s.err_v;
                total_g -= s.err_g;
                done.push(s);
                if out_of_budget {
                    break;
                }
                continue;
            }
            let mut a = self.segment(&panels, s.panel, s.f0, mid, &s.left);
            let mut b = self.segment(&panels, s.panel, mid, s.f1, &s.right);
            a.priority = priority(&a);
            b.priority = priority(&b);
            let stalled = a.priority + b.priority > STALL_RATIO * s.priority;
            let stalls = if stalled { s.stalls + 1 } else { 0 };
            for c in [&mut a, &mut b] {
                c.depth = s.depth + 1;
                c.stalls = stalls;
            }
            rays += 2 * per_segment;
            total_v += a.err_v + b.err_v - s.err_v;
            total_g += a.err_g + b.err_g - s.err_g;
            heap.push(a);
            heap.push(b);
            if total_v <= target_v && total_g <= target_g {
                (total_v, total_g) = active(&heap);
            }
        }
        let mut acc = [0.0; N];
        let (mut est_v, mut est_g) = (0.0, 0.0);
        for s in heap.iter().chain(&done) {
            add(&mut acc, &s.value);
            est_v += s.err_v;
            est_g += s.err_g;
        }
        Outcome {
            acc,
            error_estimate: Real::max(est_v, est_g),
            panels: 2 * (heap.len() + done.len()),
            rays,
            converged,
        }
    }

    /// Angular panels covering the full circle of directions.
    fn panels(&self) -> Vec<Panel> {
        let mut dirs: Vec<Vector> = Vec::new();
        for v in self.geo.u {
            let n = v.norm();
            if n > 0.0 {
                dirs.push(v / n);
            }
        }
        for &(n, c) in &self.geo.edges {
            // Grade towards the pole of the chord end r = c/(n·e) when the edge's line passes
            // within 8/c of the particle (in units of the kernel width).
            let ds = c.abs() * self.c;
            if c != 0.0 && ds < 8.0 {
                let np = Vector::new(-n.y, n.x);
                let side = n * c.signum();
                let mut delta = (ds / 16.0).max(1e-18);
                while delta < 0.5 {
                    let (sd, cd) = delta.sin_cos();
                    for d in [np * cd + side * sd, -np * cd + side * sd] {
                        dirs.push(d / d.norm());
                    }
                    delta *= 2.0;
                }
            }
        }
        let mut dirs: Vec<(Real, Vector)> = dirs.into_iter().map(|d| (d.y.atan2(d.x), d)).collect();
        dirs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pi = std::f64::consts::PI;
        let tau = 2.0 * pi;
        let m = dirs.len();
        let mut out = Vec::with_capacity(m);
        for k in 0..m {
            let (t0, a) = dirs[k];
            let (t1, b) = if k + 1 < m {
                dirs[k + 1]
            } else {
                (dirs[0].0 + tau, dirs[0].1)
            };
            let guide = t1 - t0;
            let mut delta = cross(a, b).atan2(a.dot(&b));
            if delta < 0.0 {
                delta += tau;
            }
            if (delta - guide).abs() > pi {
                delta = if guide < pi { 0.0 } else { tau };
            }
            if delta > 0.0 {
                out.push(Panel {
                    base: a,
                    perp: Vector::new(-a.y, a.x),
                    delta,
                });
            }
        }
        out
    }

    /// Gauss–Legendre in `φ` over `[f0, f1]` of one panel.
    fn panel(&self, p: &Panel, f0: Real, f1: Real) -> Acc {
        let (mid, half) = (0.5 * (f0 + f1), 0.5 * (f1 - f0));
        let mut acc = [0.0; N];
        for (t, w) in self.theta.nodes.iter().zip(&self.theta.weights) {
            let phi = mid + half * t;
            let e = p.base * phi.cos() + p.perp * phi.sin();
            self.ray([e.x, e.y], half * w, &mut acc);
        }
        acc
    }

    /// Adds `weight · ∫ f(r e) r dr` over the chord of direction `e`, where the Gaussian has
    /// not underflowed.
    fn ray(&self, e: [Real; 2], weight: Real, acc: &mut Acc) {
        let (mut lo, mut hi) = (0.0, Real::INFINITY);
        for &(n, c) in &self.geo.edges {
            let den = n.x * e[0] + n.y * e[1];
            if den > 0.0 {
                hi = Real::min(hi, c / den);
            } else if den < 0.0 {
                lo = Real::max(lo, c / den);
            } else if c < 0.0 {
                return;
            }
        }
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return;
        }
        let s_lo = self.c * lo;
        if s_lo >= S_MAX {
            return;
        }
        let s_hi = (self.c * hi).min((s_lo * s_lo + TAIL_S2).sqrt()).min(S_MAX);
        let mut a = s_lo;
        while a < s_hi {
            let b = (a + PIECE).min((a * a + PIECE_S2).sqrt()).min(s_hi);
            self.radial(e, a / self.c, b / self.c, weight, acc);
            a = b;
        }
    }

    /// Gauss–Legendre in `r` over `[a, b]`.
    fn radial(&self, e: [Real; 2], a: Real, b: Real, weight: Real, acc: &mut Acc) {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let c2 = self.c * self.c;
        let norm = c2 / std::f64::consts::PI;
        for (t, w) in self.r.nodes.iter().zip(&self.r.weights) {
            let r = mid + half * t;
            let p = [e[0] * r, e[1] * r];
            let lam = self
                .geo
                .bary
                .map(|(n, c, ih)| (c - (n.x * p[0] + n.y * p[1])) * ih);
            let wv = norm * (-c2 * r * r).exp();
            let node = weight * half * w * r;
            let f = node * wv;
            // −w'(r)·û: the gradient with respect to the particle.
            let gm = node * 2.0 * c2 * r * wv;
            let (gx, gy) = (gm * e[0], gm * e[1]);
            for (i, l) in lam.iter().enumerate() {
                acc[IV + i] += l * f;
                acc[IG + 2 * i] += l * gx;
                acc[IG + 2 * i + 1] += l * gy;
            }
            acc[IM0] += f;
            acc[IG0] += gx;
            acc[IG0 + 1] += gy;
            acc[IABSV] += f.abs();
            acc[IABSG] += gm.abs();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(c: Real) -> Gaussian {
        Gaussian { c }
    }

    #[test]
    fn whole_plane_and_half_plane() {
        let big = Triangle::from([[-1e4, -1e4], [1e4, -1e4], [0.0, 1e4]]);
        for c in [0.1, 1.0, 2.5, 100.0] {
            let r = integrate(&g(c), &big, Point::new(0.3, -0.2), 1.3, 1e-15).unwrap();
            assert!(r.converged);
            assert!((r.m0 - 1.0).abs() < 2e-15, "{c}: {}", r.m0);
            assert!(r.g0.norm() * 1.3 / c < 2e-15, "{c}: {:?}", r.g0);
        }
        // Half-plane through the particle: M0 = 1/2, h G0 = c/√π along +y.
        let half = Triangle::from([[-1e4, 0.0], [1e4, 0.0], [0.0, 1e4]]);
        for c in [0.1, 1.0, 7.0] {
            let r = integrate(&g(c), &half, Point::new(0.2, 0.0), 1.0, 1e-15).unwrap();
            assert!((r.m0 - 0.5).abs() < 2e-15, "{c}: {}", r.m0);
            let want = c / std::f64::consts::PI.sqrt();
            assert!((r.g0.y - want).abs() / c < 4e-15 && r.g0.x.abs() / c < 2e-15);
        }
    }

    #[test]
    fn half_plane_at_a_distance_matches_erfc() {
        // {y > d}: M0 = erfc(c d/h)/2.
        for (c, d) in [(1.0, 0.3), (2.5, 0.1), (0.5, 2.0), (10.0, 0.05)] {
            let t = Triangle::from([[-1e4, d], [1e4, d], [0.0, 1e4]]);
            let r = integrate(&g(c), &t, Point::origin(), 1.0, 1e-15).unwrap();
            let want = 0.5 * libm::erfc(c * d);
            assert!((r.m0 - want).abs() < 2e-15, "{c} {d}: {} {want}", r.m0);
        }
    }

    #[test]
    fn invalid_parameter_is_an_error() {
        let t = Triangle::from([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        for c in [0.0, -1.0, Real::NAN, Real::INFINITY] {
            assert!(integrate(&g(c), &t, Point::origin(), 1.0, 1e-15).is_err());
        }
        let flat = Triangle::from([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]);
        let r = integrate(&g(1.0), &flat, Point::origin(), 1.0, 1e-15).unwrap();
        assert_eq!(r.m0, 0.0);
    }
}
