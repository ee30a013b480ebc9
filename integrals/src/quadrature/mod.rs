//! Reference quadrature: the same integrals as [`crate::integrate`], computed numerically and
//! independently of the closed forms.
//!
//! Nothing here uses the generated antiderivatives, the edge reduction, or the barycentric
//! algebra of the closed forms (`Vᵢ = αᵢ M0 + βᵢ·M1`, …): every output is integrated directly
//! from its definition (docs/design.md §1),
//! ```text
//! Vᵢ   = ∫_T λᵢ W          M0 = ∫_T W          (λᵢ evaluated pointwise)
//! h·Gᵢ = ∫_T λᵢ h∇ₓW       h·G0 = ∫_T h∇ₓW     ∇ₓW(x − x') = C/h³ k'(r/h) (x − x')/r
//! ```
//! and `M0`, `G0` are integrated as quantities of their own, not summed from the weights. The
//! kernel enters only through its point values `w = C k`, `w' = C k'` and its breakpoints:
//! by default rebuilt from the declaration ([`shape::Shape`], well conditioned), optionally the
//! generated [`Kernel::w`] / [`Kernel::dw`] ([`KernelValues`]).
//!
//! # Method
//! Normalised coordinates `u = (x' − x)/h` (particle at the origin, unit support).
//!
//! **Polar** (the general case), `u = r (cos θ, sin θ)` about the particle:
//! ```text
//! ∫_T f(u) du = ∫ dθ ∫_{r_lo(θ)}^{r_hi(θ)} f(r e(θ)) r dr,     r_hi ≤ 1 (support)
//! ```
//! with `[r_lo(θ), r_hi(θ)]` the chord of the ray through the triangle, from its three
//! half-plane constraints (`r_lo > 0` when the particle is outside the triangle).
//! - The circle of directions is cut into angular panels at every vertex direction and every
//!   direction where an edge's line crosses the support or a breakpoint circle; inside a panel
//!   the chord ends are analytic in `θ` and the circles between them do not change. Edges
//!   passing close to the particle get extra cuts graded geometrically towards the edge's
//!   direction (the pole of `r = c/cos(θ − θₙ)`).
//! - In `r`, each chord is cut at the breakpoint circles and each piece (a polynomial times the
//!   linear `λᵢ` times `r`) is integrated exactly by Gauss–Legendre ([`Options::r_order`]).
//! - In `θ`, Gauss–Legendre of [`Options::theta_order`] points with global adaptive bisection
//!   (as QUADPACK's QAG): the segment whose halves disagree most with the whole is split next,
//!   until the summed disagreements are below [`Options::tol`] times `∫|W|` (for `V`, `M0`)
//!   and `h∫|∇W|` (for `h·G`, `h·G0`). Segments already at rounding-noise level are retired.
//!   Angles in a panel are offsets from its first direction, so tiny angular ranges keep their
//!   relative precision.
//!
//! **Direct** (small triangles away from the particle, inside one zone between circles, where
//! `W` is smooth over the whole triangle; or tiny ones, diameter ≤ 1e-3 h, anywhere outside the
//! particle): collapsed (Duffy) tensor Gauss–Legendre over the triangle in its own barycentric
//! coordinates, with adaptive subdivision into four, and `1 − |u|` from double-double near the
//! support edge. This keeps *relative* accuracy for tiny triangles, which polar coordinates
//! about a distant particle cannot (the chord `r_hi − r_lo` is a difference of two `O(|u|)`
//! numbers).
//!
//! The geometry comes from the exact inputs: the area by an exact orientation test, edge
//! vectors and edge-line offsets in double-double (error-free transformations), so huge
//! triangles whose edges pass near the particle, slivers and tiny triangles stay accurate.
//!
//! # Accuracy
//! Against the 25-digit fixtures (`tests/tests/quadrature_vs_fixtures.rs`, all 16 categories,
//! six kernels): absolute errors ≤ 1.2e-15 on `V` and `h·G` everywhere, exact zeros outside the
//! support, scaled errors (docs/design.md §3) ≤ 6e-14 on the ordinary categories. Typical cost:
//! about 1000 rays (a few hundred µs) per triangle.
//!
//! # Example
//! ```
//! use integrals::{Triangle, kernels::Wendland4, quadrature};
//! use nalgebra::Point2;
//! let tri = Triangle::new(Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, 1.0));
//! let x = Point2::new(0.2, 0.3);
//! let q = quadrature::integrate::<Wendland4>(&tri, x, 0.5, 1e-15)?;
//! let r = integrals::integrate::<Wendland4>(&tri, x, 0.5)?;
//! assert!((q.value() - r.value()).abs() < 1e-14);
//! assert!(q.converged);
//! # Ok::<(), integrals::IntegralError>(())
//! ```

