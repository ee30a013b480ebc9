//! [`F4`], four `f64` lanes, and [`lanes`]: whether this CPU runs them.
//!
//! On x86-64 the lanes are one AVX register (`__m256d`) whatever the flags the crate is
//! built with, and every function that computes in them is compiled for AVX2 and FMA
//! (`#[target_feature(enable = "avx2,fma")]` on the functions the entry points call, and
//! `#[inline(always)]` below them, so that the whole of a path is one function built for
//! those instructions): a crate that depends on `integrals` with default flags (the x86-64
//! baseline) runs the same instructions as a build with `-C target-cpu=native` and gets the
//! same bits. The entry points ask [`lanes`] first (run-time detection, cached by `std`); on a
//! CPU without AVX2 and FMA (x86-64 before 2013–2015) every pair takes the general
//! double-double path, right to the same digits, more slowly.
//!
//! Each operation is the one `wide::f64x4` compiles to where AVX2 and FMA are enabled
//! (`wide` 1.7: the same intrinsics, so the same bits as the earlier native builds), lane by
//! lane the IEEE operation of `f64`; [`F4::mul_add`] is fused. Elsewhere (aarch64: NEON) the
//! lanes are `wide::f64x4` and [`lanes`] is always true.
//!
//! Soundness: an [`F4`] value is only made and used inside the paths behind [`lanes`] (the
//! type is private to the crate; the tests run on machines with AVX2 and FMA, and check it).

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::F4;
#[cfg(not(target_arch = "x86_64"))]
pub(crate) type F4 = wide::f64x4;

/// Whether this CPU runs the four-lane paths (the batch entry points' lanes, the default
/// precision's double-double chords, `Precision::Fast`): AVX2 and FMA on x86-64, detected at
/// run time whatever the flags the crate was built with; always elsewhere. Without them every
/// pair takes the general path (the same results to the promised digits, more slowly).
/// `INTEGRALS_SIMD=off` in the environment (read once) turns them off, for comparing the two.
///
/// ```
/// println!("four-lane paths: {}", integrals::simd_lanes());
/// ```
#[inline]
pub fn lanes() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    static STATE: AtomicU8 = AtomicU8::new(0);
    match STATE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let on = detect() && std::env::var("INTEGRALS_SIMD").map_or(true, |v| v != "off");
            STATE.store(if on { 1 } else { 2 }, Ordering::Relaxed);
            on
        }
    }
}

#[cfg(target_arch = "x86_64")]
fn detect() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

#[cfg(not(target_arch = "x86_64"))]
fn detect() -> bool {
    true
}

