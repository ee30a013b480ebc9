//! Four (particle, triangle) pairs in lanes, for the kernels of one piece and those in
//! one-zone parts (the B-splines): the arithmetic of [`super::one_zone`] with lane `l` holding
//! pair `l` (one edge at a time) instead of edge `l` of one pair.
//!
//! # Why
//! One pair fills three of the four lanes (lane 3 is a dummy edge), and its scalar parts —
//! the input checks, how the triangle falls across the support circle, the one `atan2` of the
//! chords' angles, the barycentric weights — run one pair at a time, with branches that
//! random geometry does not let the predictor learn. With pairs in lanes every lane is
//! useful, the scalar parts are lane arithmetic too, and the branches are selects: what a
//! simulation's neighbour loop asks for ([`crate::integrate_many`] and friends).
//!
//! # The same numbers, from the same code
//! The per-pair path and the lanes differ only in layout. The checks ([`super::frame`],
//! [`super::needs_direct_forms`], [`crate::reject::box_beyond`], [`Status::decide`]), the
//! chords' angles ([`super::simd::angle_sum`]), the assembly of a part's primitives
//! ([`super::one_zone::assemble`]) and the sum of parts ([`super::one_zone::add_part`]) are
//! each one function generic over [`crate::lane::Lane`], run on one `f64` there and on four
//! lanes here; the chords' recurrence is one function over [`F4`] lanes, whatever they hold.
//! So the results equal the per-pair entry points' (to the sign of a zero, from the dummy
//! lane's `±0`). Pairs the fast path hands to the general path (invalid input, small
//! elements, slivers, a particle on an edge's line) are marked [`Status::Fallback`] and left
//! to the per-pair entry points.

use super::one_zone::{
    add_part, assemble, chord, edge_terms, on_edge_line, recurrence_sums, vertex_f, ChordTerms,
    EdgeTerms, Part, Piece, Whole,
};
use super::{frame, needs_direct_forms, Status, F4};
use crate::edge::{barycentric, barycentric_coefficients, Primitives, Terms};
use crate::kernel::Kernel;
use crate::math::{Point, Real, Vector};
use crate::reject::{box_beyond, valid, REJECT_MARGIN};
use crate::{Triangle, TriangleIntegrals};

/// One lane's pair: triangle, particle, support radius.
pub(crate) type PairRef<'a> = (&'a Triangle, Point, Real);

/// The primitives of four pairs (orientation applied), with what the barycentric weights
/// need: vertices `u` and edge vectors `w` (normalised) and `h`.
pub(crate) struct Lanes {
    pub status: [Status; 4],
    pub m0: F4,
    pub m1: [F4; 2],
    pub g0: [F4; 2],
    /// `[xx, xy, yy]`.
    pub g1: [F4; 3],
    pub u: [[F4; 2]; 3],
    pub w: [[F4; 2]; 3],
    pub h: F4,
    pub huge: Huge4,
}

/// The lanes of huge triangles ([`super::FAR_VERTEX`]) and their [`super::vertex_crosses`]
/// (zero in the other lanes), computed once for the chords and the barycentric weights.
#[derive(Clone, Copy)]
pub(crate) struct Huge4 {
    pub mask: u32,
    /// `uᵢ × uᵢ₊₁` per edge.
    pub cr: [F4; 3],
    /// Their sum, the doubled signed area.
    pub area2: F4,
}

#[inline(always)]
fn gather(p: &[PairRef; 4], f: impl Fn(&PairRef) -> Real) -> F4 {
    F4::from([f(&p[0]), f(&p[1]), f(&p[2]), f(&p[3])])
}

/// The four pairs in the particles' frames, with [`crate::reject::outside_support`]'s and
/// [`super::fast_or_none`]'s checks and the edges at the support radius
/// ([`super::one_zone`]'s `edge_lanes`), lane by lane (the same generic checks).
pub(super) struct Setup {
    pub beyond: F4,
    pub ok: F4,
    pub cross_in: F4,
    pub area2: F4,
    sigma: F4,
    ux: [F4; 3],
    uy: [F4; 3],
    wx: [F4; 3],
    wy: [F4; 3],
    /// `|u|²` and `|u|` per vertex.
    ra2: [F4; 3],
    r: [F4; 3],
    e: [EdgeTerms; 3],
    h: F4,
    huge: Huge4,
}