mod angular;
mod dd;
mod direct;
#[doc(inline)]
pub use crate::gauss_legendre;
pub mod gaussian;
mod polar;
pub mod shape;

use crate::error::IntegralError;
use crate::geometry::Triangle;
use crate::kernel::Kernel;
use crate::math::{Point, Real, Vector};
use shape::Shape;

/// Where the quadrature takes the kernel's point values `w(q)`, `w'(q)` from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelValues {
    /// Rebuilt from the declaration in [`Kernel::INFO`] in a well-conditioned form
    /// ([`Shape`]: Chebyshev per piece, powers of `1 − q` near the support edge).
    #[default]
    Declared,
    /// The generated [`Kernel::w`] / [`Kernel::dw`] (expanded monomials, Horner). Their
    /// rounding limits the quadrature to about `1e-12` for `wendland6`.
    Generated,
}

/// Integrals of one particle against one triangle computed by [quadrature](self).
///
/// Same quantities and units as [`crate::TriangleIntegrals`], plus the absolute integrals used
/// by the scaled error measures of docs/design.md §3 and diagnostics of the quadrature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// `Vᵢ = ∫_T λᵢ W` (dimensionless), one per vertex as given.
    pub v: [Real; 3],
    /// `Gᵢ = ∫_T λᵢ ∇ₓW` (units 1/h), one per vertex as given.
    pub g: [Vector; 3],
    /// `M0 = ∫_T W`, integrated on its own.
    pub m0: Real,
    /// `G0 = ∫_T ∇ₓW` (units 1/h), integrated on its own.
    pub g0: Vector,
    /// `∫_T |W|`.
    pub abs_v: Real,
    /// `∫_T |∇ₓW|` (units 1/h).
    pub abs_g: Real,
    /// Sum over the final segments of the largest component difference between a segment and
    /// its halves (dimensionless: `V` and `h·G`). A pessimistic bound on the error of what is
    /// returned (the halves); `0` for [`polar_gauss`] (no estimate).
    pub error_estimate: Real,
    /// Number of integration cells finally used (angular segments, or sub-triangles).
    pub panels: usize,
    /// Number of kernel-evaluating nodes at the outer level (rays in polar coordinates, points
    /// for the direct rule).
    pub rays: usize,
    /// `false` if some cell hit [`Options::max_depth`] or the budget [`Options::max_rays`]
    /// before meeting the tolerance.
    pub converged: bool,
}

impl Reference {
    /// `Vᵢ`, as [`crate::TriangleIntegrals::value_weights`].
    pub fn value_weights(&self) -> [Real; 3] {
        self.v
    }
    /// `Gᵢ`, as [`crate::TriangleIntegrals::gradient_weights`].
    pub fn gradient_weights(&self) -> [Vector; 3] {
        self.g
    }
    /// `M0`, as [`crate::TriangleIntegrals::value`].
    pub fn value(&self) -> Real {
        self.m0
    }
    /// `G0`, as [`crate::TriangleIntegrals::gradient`].
    pub fn gradient(&self) -> Vector {
        self.g0
    }

    fn zero() -> Self {
        Reference {
            v: [0.0; 3],
            g: [Vector::zeros(); 3],
            m0: 0.0,
            g0: Vector::zeros(),
            abs_v: 0.0,
            abs_g: 0.0,
            error_estimate: 0.0,
            panels: 0,
            rays: 0,
            converged: true,
        }
    }
}

