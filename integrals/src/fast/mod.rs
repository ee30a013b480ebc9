//! [`Precision::Fast`](crate::Precision::Fast): the edge reduction of [`crate::edge`] in plain
//! `f64`, built from the monomial coefficients of the radial antiderivatives
//! ([`Kernel::PHI_POLY`]) and one recurrence per edge piece.
//!
//! # Formula
//! On an edge in its own frame (signed distance `d`, coordinate `s`, `ρ = √(d² + s²)`), in a
//! zone where `Φ_P(ρ) = Σₖ cₖ ρᵏ`, the edge integrands of docs/design.md §2 (see [`crate::edge`])
//! are sums of `Iₘ = ∫ ρᵐ ds` and `Jₘ = ∫ s ρᵐ ds`:
//! ```text
//! M0      d Σ cₖ I_{k−2}
//! M1, G0  (ν) d² Σ cₖ I_{k−3},   (e) d Σ cₖ J_{k−3}
//! G1      (νν) d³ Σ cₖ I_{k−4},  (νe) d² Σ cₖ J_{k−4},  (ee) d Σ cₖ I_{k−2} − (νν)
//! Iₘ = (s ρᵐ + m d² I_{m−2}) / (m + 1),   I₀ = s,   I₋₁ = ln(s + ρ)
//! Jₘ = ρ^{m+2} / (m + 2),                 J₋₂ = ln ρ
//! d I₋₂ = atan(s/d),   d² I₋₃ = s/ρ,   d³ I₋₄ = (atan(s/d) + d s/ρ²) / 2
//! ```
//! The recurrence runs on the *differences* `ΔIₘ = Iₘ(b) − Iₘ(a)` over a piece `[a, b]`, so
//! every coefficient multiplies one difference (one dot product per component and piece,
//! instead of two evaluations of a closed form in `(s, d, ρ)`), and it is stable: inside the
//! support `m d²/(m + 1) < 1` damps the error of `ΔI_{m−2}`, and every term is at most
//! `O(1)`. Only pieces that need them call `ln` (odd powers); the angles that constant
//! `Φ` terms need (the outside zone) are summed per zone over the whole triangle with one
//! `atan2` ([`Angles`]). The inside pieces of a triangle run the recurrence side by side, in
//! [`LANES`] lanes ([`simd::F4`], [`poly_f4`]).
//!
//! Kernels of one piece (the Wendland functions, `poly6`) take a leaner form, [`one_zone`]:
//! the winding number plus the chords inside the support, four sums per chord instead of
//! eight, everything in lanes without branches. Piecewise kernels continuous at their
//! breakpoints (the B-splines) are sums of such one-zone parts, one per breakpoint circle
//! ([`one_zone::fast_in_parts`]); the per-piece `Φ` form below serves the rest.
//!
//! # Accuracy
//! Absolute: the terms are `O(cₖ)` and the result is their sum, so the error is a small
//! multiple of `ε Σₖ |cₖ|` ([`fast_error_scale`]; measured in `docs/speed-vs-error.md`). Triangles where absolute accuracy is not enough
//! — small elements and slivers, whose answers are far below 1 — are handed back to the
//! double-double path and its direct forms ([`fast_or_none`] returns [`Status::Fallback`]).
//!
//! # References
//! R. Winchenbach, A. Kolb, N. Thuerey, "Fully Analytic Higher-Order Boundary Integrals for
//! Two-Dimensional SPH", §IV (edge reduction), eqs. 27–33 (the powers of `ρ` on an edge).

// (`unsafe`: calls of the functions built for the lanes' instruction sets, from the
// functions that are inlined into theirs: `crate::simd`.)
#![allow(unsafe_code)]
use crate::edge::{Primitives, Terms, V2};
use crate::geometry::{dist2_to_segment, Triangle};
use crate::kernel::Kernel;
use crate::lane::Lane;
use crate::math::{Point, Real};
use crate::reject::{hi, lo, REJECT_MARGIN};
use crate::scalar::cross;
use crate::{sliver, small_element};

pub(crate) mod checked;
mod compensated;
mod one_zone;
pub(crate) mod pairs;
mod pieces;
mod recurrence;
mod simd;
mod tables;

use pieces::*;
use recurrence::*;
use tables::*;

pub(crate) use pieces::region;
pub use tables::fast_error_scale;
pub(crate) use tables::in_lanes;

use simd::F4;

