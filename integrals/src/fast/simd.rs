//! The lanes' functions: [`ln_ratio4`], [`atan2`], the angle sums. [`F4`] is four `f64` lanes
//! (`crate::simd`: one AVX register on x86-64, built for AVX2 and FMA and chosen at run time;
//! `wide::f64x4` elsewhere). The compiler's own vectoriser turned the unrolled lane loops of
//! the recurrence (plain arrays) back into scalar code; with explicit lanes every step is a
//! handful of packed instructions.
//!
//! Arithmetic is the IEEE operation lane by lane (nothing is fused but by `mul_add`, which
//! only the error-free products call). [`ln_ratio4`] is after fdlibm's `log`, in lanes: `wide`'s
//! own `ln` emulates 64-bit integer comparisons lane by lane on SSE2 and costs more than three
//! calls of `std`'s.

use crate::lane::Lane;

pub(super) use crate::math::F4;

/// `ln(n/d)` for positive, finite, normal lanes `n`, `d` (the fast path's ratios
/// `(b + ρ_b)/(a + ρ_a)`), with one division, after fdlibm's `e_log.c` (Sun Microsystems, 1993),
/// in lanes, on the ratio of the mantissas. `n = mₙ 2^kₙ`, `d = m_d 2^k_d` with `mₙ, m_d ∈ [1, 2)`;
/// `mₙ` halved or doubled (exactly) so that `m = mₙ/m_d ∈ [√½, √2)` (to an ulp at the ends: the
/// cut is the rounded `√2 m_d`), `k` the difference of the
/// exponents; then `s = (mₙ − m_d)/(mₙ + m_d)` (the difference exact: Sterbenz), and
/// `ln m = 2s + s R(s²)` with fdlibm's minimax `R`, `k ln 2` in two parts. Within two ulps of
/// `ln(n/d)` — and more accurate than `ln` of the rounded quotient for ratios near 1 (short
/// pieces), whose rounding is an absolute `ε` in the log.
// (The coefficients as fdlibm and Cephes publish them.)
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub(super) fn ln_ratio4(n: F4, d: F4) -> F4 {
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const LG: [f64; 7] = [
        6.666_666_666_666_735_130e-1,
        3.999_999_999_940_941_908e-1,
        2.857_142_874_366_239_149e-1,
        2.222_219_843_214_978_396e-1,
        1.818_357_216_161_805_012e-1,
        1.531_383_769_920_937_332e-1,
        1.479_819_860_511_658_591e-1,
    ];
    let ((mn, en), (md, ed)) = (mantissa_exponent(n), mantissa_exponent(d));
    let k = en - ed;
    // (`big ? mₙ/2 : small ? 2mₙ : mₙ` and `k ± 1` as masked terms, exactly.)
    let big = mn.simd_gt(F4::splat(std::f64::consts::SQRT_2) * md);
    let small = (F4::splat(std::f64::consts::SQRT_2) * mn).simd_lt(md);
    let mn = (mn - (big & (mn * 0.5))) + (small & mn);
    let k = (k + (big & F4::splat(1.0))) - (small & F4::splat(1.0));
    let s = (mn - md) / (mn + md);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG[1] + w * (LG[3] + w * LG[5]));
    let t2 = z * (LG[0] + w * (LG[2] + w * (LG[4] + w * LG[6])));
    let r = t2 + t1;
    k * LN2_HI + ((s + s) + (s * r + k * LN2_LO))
}

pub(super) use crate::simd::mantissa_exponent;

