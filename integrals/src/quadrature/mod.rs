//! Reference quadrature: the same integrals as [`crate::integrate`], computed numerically and
//! independently of the closed forms.
//!
//! Only the kernel's point values [`Kernel::w`], [`Kernel::dw`] and its
//! [`Kernel::BREAKPOINTS`] are used — none of the generated antiderivatives, none of the edge
//! reduction, and none of the barycentric algebra (`Vᵢ = αᵢ M0 + βᵢ·M1`, …): every output is
//! integrated directly from its definition (DESIGN.md §1),
//! ```text
//! Vᵢ   = ∫_T λᵢ W          M0 = ∫_T W          (λᵢ evaluated pointwise from sub-triangle areas)
//! h·Gᵢ = ∫_T λᵢ h∇ₓW       h·G0 = ∫_T h∇ₓW     ∇ₓW(x − x') = C/h³ k'(r/h) (x − x')/r
//! ```
//! `M0` and `G0` are integrated as quantities of their own, not summed from the weights.
//!
//! # Method
//! Normalised coordinates `u = (x' − x)/h` (particle at the origin, unit support), then polar
//! coordinates `u = r (cos θ, sin θ)` about the particle:
//! ```text
//! ∫_T f(u) du = ∫ dθ ∫_{r_lo(θ)}^{r_hi(θ)} f(r e(θ)) r dr,     r_hi ≤ 1 (support)
//! ```
//! where `[r_lo(θ), r_hi(θ)]` is the chord of the ray in direction `θ` through the triangle,
//! from the three half-plane constraints (`r_lo > 0` when the particle is outside the triangle,
//! `0` when it is inside or on its boundary).
//! - The full circle of directions is cut into angular panels at every vertex direction and at
//!   every direction where an edge's line crosses the support circle or a breakpoint circle.
//!   Inside a panel the chord ends are analytic functions of `θ` and the set of circles between
//!   them does not change.
//! - In `r`, each chord is cut at the breakpoint circles; on each piece the integrand is a
//!   polynomial (`w` times the linear `λᵢ` times `r`), integrated exactly by Gauss–Legendre of
//!   order [`Options::r_order`] (exact for kernel pieces of degree `≤ 2·r_order − 3`).
//! - In `θ`, each panel is integrated by Gauss–Legendre of order [`Options::theta_order`] with
//!   adaptive bisection: a panel is accepted when the two halves agree with the whole to
//!   [`Options::tol`] relative to the panel's own `∫|W| + h∫|∇W|`, else both halves are refined,
//!   down to [`Options::max_depth`] levels (or until [`Options::max_evaluations`] rays).
//!   Angles inside a panel are offsets from the panel's first direction (a unit vector), so tiny
//!   angular ranges keep their relative precision.
//!
//! # Accuracy
//! About `1e-16…1e-15` absolute (on `V` and `h·G`) on ordinary triangles; see
//! `tests/tests/quadrature_vs_fixtures.rs` for the measured errors per fixture category. Tiny
//! triangles far from the particle lose relative accuracy: the chord `r_hi − r_lo` is a
//! difference of two `O(|u|)` numbers, so the relative error is about `1e-16·|u|/diameter`.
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

pub mod gauss_legendre;
pub mod shape;

use crate::error::IntegralError;
use crate::geometry::Triangle;
use crate::kernel::Kernel;
use crate::math::{Point, Real, Vector};
use gauss_legendre::Rule;
use shape::Shape;

/// Where the quadrature takes the kernel's point values `w(q)`, `w'(q)` from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelValues {
    /// Rebuilt from the declaration in [`Kernel::INFO`] in a well-conditioned (Chebyshev) form
    /// ([`Shape`]): absolute error of a few ulps.
    #[default]
    Declared,
    /// The generated [`Kernel::w`] / [`Kernel::dw`] (expanded monomials, Horner).
    Generated,
}

