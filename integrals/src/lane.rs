//! [`Lane`]: the arithmetic, comparisons and selects that the fast path's checks and sums are
//! written in once, for one pair in `f64` and for four pairs (or four edges) in [`F4`].
//!
//! A check such as "the triangle's box lies beyond the support square" or "the pair needs the
//! direct forms" is the same arithmetic whether it decides one pair or four side by side; the
//! only differences are what a comparison returns (a `bool`, or a mask lane by lane) and how
//! a choice is made (a branch-free select either way). Code generic over `L: Lane` states it
//! once; `f64` and [`F4`] give it the same IEEE operations, so both instantiations round
//! alike, lane by lane.
//!
//! The method names are those of `wide` (`simd_lt`, `fast_min`, …), so that code written for
//! [`F4`] reads the same generic; [`Lane::select`] and [`Lane::keep`] are associated functions
//! (a `bool` has no methods to add).

use crate::math::{Real, F4};
use std::ops::{Add, BitAnd, BitAndAssign, BitOr, BitOrAssign, Div, Mul, Neg, Not, Sub};

/// One `f64` or four lanes of them (module docs).
pub(crate) trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// What a comparison gives: `bool`, or a lane mask.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>
        + BitAndAssign
        + BitOrAssign;

    /// `v` in every lane.
    fn splat(v: Real) -> Self;
    /// `self < o`, lane by lane.
    fn simd_lt(self, o: Self) -> Self::Mask;
    /// `self ≤ o`.
    fn simd_le(self, o: Self) -> Self::Mask;
    /// `self > o`.
    fn simd_gt(self, o: Self) -> Self::Mask;
    /// `self ≥ o`.
    fn simd_ge(self, o: Self) -> Self::Mask;
    /// `m ? t : f`, lane by lane, without a branch.
    fn select(m: Self::Mask, t: Self, f: Self) -> Self;
    /// `m ? v : +0` (a third of a select on SSE2 for [`F4`]).
    fn keep(m: Self::Mask, v: Self) -> Self;
    /// `self < o ? self : o`: one comparison (it may drop a NaN; callers decide NaN input
    /// first), the `minpd` of x86.
    fn fast_min(self, o: Self) -> Self;
    /// `self > o ? self : o`, as [`Lane::fast_min`].
    fn fast_max(self, o: Self) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// `self` with the sign bit of `s` (for `self ≥ +0`: `copysign`).
    fn sign_of(self, s: Self) -> Self;
    /// Whether the sign bit is set (`−0` included), as a mask.
    fn negative(self) -> Self::Mask;
    /// Whether every lane of `m` is set.
    fn all(m: Self::Mask) -> bool;

    /// Lanes whose values are finite (as `f64::is_finite`).
    #[inline(always)]
    fn finite(self) -> Self::Mask {
        self.abs().simd_lt(Self::splat(Real::INFINITY))
    }
}

impl Lane for Real {
    type Mask = bool;

    #[inline(always)]
    fn splat(v: Real) -> Self {
        v
    }
    #[inline(always)]
    fn simd_lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn simd_le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn simd_gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn simd_ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn select(m: bool, t: Self, f: Self) -> Self {
        // (How random geometry falls is not predictable: a conditional move, not a branch.)
        std::hint::select_unpredictable(m, t, f)
    }
    #[inline(always)]
    fn keep(m: bool, v: Self) -> Self {
        std::hint::select_unpredictable(m, v, 0.0)
    }
    #[inline(always)]
    fn fast_min(self, o: Self) -> Self {
        std::hint::select_unpredictable(self < o, self, o)
    }
    #[inline(always)]
    fn fast_max(self, o: Self) -> Self {
        std::hint::select_unpredictable(self > o, self, o)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Real::abs(self)
    }
    #[inline(always)]
    fn sign_of(self, s: Self) -> Self {
        self.copysign(s)
    }
    #[inline(always)]
    fn negative(self) -> bool {
        self.is_sign_negative()
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
}

impl Lane for F4 {
    type Mask = F4;

