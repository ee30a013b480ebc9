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

use super::angular::{self, Angular, Panel, Rays};
use super::gauss_legendre::{self, Rule};
use super::{accumulate, normalize, Acc, Geometry, Options, Reference};
use crate::error::IntegralError;
use crate::geometry::Triangle;
use crate::kernels::Gaussian;
use crate::math::{Point, Real};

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
    let Some((geo, c)) = prepare(g, tri, x, h)? else {
        return Ok(Reference::zero());
    };
    let p = GaussPolar::new(&geo, c, opts.theta_order);
    Ok(p.angular().adaptive(&p.panels(), opts).finish(h))
}

/// Fixed-order polar quadrature of the Gaussian, no adaptivity: each angular panel (cut as
/// in [`integrate`]) gets one Gauss–Legendre rule of `theta_order` points; the rays are
/// integrated as in [`integrate`]. For speed-versus-error studies; `error_estimate` is 0.
///
/// Panics if `theta_order` is 0 or above [`gauss_legendre::MAX_ORDER`].
pub fn polar_gauss(
    g: &Gaussian,
    tri: &Triangle,
    x: Point,
    h: Real,
    theta_order: usize,
) -> Result<Reference, IntegralError> {
    let Some((geo, c)) = prepare(g, tri, x, h)? else {
        return Ok(Reference::zero());
    };
    let p = GaussPolar::new(&geo, c, theta_order);
    Ok(p.angular().fixed(&p.panels()).finish(h))
}

/// Validated input: the geometry (`None` for a zero-area triangle) and `c`.
fn prepare(
    g: &Gaussian,
    tri: &Triangle,
    x: Point,
    h: Real,
) -> Result<Option<(Geometry, Real)>, IntegralError> {
    let u = normalize(tri, x, h)?;
    if !(g.c.is_finite() && g.c > 0.0) {
        return Err(IntegralError::BadSupport { h: h / g.c });
    }
    Ok(Geometry::new(tri, x, h, u).map(|geo| (geo, g.c)))
}

struct GaussPolar<'a> {
    geo: &'a Geometry,
    c: Real,
    theta: &'static Rule,
    r: &'static Rule,
}

impl<'a> GaussPolar<'a> {
    fn new(geo: &'a Geometry, c: Real, theta_order: usize) -> Self {
        GaussPolar {
            geo,
            c,
            theta: gauss_legendre::rule(theta_order),
            r: gauss_legendre::rule(R_ORDER),
        }
    }

    fn angular(&self) -> Angular<'_, Self> {
        Angular {
            rays: self,
            theta: self.theta,
            geo: self.geo,
        }
    }

    /// Angular panels covering the full circle of directions.
    fn panels(&self) -> Vec<Panel> {
        let mut dirs = angular::vertex_directions(self.geo, 3);
        for &(n, c) in &self.geo.edges {
            // Grade towards the pole of the chord end r = c/(n·e) when the edge's line passes
            // within 8/c of the particle (in units of the kernel width).
            let ds = c.abs() * self.c;
            if c != 0.0 && ds < 8.0 {
                angular::graded_towards_edge(&mut dirs, n, c, (ds / 16.0).max(1e-18));
            }
        }
        angular::panels(dirs)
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
            // −w'(r)·û: the gradient with respect to the particle.
            accumulate(acc, node * wv, node * 2.0 * c2 * r * wv, e, lam);
        }
    }
}

impl Rays for GaussPolar<'_> {
    /// Adds `weight · ∫ f(r e) r dr` over the chord of direction `e`, where the Gaussian has
    /// not underflowed.
    fn ray(&self, e: [Real; 2], weight: Real, acc: &mut Acc) {
        let Some((lo, hi)) = angular::chord(self.geo, e, Real::INFINITY) else {
            return;
        };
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
    fn fixed_order_converges_to_adaptive() {
        let t = Triangle::from([[0.1, -0.3], [0.9, 0.2], [-0.2, 0.7]]);
        let x = Point::new(0.2, 0.1);
        for c in [0.5, 2.5, 10.0] {
            let a = integrate(&g(c), &t, x, 0.8, 1e-15).unwrap();
            let f = polar_gauss(&g(c), &t, x, 0.8, 40).unwrap();
            assert!(f.converged && f.error_estimate == 0.0);
            assert!((a.m0 - f.m0).abs() < 1e-14, "{c}");
            for i in 0..3 {
                assert!((a.v[i] - f.v[i]).abs() < 1e-14, "{c}");
                assert!(((a.g[i] - f.g[i]) * 0.8 / c).norm() < 1e-14, "{c}");
            }
            // A low order is cheaper and less accurate.
            let coarse = polar_gauss(&g(c), &t, x, 0.8, 2).unwrap();
            assert!(coarse.rays < f.rays);
        }
    }

    #[test]
    fn invalid_parameter_is_an_error() {
        let t = Triangle::from([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        for c in [0.0, -1.0, Real::NAN, Real::INFINITY] {
            assert!(integrate(&g(c), &t, Point::origin(), 1.0, 1e-15).is_err());
            assert!(polar_gauss(&g(c), &t, Point::origin(), 1.0, 8).is_err());
        }
        let flat = Triangle::from([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]);
        let r = integrate(&g(1.0), &flat, Point::origin(), 1.0, 1e-15).unwrap();
        assert_eq!(r.m0, 0.0);
    }
}
