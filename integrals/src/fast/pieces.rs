//! The per-piece `Φ` form of the fast path: each edge split at the support and breakpoint
//! circles ([`edge`], by the general path's [`crate::edge::split_at_circles`]), every piece's recurrence in the lanes ([`super::recurrence`]), the
//! constant and low-order terms of the zones away from the particle ([`low_piece`]), summed
//! over the triangle ([`edges3`]) or over a mesh region's surface edges ([`region`]); for the
//! piecewise kernels the one-zone parts do not serve, and for a particle on an edge's line.

use super::*;
use crate::edge::{Primitives, Terms, V2};
use crate::geometry::dist2_to_segment;
use crate::kernel::Kernel;
use crate::math::Real;
use crate::scalar::cross;

/// Adds the negative powers of the piece `[a, b]` of `zone` (the constant, linear and
/// quadratic `Φ` terms: the outside zone, and zones away from the particle) to `acc`.
#[inline(always)]
pub(super) fn low_piece<K: Kernel, const TM: u8, const PSI: bool>(
    acc: &mut EdgeSum,
    angles: &mut Angles,
    zone: usize,
    d: Real,
    a: End,
    b: End,
) {
    let terms = Terms::from_bits(TM);
    let tb = &tables_of::<K, PSI>()[zone];
    let used = terms.used();
    let mut low = [[0.0; 3]; 4];
    for p in 0..4 {
        if used[p] {
            low[p] = tb.low[p];
        }
    }
    let d2 = d * d;
    // Δθ = atan(b/d) − atan(a/d): where only the constant terms of M0 and G1 need it, its
    // contribution (c₀ Δθ to M0, c₀ Δθ/2 · I to G1) is left to `angles`, which sums the
    // angles of a zone over the triangle with one atan2; linear terms need it here.
    let local = low[1][1] != 0.0 || low[2][1] != 0.0 || low[3][2] != 0.0;
    let deferred = !local && (low[0][0] != 0.0 || low[3][0] != 0.0);
    let any_sr = low[1][0] != 0.0 || low[2][0] != 0.0 || low[3][1] != 0.0;
    if deferred {
        angles.add(zone, d, a, b);
    }
    if !(local || any_sr || (terms.g1 && low[3][0] != 0.0)) {
        return;
    }
    let th = if local {
        (d * (b.s - a.s)).atan2(d2 + a.s * b.s)
    } else {
        0.0
    };
    let sr = b.s / b.rho - a.s / a.rho;
    let (ira, irb) = (1.0 / a.rho, 1.0 / b.rho);
    acc.m0 += low[0][0] * th;
    for (v, c) in [&mut acc.m1, &mut acc.g0].into_iter().zip([low[1], low[2]]) {
        // c₀: d² I₋₃ = s/ρ, d J₋₃ = −d/ρ;  c₁: d² I₋₂ = d atan, d J₋₂ = d ln ρ.
        if c[0] != 0.0 {
            v[0] += c[0] * sr;
            v[1] += c[0] * d * (ira - irb);
        }
        if c[1] != 0.0 {
            v[0] += c[1] * d * th;
            v[1] += c[1] * d * (b.rho * ira).ln();
        }
    }
    let [g0, g1, g2] = low[3];
    if g0 != 0.0 {
        // d³ I₋₄ = (atan + d s/ρ²)/2,  d² J₋₄ = −d²/(2ρ²);  ee: d I₋₂ − d³ I₋₄. (The
        // isotropic part g₀ Δθ/2 · I is added here only when Δθ is local.)
        let ssq = b.s * irb * irb - a.s * ira * ira;
        let q = g0 * 0.5 * d * ssq;
        let iso = g0 * 0.5 * th;
        acc.g1[0] += iso + q;
        acc.g1[1] += g0 * 0.5 * d2 * (ira * ira - irb * irb);
        acc.g1[2] += iso - q;
    }
    if g1 != 0.0 {
        // d³ I₋₃ = d s/ρ,  d² J₋₃ = −d²/ρ;  ee: d I₋₁ (polynomial part) − d³ I₋₃.
        acc.g1[0] += g1 * d * sr;
        acc.g1[1] += g1 * d2 * (ira - irb);
        acc.g1[2] -= g1 * d * sr;
    }
    if g2 != 0.0 {
        // d³ I₋₂ = d² atan,  d² J₋₂ = d² ln ρ;  ee: d I₀ (polynomial part) − d³ I₋₂.
        acc.g1[0] += g2 * d2 * th;
        acc.g1[1] += g2 * d2 * (b.rho * ira).ln();
        acc.g1[2] -= g2 * d2 * th;
    }
}