/// Parameters of the adaptive quadrature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Relative tolerance: refinement stops when the summed error estimates of `V` (and `M0`)
    /// are below `tol·∫_T|W|` and those of `h·G` (and `h·G0`) below `tol·h∫_T|∇W|`.
    pub tol: Real,
    /// Gauss–Legendre order in `θ` per angular segment (polar method).
    pub theta_order: usize,
    /// Gauss–Legendre order in `r` per radial piece (polar method); `None` picks the smallest
    /// order that is exact for the kernel's polynomial degree.
    pub r_order: Option<usize>,
    /// Maximum bisection depth of an angular panel (subdivision depth of the direct method is
    /// capped at a quarter of it).
    pub max_depth: u32,
    /// Budget of rays (angular nodes) for one triangle; refinement stops, with
    /// `converged = false`, beyond it.
    pub max_rays: usize,
    /// Source of the kernel's point values.
    pub kernel_values: KernelValues,
    /// Allow the direct method for small triangles in a smooth zone (else always polar).
    pub direct: bool,
    /// Absolute error estimates (dimensionless, `V` and `h·G`) below this are never refined,
    /// whatever the relative tolerance: it bounds the work on triangles whose answers are far
    /// below any meaningful size (docs/design.md §3 asks for `1e-32` absolute below `1e-20`).
    pub abs_floor: Real,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tol: 1e-15,
            theta_order: 16,
            r_order: None,
            max_depth: 60,
            max_rays: 250_000,
            kernel_values: KernelValues::Declared,
            direct: true,
            abs_floor: 1e-34,
        }
    }
}

/// Adaptive reference quadrature with relative tolerance `tol` (see [`Options`]; the other
/// options default). Invalid input gives the same errors as [`crate::integrate`]; a zero-area
/// triangle gives exact zeros.
pub fn integrate<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    tol: Real,
) -> Result<Reference, IntegralError> {
    integrate_with::<K>(
        tri,
        x,
        h,
        &Options {
            tol,
            ..Options::default()
        },
    )
}

/// Adaptive reference quadrature with explicit [`Options`].
pub fn integrate_with<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    opts: &Options,
) -> Result<Reference, IntegralError> {
    let u = normalize(tri, x, h)?;
    let Some(geo) = Geometry::new(tri, x, h, u) else {
        return Ok(Reference::zero());
    };
    let values = Values::<K>::new(opts.kernel_values);
    let out = if opts.direct && direct::applicable::<K>(&geo) {
        direct::adaptive(&geo, &values, opts)
    } else {
        polar::Polar::new(&geo, &values, opts.theta_order, opts.r_order).adaptive(opts)
    };
    Ok(out.finish(h))
}

/// Fixed-order polar quadrature, no adaptivity: each angular panel (cut as described in the
/// [module docs](self)) gets one Gauss–Legendre rule of `theta_order` points, each radial piece
/// one of `r_order` points (`None`: exact for the kernel's degree). For speed-versus-error
/// studies; `error_estimate` is 0.
///
/// Panics if an order is 0 or above [`gauss_legendre::MAX_ORDER`].
pub fn polar_gauss<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    theta_order: usize,
    r_order: Option<usize>,
) -> Result<Reference, IntegralError> {
    let u = normalize(tri, x, h)?;
    let Some(geo) = Geometry::new(tri, x, h, u) else {
        return Ok(Reference::zero());
    };
    let values = Values::<K>::new(KernelValues::Declared);
    Ok(polar::Polar::new(&geo, &values, theta_order, r_order)
        .fixed()
        .finish(h))
}

/// Components accumulated along the way: `V₀..V₂`, `h·G` (6), `M0`, `h·G0` (2), `∫|W|`,
/// `h∫|∇W|`.
const N: usize = 14;
const IV: usize = 0;
const IG: usize = 3;
const IM0: usize = 9;
const IG0: usize = 10;
const IABSV: usize = 12;
const IABSG: usize = 13;
/// The components of `V` and `M0`, and those of `h·G` and `h·G0`.
const V_COMPONENTS: [usize; 4] = [IV, IV + 1, IV + 2, IM0];
const G_COMPONENTS: [usize; 8] = [IG, IG + 1, IG + 2, IG + 3, IG + 4, IG + 5, IG0, IG0 + 1];

/// Rounding-noise level of one cell's estimates, relative to its own `∫|f|` (times the
/// conditioning [`Geometry::kappa`] of the barycentric coordinates in the polar method): a
/// cell whose halves agree with the whole to this is not refined further.
const NOISE: Real = 32.0 * Real::EPSILON;

/// A split whose halves' error estimates sum to more than this fraction of their parent's
/// made no progress; after [`MAX_STALLS`] such splits in a row the estimate is taken to be
/// rounding noise (of chord ends or node positions) and the cell is not split again.
/// Truncation errors shrink by `1/2` per split at worst (a jump), `1/4` for a kink, far more
/// when smooth.
const STALL_RATIO: Real = 0.75;
const MAX_STALLS: u8 = 3;

type Acc = [Real; N];

fn add(acc: &mut Acc, x: &Acc) {
    for (a, b) in acc.iter_mut().zip(x) {
        *a += b;
    }
}