/// How the fast path settled a pair: one on its own ([`Fast`]) or each of four in lanes
/// ([`pairs::Lanes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Status {
    /// Every integral is exactly zero (the triangle beyond the support, a degenerate one, or
    /// no chord with the particle outside).
    Zero,
    /// The triangle contains the whole support disc.
    Disc,
    /// The primitives hold the pair's integrals.
    Edges,
    /// The general path decides (the direct forms, or an error for invalid input).
    Fallback,
}

impl Status {
    /// The outcome of the checks, in their order, for one pair or for each of four alike:
    /// the triangle's box beyond the support square (`beyond`): zero; input the fast path
    /// does not take (`!ok`, [`frame`]): the general path; no chord inside the support
    /// (`!live`): the whole disc where the particle is inside the triangle (`cross_in`),
    /// nothing elsewhere; a small element, a sliver or a particle on an edge's line (`fall`):
    /// the general path; else the chords' primitives.
    #[inline(always)]
    pub(crate) fn decide(beyond: bool, ok: bool, live: bool, cross_in: bool, fall: bool) -> Self {
        if beyond {
            Status::Zero
        } else if !ok {
            Status::Fallback
        } else if !live {
            if cross_in {
                Status::Disc
            } else {
                Status::Zero
            }
        } else if fall {
            Status::Fallback
        } else {
            Status::Edges
        }
    }
}

/// The fast path's outcome for one (particle, triangle) pair: its [`Status`], the triangle's
/// corners (for the barycentric weights of [`Status::Disc`] and [`Status::Edges`]) and the
/// primitives, orientation applied (meaningful for [`Status::Edges`]).
pub(crate) struct Fast {
    pub status: Status,
    pub corners: Corners,
    pub p: Primitives<Real>,
}

impl Fast {
    /// An outcome without primitives.
    #[inline(always)]
    pub(crate) fn of(status: Status, corners: Corners) -> Self {
        Fast {
            status,
            corners,
            p: Primitives::zero(),
        }
    }

    /// The primitives of the triangle's chords.
    #[inline(always)]
    pub(crate) fn edges(p: Primitives<Real>, corners: Corners) -> Self {
        Fast {
            status: Status::Edges,
            corners,
            p,
        }
    }
}

/// The triangle in the particle's frame, as the fast path sees it: vertices `u` and edge
/// vectors `w` in normalised coordinates and, for a huge triangle ([`FAR_VERTEX`]), its
/// [`vertex_crosses`] (computed once: the chords' lines and the barycentric coordinates both
/// use them).
#[derive(Clone, Copy, Default)]
pub(crate) struct Corners {
    pub u: [V2<Real>; 3],
    pub w: [V2<Real>; 3],
    pub huge: Option<([Real; 3], Real)>,
}

/// `p × w` as the exact difference of the two rounded products (their errors by `two_prod`
/// included): far from the particle the cross product is a difference of large products,
/// and rounding them would cost `ε |p| |w|` absolute.
#[inline(always)]
fn cross_exact(p: V2<Real>, w: V2<Real>) -> Real {
    let (x, ex) = crate::dd::two_prod(p[0], w[1]);
    let (y, ey) = crate::dd::two_prod(p[1], w[0]);
    (x - y) + (ex - ey)
}

/// Beyond this normalised coordinate the chords' cross products come from the input
/// coordinates in double-double ([`vertex_crosses`]): `(v − x)/h` rounded to `f64` moves a
/// vertex by `ε |u|`, and an edge's line, whose distance to the particle decides its chord,
/// with it (a huge triangle's chord then carries an error of `ε |u|`, 1e-10 at `|u| = 10⁶`).
pub(crate) const FAR_VERTEX: Real = 64.0;

/// `uᵢ × uⱼ` for the edges `(0, 1)`, `(1, 2)`, `(2, 0)`, and their sum (the doubled signed
/// area), with `u = (v − x)/h` in double-double (the shift exact, the division to about 106
/// bits) and the cross products in double-double, each rounded once: the particle's distance
/// to each edge's line, and its barycentric coordinates `λᵢ(x) = (uⱼ × uₖ)/(2A)`, as the
/// input defines them, for huge triangles ([`FAR_VERTEX`]).
#[inline(never)]
pub(crate) fn vertex_crosses(tri: &Triangle, x: Point, h: Real) -> ([Real; 3], Real) {
    use crate::dd::DD;
    let u = tri
        .vertices
        .map(|v| [DD::diff(v.x, x.x).div_f64(h), DD::diff(v.y, x.y).div_f64(h)]);
    let cross = |a: [DD; 2], b: [DD; 2]| a[0] * b[1] - a[1] * b[0];
    let c = [cross(u[0], u[1]), cross(u[1], u[2]), cross(u[2], u[0])];
    (c.map(DD::to_f64), (c[0] + c[1] + c[2]).to_f64())
}