/// [`Setup`], the cross products exact where a coordinate exceeds `far` (that of `edge_lanes`).
#[inline(always)]
pub(super) fn setup(pairs: &[PairRef; 4], far: Real) -> Setup {
    let zero = F4::splat(0.0);
    let one = F4::splat(1.0);
    let vx = [
        gather(pairs, |p| p.0.vertices[0].x),
        gather(pairs, |p| p.0.vertices[1].x),
        gather(pairs, |p| p.0.vertices[2].x),
    ];
    let vy = [
        gather(pairs, |p| p.0.vertices[0].y),
        gather(pairs, |p| p.0.vertices[1].y),
        gather(pairs, |p| p.0.vertices[2].y),
    ];
    let (x, y, h) = (
        gather(pairs, |p| p.1.x),
        gather(pairs, |p| p.1.y),
        gather(pairs, |p| p.2),
    );
    let dx = [vx[0] - x, vx[1] - x, vx[2] - x];
    let dy = [vy[0] - y, vy[1] - y, vy[2] - y];
    // The support square (`crate::reject::outside_support`'s first test).
    let beyond = box_beyond(&dx, &dy, h * REJECT_MARGIN) & valid(&dx, &dy, h);
    // `fast_or_none`'s frame and checks.
    let f = frame::<F4>([[vx[0], vy[0]], [vx[1], vy[1]], [vx[2], vy[2]]], [x, y], h);
    let (ux, uy) = (f.u.map(|p| p[0]), f.u.map(|p| p[1]));
    let (wx, wy) = (f.w.map(|p| p[0]), f.w.map(|p| p[1]));
    let area2 = f.area2;
    let mut ok = f.valid & area2.simd_ne(zero);
    let sigma = area2.simd_lt(zero).select(F4::splat(-1.0), one);
    // `edge_lanes`, one edge at a time: |u|² and |u| once per vertex.
    let ra2 = [
        ux[0] * ux[0] + uy[0] * uy[0],
        ux[1] * ux[1] + uy[1] * uy[1],
        ux[2] * ux[2] + uy[2] * uy[2],
    ];
    let r = [ra2[0].sqrt(), ra2[1].sqrt(), ra2[2].sqrt()];
    // The largest coordinate decides the exact cross products (`far`) and, for huge
    // triangles, those from the input coordinates (as the per-pair path).
    let size = f.size;
    let far = size.simd_gt(F4::splat(far)).to_bitmask();
    let mask = size.simd_gt(F4::splat(super::FAR_VERTEX)).to_bitmask();
    let huge = if mask != 0 {
        let c: [([Real; 3], Real); 4] = std::array::from_fn(|l| {
            if mask >> l & 1 != 0 {
                super::vertex_crosses(pairs[l].0, pairs[l].1, pairs[l].2)
            } else {
                ([0.0; 3], 0.0)
            }
        });
        Huge4 {
            mask,
            // (Written out, not by a closure: a closure here would not be built for the
            // lanes' instruction sets, `crate::simd`.)
            cr: [
                F4::from([c[0].0[0], c[1].0[0], c[2].0[0], c[3].0[0]]),
                F4::from([c[0].0[1], c[1].0[1], c[2].0[1], c[3].0[1]]),
                F4::from([c[0].0[2], c[1].0[2], c[2].0[2], c[3].0[2]]),
            ],
            area2: F4::from([c[0].1, c[1].1, c[2].1, c[3].1]),
        }
    } else {
        Huge4 {
            mask,
            cr: [zero; 3],
            area2: zero,
        }
    };
    let e = [
        edge_terms(
            [ux[0], uy[0], wx[0], wy[0], ux[1], uy[1]],
            ra2[0],
            ra2[1],
            far,
            (huge.mask, huge.cr[0]),
        ),
        edge_terms(
            [ux[1], uy[1], wx[1], wy[1], ux[2], uy[2]],
            ra2[1],
            ra2[2],
            far,
            (huge.mask, huge.cr[1]),
        ),
        edge_terms(
            [ux[2], uy[2], wx[2], wy[2], ux[0], uy[0]],
            ra2[2],
            ra2[0],
            far,
            (huge.mask, huge.cr[2]),
        ),
    ];
    let mut cross_in = zero.simd_eq(zero);
    for ek in &e {
        // (An edge whose squared length underflows: the general path.)
        ok &= ek.l2.simd_gt(zero);
        cross_in &= (sigma * ek.cr).simd_gt(zero);
    }
    Setup {
        beyond,
        ok,
        cross_in,
        area2,
        sigma,
        ux,
        uy,
        wx,
        wy,
        ra2,
        r,
        e,
        h,
        huge,
    }
}

