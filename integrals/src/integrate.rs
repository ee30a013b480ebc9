//! The public entry points: one particle against one triangle.
//!
//! Every entry point validates its input, moves to the particle's frame with unit support
//! (`u = (x' − x)/h`, docs/design.md §1, paper eq. 13), classifies the triangle ([`Situation`]),
//! and evaluates only the primitives its caller needs through the edge reduction of
//! [`crate::edge`].

// (`unsafe`: the calls into the lanes, each after `simd::lanes()`.)
#![allow(unsafe_code)]

use crate::dd::DD;
use crate::edge::{self, Primitives, Terms, V2};
use crate::error::IntegralError;
use crate::fast::{self, Status};
use crate::frame::{normalize, Normalized};
use crate::geometry::{classify, Situation, Triangle};
use crate::kernel::Kernel;
use crate::math::{Point, Real, Vector};
use crate::results::{Precision, TriangleIntegrals, ValueGradient};
use crate::scalar::Scalar;
use crate::simd;
use crate::{reject, sliver, small_element};

/// The locally accurate direct forms, where they apply: small elements
/// ([`crate::small_element`]) and slivers ([`crate::sliver`]).
///
/// [`Precision::Fast`] leaves grazing caps to the closed forms: they are common in a
/// simulation (every particle within 0.05 h of a wall's reach), their answers are below
/// ~1e-6, and the closed forms' absolute error there is far below `Fast`'s.
fn direct<K: Kernel>(n: &Normalized, precision: Precision) -> Option<small_element::Weights> {
    let caps = precision == Precision::Exact;
    small_element::integrate::<K>(n, caps).or_else(|| sliver::integrate::<K>(n))
}

/// The primitives in scalar type `T` (`DD` or `f64`), `None` when every integral is zero.
fn primitives_in<K: Kernel, T: Scalar>(
    n: &Option<Normalized>,
    terms: Terms,
    lift: impl Fn(DD) -> T,
) -> Option<Primitives<T>> {
    let n = n.as_ref()?;
    match classify(&n.u) {
        Situation::Degenerate | Situation::Outside => None,
        Situation::ContainsSupport => Some(Primitives::full_support::<K>()),
        Situation::Crossing => {
            let u = n.u_dd.map(|p| p.map(&lift));
            let w = n.w_dd.map(|p| p.map(&lift));
            Some(edge::triangle::<K, T>(&u, &w, terms))
        }
    }
}

fn primitives<K: Kernel>(
    n: &Option<Normalized>,
    terms: Terms,
    precision: Precision,
) -> Option<Primitives<DD>> {
    match precision {
        Precision::Exact => primitives_in::<K, DD>(n, terms, |x| x),
        Precision::Fast => primitives_in::<K, f64>(n, terms, DD::to_f64).map(|p| Primitives {
            m0: DD::from_f64(p.m0),
            m1: p.m1.map(DD::from_f64),
            g0: p.g0.map(DD::from_f64),
            g1: p.g1.map(DD::from_f64),
        }),
    }
}

/// `M0 = ∫_T W(x − x', h) dx'` only: the cheapest entry point (boundary density).
///
/// # Example
/// ```
/// use integrals::{Triangle, kernels::Wendland4};
/// use nalgebra::Point2;
/// let tri = Triangle::new(Point2::new(-5.0, -5.0), Point2::new(5.0, -5.0), Point2::new(0.0, 5.0));
/// let m0 = integrals::value::<Wendland4>(&tri, Point2::new(0.0, -1.0), 0.5)?;
/// assert_eq!(m0, 1.0); // the triangle contains the whole support
/// # Ok::<(), integrals::IntegralError>(())
/// ```
pub fn value<K: Kernel>(tri: &Triangle, x: Point, h: Real) -> Result<Real, IntegralError> {
    value_with::<K>(tri, x, h, Precision::Exact)
}

/// [`value`] with a chosen [`Precision`].
#[inline]
pub fn value_with<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<Real, IntegralError> {
    if reject::outside_support(tri, x, h) {
        return Ok(0.0);
    }
    value_with_full::<K>(tri, x, h, precision)
}