/// Small elements and slivers: answers far below the absolute accuracy of the closed forms in
/// `f64`; the general path has locally accurate direct forms for them (the tests are those of
/// `small_element` and `sliver`, squared, with a margin). `l2_max` is the largest squared edge
/// length, `r2_min` the squared distance from the particle to the triangle's edges, `area2` the
/// doubled area; for one pair or four.
#[inline(always)]
fn needs_direct_forms<L: Lane>(l2_max: L, r2_min: L, area2: L) -> L::Mask {
    let small = small_element::SMALL_ELEMENT;
    let thin = 2.0 * sliver::THIN;
    l2_max.simd_le(L::splat(small * small) * r2_min)
        | (area2 * area2).simd_le(L::splat(thin * thin) * l2_max * l2_max.fast_min(L::splat(1.0)))
}

/// A triangle in its particle's frame with unit support, for one pair or four: vertices
/// `u = (v − x)/h`, edge vectors `w = (vⱼ − vᵢ)/h`, their doubled signed area, the largest
/// `|coordinate|` of `u`, and whether the fast path takes the input, the area aside (`valid`:
/// `h` finite and at least 1e-150, every coordinate within [`crate::frame::U_LIMIT`], the
/// edge vectors finite). A zero area is left to the general path's exact predicate.
pub(crate) struct Frame<L: Lane> {
    pub u: [V2<L>; 3],
    pub w: [V2<L>; 3],
    pub area2: L,
    pub size: L,
    pub valid: L::Mask,
}

/// The [`Frame`] of the triangle with vertices `v` seen from particle `x` with support `h`.
#[inline(always)]
pub(crate) fn frame<L: Lane>(v: [V2<L>; 3], x: V2<L>, h: L) -> Frame<L> {
    let inv = L::splat(1.0) / h;
    let at = |p: V2<L>| [(p[0] - x[0]) * inv, (p[1] - x[1]) * inv];
    let u = [at(v[0]), at(v[1]), at(v[2])];
    let edge = |i: usize, j: usize| [(v[j][0] - v[i][0]) * inv, (v[j][1] - v[i][1]) * inv];
    let w = [edge(0, 1), edge(1, 2), edge(2, 0)];
    let limit = L::splat(crate::frame::U_LIMIT);
    let mut valid = h.finite() & h.simd_ge(L::splat(1e-150));
    let mut size = L::splat(0.0);
    for p in &u {
        for c in p {
            valid &= c.abs().simd_le(limit);
            size = size.fast_max(c.abs());
        }
    }
    // An edge vector beyond the f64 range (vertices near ±f64::MAX on both sides): the sum
    // of the components is then infinite or NaN.
    let sum = ((w[0][0] + w[0][1]) + (w[1][0] + w[1][1])) + (w[2][0] + w[2][1]);
    valid &= sum.finite();
    let area2 = w[0][0] * -w[2][1] - w[0][1] * -w[2][0];
    Frame {
        u,
        w,
        area2,
        size,
        valid,
    }
}

/// Whether [`checked::checked`] (the default precision's path) serves `K`: the kernels of
/// one piece and those summed in one-zone parts (the B-splines), in the fast path's range.
pub(crate) const fn checked_applies<K: Kernel>() -> bool {
    <K as FastPlan>::SUPPORTED && (<K as FastPlan>::ONE_ZONE || <K as FastPlan>::IN_PARTS)
}

/// Whether [`checked::checked4`] (four pairs in lanes) serves `K`: the kernels of one piece.
pub(crate) const fn checked_in_lanes<K: Kernel>() -> bool {
    <K as FastPlan>::SUPPORTED && <K as FastPlan>::ONE_ZONE
}