/// One part's chords ([`super::one_zone`]'s `chords` at its radius `b`, lane by lane): its
/// primitives (orientation applied), the lanes where a chord reaches into its disc, and those
/// it hands to the general path (small elements, slivers, a particle on an edge's line).
struct PartLanes {
    p: Primitives<F4>,
    live: F4,
    fall: F4,
    /// The radius `b` and `F_Q(1)` (the part's disc is `2π F_Q(1)`).
    b: Real,
    f1: Real,
}

/// The chords of the edges at radius `1/ib` and the checks on them, lane by lane: the
/// part's doubled area, `|u|²` and `|u|` (at most 1) per vertex, the chords `(d, a, b,
/// live)` per edge, the lanes with a chord, and those the general path takes (small
/// elements, slivers, a particle on an edge's line).
pub(super) struct ChordChecks {
    pub area2: F4,
    pub ra2: [F4; 3],
    pub ra: [F4; 3],
    pub ch: [(F4, F4, F4, F4); 3],
    pub live: F4,
    pub fall: F4,
}

#[inline(always)]
pub(super) fn chord_checks(g: &Setup, ib: Real) -> ChordChecks {
    let one = F4::splat(1.0);
    // (`part`'s `area2 * ib * ib`; exact at the support radius, `ib = 1`.)
    let area2 = g.area2 * ib * ib;
    let ib2 = ib * ib;
    let ra2 = [g.ra2[0] * ib2, g.ra2[1] * ib2, g.ra2[2] * ib2];
    let ra = [
        (g.r[0] * ib).fast_min(one),
        (g.r[1] * ib).fast_min(one),
        (g.r[2] * ib).fast_min(one),
    ];
    // (No closure: `crate::simd`.)
    let mut ch: [(F4, F4, F4, F4); 3] = [(one, one, one, one); 3];
    for (c, e) in ch.iter_mut().zip(&g.e) {
        *c = chord(e.cr * ib, e.l2, e.il, e.s0 * ib, e.s1 * ib);
    }
    let live = ch[0].3 | ch[1].3 | ch[2].3;
    let r2_min = ra2[0].fast_min(ra2[1]).fast_min(ra2[2]);
    let l2_max = g.e[0].l2.fast_max(g.e[1].l2).fast_max(g.e[2].l2) * F4::splat(ib2);
    let mut fall = needs_direct_forms(l2_max, r2_min, area2);
    for (e, c) in g.e.iter().zip(&ch) {
        fall |= c.3 & on_edge_line(e.cr * ib, e.l2);
    }
    ChordChecks {
        area2,
        ra2,
        ra,
        ch,
        live,
        fall,
    }
}

