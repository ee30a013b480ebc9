//! Kernels of one piece (one zone inside the support: the Wendland functions, `poly6`): the
//! fast path with each edge in its own lane and no branch on how the triangle falls across
//! the support circle.
//!
//! # Formula
//! With `Ψ = Φ − Φ_outside` a triangle's primitives are its winding number `n` (0 or ±1)
//! times those of the whole support disc, plus the edge integrals of `Ψ` ([`super::region`]
//! does the same for a mesh). `Ψ` vanishes outside the support, so edge `i` (signed distance
//! `d`, abscissae `[s₀, s₁]` in its frame) contributes only its chord inside the unit circle,
//! ```text
//! [a, b] = [s₀, s₁] ∩ [−t, t],   t = √(1 − d²),   ρ = 1 at a clipped end,
//! ```
//! empty when `|d| ≥ 1` or the edge misses the circle. Inside, `Ψ` is the polynomial part of
//! [`super::poly_lanes`] plus the outside zone's constants taken off: `−c₀ Δθ` (`M0`, and
//! `G1`'s isotropic part; one `atan2` per triangle, [`super::Angles`]) and `−c₀` times the
//! `s/ρ`, `d/ρ` and `d s/ρ²`, `d²/ρ²` terms of [`super::low_piece`] (`M1`, `G0`, `G1`).
//!
//! Random triangles cross the circle in every way, so everything is done in four lanes with
//! selects, not branches: edge `i` in lane `i` (lane 3 is a dummy edge far away), from the
//! clipping through the recurrence ([`super::poly_f4`]) and the logs ([`super::simd::ln4`]) to
//! the rotation into the plane's frame, the chords' angles included ([`super::simd::atan2_4`]).
//!
//! # References
//! R. Winchenbach, A. Kolb, N. Thuerey, "Fully Analytic Higher-Order Boundary Integrals for
//! Two-Dimensional SPH", §IV (edge reduction), eqs. 27–33; the closed-region form of
//! DESIGN.md §2 (winding number plus the edges inside the support).

use super::simd::atan2_4;
use super::{oriented, poly_f4, terms_of, Fast, FastPlan, F4};
use crate::edge::{Primitives, V2};
use crate::kernel::Kernel;
use crate::math::Real;
use crate::{sliver, small_element};

/// Whether the one-zone form applies to `K`: one zone inside the support, and `Ψ` without the
/// linear and quadratic negative powers that would need an angle per chord (true of every
/// kernel whose `W` has no linear term in `r`, e.g. all built-in ones of one piece).
pub(super) const fn applies<K: Kernel>() -> bool {
    if K::BREAKPOINTS.len() != 1 || !<K as FastPlan>::SUPPORTED {
        return false;
    }
    let low = &<K as FastPlan>::PSI_TABLES[0].low;
    low[1][1] == 0.0
        && low[1][2] == 0.0
        && low[2][1] == 0.0
        && low[2][2] == 0.0
        && low[3][1] == 0.0
        && low[3][2] == 0.0
}