/// Inside pieces of a triangle (kernels of several pieces), collected for [`poly_lanes`],
/// with their zones.
pub(super) struct Pieces<const CAP: usize> {
    pub(super) n: usize,
    pub(super) zone: [usize; CAP],
    pub(super) edge: [usize; CAP],
    pub(super) d: [Real; CAP],
    pub(super) a: [End; CAP],
    pub(super) b: [End; CAP],
}

impl<const CAP: usize> Pieces<CAP> {
    #[inline(always)]
    pub(super) fn new() -> Self {
        let e = End { s: 0.0, rho: 1.0 };
        Pieces {
            n: 0,
            zone: [0; CAP],
            edge: [0; CAP],
            d: [0.0; CAP],
            a: [e; CAP],
            b: [e; CAP],
        }
    }
}

/// Where the inside pieces of a triangle wait for [`poly_lanes`].
pub(super) trait Sink {
    fn push(&mut self, edge: usize, zone: usize, d: Real, a: End, b: End);
}

impl<const CAP: usize> Sink for Pieces<CAP> {
    #[inline(always)]
    fn push(&mut self, edge: usize, zone: usize, d: Real, a: End, b: End) {
        // Each edge crosses each circle at most twice: CAP always suffices.
        debug_assert!(self.n < CAP);
        if self.n < CAP {
            let n = self.n;
            self.zone[n] = zone;
            self.edge[n] = edge;
            self.d[n] = d;
            self.a[n] = a;
            self.b[n] = b;
            self.n += 1;
        }
    }
}

/// A kernel of one piece has at most one inside piece per edge: edge `i` in lane `i`.
impl Sink for Lanes {
    #[inline(always)]
    fn push(&mut self, edge: usize, _zone: usize, d: Real, a: End, b: End) {
        self.set(edge, edge, d, a, b);
    }
}

/// One piece of edge `i`: its negative powers now, its polynomial part (inside zones) later.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn add_piece<K: Kernel, const TM: u8, const PSI: bool, S: Sink>(
    i: usize,
    zone: usize,
    d: Real,
    a: End,
    b: End,
    acc: &mut EdgeSum,
    angles: &mut Angles,
    pieces: &mut S,
) {
    if PSI && zone == K::BREAKPOINTS.len() {
        // Ψ vanishes outside the support.
        return;
    }
    low_piece::<K, TM, PSI>(acc, angles, zone, d, a, b);
    if zone < K::BREAKPOINTS.len() {
        pieces.push(i, zone, d, a, b);
    }
}