/// Integrals of one particle against one triangle computed by [quadrature](self).
///
/// Same quantities and units as [`crate::TriangleIntegrals`], plus the absolute integrals used
/// by the scaled error measures of DESIGN.md §3 and diagnostics of the quadrature.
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
    /// Sum over accepted angular panels of the largest component difference between the panel
    /// and its two halves (dimensionless: `V` and `h·G`). A pessimistic error bound in smooth
    /// cases; `0` for [`polar_gauss`] (no estimate).
    pub error_estimate: Real,
    /// Number of angular panels finally integrated.
    pub panels: usize,
    /// Number of rays (angular nodes) evaluated.
    pub rays: usize,
    /// `false` if some panel hit [`Options::max_depth`] or the evaluation budget before meeting
    /// the tolerance.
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
    /// Gauss–Legendre order in `θ` per panel.
    pub theta_order: usize,
    /// Gauss–Legendre order in `r` per radial piece; `None` picks the smallest order that is
    /// exact for the kernel's polynomial degree.
    pub r_order: Option<usize>,
    /// Maximum bisection depth of an angular panel.
    pub max_depth: u32,
    /// Budget of rays (angular nodes) for one triangle; refinement stops, with
    /// `converged = false`, beyond it.
    pub max_rays: usize,
    /// Source of the kernel's point values.
    pub kernel_values: KernelValues,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            tol: 1e-15,
            theta_order: 16,
            r_order: None,
            max_depth: 60,
            max_rays: 1_000_000,
            kernel_values: KernelValues::Declared,
        }
    }
}

/// Adaptive reference quadrature with relative tolerance `tol` (see [`Options`]; the other
/// options default). Invalid input gives the same errors as [`crate::integrate`].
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