/// `(err_v, err_g)`: the largest deviations of `value` from `whole` over the `V`/`M0` and the
/// `h·G`/`h·G0` components.
fn deviation(value: &Acc, whole: &Acc) -> (Real, Real) {
    let dev = |k: &usize| (value[*k] - whole[*k]).abs();
    (
        V_COMPONENTS.iter().map(dev).fold(0.0, Real::max),
        G_COMPONENTS.iter().map(dev).fold(0.0, Real::max),
    )
}

/// What a method returns before scaling by `h`.
struct Outcome {
    acc: Acc,
    error_estimate: Real,
    panels: usize,
    rays: usize,
    converged: bool,
}

impl Outcome {
    fn finish(&self, h: Real) -> Reference {
        let acc = &self.acc;
        let mut r = Reference::zero();
        for i in 0..3 {
            r.v[i] = acc[IV + i];
            r.g[i] = Vector::new(acc[IG + 2 * i], acc[IG + 2 * i + 1]) / h;
        }
        r.m0 = acc[IM0];
        r.g0 = Vector::new(acc[IG0], acc[IG0 + 1]) / h;
        r.abs_v = acc[IABSV];
        r.abs_g = acc[IABSG] / h;
        r.error_estimate = self.error_estimate;
        r.panels = self.panels;
        r.rays = self.rays;
        r.converged = self.converged;
        r
    }
}

/// The kernel's point values `(w(q), w'(q))`.
struct Values<K> {
    /// `None`: the generated `K::w`, `K::dw`.
    shape: Option<&'static Shape>,
    _k: std::marker::PhantomData<K>,
}

impl<K: Kernel> Values<K> {
    fn new(which: KernelValues) -> Self {
        Values {
            shape: match which {
                KernelValues::Declared => Some(Shape::of::<K>()),
                KernelValues::Generated => None,
            },
            _k: std::marker::PhantomData,
        }
    }

    /// `(w(q), w'(q))`; `t = 1 − q`, possibly more accurate than `1 − q` rounded.
    #[inline]
    fn at(&self, q: Real, t: Real) -> (Real, Real) {
        match self.shape {
            Some(s) => s.w_dw(q, t),
            None => (K::w(q), K::dw(q)),
        }
    }

    /// The highest polynomial degree of the kernel's pieces.
    fn degree(&self) -> usize {
        Shape::of::<K>().degree()
    }

    /// Adds one node: `weight·(λᵢ w, −λᵢ w' û, w, −w' û, |w|, |w'|)` at distance `r`
    /// (`t = 1 − r`) in direction `(ex, ey)` (unit), with barycentric coordinates `lam`.
    #[inline]
    fn add_node(&self, acc: &mut Acc, weight: Real, r: [Real; 2], e: [Real; 2], lam: [Real; 3]) {
        let (w0, w1) = self.at(r[0], r[1]);
        // −w'(r)·(u/|u|): the gradient with respect to the particle (x − x' = −h u).
        accumulate(acc, weight * w0, -weight * w1, e, lam);
    }
}