    #[inline(always)]
    fn splat(v: Real) -> Self {
        F4::splat(v)
    }
    #[inline(always)]
    fn simd_lt(self, o: Self) -> F4 {
        F4::simd_lt(self, o)
    }
    #[inline(always)]
    fn simd_le(self, o: Self) -> F4 {
        F4::simd_le(self, o)
    }
    #[inline(always)]
    fn simd_gt(self, o: Self) -> F4 {
        F4::simd_gt(self, o)
    }
    #[inline(always)]
    fn simd_ge(self, o: Self) -> F4 {
        F4::simd_ge(self, o)
    }
    #[inline(always)]
    fn select(m: F4, t: Self, f: Self) -> Self {
        m.select(t, f)
    }
    #[inline(always)]
    fn keep(m: F4, v: Self) -> Self {
        m & v
    }
    #[inline(always)]
    fn fast_min(self, o: Self) -> Self {
        F4::fast_min(self, o)
    }
    #[inline(always)]
    fn fast_max(self, o: Self) -> Self {
        F4::fast_max(self, o)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F4::abs(self)
    }
    #[inline(always)]
    fn sign_of(self, s: Self) -> Self {
        self | (s & F4::splat(-0.0))
    }
    #[inline(always)]
    fn negative(self) -> F4 {
        ((self & F4::splat(-0.0)) | F4::splat(1.0)).simd_lt(F4::splat(0.0))
    }
    #[inline(always)]
    fn all(m: F4) -> bool {
        m.all()
    }
}

#[cfg(test)]
mod tests {
    use super::{Lane, F4};

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
    }

    /// Every operation of the four lanes is the `f64` operation lane by lane (bitwise, the sign
    /// of zero included), on values of both signs, zeros, and infinities.
    #[test]
    fn lanes_are_the_scalar_operations() {
        let mut s = 7u64;
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-310,
        ];
        for i in 0..4000 {
            let pick = |s: &mut u64, k: usize| {
                if i % 5 == 0 {
                    special[(k + i) % special.len()]
                } else {
                    lcg(s)
                }
            };
            let a: [f64; 4] = std::array::from_fn(|k| pick(&mut s, k));
            let b: [f64; 4] = std::array::from_fn(|k| pick(&mut s, k + 3));
            let (fa, fb) = (F4::from(a), F4::from(b));
            let m = <F4 as Lane>::simd_lt(fa, fb);
            let lanes = [
                <F4 as Lane>::select(m, fa, fb),
                <F4 as Lane>::keep(<F4 as Lane>::simd_ge(fa, fb), fa),
                <F4 as Lane>::fast_min(fa, fb),
                <F4 as Lane>::fast_max(fa, fb),
                <F4 as Lane>::abs(fa),
                <F4 as Lane>::sign_of(<F4 as Lane>::abs(fa), fb),
                <F4 as Lane>::select(<F4 as Lane>::negative(fa), fb, fa),
                <F4 as Lane>::select(<F4 as Lane>::finite(fa), fa, fb),
            ]
            .map(F4::to_array);
            for k in 0..4 {
                let (x, y) = (a[k], b[k]);
                let one = [
                    <f64 as Lane>::select(x < y, x, y),
                    <f64 as Lane>::keep(x >= y, x),
                    <f64 as Lane>::fast_min(x, y),
                    <f64 as Lane>::fast_max(x, y),
                    <f64 as Lane>::abs(x),
                    <f64 as Lane>::sign_of(x.abs(), y),
                    <f64 as Lane>::select(<f64 as Lane>::negative(x), y, x),
                    <f64 as Lane>::select(<f64 as Lane>::finite(x), x, y),
                ];
                for (op, (l, o)) in lanes.iter().zip(one).enumerate() {
                    assert_eq!(l[k].to_bits(), o.to_bits(), "op {op}: {x:e}, {y:e}");
                }
            }
        }
    }
}