/// A piece `[f0, f1]` of an angular panel with its two halves already integrated.
#[derive(Debug, Clone, Copy)]
struct Segment {
    panel: usize,
    f0: Real,
    f1: Real,
    depth: u32,
    left: [Real; N],
    right: [Real; N],
    /// `left + right`.
    value: [Real; N],
    /// Largest `|value − whole|` over the `V`/`M0` components, resp. the `h·G`/`h·G0` ones.
    err_v: Real,
    err_g: Real,
    priority: Real,
    /// Consecutive splits that did not reduce the error estimate (rounding noise).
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

const V_COMPONENTS: [usize; 4] = [IV, IV + 1, IV + 2, IM0];
const G_COMPONENTS: [usize; 8] = [IG, IG + 1, IG + 2, IG + 3, IG + 4, IG + 5, IG0, IG0 + 1];

/// Rounding-noise level of one segment's estimates, relative to its own `∫|f|` and to the
/// conditioning [`Setup::kappa`] of the barycentric coordinates: a segment whose halves agree
/// with the whole to this is not refined further (it would not get better).
const NOISE: Real = 32.0 * Real::EPSILON;

/// A split whose two halves' error estimates sum to more than this fraction of their parent's
/// made no progress; after [`MAX_STALLS`] such splits in a row the estimate is taken to be
/// rounding noise (of the chord ends, say) and the segment is not split again. Truncation
/// errors shrink by `1/2` per split at worst (a jump), `1/4` for a kink, far more when smooth.
const STALL_RATIO: Real = 0.75;
const MAX_STALLS: u8 = 3;

/// A segment whose estimates are below this fraction of the targets is not worth splitting.
const NEGLIGIBLE: Real = 1e-3;

/// Adaptive reference quadrature with explicit [`Options`].
///
/// Global adaptive bisection (as QUADPACK's QAG): every angular panel is integrated whole and
/// in two halves; the segment with the largest error estimate (relative to the triangle's
/// totals) is split next, until the summed estimates meet [`Options::tol`]. Segments whose
/// estimate is at rounding-noise level are not split.
pub fn integrate_with<K: Kernel>(
    tri: &Triangle,
    x: Point,
    h: Real,
    opts: &Options,
) -> Result<Reference, IntegralError> {
    let u = normalize(tri, x, h)?;
    let Some(setup) = Setup::<K>::new(
        tri,
        x,
        h,
        u,
        opts.theta_order,
        opts.r_order,
        opts.kernel_values,
    ) else {
        return Ok(Reference::zero());
    };
    let panels = setup.panels();
    let per_segment = 2 * setup.theta.order();
    let make = |panel: usize, f0: Real, f1: Real, whole: &[Real; N], depth: u32| {
        let p = &panels[panel];
        let mid = 0.5 * (f0 + f1);
        let left = setup.panel(p, f0, mid);
        let right = setup.panel(p, mid, f1);
        let mut value = left;
        add(&mut value, &right);
        let dev = |k: &usize| (value[*k] - whole[*k]).abs();
        Segment {
            panel,
            f0,
            f1,
            depth,
            left,
            right,
            value,
            err_v: V_COMPONENTS.iter().map(dev).fold(0.0, Real::max),
            err_g: G_COMPONENTS.iter().map(dev).fold(0.0, Real::max),
            priority: 0.0,
            stalls: 0,
        }
    };
    let mut segments: Vec<Segment> = Vec::with_capacity(panels.len());
    for (i, p) in panels.iter().enumerate() {
        let whole = setup.panel(p, 0.0, p.delta);
        segments.push(make(i, 0.0, p.delta, &whole, 0));
    }
    let mut rays = panels.len() * 3 * setup.theta.order();
    let scale_v: Real = segments.iter().map(|s| s.value[IABSV]).sum();
    let scale_g: Real = segments.iter().map(|s| s.value[IABSG]).sum();
    let target_v = opts.tol * scale_v;
    let target_g = opts.tol * scale_g;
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
    let mut heap = std::collections::BinaryHeap::with_capacity(segments.len());
    for mut s in segments {
        s.priority = priority(&s);
        heap.push(s);
    }
    // Segments retired without reaching the tolerance on their own: at rounding noise, or
    // negligible against the target. Their estimates are reported but no longer drive the loop.
    let mut done: Vec<Segment> = Vec::new();
    let mut converged = true;
    let active = |heap: &std::collections::BinaryHeap<Segment>| {
        heap.iter()
            .fold((0.0, 0.0), |(v, g), s| (v + s.err_v, g + s.err_g))
    };
    let (mut total_v, mut total_g) = active(&heap);
    let floor = NOISE * setup.kappa;
    while total_v > target_v || total_g > target_g {
        let Some(s) = heap.pop() else { break };
        let at_noise = (s.err_v <= floor * s.value[IABSV] && s.err_g <= floor * s.value[IABSG])
            || s.stalls >= MAX_STALLS;
        let negligible = s.err_v <= NEGLIGIBLE * target_v && s.err_g <= NEGLIGIBLE * target_g;
        let mid = 0.5 * (s.f0 + s.f1);
        let splittable = s.f0 < mid && mid < s.f1;
        if at_noise
            || negligible
            || !splittable
            || s.depth >= opts.max_depth
            || rays >= opts.max_rays
        {
            converged &= at_noise || negligible;
            let out_of_budget = rays >= opts.max_rays;
            total_v -= s.err_v;
            total_g -= s.err_g;
            done.push(s);
            if out_of_budget {
                break;
            }
            continue;
        }
        let mut a = make(s.panel, s.f0, mid, &s.left, s.depth + 1);
        let mut b = make(s.panel, mid, s.f1, &s.right, s.depth + 1);
        a.priority = priority(&a);
        b.priority = priority(&b);
        let stalled = a.priority + b.priority > STALL_RATIO * s.priority;
        let stalls = if stalled { s.stalls + 1 } else { 0 };
        (a.stalls, b.stalls) = (stalls, stalls);
        rays += 2 * per_segment;
        total_v += a.err_v + b.err_v - s.err_v;
        total_g += a.err_g + b.err_g - s.err_g;
        heap.push(a);
        heap.push(b);
        if total_v <= target_v && total_g <= target_g {
            // Running sums drift; confirm with exact ones before stopping.
            (total_v, total_g) = active(&heap);
        }
    }
    let (total_v, total_g) = heap
        .iter()
        .chain(&done)
        .fold((0.0, 0.0), |(v, g), s| (v + s.err_v, g + s.err_g));
    let mut acc = [0.0; N];
    let mut count = 0;
    for s in heap.iter().chain(&done) {
        add(&mut acc, &s.value);
        count += 2;
    }
    let mut r = finish(&acc, h);
    r.error_estimate = total_v.max(total_g);
    r.panels = count;
    r.rays = rays;
    r.converged = converged;
    Ok(r)
}

/// Fixed-order quadrature, no adaptivity: each angular panel (split as described in the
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
    let Some(setup) = Setup::<K>::new(tri, x, h, u, theta_order, r_order, KernelValues::Declared)
    else {
        return Ok(Reference::zero());
    };
    let mut acc = [0.0; N];
    let mut panels = 0;
    for p in setup.panels() {
        add(&mut acc, &setup.panel(&p, 0.0, p.delta));
        panels += 1;
    }
    let mut r = finish(&acc, h);
    r.panels = panels;
    r.rays = panels * theta_order;
    Ok(r)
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

fn add(acc: &mut [Real; N], x: &[Real; N]) {
    for (a, b) in acc.iter_mut().zip(x) {
        *a += b;
    }
}

fn finish(acc: &[Real; N], h: Real) -> Reference {
    let mut r = Reference::zero();
    for i in 0..3 {
        r.v[i] = acc[IV + i];
        r.g[i] = Vector::new(acc[IG + 2 * i], acc[IG + 2 * i + 1]) / h;
    }
    r.m0 = acc[IM0];
    r.g0 = Vector::new(acc[IG0], acc[IG0 + 1]) / h;
    r.abs_v = acc[IABSV];
    r.abs_g = acc[IABSG] / h;
    r
}

/// `(vᵢ − x)/h`, validated like [`crate::integrate`] (own implementation).
fn normalize(tri: &Triangle, x: Point, h: Real) -> Result<[Point; 3], IntegralError> {
    if !x.x.is_finite() {
        return Err(IntegralError::NonFiniteCoordinate {
            what: "x",
            value: x.x,
        });
    }
    if !x.y.is_finite() {
        return Err(IntegralError::NonFiniteCoordinate {
            what: "x",
            value: x.y,
        });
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

/// Just enough double-double arithmetic for the edge offsets (error-free transformations).
mod dd {
    use crate::math::{Point, Real};

    /// `a + b = s + e` exactly.
    fn two_sum(a: Real, b: Real) -> (Real, Real) {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    }

    /// `(v − x)/h` per coordinate as `hi + lo`, to about 1e-32 relative.
    pub fn rel(v: Point, x: Point, h: Real) -> [(Real, Real); 2] {
        let one = |a: Real, b: Real| {
            let (s, e) = two_sum(a, -b);
            let q1 = s / h;
            let rem = (-q1).mul_add(h, s) + e;
            (q1, rem / h)
        };
        [one(v.x, x.x), one(v.y, x.y)]
    }

    fn mul(a: (Real, Real), b: (Real, Real)) -> (Real, Real) {
        let p = a.0 * b.0;
        let e = a.0.mul_add(b.0, -p);
        (p, e + (a.0 * b.1 + a.1 * b.0))
    }

    /// `a × b` from double-double coordinates, rounded once at the end.
    pub fn cross(a: [(Real, Real); 2], b: [(Real, Real); 2]) -> Real {
        let (p, pe) = mul(a[0], b[1]);
        let (q, qe) = mul(a[1], b[0]);
        let (s, se) = two_sum(p, -q);
        s + (se + (pe - qe))
    }
}

fn cross(a: Vector, b: Vector) -> Real {
    a.x * b.y - a.y * b.x
}

/// One angular panel: directions `base·cos φ + perp·sin φ` for `φ ∈ [0, delta]`.
#[derive(Debug, Clone, Copy)]
struct Panel {
    base: Vector,
    perp: Vector,
    delta: Real,
}

/// The triangle in normalised coordinates, ready for rays.
struct Setup<K> {
    /// Vertices as given.
    u: [Vector; 3],
    /// Per edge of the counter-clockwise triangle: outward unit normal `n` and `c = n·p`;
    /// the triangle is `{u : n·u ≤ c}` for all three.
    edges: [(Vector, Real); 3],
    theta: &'static Rule,
    r: &'static Rule,
    /// `None`: the generated `K::w`, `K::dw`.
    shape: Option<&'static Shape>,
    /// Per vertex `i` (as given): `(n, c, 1/heightᵢ)` of the opposite edge, so that
    /// `λᵢ(p) = (c − n·p)/heightᵢ` (distance to the opposite edge over the height).
    bary: [(Vector, Real, Real); 3],
    /// Conditioning of the pointwise barycentric coordinates, `1 + maxᵢ (|cᵢ| + min(1, max|u|))/heightᵢ`
    /// (their rounding error is about `ε·κ`), used for the noise floor.
    kappa: Real,
    _k: std::marker::PhantomData<K>,
}

impl<K: Kernel> Setup<K> {
    /// `None` for a zero-area triangle (all integrals are exactly zero).
    #[allow(clippy::too_many_arguments)]
    fn new(
        tri: &Triangle,
        x: Point,
        h: Real,
        u: [Point; 3],
        theta_order: usize,
        r_order: Option<usize>,
        values: KernelValues,
    ) -> Option<Self> {
        let u = u.map(|p| p.coords);
        // Twice the signed area from the vertices' differences in double-double (exact
        // differences of the inputs), so that slivers keep accurate heights.
        let v = tri.vertices;
        let area2 = dd::cross(dd::rel(v[1], v[0], h), dd::rel(v[2], v[0], h));
        let rough = cross(u[1] - u[0], u[2] - u[0]);
        if area2 == 0.0 || rough == 0.0 || !area2.is_finite() {
            return None;
        }
        let order: [usize; 3] = if area2 > 0.0 { [0, 1, 2] } else { [0, 2, 1] };
        // Vertices relative to the particle in double-double: the offsets `c` of the edge lines
        // are then accurate even for huge triangles whose edges pass near the particle.
        let exact = tri.vertices.map(|v| dd::rel(v, x, h));
        let edges: [(Vector, Real); 3] = std::array::from_fn(|j| {
            let (ia, ib) = (order[j], order[(j + 1) % 3]);
            let t = u[ib] - u[ia];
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
            // vertex i is the edge that contains neither.
            let j = (0..3)
                .find(|&j| order[j] != i && order[(j + 1) % 3] != i)
                .unwrap_or(0);
            let (n, c) = edges[j];
            // The distance of vertex i from the opposite edge's line.
            let (a, b) = (u[order[j]], u[order[(j + 1) % 3]]);
            let height = area2.abs() / (b - a).norm();
            kappa = kappa.max(1.0 + (c.abs() + reach) / height.abs());
            (n, c, 1.0 / height)
        });
        let shape = Shape::of::<K>();
        Some(Setup {
            u,
            edges,
            bary,
            theta: gauss_legendre::rule(theta_order),
            // The integrands in r are w·λᵢ·r and w'·λᵢ·r: degree ≤ deg k + 2.
            r: gauss_legendre::rule(r_order.unwrap_or((shape.degree() + 4) / 2)),
            shape: match values {
                KernelValues::Declared => Some(shape),
                KernelValues::Generated => None,
            },
            kappa,
            _k: std::marker::PhantomData,
        })
    }

    /// The angular panels covering the full circle of directions, cut at vertex directions
    /// and at every crossing of an edge line with the support or a breakpoint circle.
    fn panels(&self) -> Vec<Panel> {
        let mut dirs: Vec<Vector> = Vec::with_capacity(3 + 6 * K::BREAKPOINTS.len());
        for v in self.u {
            let n = v.norm();
            if n > 0.0 {
                dirs.push(v / n);
            }
        }
        for &(n, c) in &self.edges {
            let np = Vector::new(-n.y, n.x);
            for &b in K::BREAKPOINTS {
                if c.abs() < b {
                    let ca = c / b;
                    let sa = ((1.0 - ca) * (1.0 + ca)).sqrt();
                    for d in [n * ca + np * sa, n * ca - np * sa] {
                        dirs.push(d / d.norm());
                    }
                }
            }
            // Near the edge's own direction (±np) the chord end r = c/(n·e) has a pole just
            // outside the panels (at angle ≈ |c| from where r = 1). Grade the panels towards
            // it geometrically (where r = 1/2, 1/4, …) so each panel stays away from the pole
            // by about its own length.
            if c != 0.0 && c.abs() < 0.25 {
                let side = n * c.signum();
                let mut delta = c.abs().max(1e-18);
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
        let tau = 2.0 * std::f64::consts::PI;
        let m = dirs.len();
        let mut out = Vec::with_capacity(m);
        for k in 0..m {
            let (t0, a) = dirs[k];
            let (t1, b) = if k + 1 < m {
                dirs[k + 1]
            } else {
                (dirs[0].0 + tau, dirs[0].1)
            };
            // The precise angle between the two directions; the sorted angles only settle
            // which branch (and the full turn when there is a single direction).
            let guide = t1 - t0;
            let mut delta = cross(a, b).atan2(a.dot(&b));
            if delta < 0.0 {
                delta += tau;
            }
            if (delta - guide).abs() > std::f64::consts::PI {
                delta = if guide < std::f64::consts::PI {
                    0.0
                } else {
                    tau
                };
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
    fn panel(&self, p: &Panel, f0: Real, f1: Real) -> [Real; N] {
        let (mid, half) = (0.5 * (f0 + f1), 0.5 * (f1 - f0));
        let mut acc = [0.0; N];
        for (t, w) in self.theta.nodes.iter().zip(&self.theta.weights) {
            let phi = mid + half * t;
            let e = p.base * phi.cos() + p.perp * phi.sin();
            self.ray(e, half * w, &mut acc);
        }
        acc
    }

    /// Adds `weight · ∫ f(r e) r dr` over the chord of direction `e` (clipped to the support).
    fn ray(&self, e: Vector, weight: Real, acc: &mut [Real; N]) {
        let (mut lo, mut hi) = (0.0, 1.0);
        for &(n, c) in &self.edges {
            let den = n.x * e.x + n.y * e.y;
            if den > 0.0 {
                hi = Real::min(hi, c / den);
            } else if den < 0.0 {
                lo = Real::max(lo, c / den);
            } else if c < 0.0 {
                return;
            }
        }
        if lo >= hi || lo.is_nan() || hi.is_nan() {
            return;
        }
        let mut a = lo;
        for &b in K::BREAKPOINTS {
            if b <= a {
                continue;
            }
            let end = b.min(hi);
            self.radial([e.x, e.y], a, end, weight, acc);
            a = end;
            if a >= hi {
                break;
            }
        }
    }

    /// Gauss–Legendre in `r` over `[a, b]`, inside one kernel piece. (Plain `f64` arithmetic:
    /// this is the innermost loop.)
    fn radial(&self, e: [Real; 2], a: Real, b: Real, weight: Real, acc: &mut [Real; N]) {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        let bary = self.bary.map(|(n, c, ih)| (n.x, n.y, c, ih));
        for (t, w) in self.r.nodes.iter().zip(&self.r.weights) {
            let r = mid + half * t;
            let wt = weight * half * w * r;
            let p = [e[0] * r, e[1] * r];
            let (w0, w1) = match self.shape {
                Some(s) => (s.w(r), s.dw(r)),
                None => (K::w(r), K::dw(r)),
            };
            let f = wt * w0;
            // −w'(r)·(u/|u|): the gradient with respect to the particle (x − x' = −h u).
            let gm = -wt * w1;
            let (gx, gy) = (gm * e[0], gm * e[1]);
            for (i, &(nx, ny, c, ih)) in bary.iter().enumerate() {
                let lam = (c - (nx * p[0] + ny * p[1])) * ih;
                acc[IV + i] += lam * f;
                acc[IG + 2 * i] += lam * gx;
                acc[IG + 2 * i + 1] += lam * gy;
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
    use crate::kernels::{Cubic, Poly6, Quintic, Wendland2, Wendland6};

    fn tri(v: [[Real; 2]; 3]) -> Triangle {
        Triangle::from(v)
    }

    #[test]
    fn whole_support_integrates_to_one() {
        let t = tri([[-10.0, -10.0], [10.0, -10.0], [0.0, 10.0]]);
        let x = Point::new(0.3, -0.2);
        for r in [
            integrate::<Wendland2>(&t, x, 1.3, 1e-15).unwrap(),
            integrate::<Cubic>(&t, x, 1.3, 1e-15).unwrap(),
            integrate::<Quintic>(&t, x, 1.3, 1e-15).unwrap(),
        ] {
            assert!(r.converged);
            assert!((r.m0 - 1.0).abs() < 2e-15, "{}", r.m0);
            assert!((r.abs_v - 1.0).abs() < 2e-15);
            assert!(r.g0.norm() * 1.3 < 2e-15, "{:?}", r.g0);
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
}