/// Adds one node of value `f = weight·w` and gradient magnitude `gm = −weight·w'` in direction
/// `e` (unit), with barycentric coordinates `lam`: `(λᵢ f, λᵢ gm e, f, gm e, |f|, |gm|)`.
#[inline]
fn accumulate(acc: &mut Acc, f: Real, gm: Real, e: [Real; 2], lam: [Real; 3]) {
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

/// `(vᵢ − x)/h`, validated like [`crate::integrate`] (own implementation).
fn normalize(tri: &Triangle, x: Point, h: Real) -> Result<[Point; 3], IntegralError> {
    for value in [x.x, x.y] {
        if !value.is_finite() {
            return Err(IntegralError::NonFiniteCoordinate { what: "x", value });
        }
    }
    const NAMES: [&str; 3] = ["tri[0]", "tri[1]", "tri[2]"];
    for (v, what) in tri.vertices.iter().zip(NAMES) {
        for value in [v.x, v.y] {
            if !value.is_finite() {
                return Err(IntegralError::NonFiniteCoordinate { what, value });
            }
        }
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(IntegralError::BadSupport { h });
    }
    let mut u = [Point::origin(); 3];
    for (ui, v) in u.iter_mut().zip(&tri.vertices) {
        *ui = Point::new((v.x - x.x) / h, (v.y - x.y) / h);
        if !(ui.x.is_finite() && ui.y.is_finite()) {
            return Err(IntegralError::Overflow);
        }
    }
    Ok(u)
}

fn cross(a: Vector, b: Vector) -> Real {
    a.x * b.y - a.y * b.x
}

/// The triangle in normalised coordinates, with what both methods need.
struct Geometry {
    /// Vertices `(vᵢ − x)/h`, as given (rounded).
    u: [Vector; 3],
    /// `(v₀ − x)/h` in double-double.
    u0: [dd::Dd; 2],
    /// `(v₁ − v₀)/h` and `(v₂ − v₀)/h`, from exact differences.
    e1: Vector,
    e2: Vector,
    /// Twice the signed area (orientation as given), from exact differences.
    area2: Real,
    /// Per edge of the counter-clockwise triangle: outward unit normal `n` and offset `c`;
    /// the triangle is `{u : n·u ≤ c}` for all three.
    edges: [(Vector, Real); 3],
    /// Per vertex `i` (as given): `(n, c, 1/heightᵢ)` of the opposite edge, so that
    /// `λᵢ(p) = (c − n·p)/heightᵢ` (the distance to the opposite edge over the height).
    bary: [(Vector, Real, Real); 3],
    /// Conditioning of those barycentric coordinates,
    /// `maxᵢ 1 + (|cᵢ| + min(1, max|u|))/heightᵢ` (their rounding error is about `ε·κ`).
    kappa: Real,
}

impl Geometry {
    /// `None` for a zero-area triangle.
    fn new(tri: &Triangle, x: Point, h: Real, u: [Point; 3]) -> Option<Self> {
        let u = u.map(|p| p.coords);
        let v = tri.vertices;
        // Twice the signed area, exactly from the inputs (zero exactly iff collinear), then
        // scaled; the edge vectors from exact differences.
        let area2 = dd::orient(v[0], v[1], v[2]) / h / h;
        if area2 == 0.0 || !area2.is_finite() {
            return None;
        }
        let (d1, d2) = (dd::rel(v[1], v[0], h), dd::rel(v[2], v[0], h));
        let e1 = Vector::new(dd::round(d1[0]), dd::round(d1[1]));
        let e2 = Vector::new(dd::round(d2[0]), dd::round(d2[1]));
        let order: [usize; 3] = if area2 > 0.0 { [0, 1, 2] } else { [0, 2, 1] };
        // Vertices relative to the particle in double-double: the offsets `c` of the edge
        // lines are then accurate even for huge triangles whose edges pass near the particle.
        let exact = v.map(|v| dd::rel(v, x, h));
        let edges: [(Vector, Real); 3] = std::array::from_fn(|j| {
            let (ia, ib) = (order[j], order[(j + 1) % 3]);
            // The edge vector from exact differences: its direction stays accurate for tiny
            // triangles far from the particle.
            let d = dd::rel(v[ib], v[ia], h);
            let t = Vector::new(dd::round(d[0]), dd::round(d[1]));
            let len = t.norm();
            (
                Vector::new(t.y, -t.x) / len,
                dd::cross(exact[ia], exact[ib]) / len,
            )
        });
        let reach = u.iter().map(|v| v.norm()).fold(0.0, Real::max).min(1.0);
        let mut kappa: Real = 1.0;
        let bary = std::array::from_fn(|i| {
            // The counter-clockwise edge j runs from order[j] to order[j+1]; the one opposite
            // vertex i contains neither end.
            let j = (0..3)
                .find(|&j| order[j] != i && order[(j + 1) % 3] != i)
                .unwrap_or(0);
            let (n, c) = edges[j];
            let (a, b) = (v[order[j]], v[order[(j + 1) % 3]]);
            let d = dd::rel(b, a, h);
            let height = area2.abs() / Vector::new(dd::round(d[0]), dd::round(d[1])).norm();
            kappa = kappa.max(1.0 + (c.abs() + reach) / height);
            (n, c, 1.0 / height)
        });
        Some(Geometry {
            u,
            u0: exact[0],
            e1,
            e2,
            area2,
            edges,
            bary,
            kappa,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::{BuiltIn, Cubic, Poly6, Quintic, Wendland2, Wendland4, Wendland6};
    use crate::with_builtin;

    fn tri(v: [[Real; 2]; 3]) -> Triangle {
        Triangle::from(v)
    }

    #[test]
    fn whole_support_integrates_to_one() {
        let t = tri([[-10.0, -10.0], [10.0, -10.0], [0.0, 10.0]]);
        let x = Point::new(0.3, -0.2);
        for k in BuiltIn::ALL {
            let r = with_builtin!(k, K => integrate::<K>(&t, x, 1.3, 1e-15)).unwrap();
            assert!(r.converged);
            assert!((r.m0 - 1.0).abs() < 2e-15, "{k:?} {}", r.m0);
            assert!((r.abs_v - 1.0).abs() < 2e-15);
            assert!(r.g0.norm() * 1.3 < 2e-15, "{k:?} {:?}", r.g0);
            assert!((r.v.iter().sum::<Real>() - 1.0).abs() < 4e-15);
        }
    }

    #[test]
    fn half_disc() {
        // Particle on the edge y = 0 of a big triangle above it: M0 = 1/2, G0 along +y.
        let t = tri([[-5.0, 0.0], [5.0, 0.0], [0.0, 5.0]]);
        let r = integrate::<Poly6>(&t, Point::origin(), 1.0, 1e-15).unwrap();
        assert!((r.m0 - 0.5).abs() < 2e-15);
        // (2C)∫₀¹ (1−q²)³ dq = 2·(4/π)·(16/35).
        let g = 2.0 * 4.0 / std::f64::consts::PI * 16.0 / 35.0;
        assert!(
            r.g0.x.abs() < 2e-15 && (r.g0.y - g).abs() < 4e-15,
            "{:?} {g}",
            r.g0
        );
    }

    #[test]
    fn zero_area_and_far_away_are_exact_zeros() {
        let t = tri([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]);
        let r = integrate::<Wendland6>(&t, Point::new(0.5, 0.4), 1.0, 1e-15).unwrap();
        assert_eq!(r, Reference::zero());
        let t = tri([[3.0, 0.0], [4.0, 0.0], [3.0, 1.0]]);
        let r = integrate::<Wendland6>(&t, Point::origin(), 1.0, 1e-15).unwrap();
        assert_eq!((r.v, r.m0, r.g0), ([0.0; 3], 0.0, Vector::zeros()));
    }

    #[test]
    fn invalid_input_is_an_error() {
        let t = tri([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(integrate::<Cubic>(&t, Point::origin(), 0.0, 1e-15).is_err());
        assert!(integrate::<Cubic>(&t, Point::new(Real::NAN, 0.0), 1.0, 1e-15).is_err());
        assert!(integrate::<Cubic>(&t, Point::origin(), Real::INFINITY, 1e-15).is_err());
    }

    #[test]
    fn fixed_order_converges_to_adaptive() {
        let t = tri([[0.1, -0.3], [0.9, 0.2], [-0.2, 0.7]]);
        let x = Point::new(0.2, 0.1);
        let a = integrate::<Quintic>(&t, x, 0.8, 1e-15).unwrap();
        let f = polar_gauss::<Quintic>(&t, x, 0.8, 40, None).unwrap();
        for i in 0..3 {
            assert!((a.v[i] - f.v[i]).abs() < 1e-14);
            assert!(((a.g[i] - f.g[i]) * 0.8).norm() < 1e-14);
        }
    }

    #[test]
    fn direct_and_polar_agree_on_a_small_triangle() {
        // Small, away from the particle, inside one zone: both methods apply.
        let t = tri([[0.41, 0.2], [0.47, 0.23], [0.43, 0.28]]);
        let x = Point::new(0.05, -0.02);
        let d = integrate::<Wendland2>(&t, x, 1.0, 1e-15).unwrap();
        let polar_only = Options {
            direct: false,
            ..Options::default()
        };
        let p = integrate_with::<Wendland2>(&t, x, 1.0, &polar_only).unwrap();
        assert!(d.converged && p.converged);
        for i in 0..3 {
            assert!((d.v[i] - p.v[i]).abs() < 1e-15 * d.abs_v.max(1e-300) * 10.0);
            assert!((d.g[i] - p.g[i]).norm() < 1e-14 * d.abs_g);
        }
        assert!((d.m0 - p.m0).abs() < 1e-14 * d.m0);
    }

    #[test]
    fn generated_values_are_close_but_less_accurate() {
        let t = tri([[-0.3, -0.2], [0.7, 0.1], [0.1, 0.6]]);
        let x = Point::new(0.1, 0.05);
        let gen = Options {
            kernel_values: KernelValues::Generated,
            ..Options::default()
        };
        let a = integrate::<Wendland4>(&t, x, 1.0, 1e-15).unwrap();
        let b = integrate_with::<Wendland4>(&t, x, 1.0, &gen).unwrap();
        assert!((a.m0 - b.m0).abs() < 1e-12);
    }
}