/// Cephes' `atan` rational form on `|z| ≤ 0.66` ([`atan2`]).
#[allow(clippy::excessive_precision)]
const ATAN_P: [f64; 5] = [
    -6.485_021_904_942_025_371_773e1,
    -1.228_866_684_490_136_173_410e2,
    -7.500_855_792_314_704_667_340e1,
    -1.615_753_718_733_365_076_637e1,
    -8.750_608_600_031_904_122_785e-1,
];
#[allow(clippy::excessive_precision)]
const ATAN_Q: [f64; 5] = [
    1.945_506_571_482_613_964_425e2,
    4.853_903_996_359_136_964_868e2,
    4.328_810_604_912_902_668_951e2,
    1.650_270_098_316_988_542_046e2,
    2.485_846_490_142_306_297_962e1,
];
/// The low part of π/4 (Cephes' MOREBITS/2).
#[allow(clippy::excessive_precision)]
const ATAN_MORE_BITS_O2: f64 = 6.123_233_995_736_765_886_130e-17 * 0.5;

/// `atan2(y, x)` for finite lanes that are not both zero (the chords' angles), one pair or
/// four: Cephes' `atan` (S. L. Moshier) as arranged in Agner Fog's vector class library —
/// fold into the first octant, `z = t` or `(t − 1)/(t + 1)` for `t = min/max ≥ 0.66` (plus
/// `π/4`; one division either way), a rational minimax form on `|z| ≤ 0.66`, unfold — with
/// selects only, within `2ε max(1, |θ|)` of `std`'s. (`std`'s `atan2` is correctly rounded,
/// about four times slower, and branches on how the chords' products fall, which is not
/// predictable; `wide`'s handles infinities with 64-bit integer operations that SSE2 lacks.)
#[inline(always)]
pub(super) fn atan2<L: Lane>(y: L, x: L) -> L {
    let k = L::splat;
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay.simd_gt(ax);
    // (No NaNs: `min`/`max` are the selects `swap ? ax : ay` and `swap ? ay : ax`.)
    let (num, den) = (ax.fast_min(ay), ax.fast_max(ay));
    // t = num/den ∈ [0, 1]; z = t, or (t − 1)/(t + 1) from t ≥ 0.66, with one division.
    let mid = num.simd_ge(k(0.66) * den);
    let z = (num - L::keep(mid, den)) / (den + L::keep(mid, num));
    let zz = z * z;
    let (pc, qc) = (ATAN_P, ATAN_Q);
    let p = (((k(pc[4]) * zz + k(pc[3])) * zz + k(pc[2])) * zz + k(pc[1])) * zz + k(pc[0]);
    let q = ((((zz + k(qc[4])) * zz + k(qc[3])) * zz + k(qc[2])) * zz + k(qc[1])) * zz + k(qc[0]);
    let r = (p / q) * (z * zz) + z;
    // (The low part first: added to π/4 it would round away.)
    let r = (r + L::keep(mid, k(ATAN_MORE_BITS_O2))) + L::keep(mid, k(std::f64::consts::FRAC_PI_4));
    let r = L::select(swap, k(std::f64::consts::FRAC_PI_2) - r, r);
    let r = L::select(x.simd_lt(k(0.0)), k(std::f64::consts::PI) - r, r);
    // r ∈ [0, π]: y's sign bit onto it (`−0` as `std`: `atan2(−0, −1) = −π`).
    r.sign_of(y)
}

/// The whole turns `turns` of a product of angles after one more factor, of imaginary part
/// `s` (angle within (−π, π)), took it from imaginary part `im` to `nim`: `+1` where it
/// crosses the negative real axis upwards in angle (`s > 0`, upper to lower half-plane), `−1`
/// the other way. The lower half-plane is `im < 0` or `im = −0` (where `atan2` gives −π). No
/// branch; integers, exactly, in `f64`.
#[inline(always)]
pub(super) fn half_turns<L: Lane>(turns: L, s: L, im: L, nim: L) -> L {
    let (was, is) = (im.negative(), nim.negative());
    let zero = L::splat(0.0);
    let plus = s.simd_gt(zero) & is & !was;
    let minus = s.simd_lt(zero) & was & !is;
    (turns + L::keep(plus, L::splat(1.0))) - L::keep(minus, L::splat(1.0))
}