fn value_with_full<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<Real, IntegralError> {
    let (lanes, precision) = lanes_and_precision(precision);
    if precision == Precision::Exact && fast::checked_applies::<K>() && lanes {
        // SAFETY: the CPU runs the lanes (`lanes`, from `simd::lanes`).
        let c = unsafe { fast::checked::checked::<K, { Terms::VALUE.bits() }>(tri, x, h) };
        let m0 = c.p.m0.to_f64();
        // (No gradient: its check always holds.)
        if m0.is_finite() && settled(&c, Real::INFINITY, 0.0) {
            return Ok(m0);
        }
    }
    if precision == Precision::Fast && lanes {
        // SAFETY: the CPU runs the lanes (`lanes`, from `simd::lanes`).
        let f = unsafe { fast::fast_or_none::<K, { Terms::VALUE.bits() }>(tri, x, h) };
        match f.status {
            Status::Zero => return Ok(0.0),
            Status::Disc => return Ok(1.0),
            Status::Edges if f.p.m0.is_finite() => return Ok(f.p.m0),
            _ => {}
        }
    }
    let n = normalize(tri, x, h)?;
    let m0 = match n.as_ref().and_then(|n| direct::<K>(n, precision)) {
        Some((v, _)) => (v[0] + v[1] + v[2]).to_f64(),
        None => primitives::<K>(&n, Terms::VALUE, precision).map_or(0.0, |p| p.m0.to_f64()),
    };
    if m0.is_finite() {
        Ok(m0)
    } else {
        Err(IntegralError::Overflow)
    }
}

/// `M0` and `G0`: what a field that is constant over the triangle needs (e.g. boundary pressure
/// with one value per triangle, paper eq. 53).
pub fn value_and_gradient<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
) -> Result<ValueGradient, IntegralError> {
    value_and_gradient_with::<K>(tri, x, h, Precision::Exact)
}

/// [`value_and_gradient`] with a chosen [`Precision`].
#[inline]
pub fn value_and_gradient_with<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<ValueGradient, IntegralError> {
    if reject::outside_support(tri, x, h) {
        return Ok(ValueGradient {
            value: 0.0,
            gradient: Vector::zeros(),
        });
    }
    value_and_gradient_with_full::<K>(tri, x, h, precision)
}

fn value_and_gradient_with_full<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<ValueGradient, IntegralError> {
    let r = value_and_gradient_inner::<K>(tri, x, h, precision)?;
    // Gradients carry 1/h: with h near the bottom of the f64 range they can overflow.
    if r.gradient.x.is_finite() && r.gradient.y.is_finite() {
        Ok(r)
    } else {
        Err(IntegralError::Overflow)
    }
}

fn value_and_gradient_inner<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<ValueGradient, IntegralError> {
    let (lanes, precision) = lanes_and_precision(precision);
    if precision == Precision::Exact && fast::checked_applies::<K>() && lanes {
        // SAFETY: the CPU runs the lanes (`lanes`, from `simd::lanes`).
        let c = unsafe { fast::checked::checked::<K, { Terms::VALUE_GRADIENT.bits() }>(tri, x, h) };
        let hg = c.p.g0[0].hi.abs().max(c.p.g0[1].hi.abs());
        let r = ValueGradient {
            value: c.p.m0.to_f64(),
            gradient: Vector::new(c.p.g0[0].to_f64(), c.p.g0[1].to_f64()) / h,
        };
        let finite = (r.value + r.gradient.x + r.gradient.y).is_finite();
        if finite && settled(&c, hg, 0.0) {
            return Ok(r);
        }
    }
    if precision == Precision::Fast && lanes {
        // SAFETY: the CPU runs the lanes (`lanes`, from `simd::lanes`).
        let f = unsafe { fast::fast_or_none::<K, { Terms::VALUE_GRADIENT.bits() }>(tri, x, h) };
        let p = &f.p;
        match f.status {
            Status::Zero => {
                return Ok(ValueGradient {
                    value: 0.0,
                    gradient: Vector::zeros(),
                })
            }
            Status::Disc => {
                return Ok(ValueGradient {
                    value: 1.0,
                    gradient: Vector::zeros(),
                })
            }
            Status::Edges if (p.m0 + p.g0[0] + p.g0[1]).is_finite() => {
                return Ok(ValueGradient {
                    value: p.m0,
                    gradient: Vector::new(p.g0[0], p.g0[1]) / h,
                })
            }
            _ => {}
        }
    }
    let n = normalize(tri, x, h)?;
    if let Some((v, g)) = n.as_ref().and_then(|n| direct::<K>(n, precision)) {
        let sum = |c: usize| (g[0][c] + g[1][c] + g[2][c]).to_f64() / h;
        return Ok(ValueGradient {
            value: (v[0] + v[1] + v[2]).to_f64(),
            gradient: Vector::new(sum(0), sum(1)),
        });
    }
    Ok(
        match primitives::<K>(&n, Terms::VALUE_GRADIENT, precision) {
            None => ValueGradient {
                value: 0.0,
                gradient: Vector::zeros(),
            },
            Some(p) => ValueGradient {
                value: p.m0.to_f64(),
                gradient: Vector::new(p.g0[0].to_f64(), p.g0[1].to_f64()) / h,
            },
        },
    )
}

