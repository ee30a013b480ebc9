//! Double-double arithmetic: an unevaluated sum `hi + lo` of two `f64`s, about 106 bits.
//!
//! The closed forms of an edge are sums of terms much larger than their result (kernels in the
//! monomial basis have large alternating coefficients, docs/design.md §3), so the runtime evaluates
//! them in double-double and rounds once at the end. The algorithms are the classical ones of
//! Dekker (1971) and Knuth, as collected by Hida, Li & Bailey, "Library for double-double and
//! quad-double arithmetic" (2001); the transcendental functions refine an `f64` first guess by
//! one Newton step, which doubles its number of correct digits.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A double-double number `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DD {
    /// Leading part.
    pub hi: f64,
    /// Trailing part.
    pub lo: f64,
}

#[inline]
pub(crate) fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

#[inline]
fn split(a: f64) -> (f64, f64) {
    const SPLITTER: f64 = 134_217_729.0; // 2^27 + 1
    const THRESHOLD: f64 = 6.696_928_794_914_17e299; // 2^996: SPLITTER·a would overflow
    if a.abs() > THRESHOLD {
        let a = a * 3.725_290_298_461_914e-9; // 2^-28
        let t = SPLITTER * a;
        let hi = t - (t - a);
        return (hi * 268_435_456.0, (a - hi) * 268_435_456.0);
    }
    let t = SPLITTER * a;
    let hi = t - (t - a);
    (hi, a - hi)
}

/// `a·b` exactly, as `(p, e)` with `p = fl(a·b)`.
#[inline]
pub(crate) fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    // (On x86-64 always by `mul_add`: inlined into the lanes' paths, built for FMA
    // (`crate::simd`), it is one instruction; elsewhere in a build without FMA it is a call of
    // the C library's `fma`, which uses the instruction where the CPU has it, and was still
    // faster than Dekker's split in the general path, 8–16 % per pair on the `random` and
    // `huge` cases.)
    if cfg!(any(target_feature = "fma", target_arch = "x86_64")) {
        (p, a.mul_add(b, -p))
    } else {
        let (ah, al) = split(a);
        let (bh, bl) = split(b);
        (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
    }
}

/// `1/n!` as double-doubles (exact rationals rounded twice, computed offline with exact
/// fractions).
const INV_FACT: [(f64, f64); 30] = [
    (1.0, 0.0),
    (1.0, 0.0),
    (0.5, 0.0),
    (0.16666666666666666, 9.25185853854297e-18),
    (0.041666666666666664, 2.3129646346357427e-18),
    (0.008333333333333333, 1.1564823173178714e-19),
    (0.001388888888888889, -5.300543954373577e-20),
    (0.0001984126984126984, 1.7209558293420705e-22),
    (2.48015873015873e-05, 2.1511947866775882e-23),
    (2.7557319223985893e-06, -1.858393274046472e-22),
    (2.755731922398589e-07, 2.3767714622250297e-23),
    (2.505210838544172e-08, -1.448814070935912e-24),
    (2.08767569878681e-09, -1.20734505911326e-25),
    (1.6059043836821613e-10, 1.2585294588752098e-26),
    (1.1470745597729725e-11, 2.0655512752830745e-28),
    (7.647163731819816e-13, 7.03872877733453e-30),
    (4.779477332387385e-14, 4.399205485834081e-31),
    (2.8114572543455206e-15, 1.6508842730861433e-31),
    (1.5619206968586225e-16, 1.1910679660273754e-32),
    (8.22063524662433e-18, 2.2141894119604265e-34),
    (4.110317623312165e-19, 1.4412973378659527e-36),
    (1.9572941063391263e-20, -1.3643503830087908e-36),
    (8.896791392450574e-22, -7.911402614872376e-38),
    (3.868170170630684e-23, -8.843177655482344e-40),
    (1.6117375710961184e-24, -3.6846573564509766e-41),
    (6.446950284384474e-26, -1.9330404233703465e-42),
    (2.4795962632247976e-27, -1.2953730964765229e-43),
    (9.183689863795546e-29, 1.4303150396787322e-45),
    (3.279889237069838e-30, 1.5117542744029879e-46),
    (1.1309962886447716e-31, 1.0498015412959506e-47),
];