#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn part4<P: Piece, const TM: u8>(g: &Setup, b: Real) -> PartLanes {
    let terms = Terms::from_bits(TM);
    let zero = F4::splat(0.0);
    let one = F4::splat(1.0);
    let k = chord_checks(g, 1.0 / b);
    let (area2, ra2, ra, ch, live, fall) = (k.area2, k.ra2, k.ra, k.ch, k.live, k.fall);
    let mut out = PartLanes {
        p: Primitives::splat(zero),
        live,
        fall,
        b,
        f1: P::F1,
    };
    if !live.any() {
        // (No chord in any lane: every pair's part is its whole disc or nothing.)
        return out;
    }
    let fv = if terms.g1 {
        [
            vertex_f::<P, TM>(ra[0]),
            vertex_f::<P, TM>(ra[1]),
            vertex_f::<P, TM>(ra[2]),
        ]
    } else {
        [zero; 3]
    };
    // Edge `k` of the four pairs: its chord's sums and angle, for the assembly.
    let edge = |k: usize| {
        let n = (k + 1) % 3;
        let e = &g.e[k];
        let (d, a, b, lv) = ch[k];
        let (m0, m1, w) = recurrence_sums::<P, TM>(lv, d, a, ra[k], b, ra[n]);
        ChordTerms {
            m0,
            m1,
            w,
            f: if terms.g1 { lv & (fv[n] - fv[k]) } else { zero },
            ex: e.ex,
            ey: e.ey,
            d,
            y: d * (b - a),
            x: lv.select(d * d + a * b, one),
        }
    };
    let c: [ChordTerms<F4>; 3] = [edge(0), edge(1), edge(2)];
    let whole = ra2[0].simd_le(one) & ra2[1].simd_le(one) & ra2[2].simd_le(one);
    // (`oriented` by the scaled area's sign: the same.)
    let angles = (!whole & live).any();
    out.p = assemble::<P, TM, F4>(&c, whole, angles, g.cross_in, g.sigma, area2.simd_lt(zero));
    out
}

/// The fast path for four pairs ([`super::fast_or_none`] lane by lane): a kernel of one piece
/// as [`super::one_zone::fast`], a piecewise one as `fast_in_parts` (its one-zone parts, the
/// outer one deciding the pairs that miss the support or hold all of it), for the primitives
/// `TM`.
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(crate) fn fast4<K: Kernel, const TM: u8>(pairs: &[PairRef; 4]) -> Lanes {
    let n = K::BREAKPOINTS.len();
    let whole = <K as super::FastPlan>::ONE_ZONE;
    let g = setup(pairs, if whole { 2.0 } else { 2.0 * K::BREAKPOINTS[0] });
    let outer = if whole {
        part4::<Whole<K>, TM>(&g, 1.0)
    } else if n == 3 {
        part4::<Part<K, 2>, TM>(&g, 1.0)
    } else {
        part4::<Part<K, 1>, TM>(&g, 1.0)
    };
    let mut p = outer.p;
    let mut fall = outer.fall;
    if !whole && (outer.live & g.ok & !g.beyond).any() {
        // `fast_in_parts`: the sum from zero, the outer part (`b = 1`), then the inner ones.
        let mut sum = Primitives::splat(F4::splat(0.0));
        let mut add = |q: &PartLanes| {
            add_part(&mut sum, &q.p, q.b, q.f1, q.live, !q.live & g.cross_in);
            fall |= q.live & q.fall;
        };
        add(&outer);
        add(&part4::<Part<K, 0>, TM>(&g, K::BREAKPOINTS[0]));
        if n == 3 {
            add(&part4::<Part<K, 1>, TM>(&g, K::BREAKPOINTS[1]));
        }
        p = sum;
    }
    // The outcome, in the per-pair path's order.
    let (beyond, ok, live, cross_in, fall) = (
        g.beyond.to_bitmask(),
        g.ok.to_bitmask(),
        outer.live.to_bitmask(),
        g.cross_in.to_bitmask(),
        fall.to_bitmask(),
    );
    let on = |m: u32, l: usize| m >> l & 1 != 0;
    Lanes {
        status: std::array::from_fn(|l| {
            Status::decide(
                on(beyond, l),
                on(ok, l),
                on(live, l),
                on(cross_in, l),
                on(fall, l),
            )
        }),
        m0: p.m0,
        m1: p.m1,
        g0: p.g0,
        g1: p.g1,
        u: [[g.ux[0], g.uy[0]], [g.ux[1], g.uy[1]], [g.ux[2], g.uy[2]]],
        w: [[g.wx[0], g.wy[0]], [g.wx[1], g.wy[1]], [g.wx[2], g.wy[2]]],
        h: g.h,
        huge: g.huge,
    }
}