/// `min` and `max` as one comparison each (no NaN reaches them).
#[inline(always)]
fn lo(a: Real, b: Real) -> Real {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn hi(a: Real, b: Real) -> Real {
    if a > b {
        a
    } else {
        b
    }
}

/// The fast path for a kernel of one piece ([`applies`]), after [`super::fast_or_none`]'s
/// input checks: vertices `u` and edge vectors `w` in normalised coordinates, `area2` their
/// (non-zero) doubled signed area. `None` hands small elements and slivers to the general path,
/// as [`super::fast_or_none`] does.
#[inline(always)]
pub(super) fn fast<K: Kernel, const TM: u8>(
    u: &[V2<Real>; 3],
    w: &[V2<Real>; 3],
    area2: Real,
) -> Option<Fast> {
    let terms = terms_of(TM);
    let sigma = area2.signum();
    // Lane 3: the edge from (0, 2) to (1, 2), beyond the support.
    let px = F4::new([u[0][0], u[1][0], u[2][0], 0.0]);
    let py = F4::new([u[0][1], u[1][1], u[2][1], 2.0]);
    let vx = F4::new([w[0][0], w[1][0], w[2][0], 1.0]);
    let vy = F4::new([w[0][1], w[1][1], w[2][1], 0.0]);
    // The far end of each edge (lane 3: (1, 2)).
    let qx = F4::new([u[1][0], u[2][0], u[0][0], 1.0]);
    let qy = F4::new([u[1][1], u[2][1], u[0][1], 2.0]);
    let (ra2, rb2) = (px * px + py * py, qx * qx + qy * qy);
    let (r, rb) = (ra2.sqrt(), rb2.sqrt());
    let l2 = vx * vx + vy * vy;
    let len = l2.sqrt();
    let il = F4::splat(1.0) / len;
    // `Ψ` has `1/ρ²` terms inside the support, so the chords' ends must be consistent with
    // the vertex distances to the particle's own scale: each end's abscissa from its own
    // vertex (not `s₀ + |w|`, which loses `ε |s₀|`), and the cross product from the end
    // nearer the particle (its rounding is `ε |u| |w|`). Far vertices: the cross products as
    // exact differences of rounded products (as in `super::edge`).
    let near_a = ra2.simd_le(rb2);
    let (ex, ey) = (near_a.select(px, qx), near_a.select(py, qy));
    let far = u.iter().flatten().fold(false, |f, c| f | (c.abs() > 2.0));
    let cr = if far {
        let (pxa, pya, vxa, vya) = (ex.to_array(), ey.to_array(), vx.to_array(), vy.to_array());
        F4::new(std::array::from_fn(|l| {
            let (x, e1) = crate::dd::two_prod(pxa[l], vya[l]);
            let (y, e2) = crate::dd::two_prod(pya[l], vxa[l]);
            (x - y) + (e1 - e2)
        }))
    } else {
        ex * vy - ey * vx
    };
    let d = cr * il;
    let s0 = (px * vx + py * vy) * il;
    let s1 = (qx * vx + qy * vy) * il;
    let zero = F4::splat(0.0);
    let one = F4::splat(1.0);
    // Squared distance from the particle to each edge (segment): to an end, or to the foot
    // of the perpendicular.
    let seg2 = s0
        .simd_ge(zero)
        .select(ra2, s1.simd_le(zero).select(rb2, d * d));
    let seg2 = seg2.to_array();
    let r2_min = lo(lo(seg2[0], seg2[1]), seg2[2]);
    let cross_in = (F4::splat(sigma) * cr).simd_gt(zero).to_bitmask() & 7 == 7;
    if r2_min >= 1.0 {
        // No edge reaches into the support: the disc is wholly inside or wholly outside.
        return Some(if cross_in {
            Fast::Disc(*u, *w)
        } else {
            Fast::Zero
        });
    }
    // Small elements and slivers (see `super::fast_or_none`).
    let l2a = l2.to_array();
    let l2_max = hi(hi(l2a[0], l2a[1]), l2a[2]);
    let (small, thin) = (small_element::SMALL_ELEMENT, 2.0 * sliver::THIN);
    if l2_max <= small * small * r2_min || area2 * area2 <= thin * thin * l2_max * l2_max.min(1.0) {
        return None;
    }
    // The chords.
    let ad = d.abs();
    let t = ((one - ad) * (one + ad)).fast_max(zero).sqrt();
    let a = s0.fast_max(-t).fast_min(t);
    let b = s1.fast_max(-t).fast_min(t);
    let live = b.simd_gt(a);
    if (live & (cr * cr).simd_le(F4::splat(1e-280) * l2)).any() {
        // The particle on an edge's line across the support: the Φ form.
        let p = super::edges3::<K, TM, false>(u, w);
        return Some(Fast::Edges(oriented(p, area2), *u, *w));
    }
    let ra = live.select(a.simd_eq(s0).select(r, one), one);
    let rb = live.select(b.simd_eq(s1).select(rb, one), one);
    let (d, a, b) = (
        live.select(d, zero),
        live.select(a, zero),
        live.select(b, zero),
    );
    let mut s = poly_f4::<K, TM, 0>(d, a, ra, b, rb);
    // The outside constants taken off inside (`super::low_piece`'s c₀ terms).
    let low = &<K as FastPlan>::PSI_TABLES[0].low;
    let (ira, irb) = (one / ra, one / rb);
    if terms.m1 || terms.g0 {
        let sr = b * irb - a * ira;
        let dr = d * (ira - irb);
        if terms.m1 {
            s.m1[0] += low[1][0] * sr;
            s.m1[1] += low[1][0] * dr;
        }
        if terms.g0 {
            s.g0[0] += low[2][0] * sr;
            s.g0[1] += low[2][0] * dr;
        }
    }
    if terms.g1 {
        let g = 0.5 * low[3][0];
        let (ia2, ib2) = (ira * ira, irb * irb);
        let q = g * d * (b * ib2 - a * ia2);
        s.g1[0] += q;
        s.g1[1] += g * (d * d) * (ia2 - ib2);
        s.g1[2] -= q;
    }
    // The chords' angles `Δθ = arg(d² + a b + i d (b − a))` (each within (−π, π)).
    let theta = atan2_4(d * (b - a), live.select(d * d + a * b, one)).reduce_add();
    // Into the plane's frame: e = w/|w|, ν = (e_y, −e_x).
    let (ex, ey) = (vx * il, vy * il);
    let mut out = Primitives {
        m0: s.m0.reduce_add() + low[0][0] * theta,
        m1: [0.0; 2],
        g0: [0.0; 2],
        g1: [0.0; 3],
    };
    let rotate = |v: [F4; 2]| {
        [
            (ey * v[0] + ex * v[1]).reduce_add(),
            (ey * v[1] - ex * v[0]).reduce_add(),
        ]
    };
    if terms.m1 {
        out.m1 = rotate(s.m1);
    }
    if terms.g0 {
        out.g0 = rotate(s.g0);
    }
    if terms.g1 {
        let [nn, ne, ee] = s.g1;
        let iso = 0.5 * low[3][0] * theta;
        out.g1 = [
            (nn * ey * ey + 2.0 * ne * ey * ex + ee * ex * ex).reduce_add() + iso,
            (-(nn * ey * ex) + ne * (ey * ey - ex * ex) + ee * ex * ey).reduce_add(),
            (nn * ex * ex - 2.0 * ne * ex * ey + ee * ey * ey).reduce_add() + iso,
        ];
    }
    if cross_in {
        // Winding number σ: the whole disc, in the edges' orientation.
        let disc = Primitives::<Real>::full_support::<K>();
        out.m0 += sigma * disc.m0;
        out.g1[0] += sigma * disc.g1[0];
        out.g1[2] += sigma * disc.g1[2];
    }
    Some(Fast::Edges(oriented(out, area2), *u, *w))
}