/// `Σ atan2(yᵢ, xᵢ)` over three chords (`(yᵢ, xᵢ)` in `yx`), each angle within (−π, π), with
/// one `atan2`: the product of the complex numbers `xᵢ + i yᵢ` gives the sum modulo 2π, and the
/// whole turns are counted as the product crosses the negative real axis ([`half_turns`]).
/// Where the product is too small to keep its precision (below 1e-280: the factors'
/// magnitudes are at most about 1, `|xᵢ + i yᵢ| = ρ_a ρ_b`), the sum of the three angles.
#[inline(always)]
pub(super) fn angle_sum<L: Lane>(yx: [(L, L); 3]) -> L {
    let (mut re, mut im) = (yx[0].1, yx[0].0);
    let mut turns = L::splat(0.0);
    for &(y, x) in &yx[1..] {
        let (nre, nim) = (re * x - im * y, re * y + im * x);
        turns = half_turns(turns, y, im, nim);
        (re, im) = (nre, nim);
    }
    let theta = atan2(im, re) + L::splat(std::f64::consts::TAU) * turns;
    let kept = (re.abs() + im.abs()).simd_ge(L::splat(1e-280));
    if L::all(kept) {
        theta
    } else {
        let each = (atan2(yx[0].0, yx[0].1) + atan2(yx[1].0, yx[1].1)) + atan2(yx[2].0, yx[2].1);
        L::select(kept, theta, each)
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::F4;

    /// A linear congruential generator's next value in `[0, 1)` (the fast path's tests'
    /// shared source of inputs).
    pub(in crate::fast) fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*s >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn arithmetic_is_the_scalar_operations() {
        let a = [1.5, -2.25, 3.0e300, 7.0e-310];
        let b = [0.1, 4.0, -2.0, 3.0];
        let (x, y) = (F4::from(a), F4::from(b));
        let (s, p, q) = (
            (x + y).to_array(),
            (x * y - y).to_array(),
            (x / y).to_array(),
        );
        for l in 0..4 {
            assert_eq!(s[l].to_bits(), (a[l] + b[l]).to_bits());
            assert_eq!(p[l].to_bits(), (a[l] * b[l] - b[l]).to_bits());
            assert_eq!(q[l].to_bits(), (a[l] / b[l]).to_bits());
        }
    }

    /// `ln(n/d)` from the mantissas' quotient in double-double (`q + q_lo`, the remainder exact
    /// by a fused product: `ln q + q_lo/q`) and the exponents' difference times `ln 2` (in two
    /// parts): for normal `n`, `d`, within about an ulp (each part within half an ulp of its
    /// own, no cancellation between them).
    fn reference_ln_ratio(n: f64, d: f64) -> f64 {
        let split = |x: f64| {
            let e = ((x.to_bits() >> 52) & 0x7ff) as i64 - 1023;
            (
                f64::from_bits((x.to_bits() & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000),
                e,
            )
        };
        let ((mn, en), (md, ed)) = (split(n), split(d));
        // (The quotient brought to [√½, √2] by an exact factor 2^∓1: no cancellation against
        // `k ln 2`.)
        let (mn, en) = if mn > std::f64::consts::SQRT_2 * md {
            (mn * 0.5, en + 1)
        } else if mn * std::f64::consts::SQRT_2 < md {
            (mn * 2.0, en - 1)
        } else {
            (mn, en)
        };
        let q = mn / md;
        let lo = (-q).mul_add(md, mn) / md;
        let k = (en - ed) as f64;
        let (ln2_hi, ln2_lo) = (
            f64::from_bits(0x3fe6_2e42_fee0_0000),
            f64::from_bits(0x3dea_39ef_3579_3c76),
        );
        k * ln2_hi + (q.ln() + (lo / q + k * ln2_lo))
    }

    /// `ln(n/d)` against [`reference_ln_ratio`]: within two ulps of the result, over ratios
    /// near 1 (short pieces), of every size (up to about 1e280 in the fast path; tested to
    /// 2^±1800) and across the reduction's boundaries; 0 for equal lanes (the empty ones).
    #[test]
    fn ln_ratio4_is_within_two_ulps() {
        let ulp = |x: f64| f64::from_bits(x.abs().to_bits() + 1) - x.abs();
        let mut s = 7;
        let mut worst: f64 = 0.0;
        let mut widest: f64 = 0.0;
        for i in 0..200_000 {
            let mut d = [0.0; 4];
            let n: [f64; 4] = std::array::from_fn(|l| {
                let u = lcg(&mut s);
                d[l] = (1.0 + lcg(&mut s)) * ((lcg(&mut s) - 0.5) * 1800.0).exp2();
                match (i + l) % 4 {
                    // near 1: short pieces
                    0 => d[l] * (1.0 + (u - 0.5) * 1e-3),
                    // any ratio: n and d on their own
                    1 => (1.0 + u) * ((lcg(&mut s) - 0.5) * 1800.0).exp2(),
                    2 => d[l] * (std::f64::consts::SQRT_2 * (1.0 + (u - 0.5) * 1e-12)),
                    _ => d[l] * (0.5 + 2.0 * u),
                }
            });
            let got = super::ln_ratio4(F4::from(n), F4::from(d)).to_array();
            for k in 0..4 {
                let want = reference_ln_ratio(n[k], d[k]);
                let err = (got[k] - want).abs() / ulp(want).max(f64::MIN_POSITIVE);
                worst = worst.max(err);
                widest = widest.max(want.abs());
                assert!(
                    err <= 2.0,
                    "ln({:e}/{:e}): {} against {}",
                    n[k],
                    d[k],
                    got[k],
                    want
                );
            }
        }
        assert!(worst > 0.0, "the comparison must see some rounding");
        assert!(widest > 1000.0, "ratios up to 2^±1800: {widest}");
        let x = F4::from([1.0, 3.0, 1e-280, 1e280]);
        assert_eq!(super::ln_ratio4(x, x).to_array(), [0.0; 4]);
        for (n, d) in [
            (f64::MAX, f64::MIN_POSITIVE),
            (f64::MIN_POSITIVE, 1.0),
            (2.0, 1.0),
        ] {
            let l = super::ln_ratio4(F4::splat(n), F4::splat(d)).to_array()[0];
            let want = n.ln() - d.ln();
            assert!((l - want).abs() <= 2.0 * ulp(want), "ln({n:e}/{d:e})");
        }
    }

    /// Angles in every quadrant and octant, of every size (the chords' `d (b − a)` and
    /// `d² + ab` run from about 1e-280 to 1): within two ulps of `std`'s (absolute, of the
    /// larger of the angle and 1, since the result is added to other angles).
    #[test]
    fn atan2_in_lanes_and_on_one_f64_is_within_two_ulps_of_std() {
        let mut s = 11;
        for i in 0..200_000 {
            let mut pick = || {
                let u = 2.0 * lcg(&mut s) - 1.0;
                if i % 4 == 0 {
                    u * ((lcg(&mut s) - 1.0) * 900.0).exp2()
                } else {
                    u
                }
            };
            let y: [f64; 4] = std::array::from_fn(|_| pick());
            let x: [f64; 4] = std::array::from_fn(|_| pick());
            let t = super::atan2::<F4>(F4::from(y), F4::from(x)).to_array();
            for k in 0..4 {
                let want = y[k].atan2(x[k]);
                let tol = 2.0 * f64::EPSILON * want.abs().max(1.0);
                assert!((t[k] - want).abs() <= tol, "atan2({:e}, {:e})", y[k], x[k]);
                // The scalar form: the same arithmetic.
                let one = super::atan2::<f64>(y[k], x[k]);
                assert!(
                    (one - want).abs() <= tol,
                    "atan2 (one f64)({:e}, {:e})",
                    y[k],
                    x[k]
                );
            }
        }
        let axes = super::atan2::<F4>(
            F4::from([0.0, 1.0, 0.0, -1.0]),
            F4::from([1.0, 0.0, -1.0, 0.0]),
        );
        let pi = std::f64::consts::PI;
        assert_eq!(axes.to_array(), [0.0, pi / 2.0, pi, -pi / 2.0]);
        let axes1 = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)]
            .map(|(y, x)| super::atan2::<f64>(y, x));
        assert_eq!(axes1, [0.0, pi / 2.0, pi, -pi / 2.0]);
        // The sign of a zero `y` as in `std`.
        let (ys, xs) = ([-0.0, -0.0, 0.0, -0.0], [1.0, -1.0, -1.0, 0.5]);
        let zeros = super::atan2::<F4>(F4::from(ys), F4::from(xs)).to_array();
        for l in 0..4 {
            let want = f64::atan2(ys[l], xs[l]);
            let one = super::atan2::<f64>(ys[l], xs[l]);
            assert_eq!(
                one.to_bits(),
                want.to_bits(),
                "atan2 (one f64)({}, {})",
                ys[l],
                xs[l]
            );
            assert_eq!(
                zeros[l].to_bits(),
                want.to_bits(),
                "atan2({}, {})",
                ys[l],
                xs[l]
            );
        }
    }

    /// One `atan2` of the product, with the half-turns counted, is the sum of the three
    /// chords' `atan2`s: angles of every size and sign (sums across ±π, ±2π), magnitudes down
    /// to 1e-90 (and products below the range kept, summed angle by angle), zeros of both
    /// signs; four triples in lanes give the one-`f64` results bit for bit.
    #[test]
    fn angle_sum_is_the_sum_of_the_angles() {
        let mut s = 3u64;
        let (mut near_pi, mut wrapped, mut tiny) = (0, 0, 0);
        let mut group: Vec<([(f64, f64); 3], f64)> = Vec::new();
        for i in 0..200_000 {
            let mut yx = [(0.0, 0.0); 3];
            for c in yx.iter_mut() {
                // Angles within (−π, π), biased towards ±π in a quarter of the cases.
                let theta = if i % 4 == 0 {
                    std::f64::consts::PI * (1.0 - 1e-3 * lcg(&mut s)) * (lcg(&mut s) - 0.5).signum()
                } else {
                    std::f64::consts::PI * (2.0 * lcg(&mut s) - 1.0)
                };
                let m = match i % 7 {
                    0 => 10f64.powf(-90.0 * lcg(&mut s)),
                    1 if i % 3 == 0 => 10f64.powf(-100.0 - 40.0 * lcg(&mut s)),
                    _ => lcg(&mut s),
                };
                *c = (m * theta.sin(), m * theta.cos());
            }
            if i % 11 == 0 {
                yx[1] = (if i % 2 == 0 { 0.0 } else { -0.0 }, 0.5);
            }
            let want: f64 = yx.iter().map(|&(y, x)| y.atan2(x)).sum();
            near_pi += usize::from(want.abs() > 2.5);
            wrapped += usize::from(want.abs() > std::f64::consts::PI);
            let m: f64 = yx.iter().map(|&(y, x)| y.hypot(x)).product();
            tiny += usize::from(m < 1e-290);
            let one = super::angle_sum::<f64>(yx);
            assert!(
                (one - want).abs() <= 1e-14,
                "chords {yx:?}: {one} against {want}"
            );
            group.push((yx, one));
            if group.len() == 4 {
                let lane = |k: usize, y: bool| {
                    F4::from(std::array::from_fn(|l| {
                        let (cy, cx) = group[l].0[k];
                        if y {
                            cy
                        } else {
                            cx
                        }
                    }))
                };
                let four =
                    super::angle_sum::<F4>([0, 1, 2].map(|k| (lane(k, true), lane(k, false))));
                for (l, g) in group.iter().enumerate() {
                    assert_eq!(four.to_array()[l].to_bits(), g.1.to_bits(), "{:?}", g.0);
                }
                group.clear();
            }
        }
        assert!(near_pi > 10_000 && wrapped > 10_000, "{near_pi} {wrapped}");
        assert!(tiny > 1000, "products below the range kept: {tiny}");
    }
}