fn inv_fact(n: usize) -> DD {
    let (hi, lo) = INV_FACT[n];
    DD { hi, lo }
}

impl DD {
    /// Zero.
    pub const ZERO: DD = DD { hi: 0.0, lo: 0.0 };
    /// One.
    pub const ONE: DD = DD { hi: 1.0, lo: 0.0 };
    /// π.
    pub const PI: DD = DD {
        hi: std::f64::consts::PI,
        lo: 1.224_646_799_147_353_2e-16,
    };
    /// π/2.
    pub const FRAC_PI_2: DD = DD {
        hi: std::f64::consts::FRAC_PI_2,
        lo: 6.123_233_995_736_766e-17,
    };
    /// ln 2.
    pub const LN_2: DD = DD {
        hi: std::f64::consts::LN_2,
        lo: 2.319_046_813_846_299_6e-17,
    };

    /// `hi + lo` from two parts that are already normalised (as emitted by the code generator).
    #[inline]
    pub const fn new(hi: f64, lo: f64) -> DD {
        DD { hi, lo }
    }

    /// The exact value of `a`.
    #[inline]
    pub const fn from_f64(a: f64) -> DD {
        DD { hi: a, lo: 0.0 }
    }

    /// `a − b` exactly.
    #[inline]
    pub fn diff(a: f64, b: f64) -> DD {
        let (s, e) = two_sum(a, -b);
        DD { hi: s, lo: e }
    }

    /// `a·b` exactly.
    #[inline]
    pub fn prod(a: f64, b: f64) -> DD {
        let (p, e) = two_prod(a, b);
        DD { hi: p, lo: e }
    }

    /// Rounded to the nearest `f64` (up to one rounding of `hi + lo`).
    #[inline]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// `|self|`.
    #[inline]
    pub fn abs(self) -> DD {
        if self.hi < 0.0 {
            -self
        } else {
            self
        }
    }

    /// `self · 2ᵏ` for a small power of two factor `f` (exact).
    #[inline]
    pub fn scale(self, f: f64) -> DD {
        DD {
            hi: self.hi * f,
            lo: self.lo * f,
        }
    }

    /// `self · b` for an `f64` `b`.
    #[inline]
    pub fn mul_f64(self, b: f64) -> DD {
        let (p, e) = two_prod(self.hi, b);
        let e = e + self.lo * b;
        let (hi, lo) = quick_two_sum(p, e);
        DD { hi, lo }
    }

    /// `self / b` for an `f64` `b`.
    #[inline]
    pub fn div_f64(self, b: f64) -> DD {
        let q1 = self.hi / b;
        let r = self - DD::prod(q1, b);
        let q2 = r.hi / b;
        let r = r - DD::prod(q2, b);
        let q3 = r.hi / b;
        let (hi, lo) = quick_two_sum(q1, q2);
        DD { hi, lo } + DD::from_f64(q3)
    }

    /// `√self` (zero for non-positive input).
    pub fn sqrt(self) -> DD {
        if self.hi <= 0.0 {
            return DD::ZERO;
        }
        let y = self.hi.sqrt();
        let r = self - DD::prod(y, y);
        let (hi, lo) = quick_two_sum(y, r.hi / (2.0 * y));
        DD { hi, lo }
    }

