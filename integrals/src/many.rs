//! The entry points for many (particle, triangle) pairs at once: what a simulation's
//! neighbour loop calls.
//!
//! Each result equals that of the per-pair entry point ([`crate::value_with`],
//! [`crate::value_and_gradient_with`], [`crate::integrate_with`]) for the same pair and
//! [`Precision`] (to the sign of a zero). With [`Precision::Fast`] and a kernel of one piece
//! (the Wendland functions, `poly6`) or one the fast path sums as one-zone parts (the
//! B-splines), four pairs share the SIMD lanes, one pair per lane (`crate::fast::pairs`):
//! every lane does useful work, and how each triangle falls across its particle's support is
//! a select instead of a branch. With [`Precision::Exact`] and a kernel of one piece, four
//! pairs share the double-double lanes of the default path the same way
//! (`crate::fast::checked::checked4`). Pairs the lanes do not settle — and every pair for
//! other kernels, the B-splines with [`Precision::Exact`] included — go through the
//! per-pair entry point.
//!
//! # Example
//! ```
//! use integrals::{kernels::Wendland4, Pair, Precision, Triangle};
//! use nalgebra::Point2;
//! let tri = Triangle::new(Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, 1.0));
//! let pairs: Vec<Pair> = (0..10)
//!     .map(|i| Pair::new(tri, Point2::new(0.1 * i as f64, 0.2), 0.5))
//!     .collect();
//! let mut out = Vec::new();
//! integrals::value_many::<Wendland4>(&pairs, Precision::Fast, &mut out);
//! for (p, m0) in pairs.iter().zip(&out) {
//!     let one = integrals::value_with::<Wendland4>(&p.tri, p.x, p.h, Precision::Fast);
//!     assert_eq!(m0, &one);
//! }
//! ```

// (`unsafe`: the calls into the lanes, after `simd::lanes()`.)
#![allow(unsafe_code)]
use crate::edge::Terms;
use crate::error::IntegralError;
use crate::fast;
use crate::fast::checked::{barycentric4, checked4};
use crate::fast::pairs::{self, PairRef};
use crate::fast::Status;
use crate::geometry::Triangle;
use crate::integrate::settled_parts;
use crate::kernel::Kernel;
use crate::math::{Point, Real, Vector, F4};
use crate::reject;
use crate::{
    integrate_with, value_and_gradient_with, value_with, Precision, TriangleIntegrals,
    ValueGradient,
};

/// One particle against one triangle: the input of the batch entry points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// The triangle.
    pub tri: Triangle,
    /// The particle.
    pub x: Point,
    /// The support radius.
    pub h: Real,
}

impl Pair {
    /// The pair of `tri` and the particle at `x` with support radius `h`.
    pub fn new(tri: Triangle, x: Point, h: Real) -> Self {
        Pair { tri, x, h }
    }
}

/// Whether the four-pair lanes serve `K` at `precision`: the fast path's
/// ([`pairs::fast4`]) or the default precision's double-double path
/// ([`fast::checked::checked4`]).
fn in_lanes<K: Kernel>(precision: Precision) -> bool {
    match precision {
        Precision::Fast => fast::in_lanes::<K>(),
        Precision::Exact => fast::checked_in_lanes::<K>(),
    }
}

