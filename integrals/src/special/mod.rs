//! Special functions for the Gaussian kernel ([`crate::kernels::Gaussian`]): the error function
//! and Owen's T function.
//!
//! - [`erf`], [`erfc`]: thin wrappers over the `libm` crate (rust-lang's port of musl's libm,
//!   which is Sun's fdlibm algorithm: rational approximations). Checked in the tests against
//!   double-double references: `erf` within 0.62 ulp, `erfc` within 1.92 ulp (relative error
//!   below `4.3e-16` down to `x = 26`).
//! - [`owens_t()`]: Owen's T function by the method of Patefield & Tandy (2000), see
//!   [`owens_t`](mod@owens_t).
//!
//! Normal-distribution helpers in the form the Gaussian kernel uses them: [`norm_pdf`] and the
//! probability [`norm_interval`] of an interval, formed without cancellation.

pub mod owens_t;

pub use owens_t::owens_t;

/// `1/√(2π)`.
pub const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_7;
/// `1/(2π)`.
pub const FRAC_1_2PI: f64 = 0.159_154_943_091_895_35;

/// The error function `erf x = (2/√π) ∫₀ˣ e^(−t²) dt`.
#[inline]
pub fn erf(x: f64) -> f64 {
    libm::erf(x)
}

/// The complementary error function `erfc x = 1 − erf x`, accurate relative to its own size
/// (down to the underflow threshold near `x ≈ 26.5`).
#[inline]
pub fn erfc(x: f64) -> f64 {
    libm::erfc(x)
}

/// The standard normal density `φ(x) = e^(−x²/2)/√(2π)` (zero, not NaN, for huge `|x|`).
#[inline]
pub fn norm_pdf(x: f64) -> f64 {
    if x.abs() > 40.0 {
        return 0.0;
    }
    FRAC_1_SQRT_2PI * (-0.5 * x * x).exp()
}

/// The upper tail `Q(x) = P(Z > x) = erfc(x/√2)/2` of the standard normal distribution.
#[inline]
pub fn norm_q(x: f64) -> f64 {
    0.5 * erfc(x * std::f64::consts::FRAC_1_SQRT_2)
}

/// `Φ(b) − Φ(a)` for `a ≤ b`: the standard normal probability of `[a, b]`, from upper tails when
/// both ends are on one side (no cancellation of two numbers near 1) and from `erf` otherwise.
#[inline]
pub fn norm_interval(a: f64, b: f64) -> f64 {
    let r = std::f64::consts::FRAC_1_SQRT_2;
    if a >= 0.0 {
        0.5 * (erfc(a * r) - erfc(b * r))
    } else if b <= 0.0 {
        0.5 * (erfc(-b * r) - erfc(-a * r))
    } else {
        0.5 * (erf(b * r) - erf(a * r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dd::DD;

    /// `2/√π` in double-double.
    fn two_over_sqrt_pi() -> DD {
        DD::from_f64(2.0) / DD::PI.sqrt()
    }

    /// `erf x` for `|x| ≤ 2` by its Taylor series in double-double (terms at most `e^(x²)` ≈ 55:
    /// about 30 digits survive).
    fn erf_series(x: f64) -> DD {
        let x = DD::from_f64(x);
        let x2 = x * x;
        let mut term = x; // (−1)ⁿ x^(2n+1)/n!
        let mut sum = x;
        for n in 1..200 {
            term = -(term * x2).div_f64(n as f64);
            let t = term.div_f64((2 * n + 1) as f64);
            sum = sum + t;
            if t.hi.abs() < 1e-40 {
                break;
            }
        }
        sum * two_over_sqrt_pi()
    }

    /// `erfc x` for `x ≥ 0` as `(2/√π) e^(−x²) ∫₀^S e^(−2xs − s²) ds` by composite Gauss–Legendre
    /// in double-double (the tail past `S` is below `1e-40` relative).
    fn erfc_quad(x: f64) -> DD {
        let rule = super::owens_t::tests::gauss_legendre_dd(20);
        let xd = DD::from_f64(x);
        // e^(−2xS − S²) < 1e-40 ⇔ 2xS + S² > 92.
        let s_max = -x + (x * x + 92.0).sqrt();
        let panel = 0.25 / (1.0 + x);
        let n = (s_max / panel).ceil().max(1.0) as usize;
        let width = DD::from_f64(s_max).div_f64(n as f64);
        let mut sum = DD::ZERO;
        for p in 0..n {
            let a = width.mul_f64(p as f64);
            let half = width.scale(0.5);
            let mid = a + half;
            for &(t, w) in &rule {
                let s = mid + half * t;
                let arg = -(xd.scale(2.0) * s + s * s);
                sum = sum + arg.exp() * half * w;
            }
        }
        sum * (-(xd * xd)).exp() * two_over_sqrt_pi()
    }

    /// `|a − b|` in units of the last place of `b` (the spacing of doubles at `b`).
    fn ulps(a: f64, b: DD) -> f64 {
        let b0 = b.to_f64().abs();
        let ulp = f64::from_bits(b0.to_bits() + 1) - b0;
        (DD::from_f64(a) - b).to_f64().abs() / ulp
    }

    #[test]
    fn erf_and_erfc_are_within_two_ulps_of_double_double_references() {
        let mut worst_erf: f64 = 0.0;
        let mut worst_erfc: f64 = 0.0;
        for k in 1..=400 {
            let x = k as f64 * 0.005 + 1e-3 * (k % 7) as f64; // (0, 2]
            worst_erf = worst_erf.max(ulps(erf(x), erf_series(x)));
            worst_erf = worst_erf.max(ulps(erf(-x), -erf_series(x)));
        }
        for k in 0..=520 {
            let x = k as f64 * 0.05; // [0, 26]
            let want = erfc_quad(x);
            let (u1, u2) = (
                ulps(erfc(x), want),
                ulps(erfc(-x), DD::from_f64(2.0) - want),
            );
            worst_erfc = worst_erfc.max(u1).max(u2);
            if x >= 2.0 {
                // erf near 1, checked as 1 − erfc.
                worst_erf = worst_erf.max(ulps(erf(x), DD::ONE - want));
            }
        }
        // Measured: erf 0.62 ulp; erfc 1.92 ulp (at x = 17.8; above 1 ulp only for x > 1.8,
        // where musl's exp-times-rational form rounds twice), i.e. relative error < 4.3e-16.
        assert!(worst_erf < 1.0, "erf: {worst_erf} ulp");
        assert!(worst_erfc < 2.0, "erfc: {worst_erfc} ulp");
        // The two references agree where both apply.
        for x in [0.1, 0.7, 1.3, 2.0] {
            let a = DD::ONE - erf_series(x);
            assert!(
                ((a - erfc_quad(x)).to_f64() / a.to_f64()).abs() < 1e-28,
                "{x}"
            );
        }
    }

    #[test]
    fn normal_helpers() {
        assert_eq!(norm_pdf(1e300), 0.0);
        assert!((norm_pdf(0.0) - FRAC_1_SQRT_2PI).abs() < 1e-17);
        assert_eq!(norm_interval(-f64::INFINITY, f64::INFINITY), 1.0);
        // Far in the tail the probability keeps its relative accuracy.
        let p = norm_interval(30.0, 31.0);
        let want = norm_q(30.0) - norm_q(31.0);
        assert!(p > 0.0 && ((p - want) / want).abs() < 1e-15);
        assert_eq!(norm_interval(-3.0, -2.0), norm_interval(2.0, 3.0));
    }
}
