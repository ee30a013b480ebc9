//! The chord sums of [`super::one_zone`] in double-double lanes: the core of the default
//! precision's path ([`super::checked`]).
//!
//! # Where the digits go in `f64`, and how they come back
//! The chord sums `Σ cₖ ΔI_{k−2}` of a polynomial kernel in the monomial basis are sums of
//! terms far larger than their result (the coefficients alternate, `Σ|cₖ|` is 10 to 1000
//! times the result), and every `ΔIₘ` of the recurrence
//! `ΔIₘ = (Δ(s ρᵐ) + m d² ΔI_{m−2}) / (m + 1)` is a difference of its two ends. Measured
//! (`docs/research/compensated_recurrence.py`), the `f64` recurrence loses up to 8.7e-15 per
//! chord for `wendland4`. Here every quantity is an unevaluated sum `(hi, lo)` of four lanes
//! (the three chords of one triangle and a spare), to about 106 bits:
//! - products by `two_prod` (FMA: always on x86-64, where the lanes run only with it; off
//!   x86-64 Dekker's split where the build has no FMA, `wide`'s `mul_add` not being fused
//!   there), sums by Knuth's `two_sum`, dot products as `Dot2` (Ogita,
//!   Rump & Oishi, "Accurate sum and dot product", SIAM J. Sci. Comput. 26, 2005);
//! - the recurrence unscaled (the fast path's `βₘ` scales put a rounding into every step)
//!   and the coefficients `(hi, lo)` from the engine (`Kernel::PHI_POLY_LO`), so `k·cₖ` is
//!   exact;
//! - `ρ` from `(d, s)` at both ends, clipped ends too;
//! - `Δ ln(s + ρ)` by [`ln_ratio2`]: the log's own rounding, amplified by the odd
//!   coefficients along the chain `ΔI₋₁ → ΔI₁ → …`, was the largest error left once the rest
//!   was compensated (`wendland6`: 2e-14 in `h·G0` from a 2-ulp log);
//! - `ΔF = Σ cₖ Δρᵏ` (for `G1`) from the powers at both ends, not from `F` at each vertex.

use super::one_zone::{Chord, Piece};
use super::simd::{mantissa_exponent, F4};
use crate::dd::DD;
use crate::edge::Terms;
use crate::math::Real;

/// An unevaluated sum `hi + lo` of four lanes.
pub(super) type Two = (F4, F4);

