//! The number types the generated closed forms are evaluated in: `f64`, and [`DD`]
//! (double-double) where cancellation would otherwise cost digits.

use crate::dd::DD;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Arithmetic the generated edge antiderivatives need.
pub trait Scalar:
    Copy
    + core::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A coefficient given as `hi + lo` (exact rational rounded to two `f64`s).
    fn c(hi: f64, lo: f64) -> Self;
    /// An `f64` value.
    fn from_f64(x: f64) -> Self;
    /// Rounded to `f64`.
    fn to_f64(self) -> f64;
    /// The leading `f64` part (for comparisons).
    fn hi(self) -> f64;
    /// `√self`.
    fn sqrt(self) -> Self;
    /// `|self|`.
    fn abs(self) -> Self;
    /// `ln self`.
    fn ln(self) -> Self;
    /// `atan2(y, x)`.
    fn atan2(y: Self, x: Self) -> Self;
    /// `self < other`.
    fn lt(self, other: Self) -> bool;
}

impl Scalar for f64 {
    #[inline]
    fn c(hi: f64, _lo: f64) -> Self {
        hi
    }
    #[inline]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn hi(self) -> f64 {
        self
    }
    #[inline]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline]
    fn atan2(y: Self, x: Self) -> Self {
        f64::atan2(y, x)
    }
    #[inline]
    fn lt(self, other: Self) -> bool {
        self < other
    }
}

impl Scalar for DD {
    #[inline]
    fn c(hi: f64, lo: f64) -> Self {
        DD::new(hi, lo)
    }
    #[inline]
    fn from_f64(x: f64) -> Self {
        DD::from_f64(x)
    }
    #[inline]
    fn to_f64(self) -> f64 {
        DD::to_f64(self)
    }
    #[inline]
    fn hi(self) -> f64 {
        self.hi
    }
    #[inline]
    fn sqrt(self) -> Self {
        DD::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        DD::abs(self)
    }
    #[inline]
    fn ln(self) -> Self {
        DD::ln(self)
    }
    #[inline]
    fn atan2(y: Self, x: Self) -> Self {
        DD::atan2(y, x)
    }
    #[inline]
    fn lt(self, other: Self) -> bool {
        DD::lt(self, other)
    }
}

pub type V2<T> = [T; 2];

/// `a · b`.
#[inline]
pub(crate) fn dot<T: Scalar>(a: V2<T>, b: V2<T>) -> T {
    a[0] * b[0] + a[1] * b[1]
}

/// `a × b` (the z component).
#[inline]
pub(crate) fn cross<T: Scalar>(a: V2<T>, b: V2<T>) -> T {
    a[0] * b[1] - a[1] * b[0]
}