/// `m ∈ [1, 2)` from the mantissa of positive normal lanes, and the biased exponent as a
/// float: exactly, through the bits of `2⁵² + e`.
#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
pub(crate) fn mantissa_exponent(x: F4) -> (F4, F4) {
    use wide::bytemuck::cast;
    use wide::u64x4;
    let bits: u64x4 = cast(x);
    let m: F4 =
        cast((bits & u64x4::splat(0x000f_ffff_ffff_ffff)) | u64x4::splat(0x3ff0_0000_0000_0000));
    let e: F4 = cast((bits >> 52) | u64x4::splat(0x4330_0000_0000_0000));
    (m, e)
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx::mantissa_exponent;

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

    /// Four `f64` lanes in one AVX register (module docs of [`super`]).
    #[derive(Clone, Copy)]
    #[repr(transparent)]
    pub(crate) struct F4(__m256d);

    // SAFETY (every `unsafe` block below): the intrinsics need AVX, AVX2 or FMA, which the
    // CPU has wherever an `F4` exists (`super::lanes` guards every path that makes one); they
    // touch no memory but their own arguments (unaligned loads and stores of a `[f64; 4]`).

    /// The comparisons `$name(self, o)` by the predicate `$pred` of `vcmppd`.
    macro_rules! compare {
        ($($(#[$doc:meta])* $name:ident $pred:ident;)*) => {$(
            $(#[$doc])*
            #[inline(always)]
            pub fn $name(self, o: F4) -> F4 {
                F4(unsafe { _mm256_cmp_pd::<$pred>(self.0, o.0) })
            }
        )*};
    }

    impl F4 {
        /// All lanes `+0`.
        pub const ZERO: F4 = F4::from_array([0.0; 4]);

        const fn from_array(a: [f64; 4]) -> F4 {
            // SAFETY: `__m256d` is four `f64` (same size, any bits valid).
            F4(unsafe { std::mem::transmute::<[f64; 4], __m256d>(a) })
        }

        /// `v` in every lane.
        #[inline(always)]
        pub fn splat(v: f64) -> F4 {
            F4(unsafe { _mm256_set1_pd(v) })
        }
        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            // SAFETY: as `from_array`.
            unsafe { std::mem::transmute::<__m256d, [f64; 4]>(self.0) }
        }
        compare! {
            /// `self < o`, lane by lane: all ones or all zeros (ordered: false for a NaN).
            simd_lt _CMP_LT_OQ;
            /// `self ≤ o`.
            simd_le _CMP_LE_OQ;
            /// `self > o`.
            simd_gt _CMP_GT_OQ;
            /// `self ≥ o`.
            simd_ge _CMP_GE_OQ;
            /// `self = o` (ordered).
            simd_eq _CMP_EQ_OQ;
            /// `self ≠ o` (unordered: true for a NaN).
            simd_ne _CMP_NEQ_UQ;
        }
        /// Lanes that are NaN.
        #[inline(always)]
        pub fn is_nan(self) -> F4 {
            F4(unsafe { _mm256_cmp_pd::<_CMP_UNORD_Q>(self.0, self.0) })
        }
        /// For a mask: `self ? t : f`, lane by lane (by the mask's sign bits).
        #[inline(always)]
        pub fn select(self, t: F4, f: F4) -> F4 {
            F4(unsafe { _mm256_blendv_pd(f.0, t.0, self.0) })
        }
        #[inline(always)]
        fn mask_bits(self) -> i32 {
            unsafe { _mm256_movemask_pd(self.0) }
        }
        /// For a mask: bit `l` set where lane `l` is.
        #[inline(always)]
        pub fn to_bitmask(self) -> u32 {
            self.mask_bits() as u32
        }
        /// For a mask: whether any lane is set.
        #[inline(always)]
        pub fn any(self) -> bool {
            self.mask_bits() != 0
        }
        /// For a mask: whether every lane is set.
        #[inline(always)]
        pub fn all(self) -> bool {
            self.mask_bits() == 0b1111
        }
        /// `|self|`.
        #[inline(always)]
        pub fn abs(self) -> F4 {
            self & F4::splat(f64::from_bits(i64::MAX as u64))
        }
        /// `maxpd`: `self > o ? self : o`.
        #[inline(always)]
        pub fn fast_max(self, o: F4) -> F4 {
            F4(unsafe { _mm256_max_pd(self.0, o.0) })
        }
        /// `minpd`: `self < o ? self : o`.
        #[inline(always)]
        pub fn fast_min(self, o: F4) -> F4 {
            F4(unsafe { _mm256_min_pd(self.0, o.0) })
        }
        /// The larger, `self` where `o` is NaN (as `wide`).
        #[inline(always)]
        pub fn max(self, o: F4) -> F4 {
            o.is_nan().select(self, self.fast_max(o))
        }
        /// The smaller, `self` where `o` is NaN (as `wide`).
        #[inline(always)]
        pub fn min(self, o: F4) -> F4 {
            o.is_nan().select(self, self.fast_min(o))
        }
        /// `√self`, correctly rounded.
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            F4(unsafe { _mm256_sqrt_pd(self.0) })
        }
        /// `self·a + b`, rounded once.
        #[inline(always)]
        pub fn mul_add(self, a: F4, b: F4) -> F4 {
            F4(unsafe { _mm256_fmadd_pd(self.0, a.0, b.0) })
        }
        /// The nearest integer, halves away from zero (`f64::round`; `wide`'s AVX2 form:
        /// `|x| + ½` truncated, the sign put back, `|x| ≥ 2⁵²` unchanged).
        #[inline(always)]
        pub fn round(self) -> F4 {
            let a = self.abs();
            let t = F4(unsafe {
                _mm256_round_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(
                    (a + F4::splat(0.5)).0,
                )
            });
            let t = t & a.simd_ne(F4::splat(0.5f64.next_down()));
            let small = F4(unsafe {
                _mm256_castsi256_pd(_mm256_cmpgt_epi64(
                    _mm256_castpd_si256(F4::splat(4503599627370496.0).0),
                    _mm256_castpd_si256(a.0),
                ))
            })
            .abs();
            // Bits of `t` where `small` (but the sign), of `self` elsewhere.
            (small & t) | F4(unsafe { _mm256_andnot_pd(small.0, self.0) })
        }
    }

    /// `m ∈ [1, 2)` from the mantissa of positive normal lanes, and the biased exponent as
    /// a float: exactly, through the bits of `2⁵² + e`.
    #[inline(always)]
    pub(crate) fn mantissa_exponent(x: F4) -> (F4, F4) {
        unsafe {
            let bits = _mm256_castpd_si256(x.0);
            let m = _mm256_or_si256(
                _mm256_and_si256(bits, _mm256_set1_epi64x(0x000f_ffff_ffff_ffff)),
                _mm256_set1_epi64x(0x3ff0_0000_0000_0000),
            );
            let e = _mm256_or_si256(
                _mm256_srli_epi64::<52>(bits),
                _mm256_set1_epi64x(0x4330_0000_0000_0000),
            );
            (F4(_mm256_castsi256_pd(m)), F4(_mm256_castsi256_pd(e)))
        }
    }

    impl From<[f64; 4]> for F4 {
        #[inline(always)]
        fn from(a: [f64; 4]) -> F4 {
            F4(unsafe { _mm256_loadu_pd(a.as_ptr()) })
        }
    }

    impl From<f64> for F4 {
        #[inline(always)]
        fn from(v: f64) -> F4 {
            F4::splat(v)
        }
    }

    impl std::fmt::Debug for F4 {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            self.to_array().fmt(f)
        }
    }

    impl PartialEq for F4 {
        fn eq(&self, o: &F4) -> bool {
            self.to_array() == o.to_array()
        }
    }

    impl Default for F4 {
        fn default() -> F4 {
            F4::ZERO
        }
    }

    macro_rules! binary {
        ($($tr:ident $m:ident $op:ident;)*) => {$(
            impl $tr for F4 {
                type Output = F4;
                #[inline(always)]
                fn $m(self, o: F4) -> F4 {
                    F4(unsafe { $op(self.0, o.0) })
                }
            }
            // (A scalar on either side is splat, as `wide` does.)
            impl $tr<f64> for F4 {
                type Output = F4;
                #[inline(always)]
                fn $m(self, o: f64) -> F4 {
                    self.$m(F4::splat(o))
                }
            }
            impl $tr<F4> for f64 {
                type Output = F4;
                #[inline(always)]
                fn $m(self, o: F4) -> F4 {
                    F4::splat(self).$m(o)
                }
            }
        )*};
    }

    binary! {
        Add add _mm256_add_pd;
        Sub sub _mm256_sub_pd;
        Mul mul _mm256_mul_pd;
        Div div _mm256_div_pd;
        BitAnd bitand _mm256_and_pd;
        BitOr bitor _mm256_or_pd;
        BitXor bitxor _mm256_xor_pd;
    }

    macro_rules! assign {
        ($($tr:ident $m:ident $op:tt;)*) => {$(
            impl std::ops::$tr for F4 {
                #[inline(always)]
                fn $m(&mut self, o: F4) {
                    *self = *self $op o;
                }
            }
        )*};
    }

    assign! {
        AddAssign add_assign +;
        SubAssign sub_assign -;
        MulAssign mul_assign *;
        DivAssign div_assign /;
        BitAndAssign bitand_assign &;
        BitOrAssign bitor_assign |;
        BitXorAssign bitxor_assign ^;
    }

    impl Neg for F4 {
        type Output = F4;
        #[inline(always)]
        fn neg(self) -> F4 {
            self ^ F4::splat(-0.0)
        }
    }

    impl Not for F4 {
        type Output = F4;
        #[inline(always)]
        fn not(self) -> F4 {
            self ^ F4::splat(f64::from_bits(u64::MAX))
        }
    }
}