    /// `eˢᵉˡᶠ`, for `|self| < 700`.
    pub fn exp(self) -> DD {
        if self.hi > 709.0 {
            return DD::from_f64(f64::INFINITY);
        }
        if self.hi < -745.0 {
            return DD::ZERO;
        }
        // self = k ln2 + r, |r| ≤ ln2/2; then e^r = (e^(r/512))^512 with a Taylor series.
        let k = (self.hi / std::f64::consts::LN_2).round();
        let r = (self - DD::LN_2.mul_f64(k)).scale(1.0 / 512.0);
        // e^r − 1 = r + r²/2! + … + r¹¹/11! in Horner form (|r| ≤ 7e-4: r¹²/12! < 1e-46).
        let mut sum = inv_fact(11);
        for n in (1..11).rev() {
            sum = sum * r + inv_fact(n);
        }
        let mut sum = sum * r;
        // (1 + s)^2 − 1 = s (2 + s), nine times, keeping the small part exact.
        for _ in 0..9 {
            sum = sum * (sum + DD::from_f64(2.0));
        }
        (sum + DD::ONE).scale(2f64.powi(k as i32))
    }

    /// `ln self` for `self > 0`.
    pub fn ln(self) -> DD {
        let y = DD::from_f64(self.hi.ln());
        // One Newton step for exp(y) = x: y ← y + x·e^(−y) − 1.
        y + self * (-y).exp() - DD::ONE
    }

    /// `asinh self = ln(self + √(self² + 1))`, by symmetry for negative `self` (no
    /// cancellation in the sum).
    pub fn asinh(self) -> DD {
        if self.hi < 0.0 {
            return -(-self).asinh();
        }
        (self + (self * self + DD::ONE).sqrt()).ln()
    }

    /// `sinh self = (eˢᵉˡᶠ − e⁻ˢᵉˡᶠ)/2`.
    pub fn sinh(self) -> DD {
        let e = self.exp();
        (e - DD::ONE / e) * DD::from_f64(0.5)
    }