/// Pushes one result per pair, in order: each group of four consecutive pairs is first
/// tested in lanes for triangles outside their particles' supports
/// ([`reject::outside_support4`], the per-pair entry points' first test, as cheap here): a
/// group wholly outside pushes four `zero`s; otherwise `four` pushes the group's results
/// (with `lanes`), or each pair gets `zero` if outside and `one` if not. The remainder gets
/// `one` unless outside.
#[inline(always)]
fn each<T>(
    pairs: &[Pair],
    lanes: bool,
    out: &mut Vec<T>,
    zero: impl Fn() -> T,
    mut four: impl FnMut(&[PairRef; 4], u32, &mut Vec<T>),
    one: impl Fn(&Pair) -> T,
) {
    out.clear();
    out.reserve(pairs.len());
    let (groups, rest) = pairs.as_chunks::<4>();
    for g in groups {
        let outside = reject::outside_support4(&frames4(g));
        if outside == 0b1111 {
            out.extend([zero(), zero(), zero(), zero()]);
            continue;
        }
        if lanes {
            four_of(&mut four, g, outside, out);
        } else {
            some_of(&one, &zero, g, outside, out);
        }
    }
    if let Some(first) = rest.first() {
        // The last one to three pairs: rejected in lanes too (padded with the first of
        // them), the others pair by pair.
        let g: [Pair; 4] = std::array::from_fn(|l| *rest.get(l).unwrap_or(first));
        let outside = reject::outside_support4(&frames4(&g));
        some_of(&one, &zero, &g[..rest.len()], outside, out);
    }
}

/// `four` on a group not wholly outside, out of line: the reject loop of [`each`] stays small.
#[inline(never)]
fn four_of<T>(
    four: &mut impl FnMut(&[PairRef; 4], u32, &mut Vec<T>),
    g: &[Pair; 4],
    outside: u32,
    out: &mut Vec<T>,
) {
    let refs: [PairRef; 4] = [
        (&g[0].tri, g[0].x, g[0].h),
        (&g[1].tri, g[1].x, g[1].h),
        (&g[2].tri, g[2].x, g[2].h),
        (&g[3].tri, g[3].x, g[3].h),
    ];
    four(&refs, outside, out);
}

/// `zero` or `one` for each pair of a group not wholly outside (bit `l` of `outside` for
/// pair `l`), out of line (as [`four_of`]).
#[inline(never)]
fn some_of<T>(
    one: &impl Fn(&Pair) -> T,
    zero: &impl Fn() -> T,
    g: &[Pair],
    outside: u32,
    out: &mut Vec<T>,
) {
    for (l, p) in g.iter().enumerate() {
        out.push(if outside & (1 << l) != 0 {
            zero()
        } else {
            one(p)
        });
    }
}

/// Without the lanes (`crate::simd::lanes`): `one` for every pair, in order, into `out`
/// (cleared first).
fn pair_by_pair<T>(pairs: &[Pair], out: &mut Vec<T>, one: impl Fn(&Pair) -> T) {
    out.clear();
    out.extend(pairs.iter().map(one));
}

/// The four pairs' vertices relative to their particles, in lanes.
#[inline(always)]
fn frames4(g: &[Pair; 4]) -> reject::Frames4 {
    #[inline(always)]
    fn lane(g: &[Pair; 4], f: impl Fn(&Pair) -> Real) -> F4 {
        F4::from([f(&g[0]), f(&g[1]), f(&g[2]), f(&g[3])])
    }
    reject::Frames4 {
        dx: [
            lane(g, |p| p.tri.vertices[0].x - p.x.x),
            lane(g, |p| p.tri.vertices[1].x - p.x.x),
            lane(g, |p| p.tri.vertices[2].x - p.x.x),
        ],
        dy: [
            lane(g, |p| p.tri.vertices[0].y - p.x.y),
            lane(g, |p| p.tri.vertices[1].y - p.x.y),
            lane(g, |p| p.tri.vertices[2].y - p.x.y),
        ],
        h: lane(g, |p| p.h),
    }
}

/// [`value_with`] for every pair: `out` is cleared, then holds one result per pair, in order.
pub fn value_many<K: Kernel>(
    pairs: &[Pair],
    precision: Precision,
    out: &mut Vec<Result<Real, IntegralError>>,
) {
    if crate::simd::lanes() {
        // SAFETY: the CPU runs the lanes.
        unsafe { value_many_lanes::<K>(pairs, precision, out) }
    } else {
        pair_by_pair(pairs, out, |p| value_with::<K>(&p.tri, p.x, p.h, precision));
    }
}

