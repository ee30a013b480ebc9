//! Exact rational numbers (`Q = BigRational`) and their one-time rounding to `f64`.
//!
//! Every coefficient the engine derives is an exact rational, or an exact rational times `1/π`
//! (the 2D normalisation brings in the `π`). Both are rounded to the nearest `f64` exactly once,
//! when code is emitted: [`to_f64`] rounds a rational correctly (round half to even), and
//! [`over_pi_to_f64`] rounds `q/π` using a 120-digit value of `π`, which is correct unless the
//! true value lies within 1e-110 (relative) of a rounding boundary.

use num_bigint::{BigInt, Sign};
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// The exact rational type used throughout the engine.
pub type Q = BigRational;

/// `n/d` as an exact rational. Panics if `d == 0` (only ever called with literal constants).
pub fn q(n: i64, d: i64) -> Q {
    Q::new(BigInt::from(n), BigInt::from(d))
}

/// The integer `n` as a rational.
pub fn qi(n: i64) -> Q {
    Q::from_integer(BigInt::from(n))
}

/// π to 120 significant digits (a mathematical constant, used only to round `q/π` once).
const PI_DIGITS: &str = "3141592653589793238462643383279502884197169399375105820974944592307816406286208998628034825342117067982148086513282306647093844";

/// π as a rational, accurate to about 1e-125.
pub fn pi_approx() -> Q {
    let num: BigInt = PI_DIGITS
        .parse()
        .expect("the digits of π are a valid integer");
    let den = num_traits::pow(BigInt::from(10), PI_DIGITS.len() - 1);
    Q::new(num, den)
}

/// Rounds an exact rational to the nearest `f64` (ties to even). Values beyond the `f64` range
/// give `None`; tiny values round to subnormals or zero as IEEE 754 prescribes.
pub fn to_f64(x: &Q) -> Option<f64> {
    if x.is_zero() {
        return Some(0.0);
    }
    let negative = x.is_negative();
    let num = x.numer().abs();
    let den = x.denom().clone();
    // Find e with 2^52 <= num / den * 2^-e < 2^53.
    let mut e: i64 = num.bits() as i64 - den.bits() as i64 - 53;
    let scaled = |e: i64| -> (BigInt, BigInt) {
        if e >= 0 {
            (num.clone(), &den << (e as usize))
        } else {
            (&num << ((-e) as usize), den.clone())
        }
    };
    let lo = BigInt::one() << 52usize;
    let hi = BigInt::one() << 53usize;
    loop {
        let (n, d) = scaled(e);
        let m = &n / &d;
        if m < lo {
            e -= 1;
        } else if m >= hi {
            e += 1;
        } else {
            break;
        }
    }
    // Subnormal range: the exponent of the last mantissa bit cannot go below -1074.
    if e < -1074 {
        e = -1074;
    }
    let (n, d) = scaled(e);
    let (mut m, r) = n.div_rem(&d);
    let twice_r = &r << 1usize;
    if twice_r > d || (twice_r == d && m.is_odd()) {
        m += 1;
    }
    let mantissa = m.to_u64()?;
    // mantissa * 2^e, computed exactly: mantissa < 2^54 and the scaling is a power of two.
    let value = scale_pow2(mantissa as f64, e)?;
    Some(if negative { -value } else { value })
}

/// `m * 2^e` for an integer-valued `m < 2^54`, exact unless the result overflows.
fn scale_pow2(m: f64, e: i64) -> Option<f64> {
    let mut v = m;
    let mut e = e;
    while e > 0 {
        let step = e.min(1000);
        v *= 2f64.powi(step as i32);
        e -= step;
    }
    while e < 0 {
        // Scale down in steps that keep intermediate values normal until the last one.
        let step = (-e).min(1000);
        v *= 2f64.powi(-(step as i32));
        e += step;
    }
    v.is_finite().then_some(v)
}