    /// `(sin θ, cos θ)` for `|θ| ≤ π` (reduced to `|r| ≤ π/4` by quarter turns).
    pub fn sin_cos(self) -> (DD, DD) {
        let j = (self.hi / std::f64::consts::FRAC_PI_2).round();
        let r = self - DD::FRAC_PI_2.mul_f64(j);
        let r2 = r * r;
        // Taylor series in Horner form, |r| ≤ π/4: terms to r²⁷/27! reach 1e-33.
        let sign = |k: usize| if k.is_multiple_of(2) { 1.0 } else { -1.0 };
        let mut s = inv_fact(27).scale(sign(13));
        let mut c = inv_fact(28).scale(sign(14));
        for k in (0..13).rev() {
            s = s * r2 + inv_fact(2 * k + 1).scale(sign(k));
            c = c * r2 + inv_fact(2 * k + 2).scale(sign(k + 1));
        }
        let s = s * r;
        let c = c * r2 + DD::ONE;
        match (j as i64).rem_euclid(4) {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    /// `atan2(y, x)` in `(−π, π]`.
    pub fn atan2(y: DD, x: DD) -> DD {
        if y.hi == 0.0 && x.hi == 0.0 {
            return DD::ZERO;
        }
        let t0 = DD::from_f64(y.hi.atan2(x.hi));
        let (s, c) = t0.sin_cos();
        // θ = θ₀ + atan((y cos θ₀ − x sin θ₀)/(x cos θ₀ + y sin θ₀)); the argument is O(ε).
        let num = y * c - x * s;
        let den = x * c + y * s;
        t0 + num / den
    }

    /// Whether `self < other`.
    #[inline]
    pub fn lt(self, other: DD) -> bool {
        self.hi < other.hi || (self.hi == other.hi && self.lo < other.lo)
    }
}

impl Add for DD {
    type Output = DD;
    #[inline]
    fn add(self, b: DD) -> DD {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let e = e + t;
        let (s, e) = quick_two_sum(s, e);
        let e = e + f;
        let (hi, lo) = quick_two_sum(s, e);
        DD { hi, lo }
    }
}

impl Sub for DD {
    type Output = DD;
    #[inline]
    fn sub(self, b: DD) -> DD {
        self + (-b)
    }
}

impl Neg for DD {
    type Output = DD;
    #[inline]
    fn neg(self) -> DD {
        DD {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Mul for DD {
    type Output = DD;
    #[inline]
    fn mul(self, b: DD) -> DD {
        let (p, e) = two_prod(self.hi, b.hi);
        let e = e + (self.hi * b.lo + self.lo * b.hi);
        let (hi, lo) = quick_two_sum(p, e);
        DD { hi, lo }
    }
}

impl Div for DD {
    type Output = DD;
    #[inline]
    fn div(self, b: DD) -> DD {
        let q1 = self.hi / b.hi;
        let r = self - b.mul_f64(q1);
        let q2 = r.hi / b.hi;
        let r = r - b.mul_f64(q2);
        let q3 = r.hi / b.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        DD { hi, lo } + DD::from_f64(q3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DD, b: DD, tol: f64) -> bool {
        (a - b).to_f64().abs() <= tol * b.to_f64().abs().max(1e-300)
    }

    #[test]
    fn arithmetic_identities_hold_to_double_double_precision() {
        let third = DD::ONE / DD::from_f64(3.0);
        assert!(close(third * DD::from_f64(3.0), DD::ONE, 1e-31));
        let two = DD::from_f64(2.0);
        let r = two.sqrt();
        assert!(close(r * r, two, 1e-31));
        assert_eq!(DD::from_f64(0.0).sqrt(), DD::ZERO);
    }

    #[test]
    fn exp_and_ln_are_inverse_and_match_known_values() {
        // e = 2.718281828459045235360287471352662497757...
        let e = DD::ONE.exp();
        assert!(close(
            e,
            DD::new(std::f64::consts::E, 1.445_646_891_729_250_2e-16),
            1e-31
        ));
        for x in [1e-8, 0.3, 1.0, 2.5, 17.0, 1e5] {
            let v = DD::from_f64(x);
            // exp amplifies the absolute error of ln x by x: relative 1e-32 · |ln x| ≤ 2e-30.
            assert!(close(v.ln().exp(), v, 4e-30), "{x}");
        }
        assert!(close(DD::from_f64(2.0).ln(), DD::LN_2, 1e-31));
    }

    #[test]
    fn asinh_inverts_sinh() {
        for x in [-3.0, -0.4, 1e-3, 0.7, 2.0, 6.5] {
            let v = DD::from_f64(x);
            assert!(close(v.sinh().asinh(), v, 1e-30), "{x}");
        }
        assert_eq!(DD::ZERO.asinh(), DD::ZERO);
    }

    #[test]
    fn atan2_matches_exact_angles() {
        // atan2(1, 1) = π/4; atan2(1, 0) = π/2; atan2(0, −1) = π; atan2(√3, 1) = π/3.
        let one = DD::ONE;
        assert!(close(DD::atan2(one, one), DD::PI.scale(0.25), 1e-31));
        assert!(close(DD::atan2(one, DD::ZERO), DD::FRAC_PI_2, 1e-31));
        assert!(close(DD::atan2(DD::ZERO, -one), DD::PI, 1e-31));
        let s3 = DD::from_f64(3.0).sqrt();
        assert!(close(DD::atan2(s3, one), DD::PI / DD::from_f64(3.0), 1e-31));
        assert!(close(
            DD::atan2(-s3, -one),
            -(DD::PI * DD::from_f64(2.0) / DD::from_f64(3.0)),
            1e-31
        ));
    }

    #[test]
    fn sin_cos_pythagoras() {
        for x in [0.1, 0.7, 1.5, 2.9, -3.1] {
            let (s, c) = DD::from_f64(x).sin_cos();
            assert!(close(s * s + c * c, DD::ONE, 1e-31), "{x}");
            assert!((s.to_f64() - x.sin()).abs() < 1e-15);
        }
    }
}