/// [`value_many`] in the lanes (module docs).
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn value_many_lanes<K: Kernel>(
    pairs: &[Pair],
    precision: Precision,
    out: &mut Vec<Result<Real, IntegralError>>,
) {
    let one = |p: &Pair| value_with::<K>(&p.tri, p.x, p.h, precision);
    each(
        pairs,
        in_lanes::<K>(precision),
        out,
        || Ok(0.0),
        |g, outside, out| {
            if precision == Precision::Exact {
                let c = checked4::<K, { Terms::VALUE.bits() }>(g);
                for (l, p) in g.iter().enumerate() {
                    let m0 = c.p[l].m0.to_f64();
                    let s = c.status[l];
                    out.push(match s {
                        _ if outside & (1 << l) != 0 => Ok(0.0),
                        Status::Zero => Ok(0.0),
                        Status::Edges
                            if m0.is_finite()
                                && settled_parts(
                                    s,
                                    c.scale[l],
                                    c.p[l].m0.hi,
                                    Real::INFINITY,
                                    0.0,
                                ) =>
                        {
                            Ok(m0)
                        }
                        _ => value_with::<K>(p.0, p.1, p.2, precision),
                    });
                }
                return;
            }
            let lanes = pairs::fast4::<K, { Terms::VALUE.bits() }>(g);
            let (status, m0) = (lanes.status, lanes.m0());
            for l in 0..4 {
                out.push(match status[l] {
                    _ if outside & (1 << l) != 0 => Ok(0.0),
                    Status::Zero => Ok(0.0),
                    Status::Disc => Ok(1.0),
                    Status::Edges if m0[l].is_finite() => Ok(m0[l]),
                    _ => value_with::<K>(g[l].0, g[l].1, g[l].2, precision),
                });
            }
        },
        one,
    );
}

/// [`value_and_gradient_with`] for every pair: `out` is cleared, then holds one result per
/// pair, in order.
pub fn value_and_gradient_many<K: Kernel>(
    pairs: &[Pair],
    precision: Precision,
    out: &mut Vec<Result<ValueGradient, IntegralError>>,
) {
    if crate::simd::lanes() {
        // SAFETY: the CPU runs the lanes.
        unsafe { value_and_gradient_many_lanes::<K>(pairs, precision, out) }
    } else {
        pair_by_pair(pairs, out, |p| {
            value_and_gradient_with::<K>(&p.tri, p.x, p.h, precision)
        });
    }
}

/// [`value_and_gradient_many`] in the lanes (module docs).
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn value_and_gradient_many_lanes<K: Kernel>(
    pairs: &[Pair],
    precision: Precision,
    out: &mut Vec<Result<ValueGradient, IntegralError>>,
) {
    let one = |p: &Pair| value_and_gradient_with::<K>(&p.tri, p.x, p.h, precision);
    let zero = || {
        Ok(ValueGradient {
            value: 0.0,
            gradient: Vector::zeros(),
        })
    };
    each(
        pairs,
        in_lanes::<K>(precision),
        out,
        zero,
        |g, outside, out| {
            if precision == Precision::Exact {
                let c = checked4::<K, { Terms::VALUE_GRADIENT.bits() }>(g);
                for (l, q) in g.iter().enumerate() {
                    let (p, s, h) = (&c.p[l], c.status[l], q.2);
                    let hg = p.g0[0].hi.abs().max(p.g0[1].hi.abs());
                    let r = ValueGradient {
                        value: p.m0.to_f64(),
                        gradient: Vector::new(p.g0[0].to_f64(), p.g0[1].to_f64()) / h,
                    };
                    let fine = (r.value + r.gradient.x + r.gradient.y).is_finite()
                        && settled_parts(s, c.scale[l], p.m0.hi, hg, 0.0);
                    out.push(match s {
                        _ if outside & (1 << l) != 0 => zero(),
                        Status::Zero => zero(),
                        Status::Edges if fine => Ok(r),
                        _ => value_and_gradient_with::<K>(q.0, q.1, q.2, precision),
                    });
                }
                return;
            }
            let lanes = pairs::fast4::<K, { Terms::VALUE_GRADIENT.bits() }>(g);
            let (status, m0, [gx, gy]) = (lanes.status, lanes.m0(), lanes.gradient());
            let (g0x, g0y) = (lanes.g0[0].to_array(), lanes.g0[1].to_array());
            for l in 0..4 {
                let fine =
                    (m0[l] + g0x[l] + g0y[l]).is_finite() && gx[l].is_finite() && gy[l].is_finite();
                out.push(match status[l] {
                    _ if outside & (1 << l) != 0 => zero(),
                    Status::Zero => zero(),
                    Status::Disc => Ok(ValueGradient {
                        value: 1.0,
                        gradient: Vector::zeros(),
                    }),
                    Status::Edges if fine => Ok(ValueGradient {
                        value: m0[l],
                        gradient: Vector::new(gx[l], gy[l]),
                    }),
                    _ => value_and_gradient_with::<K>(g[l].0, g[l].1, g[l].2, precision),
                });
            }
        },
        one,
    );
}