/// The full barycentric set: `Vᵢ`, `Gᵢ`, `M0`, `G0` (paper eqs. 23–26, all nine terms).
///
/// # Example
/// ```
/// use integrals::{Triangle, TriangleIntegrals, kernels::Wendland4};
/// use nalgebra::Point2;
/// let tri = Triangle::new(Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, 1.0));
/// let r: TriangleIntegrals = integrals::integrate::<Wendland4>(&tri, Point2::new(0.2, 0.3), 0.5)?;
/// let v = r.value_weights();
/// assert!((v[0] + v[1] + v[2] - r.value()).abs() < 1e-15);
/// # Ok::<(), integrals::IntegralError>(())
/// ```
pub fn integrate<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
) -> Result<TriangleIntegrals, IntegralError> {
    integrate_with::<K>(tri, x, h, Precision::Exact)
}

/// [`integrate`] with a chosen [`Precision`].
#[inline]
pub fn integrate_with<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<TriangleIntegrals, IntegralError> {
    if reject::outside_support(tri, x, h) {
        return Ok(TriangleIntegrals::zero());
    }
    integrate_with_full::<K>(tri, x, h, precision)
}

fn integrate_with_full<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<TriangleIntegrals, IntegralError> {
    let (lanes, precision) = lanes_and_precision(precision);
    if precision == Precision::Exact && fast::checked_applies::<K>() && lanes {
        // SAFETY: the CPU runs the lanes (`lanes`, from `simd::lanes`).
        let c = unsafe { fast::checked::checked::<K, { Terms::ALL.bits() }>(tri, x, h) };
        match c.status {
            Status::Zero => return Ok(TriangleIntegrals::zero()),
            Status::Disc | Status::Edges => {
                // SAFETY: as above.
                let (r, k) = unsafe { fast::checked::barycentric(&c, h) };
                let hg = r.g.iter().fold(r.g0.amax(), |m, g| m.max(g.amax())) * h;
                if r.is_finite() && settled(&c, hg, k) {
                    return Ok(r);
                }
            }
            Status::Fallback => {}
        }
    }
    if precision == Precision::Fast && lanes {
        // SAFETY: the CPU runs the lanes (`lanes`, from `simd::lanes`).
        let f = unsafe { fast::fast_or_none::<K, { Terms::ALL.bits() }>(tri, x, h) };
        match f.status {
            Status::Zero => return Ok(TriangleIntegrals::zero()),
            Status::Disc => {
                let p = Primitives::<f64>::full_support::<K>();
                return Ok(barycentric_f64(&p, &f.corners, h));
            }
            Status::Edges => {
                // (Never non-finite in the fast path's range; if it were, the general path
                // decides.)
                let r = barycentric_f64(&f.p, &f.corners, h);
                if r.is_finite() {
                    return Ok(r);
                }
            }
            _ => {}
        }
    }
    let r = integrate_inner::<K>(tri, x, h, precision)?;
    let finite = |g: &Vector| g.x.is_finite() && g.y.is_finite();
    // Gradients carry 1/h: with h near the bottom of the f64 range they can overflow.
    if r.g.iter().all(finite) && finite(&r.g0) {
        Ok(r)
    } else {
        Err(IntegralError::Overflow)
    }
}

fn integrate_inner<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    precision: Precision,
) -> Result<TriangleIntegrals, IntegralError> {
    let n = normalize(tri, x, h)?;
    if let Some((v, g)) = n.as_ref().and_then(|n| direct::<K>(n, precision)) {
        let sum = |c: usize| (g[0][c] + g[1][c] + g[2][c]).to_f64() / h;
        return Ok(TriangleIntegrals {
            v: v.map(DD::to_f64),
            g: g.map(|gi| Vector::new(gi[0].to_f64(), gi[1].to_f64()) / h),
            m0: (v[0] + v[1] + v[2]).to_f64(),
            g0: Vector::new(sum(0), sum(1)),
        });
    }
    let (Some(p), Some(n)) = (primitives::<K>(&n, Terms::ALL, precision), n) else {
        return Ok(TriangleIntegrals::zero());
    };
    // λᵢ is scale invariant: form αᵢ, βᵢ from vertices scaled by a power of two (exact) so
    // that cross products cannot overflow, then undo the scale on βᵢ.
    let size = n
        .u_dd
        .iter()
        .chain(&n.w_dd)
        .flatten()
        .map(|c| c.hi.abs())
        .fold(0.0, f64::max);
    let k = crate::math::scale_for(size);
    let kd = DD::from_f64(k);
    let u = n.u_dd.map(|p| p.map(|c| c * kd));
    let w = n.w_dd.map(|p| p.map(|c| c * kd));
    let cross = |a: V2<DD>, b: V2<DD>| a[0] * b[1] - a[1] * b[0];
    let area2 = cross(w[0], [-w[2][0], -w[2][1]]);
    // λᵢ(u) = αᵢ + βᵢ·u (docs/design.md §1), all in double-double, with the opposite edge
    // b − a = w[i+1] taken from the input coordinates: αᵢ = (a × b)/2A = (a × w)/2A.
    let alpha = [0, 1, 2].map(|i| cross(u[(i + 1) % 3], w[(i + 1) % 3]) / area2);
    let beta = [0, 1, 2].map(|i| {
        let wi = w[(i + 1) % 3];
        [-(wi[1] * kd) / area2, (wi[0] * kd) / area2]
    });
    let (v, g) = edge::barycentric(&p, alpha, beta);
    Ok(TriangleIntegrals {
        v: v.map(DD::to_f64),
        g: g.map(|gi| Vector::new(gi[0].to_f64(), gi[1].to_f64()) / h),
        m0: p.m0.to_f64(),
        g0: Vector::new(p.g0[0].to_f64(), p.g0[1].to_f64()) / h,
    })
}