/// Rounds `x / π` to the nearest `f64` (see the module docs for the precision of `π` used).
pub fn over_pi_to_f64(x: &Q) -> Option<f64> {
    to_f64(&(x / pi_approx()))
}

/// Exact decimal text of a rational: `"7"`, `"-35/3"`.
pub fn display(x: &Q) -> String {
    if x.denom().is_one() {
        x.numer().to_string()
    } else {
        format!("{}/{}", x.numer(), x.denom())
    }
}

/// A rational as `num/den` with `π` in the denominator, as the kernel table writes constants:
/// `9/π`, `78/(7π)`, `-1/(2π)`.
pub fn display_over_pi(x: &Q) -> String {
    let sign = if x.numer().sign() == Sign::Minus {
        "-"
    } else {
        ""
    };
    let n = x.numer().abs();
    if x.denom().is_one() {
        format!("{sign}{n}/π")
    } else {
        format!("{sign}{n}/({}π)", x.denom())
    }
}

/// The first `digits` significant decimal digits of `|x|` (truncated) with the decimal exponent,
/// as `d.ddd…e±X`. Used by tests as an independent route to `f64` (Rust's parser rounds exactly).
pub fn to_decimal_string(x: &Q, digits: usize) -> String {
    if x.is_zero() {
        return "0".to_string();
    }
    let sign = if x.is_negative() { "-" } else { "" };
    let mut num = x.numer().abs();
    let mut den = x.denom().clone();
    let ten = BigInt::from(10);
    let mut exp10: i64 = 0;
    while num >= &den * &ten {
        den *= &ten;
        exp10 += 1;
    }
    while num < den {
        num *= &ten;
        exp10 -= 1;
    }
    let mut out = String::new();
    for i in 0..digits {
        let (digit, rem) = num.div_rem(&den);
        out.push_str(&digit.to_string());
        if i == 0 {
            out.push('.');
        }
        num = rem * &ten;
    }
    format!("{sign}{out}e{exp10}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_exact(x: &Q) -> f64 {
        to_decimal_string(x, 60).parse().unwrap()
    }

    #[test]
    fn rounding_matches_rusts_correctly_rounded_parser() {
        let cases = [
            q(1, 3),
            q(-35, 3),
            q(2, 7),
            q(1, 10),
            q(123_456_789, 1_000),
            q(9_007_199_254_740_993, 1),
            q(1, 9_007_199_254_740_993),
            q(15309, 478),
            q(-78, 7),
        ];
        for x in &cases {
            assert_eq!(to_f64(x).unwrap(), parse_exact(x), "{x}");
        }
    }

    #[test]
    fn ties_round_to_even() {
        // 2^53 + 1 is halfway between 2^53 and 2^53 + 2: ties to the even mantissa 2^53.
        assert_eq!(
            to_f64(&qi(9_007_199_254_740_993)).unwrap(),
            9_007_199_254_740_992.0
        );
        // 2^53 + 3 is halfway between 2^53 + 2 and 2^53 + 4: rounds to 2^53 + 4.
        assert_eq!(
            to_f64(&qi(9_007_199_254_740_995)).unwrap(),
            9_007_199_254_740_996.0
        );
    }

    #[test]
    fn over_pi_agrees_with_f64_division_to_an_ulp() {
        for x in [q(9, 1), q(7, 1), q(78, 7), q(80, 7), q(15309, 478), q(4, 1)] {
            let exact = over_pi_to_f64(&x).unwrap();
            let naive = to_f64(&x).unwrap() / std::f64::consts::PI;
            assert!((exact - naive).abs() <= 2.0 * f64::EPSILON * exact.abs());
        }
        assert_eq!(over_pi_to_f64(&qi(1)).unwrap(), std::f64::consts::FRAC_1_PI);
    }

    #[test]
    fn displays() {
        assert_eq!(display_over_pi(&q(9, 1)), "9/π");
        assert_eq!(display_over_pi(&q(78, 7)), "78/(7π)");
        assert_eq!(display(&q(-35, 3)), "-35/3");
    }
}