/// `a·b = p + e` exactly (lane by lane).
#[inline(always)]
pub(super) fn two_prod(a: F4, b: F4) -> Two {
    let p = a * b;
    // (On x86-64 the lanes run only where the CPU has FMA: `crate::simd`.)
    if cfg!(any(target_arch = "x86_64", target_feature = "fma")) {
        (p, a.mul_add(b, -p))
    } else {
        // Dekker's split (off x86-64 without FMA: `wide`'s `mul_add` is not fused there).
        let split = |x: F4| {
            let t = F4::splat(134_217_729.0) * x;
            let h = t - (t - x);
            (h, x - h)
        };
        let ((ah, al), (bh, bl)) = (split(a), split(b));
        (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
    }
}

/// `a + b = s + e` exactly (lane by lane).
#[inline(always)]
pub(super) fn two_sum(a: F4, b: F4) -> Two {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `x·c` for a `(hi, lo)` `x` and a `(hi, lo)` constant `c`, to about 106 bits.
#[inline(always)]
fn mul_c(x: Two, c: (Real, Real)) -> Two {
    let (p, e) = two_prod(x.0, F4::splat(c.0));
    (p, e + (x.0 * c.1 + x.1 * c.0))
}

/// `x·y` for two `(hi, lo)` values, to about 106 bits (not renormalised: the recurrence's
/// sums keep their lo parts apart; [`mul2n`] where the next step takes the hi part for the
/// value).
#[inline(always)]
pub(super) fn mul2(x: Two, y: Two) -> Two {
    let (p, e) = two_prod(x.0, y.0);
    (p, e + (x.0 * y.1 + x.1 * y.0))
}

/// `x + y`, to about 106 bits (not renormalised, as [`mul2`]).
#[inline(always)]
pub(super) fn add2(x: Two, y: Two) -> Two {
    let (s, e) = two_sum(x.0, y.0);
    (s, e + (x.1 + y.1))
}

/// [`mul2`] renormalised (`|lo| ≤ ulp(hi)/2`).
#[inline(always)]
pub(super) fn mul2n(x: Two, y: Two) -> Two {
    let (p, e) = mul2(x, y);
    let s = p + e;
    (s, e - (s - p))
}

/// [`add2`] renormalised: after a cancellation of the hi parts the lo parts may be as large
/// as the sum, and a square root's Newton step or a comparison takes the hi part for the
/// value.
#[inline(always)]
pub(super) fn add2n(x: Two, y: Two) -> Two {
    let (s, e) = add2(x, y);
    two_sum(s, e)
}

/// `acc += c·x` (`Dot2`).
#[inline(always)]
fn mac2(acc: &mut Two, c: (Real, Real), x: Two) {
    if c.0 != 0.0 {
        *acc = add2(*acc, mul_c(x, c));
    }
}

/// `c` in every lane.
#[inline(always)]
pub(super) fn splat_pair(c: (Real, Real)) -> Two {
    (F4::splat(c.0), F4::splat(c.1))
}

/// `√x` to about 106 bits (one Newton correction `δ = (x − r²)/(2r)` of the `f64` root `r`),
/// 0 where `x ≤ 0`.
#[inline(always)]
pub(super) fn sqrt2(x: Two) -> Two {
    let pos = x.0.simd_gt(F4::splat(0.0));
    let r = pos.select(x.0, F4::splat(1.0)).sqrt();
    let (rr, er) = two_prod(r, r);
    let root = (r, (((x.0 - rr) - er) + x.1) / (r + r));
    (
        pos.select(root.0, F4::splat(0.0)),
        pos.select(root.1, F4::splat(0.0)),
    )
}

/// `ρ = √(d² + s²)` as `(hi, lo)`: the sum formed to about 106 bits, then [`sqrt2`].
#[inline(always)]
fn rho(d: Two, s: Two) -> Two {
    sqrt2(add2(mul2(d, d), mul2(s, s)))
}

/// `x/y` for two `(hi, lo)` values, to about 106 bits (one correction of the quotient of the
/// hi parts by the exact remainder).
#[inline(always)]
pub(super) fn div2(x: Two, y: Two) -> Two {
    // (One division: the quotient need not be the rounded one, the exact remainder corrects
    // it.)
    let inv = F4::splat(1.0) / y.0;
    let q = x.0 * inv;
    let (p, e) = two_prod(q, y.0);
    let r = ((x.0 - p) - e) + (x.1 - q * y.1);
    (q, r * inv)
}

/// `1/√x` to about 106 bits for positive hi parts (one Newton correction
/// `δ = r (1 − x r²)/2` of the `f64` `r`, the residual `1 − x r²` formed exactly to first
/// order).
#[inline(always)]
pub(super) fn rsqrt2(x: Two) -> Two {
    let r = F4::splat(1.0) / x.0.sqrt();
    let (rr, er) = two_prod(r, r);
    // 1 − x r² = 1 − x (rr + er): (x.0 rr) by two_prod, the rest to first order.
    let (p, e) = two_prod(x.0, rr);
    let res = ((F4::splat(1.0) - p) - e) - (x.0 * er + x.1 * rr);
    (r, r * res * F4::splat(0.5))
}

/// `ln(1 + j/64)`, `j = −19 … 27`, in double-double (mpmath, 200 bits).
const LN_64THS: [(f64, f64); 47] = [
    (-0.3522205935893521, -5.7233316949182485e-18),
    (-0.33024168687057687, 1.0828321637483858e-17),
    (-0.3087354816496133, 1.6199186085148102e-17),
    (-0.2876820724517809, -2.607160616442564e-17),
    (-0.26706278524904525, 7.32891532732017e-18),
    (-0.24686007793152578, -1.361743371748368e-17),
    (-0.22705745063534608, -9.551415762738488e-18),
    (-0.2076393647782445, -1.2053243216686129e-17),
    (-0.18859116980755003, 7.432164219196925e-18),
    (-0.16989903679539747, 4.868008764439071e-19),
    (-0.15154989812720093, -5.1669593684615594e-18),
    (-0.13353139262452263, 3.664457663660085e-18),
    (-0.1158318155251217, -4.338484369808096e-18),
    (-0.09844007281325252, 4.439009633675136e-18),
    (-0.0813456394539524, -5.07707635593117e-18),
    (-0.06453852113757118, 6.470486661692933e-18),
    (-0.048009219186360606, -1.4390903347292205e-18),
    (-0.0317486983145803, -3.0382263084680858e-18),
    (-0.015748356968139168, -1.0021578630528974e-18),
    (0.0, 0.0),
    (0.015504186535965254, -3.278321022892429e-19),
    (0.030771658666753687, 1.0431732029005968e-18),
    (0.0458095360312942, 1.902959866474257e-18),
    (0.06062462181643484, 2.6424025938726934e-18),
    (0.07522342123758753, -5.930604196293241e-18),
    (0.08961215868968714, -5.4268129336647135e-18),
    (0.10379679368164356, 5.47772415726659e-18),
    (0.11778303565638346, -1.1971685747593677e-18),
    (0.13157635778871926, 1.1123000879729588e-17),
    (0.1451820098444979, 8.242418783022475e-18),
    (0.15860503017663857, 1.1257003872182592e-17),
    (0.17185025692665923, -6.0224538210113705e-18),
    (0.184922338494012, 3.0236614153574064e-18),
    (0.19782574332991987, 1.2821194372980142e-17),
    (0.21056476910734964, -4.249405314729895e-18),
    (0.22314355131420976, -9.091270597324799e-18),
    (0.2355660713127669, -2.3943371495187355e-18),
    (0.24783616390458127, -1.2432209578702523e-17),
    (0.25995752443692605, 2.069806938978935e-17),
    (0.27193371548364176, 7.83319637697442e-19),
    (0.2837681731306446, -2.032665581126656e-17),
    (0.2954642128938359, -2.16461086040599e-17),
    (0.3070250352949119, -1.2319916200101964e-17),
    (0.3184537311185346, 2.7114779367326236e-17),
    (0.329753286372468, 2.122020616196946e-18),
    (0.3409265869705932, 1.7467136443544747e-17),
    (0.3519764231571782, -1.2953893030191963e-17),
];
/// `1/3` and `1/5` in double-double (mpmath, 200 bits).
const THIRD: (f64, f64) = (0.3333333333333333, 1.850371707708594e-17);
const FIFTH: (f64, f64) = (0.2, -1.1102230246251566e-17);

/// `ln(n/d)` for `(hi, lo)` lanes with positive normal hi parts, to about 106 bits:
/// [`super::simd::ln_ratio4`]'s reduction (`n/d = 2ᵏ m`, `m = mₙ/m_d ∈ [√½, √2)`, from the
/// mantissas; exact) with the lo parts carried along; `m` reduced by the nearest
/// `c = 1 + j/64` (`ln m = ln c + 2 atanh s`, `s = (mₙ − c m_d)/(mₙ + c m_d)`, one division,
/// `|s| < 0.0056`), and `atanh s = s + s³/3 + s⁵/5 + t`, the first three terms in `(hi, lo)`
/// and the tail `t = s⁷/7 + … + s¹³/13` (below `2.6e-17`; its successor below `1e-33`) in
/// `f64`.
#[inline(always)]
fn ln_ratio2(n: Two, d: Two) -> Two {
    let ((mn, en), (md, ed)) = (mantissa_exponent(n.0), mantissa_exponent(d.0));
    // The lo parts at the mantissas' scale (a power of two: exact).
    let (ln, ld) = (n.1 * (mn / n.0), d.1 * (md / d.0));
    let k = en - ed;
    let sqrt2 = F4::splat(std::f64::consts::SQRT_2);
    let big = mn.simd_gt(sqrt2 * md);
    let small = (sqrt2 * mn).simd_lt(md);
    let half = F4::splat(0.5);
    let (mn, ln) = (
        (mn - (big & (mn * half))) + (small & mn),
        (ln - (big & (ln * half))) + (small & ln),
    );
    let k = (k + (big & F4::splat(1.0))) - (small & F4::splat(1.0));
    let j = ((mn / md - F4::splat(1.0)) * F4::splat(64.0)).round();
    let c = F4::splat(1.0) + j * F4::splat(1.0 / 64.0);
    let cm = {
        let (p, e) = two_prod(c, md);
        (p, e + c * ld)
    };
    let s = div2(add2n((mn, ln), (-cm.0, -cm.1)), add2((mn, ln), cm));
    let s2 = mul2(s, s);
    let s3 = mul2(s2, s);
    let s5 = mul2(s3, s2);
    let x = s2.0;
    let tail = s5.0
        * x
        * (F4::splat(1.0 / 7.0)
            + x * (F4::splat(1.0 / 9.0) + x * (F4::splat(1.0 / 11.0) + x * (1.0 / 13.0))));
    let atanh = add2(
        s,
        add2(
            add2(mul2(s3, splat_pair(THIRD)), mul2(s5, splat_pair(FIFTH))),
            (tail, F4::splat(0.0)),
        ),
    );
    let ja = j.to_array();
    // (Written out: `array::map`'s closures are left out of line.)
    let e = |l: usize| LN_64THS[(ja[l] as i64 + 19).clamp(0, 46) as usize];
    let (e0, e1, e2, e3) = (e(0), e(1), e(2), e(3));
    let table = (
        F4::from([e0.0, e1.0, e2.0, e3.0]),
        F4::from([e0.1, e1.1, e2.1, e3.1]),
    );
    let kl = two_prod(k, F4::splat(DD::LN_2.hi));
    let kl = (kl.0, kl.1 + k * F4::splat(DD::LN_2.lo));
    let sum = add2(add2(kl, table), (atanh.0 + atanh.0, atanh.1 + atanh.1));
    two_sum(sum.0, sum.1)
}

/// The sums of [`super::one_zone`]'s `ChordSums` (`m0 = d Σ cₖ ΔI_{k−2}`, `m1`, `w` and
/// `f = ΔF`) over four chords `[sa, sb]` at signed distances `d`, all `(hi, lo)` (module
/// docs); lanes not `live` give zero.
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(super) fn chord_sums<P: Piece, const TM: u8>(live: F4, d: Two, sa: Two, sb: Two) -> [Two; 4] {
    let terms = Terms::from_bits(TM);
    let c = &Chord::<P, TM>::C;
    let c_lo = &P::C_LO;
    let steps = Chord::<P, TM>::STEPS;
    let g0 = terms.g0 || terms.g1;
    let z = F4::splat(0.0);
    let zz = (z, z);
    let d2 = mul2(d, d);
    let (ra, rb) = (rho(d, sa), rho(d, sb));
    // Δ ln(s + ρ), each argument formed without cancellation (`delta_log4`'s selects), by
    // the double-double `ln_ratio2`.
    let lg = if Chord::<P, TM>::LOG {
        let (pos, neg) = (sa.0.simd_ge(z), sb.0.simd_le(z));
        let up = add2(sb, rb);
        let down = add2(ra, (-sa.0, -sa.1));
        let pa = add2(sa, ra);
        let qb = add2(rb, (-sb.0, -sb.1));
        let mid = mul2(up, down);
        let sel = |m: F4, a: Two, b: Two, c: Two| {
            (
                m.select(a.0, neg.select(b.0, c.0)),
                m.select(a.1, neg.select(b.1, c.1)),
            )
        };
        let num = sel(pos, up, down, mid);
        let den = sel(pos, pa, qb, d2);
        let (h, e) = ln_ratio2(num, den);
        (live & h, live & e)
    } else {
        zz
    };
    let cc = |k: usize| (c[k], c_lo[k]);
    // t = 0: ΔI₋₁ (`c₋₁ = 0` for m1).
    let (mut m0, mut m1, mut w) = (zz, zz, zz);
    mac2(&mut m0, cc(1), lg);
    mac2(&mut w, cc(1), lg);
    let (mut j3, mut j2) = (zz, lg);
    // s ρᵐ at both ends.
    let (mut qa, mut qb) = (sa, sb);
    crate::fast::unrolled!(t => {
        if t < steps {
            // ΔI_m, m = t − 1, unscaled.
            let m = (t - 1) as Real;
            let delta = add2(qb, (-qa.0, -qa.1));
            let j1 = if t > 1 {
                let x = add2(delta, mul_c(mul2(d2, j3), (m, 0.0)));
                // 1/(m + 1) as (hi, lo).
                let inv = 1.0 / (m + 1.0);
                let inv_lo = (-inv).mul_add(m + 1.0, 1.0) / (m + 1.0);
                mul_c(x, (inv, inv_lo))
            } else {
                delta
            };
            qa = mul2(qa, ra);
            qb = mul2(qb, rb);
            mac2(&mut m0, cc(t + 1), j1);
            if terms.m1 {
                let c1 = if t == 1 {
                    let (s, e) = crate::dd::two_sum(c[0], -P::F1);
                    (s, e + (c_lo[0] - P::F1_LO))
                } else {
                    cc(t - 1)
                };
                mac2(&mut m1, c1, j1);
            }
            if g0 {
                // k·cₖ exactly, as (hi, lo).
                let k = (t + 1) as Real;
                let (ch, cl) = crate::dd::two_prod(k, c[t + 1]);
                mac2(&mut w, (ch, cl + k * c_lo[t + 1]), j1);
            }
            j3 = j2;
            j2 = j1;
        }
    });
    let _ = (j2, j3, qa, qb);
    // ΔF = Σ cₖ Δρᵏ (for G1).
    let mut f = zz;
    if terms.g1 {
        let (mut pa, mut pb) = (ra, rb);
        crate::fast::unrolled!(k => {
            if k <= Chord::<P, TM>::DEG {
                if k > 1 {
                    pa = mul2(pa, ra);
                    pb = mul2(pb, rb);
                }
                let dr = add2(pb, (-pa.0, -pa.1));
                mac2(&mut f, cc(k), dr);
            }
        });
    }
    let f = (live & f.0, live & f.1);
    let dm0 = mul2(d, m0);
    [dm0, m1, w, f]
}

#[cfg(test)]
mod tests {
    use super::super::simd::tests::lcg;
    use super::{chord_sums, ln_ratio2, F4};
    use crate::dd::DD;

    /// `ln_ratio2` against `DD::ln` of the double-double quotient (Newton on `exp`,
    /// independent), over ratios from 1e-6 to 1e6 and near 1, with lo parts.
    #[test]
    fn ln_ratio_is_double_double() {
        let mut s = 7u64;
        for _ in 0..500 {
            let mut lanes = [(DD::ZERO, DD::ZERO); 4];
            for l in &mut lanes {
                let n = 10f64.powf(6.0 * (2.0 * lcg(&mut s) - 1.0));
                let d = if lcg(&mut s) < 0.5 {
                    n * (1.0 + 1e-3 * (lcg(&mut s) - 0.5))
                } else {
                    10f64.powf(6.0 * (2.0 * lcg(&mut s) - 1.0))
                };
                *l = (
                    DD::new(n, n * 1e-17 * (lcg(&mut s) - 0.5)),
                    DD::new(d, d * 1e-17 * (lcg(&mut s) - 0.5)),
                );
            }
            let two = |f: fn(&(DD, DD)) -> DD| {
                (
                    F4::from(lanes.map(|x| f(&x).hi)),
                    F4::from(lanes.map(|x| f(&x).lo)),
                )
            };
            let r = ln_ratio2(two(|x| x.0), two(|x| x.1));
            let (hi, lo) = (r.0.to_array(), r.1.to_array());
            for (l, (n, d)) in lanes.iter().enumerate() {
                let want = (*n / *d).ln();
                let got = DD::from_f64(hi[l]) + DD::from_f64(lo[l]);
                let e = (got - want).abs().hi;
                assert!(
                    e <= 1e-30 * want.hi.abs().max(1.0),
                    "{n:?}/{d:?}: {got:?} vs {want:?}"
                );
            }
        }
    }

    /// Empty lanes (`d = 0`, `a = b = 1`, not live) give exact zeros.
    #[test]
    fn empty_lanes_are_zero() {
        use crate::kernels::Wendland4;
        let z = F4::splat(0.0);
        let one = (F4::splat(1.0), z);
        assert!(crate::simd::lanes(), "the tests run where the lanes do");
        // SAFETY: checked just above.
        let s = unsafe {
            chord_sums::<
                super::super::one_zone::Whole<Wendland4, true>,
                { crate::edge::Terms::ALL.bits() },
            >(z, (z, z), one, one)
        };
        for v in s {
            assert_eq!((v.0 + v.1).to_array(), [0.0; 4]);
        }
    }
}