/// The pair's [`Corners`] and doubled signed area, or its outcome where the fast path does
/// not take it: exactly collinear input (zero), input beyond the fast path's range or a
/// rounded zero area (the general path, whose exact predicate decides).
#[inline(always)]
pub(crate) fn prepare(tri: &Triangle, x: Point, h: Real) -> Result<(Corners, Real), Status> {
    let v = &tri.vertices;
    let f = frame::<Real>(
        [[v[0].x, v[0].y], [v[1].x, v[1].y], [v[2].x, v[2].y]],
        [x.x, x.y],
        h,
    );
    let (u, w, area2) = (f.u, f.w, f.area2);
    if !f.valid || area2 == 0.0 {
        // Exactly collinear input has every integral zero; a rounded zero is left to the
        // general path's exact predicate.
        let zero = f.valid && tri.is_degenerate();
        return Err(if zero { Status::Zero } else { Status::Fallback });
    }
    let huge = (f.size > FAR_VERTEX).then(|| vertex_crosses(tri, x, h));
    Ok((Corners { u, w, huge }, area2))
}

/// The fast path for one pair; [`Status::Fallback`] when the pair needs the general path:
/// invalid input (whose error the general path reports), coordinates beyond the range the
/// fast path keeps finite, small elements and slivers (the double-double direct forms), or a
/// kernel beyond [`MAX_POWER`].
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn fast_or_none<K: Kernel, const TM: u8>(tri: &Triangle, x: Point, h: Real) -> Fast {
    if !<K as FastPlan>::SUPPORTED {
        return Fast::of(Status::Fallback, Corners::default());
    }
    // (The entry points have run `reject::outside_support` already.)
    let (corners, area2) = match prepare(tri, x, h) {
        Ok(c) => c,
        Err(status) => return Fast::of(status, Corners::default()),
    };
    let (u, w) = (corners.u, corners.w);
    if <K as FastPlan>::ONE_ZONE {
        return one_zone::fast::<one_zone::Whole<K>, TM>(&corners, area2);
    }
    if <K as FastPlan>::IN_PARTS {
        return one_zone::fast_in_parts::<K, TM>(&corners, area2);
    }
    // Cheap reject: the particle beyond one edge's line by more than the support radius
    // (`σ (u × w) < −|w|`, squared, with the same margin).
    let sigma = area2.signum();
    let beyond = (0..3).fold(false, |any, i| {
        let c = sigma * cross(u[i], w[i]);
        let l2 = w[i][0] * w[i][0] + w[i][1] * w[i][1];
        any | ((c < 0.0) & (c * c > l2 * (REJECT_MARGIN * REJECT_MARGIN)))
    });
    if beyond {
        return Fast::of(Status::Zero, corners);
    }
    // Squared distance from the particle to each edge (segment), and squared lengths.
    let r2_min = (0..3).fold(Real::INFINITY, |r, i| r.min(dist2_to_segment(u[i], w[i])));
    let l2_max = w
        .iter()
        .fold(0.0, |l: Real, e| l.max(e[0] * e[0] + e[1] * e[1]));
    if r2_min >= 1.0 {
        // No edge reaches into the support: the disc is wholly inside or wholly outside.
        let inside = (0..3).all(|i| sigma * cross(u[i], u[(i + 1) % 3]) > 0.0);
        let status = if inside { Status::Disc } else { Status::Zero };
        return Fast::of(status, corners);
    }
    if needs_direct_forms(l2_max, r2_min, area2) {
        return Fast::of(Status::Fallback, corners);
    }
    // The triangle's own edges, integrating Φ.
    let p = edges3::<K, TM, false>(&u, &w);
    Fast::edges(oriented(p, area2), corners)
}

/// The primitives of edges taken in the orientation of `area2`'s sign, for the triangle.
#[inline(always)]
fn oriented(mut p: Primitives<Real>, area2: Real) -> Primitives<Real> {
    if area2 < 0.0 {
        p.m0 = -p.m0;
        p.m1 = p.m1.map(|c| -c);
        p.g0 = p.g0.map(|c| -c);
        p.g1 = p.g1.map(|c| -c);
    }
    p
}

#[cfg(test)]
mod tests {
    /// The recurrence's scales satisfy `βₘ βₘ₋₁ = 1/(m + 1)` (Wallis' product telescoped;
    /// [`super::BETA`] builds them from the odd and even products separately), to an ulp or two.
    #[test]
    fn beta_products_telescope() {
        let b = &super::BETA;
        assert_eq!((b[0], b[1]), (1.0, 1.0));
        for m in 1..b.len() - 1 {
            let p = b[m + 1] * b[m] * (m + 1) as f64;
            assert!((p - 1.0).abs() <= 4.0 * f64::EPSILON, "m = {m}: {p}");
        }
    }
}