/// The edge `i` from `p` to `p + w` (normalised coordinates): its negative powers go to
/// `acc` and `angles`, its inside pieces to `pieces`; returns the unit direction.
#[inline(always)]
pub(super) fn edge<K: Kernel, const TM: u8, const PSI: bool, S: Sink>(
    i: usize,
    p: V2<Real>,
    w: V2<Real>,
    acc: &mut EdgeSum,
    angles: &mut Angles,
    pieces: &mut S,
) -> Option<V2<Real>> {
    let len2 = w[0] * w[0] + w[1] * w[1];
    if len2 == 0.0 {
        return None;
    }
    let len = len2.sqrt();
    let il = 1.0 / len;
    let e = [w[0] * il, w[1] * il];
    // d = (p × w)/|w|: far from the particle (|p| > 2) the cross product is a difference of
    // large products, and rounding them would cost ε|p| absolute; take them exactly there.
    let cross = if p[0].abs().max(p[1].abs()) > 2.0 {
        cross_exact(p, w)
    } else {
        p[0] * w[1] - p[1] * w[0]
    };
    let d = cross * il;
    // The integrand carries a factor d: an edge on (or within 1e-100 of) the particle's line
    // contributes nothing (O(d) at most). Not so for Ψ across the particle (about ±π Φ(1)):
    // `region` hands edges within 1e-140 of the particle's line back to its caller.
    if d.is_nan() || d.abs() <= if PSI { 1e-140 } else { 1e-100 } {
        return None;
    }
    let s0 = p[0] * e[0] + p[1] * e[1];
    let s1 = s0 + len;
    let d2 = d * d;
    let start = End {
        s: s0,
        rho: (d2 + s0 * s0).sqrt(),
    };
    let end = End {
        s: s1,
        rho: (d2 + s1 * s1).sqrt(),
    };
    let nb = K::BREAKPOINTS.len();
    let mut add = |zone: usize, a: End, b: End| {
        add_piece::<K, TM, PSI, S>(i, zone, d, a, b, acc, angles, pieces);
    };
    let ad = d.abs();
    if ad >= 1.0 {
        add(nb, start, end);
        return Some(e);
    }
    crate::edge::split_at_circles::<K, Real>(ad, start, end, (1.0, 1.0), add);
    Some(e)
}

/// The sum of three edge integrals, from `u[i]` to `u[i] + w[i]` (a zero `w` is no edge):
/// of `Φ` (a triangle), or with `PSI` of `Ψ = Φ − Φ_outside` (edges of a region).
#[inline(always)]
pub(super) fn edges3<K: Kernel, const TM: u8, const PSI: bool>(
    u: &[V2<Real>; 3],
    w: &[V2<Real>; 3],
) -> Primitives<Real> {
    let mut angles = Angles::new();
    let mut acc = [EdgeSum::default(); 3];
    let mut dirs = [None; 3];
    if K::BREAKPOINTS.len() == 1 {
        let mut lanes = EMPTY_LANES;
        for i in 0..3 {
            dirs[i] = edge::<K, TM, PSI, _>(i, u[i], w[i], &mut acc[i], &mut angles, &mut lanes);
        }
        let sums = poly_lanes::<K, TM, 0>(&lanes);
        for (a, s) in acc.iter_mut().zip(sums) {
            *a += s;
        }
    } else {
        let mut pieces = Pieces::<MAX_PIECES>::new();
        for i in 0..3 {
            dirs[i] = edge::<K, TM, PSI, _>(i, u[i], w[i], &mut acc[i], &mut angles, &mut pieces);
        }
        // The polynomial parts, zone by zone, LANES pieces at a time.
        for zone in 0..K::BREAKPOINTS.len().min(ZONES) {
            let mut lanes = EMPTY_LANES;
            let mut n = 0;
            for k in 0..pieces.n {
                if pieces.zone[k] == zone {
                    lanes.set(n, pieces.edge[k], pieces.d[k], pieces.a[k], pieces.b[k]);
                    n += 1;
                    if n == LANES {
                        add_lanes::<K, TM>(&mut acc, zone, &lanes, n);
                        lanes = EMPTY_LANES;
                        n = 0;
                    }
                }
            }
            if n > 0 {
                add_lanes::<K, TM>(&mut acc, zone, &lanes, n);
            }
        }
    }
    finish::<K, TM, PSI>(&acc, &dirs, &angles)
}