impl Lanes {
    /// `M0` of each lane (meaningful for [`Status::Edges`]).
    #[inline(always)]
    pub(crate) fn m0(&self) -> [Real; 4] {
        self.m0.to_array()
    }

    /// `G0/h` of each lane, by coordinate (meaningful for [`Status::Edges`]).
    #[inline(always)]
    pub(crate) fn gradient(&self) -> [[Real; 4]; 2] {
        [
            (self.g0[0] / self.h).to_array(),
            (self.g0[1] / self.h).to_array(),
        ]
    }

    /// The barycentric weights of each lane (`integrate`'s `barycentric_f64`, lane by lane),
    /// with the whole disc's primitives (`M0 = 1`, `G1 = G1_DISC I`) in the lanes of
    /// [`Status::Disc`].
    #[inline]
    #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
    pub(crate) fn barycentric(&self, g1_disc: Real) -> [TriangleIntegrals; 4] {
        let zero = F4::splat(0.0);
        let disc = F4::from(
            self.status
                .map(|s| if s == Status::Disc { 1.0 } else { 0.0 }),
        )
        .simd_eq(F4::splat(1.0));
        let (one, g1d) = (F4::splat(1.0), F4::splat(g1_disc));
        let m0 = disc.select(one, self.m0);
        let m1 = [disc.select(zero, self.m1[0]), disc.select(zero, self.m1[1])];
        let g0 = [disc.select(zero, self.g0[0]), disc.select(zero, self.g0[1])];
        let [xx, xy, yy] = [
            disc.select(g1d, self.g1[0]),
            disc.select(zero, self.g1[1]),
            disc.select(g1d, self.g1[2]),
        ];
        let (u, w) = (&self.u, &self.w);
        let ih = F4::splat(1.0) / self.h;
        let area2 = w[0][0] * -w[2][1] - w[0][1] * -w[2][0];
        let mut cr = [0, 1, 2].map(|j| u[j][0] * w[j][1] - u[j][1] * w[j][0]);
        let area2 = if self.huge.mask != 0 {
            // (Huge triangles: the setup's crosses from the input coordinates.)
            let m = F4::from(std::array::from_fn(|l| {
                if self.huge.mask >> l & 1 != 0 {
                    1.0
                } else {
                    0.0
                }
            }))
            .simd_eq(F4::splat(1.0));
            for (c, h) in cr.iter_mut().zip(&self.huge.cr) {
                *c = m.select(*h, *c);
            }
            m.select(self.huge.area2, area2)
        } else {
            area2
        };
        let (alpha, beta) = barycentric_coefficients(cr, w, F4::splat(1.0) / area2);
        let p = Primitives {
            m0,
            m1,
            g0,
            g1: [xx, xy, yy],
        };
        let (v, g) = barycentric(&p, alpha, beta);
        let g = g.map(|gi| [gi[0] * ih, gi[1] * ih]);
        let (m0, g0) = (
            m0.to_array(),
            [(g0[0] * ih).to_array(), (g0[1] * ih).to_array()],
        );
        let (v, g) = (v.map(F4::to_array), g.map(|c| c.map(F4::to_array)));
        std::array::from_fn(|l| {
            TriangleIntegrals::from_parts(
                [v[0][l], v[1][l], v[2][l]],
                [
                    Vector::new(g[0][0][l], g[0][1][l]),
                    Vector::new(g[1][0][l], g[1][1][l]),
                    Vector::new(g[2][0][l], g[2][1][l]),
                ],
                m0[l],
                Vector::new(g0[0][l], g0[1][l]),
            )
        })
    }
}