/// Whether the CPU runs the lanes (`simd::lanes`, asked once per pair), and the precision the
/// entry points compute at: as asked, but without the lanes `Fast` has no fast path, and the
/// general path in `f64` would not keep `Fast`'s documented bound on huge triangles: it takes
/// the default precision's double-double path, right to the last digits.
#[inline(always)]
fn lanes_and_precision(precision: Precision) -> (bool, Precision) {
    let lanes = simd::lanes();
    (lanes, if lanes { precision } else { Precision::Exact })
}

/// Whether the default precision's double-double path ([`fast::checked::checked`]) settles
/// the pair: zero or the whole disc (exact), or chords whose terms' magnitudes
/// (`Checked::scale`, times `1 + k` for the barycentric weights, `k` their amplification)
/// leave the default precision's digits after the double-double cancellation: with an error
/// below `2⁻⁹⁶` of them (about 200 roundings of `2⁻¹⁰⁴`), within 2e-15 (`V`, `M0`) and 1e-14
/// (`h·G`) absolute and 1e-12 relative to `M0` (`∫_T|W|` for these non-negative kernels) and
/// to `hg`, the largest `h|G|` (at most `h∫_T|∇W|`; infinite for `M0` alone). Else the
/// general path.
fn settled(c: &fast::checked::Checked, hg: Real, k: Real) -> bool {
    settled_parts(c.status, c.scale, c.p.m0.hi, hg, k)
}

/// [`settled`] from a result's parts: its status, the magnitudes of its terms and `M0`.
#[inline]
pub(crate) fn settled_parts(status: Status, scale: [Real; 2], m0: Real, hg: Real, k: Real) -> bool {
    // 2⁻⁹⁶.
    const EPS_DD: Real = 1.0 / (1u128 << 96) as Real;
    let within = |e: Real, abs: Real, size: Real| e <= abs && e <= 1e-12 * size.max(1e-20);
    match status {
        Status::Zero | Status::Disc => true,
        Status::Edges => {
            let [ev, eg] = scale.map(|s| EPS_DD * s * (1.0 + k));
            within(ev, 2e-15, m0.abs()) && within(eg, 1e-14, hg)
        }
        Status::Fallback => false,
    }
}

/// The barycentric set from `f64` primitives (the fast path): `Vᵢ = αᵢ M0 + βᵢ·M1`,
/// `h Gᵢ = αᵢ G0 + G1 βᵢ` with `λᵢ(u) = αᵢ + βᵢ·u` (docs/design.md §1); for a huge triangle the
/// `αᵢ` from the input coordinates (the corners' [`fast::vertex_crosses`]).
#[inline(always)]
fn barycentric_f64(p: &Primitives<Real>, c: &fast::Corners, h: Real) -> TriangleIntegrals {
    let (u, w) = (&c.u, &c.w);
    let cross = crate::scalar::cross::<Real>;
    // (A product, not a quotient: `1/h` is exact for the powers of two and within an ulp
    // otherwise, far inside the fast path's error.)
    let ih = 1.0 / h;
    let (cr, area2) = c.huge.unwrap_or_else(|| {
        (
            [cross(u[0], w[0]), cross(u[1], w[1]), cross(u[2], w[2])],
            cross(w[0], [-w[2][0], -w[2][1]]),
        )
    });
    let (alpha, beta) = edge::barycentric_coefficients(cr, w, 1.0 / area2);
    let (v, hg) = edge::barycentric(p, alpha, beta);
    let mut g = [Vector::zeros(); 3];
    for i in 0..3 {
        g[i] = Vector::new(hg[i][0], hg[i][1]) * ih;
    }
    TriangleIntegrals {
        v,
        g,
        m0: p.m0,
        g0: Vector::new(p.g0[0], p.g0[1]) * ih,
    }
}