/// [`integrate_with`] (the full barycentric set) for every pair: `out` is cleared, then holds
/// one result per pair, in order.
pub fn integrate_many<K: Kernel>(
    pairs: &[Pair],
    precision: Precision,
    out: &mut Vec<Result<TriangleIntegrals, IntegralError>>,
) {
    if crate::simd::lanes() {
        // SAFETY: the CPU runs the lanes.
        unsafe { integrate_many_lanes::<K>(pairs, precision, out) }
    } else {
        pair_by_pair(pairs, out, |p| {
            integrate_with::<K>(&p.tri, p.x, p.h, precision)
        });
    }
}

/// [`integrate_many`] in the lanes (module docs).
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
fn integrate_many_lanes<K: Kernel>(
    pairs: &[Pair],
    precision: Precision,
    out: &mut Vec<Result<TriangleIntegrals, IntegralError>>,
) {
    let one = |p: &Pair| integrate_with::<K>(&p.tri, p.x, p.h, precision);
    each(
        pairs,
        in_lanes::<K>(precision),
        out,
        || Ok(TriangleIntegrals::zero()),
        |g, outside, out| {
            if precision == Precision::Exact {
                let c = checked4::<K, { Terms::ALL.bits() }>(g);
                let (full, k) = barycentric4(&c, [g[0].2, g[1].2, g[2].2, g[3].2]);
                for l in 0..4 {
                    let (r, s, h) = (&full[l], c.status[l], g[l].2);
                    let hg = r.g.iter().fold(r.g0.amax(), |m, g| m.max(g.amax())) * h;
                    let fine =
                        r.is_finite() && settled_parts(s, c.scale[l], c.p[l].m0.hi, hg, k[l]);
                    out.push(match s {
                        _ if outside & (1 << l) != 0 => Ok(TriangleIntegrals::zero()),
                        Status::Zero => Ok(TriangleIntegrals::zero()),
                        Status::Edges if fine => Ok(*r),
                        _ => integrate_with::<K>(g[l].0, g[l].1, g[l].2, precision),
                    });
                }
                return;
            }
            let lanes = pairs::fast4::<K, { Terms::ALL.bits() }>(g);
            let (status, full) = (lanes.status, lanes.barycentric(K::G1_DISC));
            for l in 0..4 {
                out.push(match status[l] {
                    _ if outside & (1 << l) != 0 => Ok(TriangleIntegrals::zero()),
                    Status::Zero => Ok(TriangleIntegrals::zero()),
                    Status::Disc | Status::Edges if full[l].is_finite() => Ok(full[l]),
                    _ => integrate_with::<K>(g[l].0, g[l].1, g[l].2, precision),
                });
            }
        },
        one,
    );
}
