//! The one scalar alias, the nalgebra types used everywhere (runtime and generated code), and
//! the four-lane SIMD type.

/// The floating-point type of every computation.
pub type Real = f64;
/// A point in the plane.
pub type Point = nalgebra::Point2<Real>;
/// A vector in the plane.
pub type Vector = nalgebra::Vector2<Real>;
/// A 2×2 matrix (the symmetric tensor `G1`).
pub type Matrix = nalgebra::Matrix2<Real>;

/// Four `f64` lanes (one AVX register on x86-64, built for AVX2 and FMA whatever the crate's
/// flags: [`crate::simd`]): the fast path's and the batch rejection's SIMD type.
pub(crate) use crate::simd::F4;

/// `2^−⌈log₂ size⌉`: the power of two that scales `size` into `(1/2, 1]` (exactly, by
/// multiplication), clamped to the normal range `[2^−1022, 2^1022]`. Built from its bits:
/// `2f64.powi(-1024)` is computed as `1/2^1024 = 1/∞ = 0` at run time.
pub(crate) fn scale_for(size: Real) -> Real {
    let e = (size.log2().ceil() as i32).clamp(-1022, 1022);
    Real::from_bits(((1023 - e) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::{scale_for, Real};

    #[test]
    fn scale_for_is_a_power_of_two_bringing_size_below_one() {
        for size in [1e-310, 1e-300, 0.3, 1.0, 1.5, 3e10, 1e307, 1.7e308] {
            let k = scale_for(size);
            assert!(k > 0.0 && k.is_finite(), "{size}: {k}");
            assert_eq!(
                k.to_bits() & ((1 << 52) - 1),
                0,
                "{size}: not a power of two"
            );
            let s = size * k;
            // Within (1/2, 1], or as close as the normal range allows (below 4 at the top,
            // above 0 at the bottom).
            let clamped = k == Real::from_bits(1 << 52) || k == Real::from_bits(2045 << 52);
            assert!((s > 0.5 && s <= 1.0) || (clamped && s < 4.0), "{size}: {s}");
        }
    }
}