/// `M0` and `G0` (normalised: `h·G0`) of a region given by its boundary edges (each from `p`
/// to `p + w`, the region on its left, in normalised coordinates) and the particle's winding
/// number in it, or `None` when the particle is (within 1e-140 of) an edge's line across the
/// support, where the caller sums triangles instead.
///
/// With `Ψ = Φ − Φ_outside` the constant part of every edge integrand sums, over a closed
/// boundary, to the winding number times the whole support disc (`M0 = 1`, `G0 = 0`), so only
/// the edges that reach the support are integrated, and of them only their pieces inside it.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn region<K: Kernel>(edges: &[[V2<Real>; 2]], winding: i32) -> Option<(Real, V2<Real>)> {
    if !<K as FastPlan>::SUPPORTED {
        return None;
    }
    let mut m0 = winding as Real;
    let mut g0 = [0.0; 2];
    let mut chunk = ([[0.0; 2]; 3], [[0.0; 2]; 3]);
    let mut n = 0;
    let mut flush = |chunk: &mut ([V2<Real>; 3], [V2<Real>; 3]), n: &mut usize| {
        let p = edges3::<K, { Terms::VALUE_GRADIENT.bits() }, true>(&chunk.0, &chunk.1);
        m0 += p.m0;
        g0[0] += p.g0[0];
        g0[1] += p.g0[1];
        *chunk = ([[0.0; 2]; 3], [[0.0; 2]; 3]);
        *n = 0;
    };
    for &[p, w] in edges {
        let l2 = w[0] * w[0] + w[1] * w[1];
        if l2 == 0.0 {
            continue;
        }
        // Ψ vanishes outside the support: skip edges that do not reach it.
        if dist2_to_segment(p, w) >= 1.0 {
            continue;
        }
        let c = cross(p, w);
        if c * c <= 1e-280 * l2 {
            return None;
        }
        chunk.0[n] = p;
        chunk.1[n] = w;
        n += 1;
        if n == 3 {
            flush(&mut chunk, &mut n);
        }
    }
    if n > 0 {
        flush(&mut chunk, &mut n);
    }
    Some((m0, g0))
}

/// Rotates the edge sums to the plane's frame, adds them and the deferred angles.
#[inline(always)]
pub(super) fn finish<K: Kernel, const TM: u8, const PSI: bool>(
    acc: &[EdgeSum],
    dirs: &[Option<V2<Real>>],
    angles: &Angles,
) -> Primitives<Real> {
    let terms = Terms::from_bits(TM);
    let mut out = Primitives::zero();
    for (acc, dir) in acc.iter().zip(dirs) {
        let Some(e) = *dir else {
            continue;
        };
        let nu = [e[1], -e[0]];
        out.m0 += acc.m0;
        if terms.m1 {
            for c in 0..2 {
                out.m1[c] += nu[c] * acc.m1[0] + e[c] * acc.m1[1];
            }
        }
        if terms.g0 {
            for c in 0..2 {
                out.g0[c] += nu[c] * acc.g0[0] + e[c] * acc.g0[1];
            }
        }
        if terms.g1 {
            let [a, b, c] = acc.g1;
            out.g1[0] += a * nu[0] * nu[0] + 2.0 * b * nu[0] * e[0] + c * e[0] * e[0];
            out.g1[1] += a * nu[0] * nu[1] + b * (nu[0] * e[1] + e[0] * nu[1]) + c * e[0] * e[1];
            out.g1[2] += a * nu[1] * nu[1] + 2.0 * b * nu[1] * e[1] + c * e[1] * e[1];
        }
    }
    // The deferred angles: c₀ Θ for M0 and c₀ Θ/2 · I for G1 per zone.
    for z in 0..ZONES {
        if angles.used & (1 << z) != 0 {
            let theta = angles.total(z);
            let low = &tables_of::<K, PSI>()[z].low;
            out.m0 += low[0][0] * theta;
            if terms.g1 {
                let iso = 0.5 * low[3][0] * theta;
                out.g1[0] += iso;
                out.g1[2] += iso;
            }
        }
    }
    out
}
