//! The recurrence on `ΔIₘ = Δ∫ρᵐ ds` over the pieces of edges, four pieces in the SIMD lanes
//! ([`poly_f4`]), the per-zone angle sums ([`Angles`]) and the sums they fill ([`EdgeSum`]):
//! the arithmetic shared by the per-piece `Φ` form ([`super::pieces`]) and the one-zone forms
//! ([`super::one_zone`], [`super::pairs`]). Formula: the module docs of [`super`].

use super::*;
use crate::kernel::Kernel;
use crate::math::Real;

/// Angles `Δθ` of the pieces of each zone whose only angular terms are constant ones,
/// summed over a triangle with one `atan2` per zone: the product of the complex numbers
/// `ρ_a ρ_b e^{iΔθ} = d² + ab + i d(b − a)` gives the sum modulo 2π, and the whole turns are
/// counted as the product crosses the negative real axis (each `|Δθ| < π`, so one factor
/// crosses it at most once, in the direction of the sign of `d(b − a)`).
pub(super) struct Angles {
    pub(super) used: u32,
    pub(super) re: [Real; ZONES],
    pub(super) im: [Real; ZONES],
    pub(super) turns: [Real; ZONES],
}

impl Angles {
    #[inline]
    pub(super) fn new() -> Self {
        Angles {
            used: 0,
            re: [1.0; ZONES],
            im: [0.0; ZONES],
            turns: [0.0; ZONES],
        }
    }

    /// Adds `Δθ = atan(b/d) − atan(a/d)`.
    #[inline(always)]
    pub(super) fn add(&mut self, zone: usize, d: Real, a: End, b: End) {
        let (c, s) = (d * d + a.s * b.s, d * (b.s - a.s));
        let (re, im) = (self.re[zone], self.im[zone]);
        let (mut nre, mut nim) = (re * c - im * s, re * s + im * c);
        self.turns[zone] = super::simd::half_turns(self.turns[zone], s, im, nim);
        // Keep the product's magnitude in range (|c + is| = ρ_a ρ_b can be ~1e300).
        let m = nre.abs() + nim.abs();
        if !(1e-150..=1e150).contains(&m) {
            nre /= m;
            nim /= m;
        }
        self.re[zone] = nre;
        self.im[zone] = nim;
        self.used |= 1 << zone;
    }

    /// The sum of the angles of `zone`.
    #[inline]
    pub(super) fn total(&self, zone: usize) -> Real {
        let tau = 2.0 * std::f64::consts::PI;
        self.im[zone].atan2(self.re[zone]) + tau * self.turns[zone]
    }
}

/// One end of a piece: abscissa `s`, `ρ = √(d² + s²)` (the general path's, in `f64`).
pub(super) type End = crate::edge::End<Real>;

/// Edge-frame sums: `M0`, `M1`, `G0` in `(ν, e)`, `G1` in `(νν, νe, ee)`.
#[derive(Clone, Copy, Default)]
pub(super) struct EdgeSum {
    pub(super) m0: Real,
    pub(super) m1: [Real; 2],
    pub(super) g0: [Real; 2],
    pub(super) g1: [Real; 3],
}

/// Up to [`LANES`] pieces of one zone in lanes (structure of arrays); unused lanes are
/// empty pieces (`a = b = 0`, `ρ = 1`, `d = 0`), which contribute nothing.
#[derive(Clone, Copy)]
pub(super) struct Lanes {
    pub(super) edge: [usize; LANES],
    pub(super) d: [Real; LANES],
    pub(super) sa: [Real; LANES],
    pub(super) ra: [Real; LANES],
    pub(super) sb: [Real; LANES],
    pub(super) rb: [Real; LANES],
}

pub(super) const EMPTY_LANES: Lanes = Lanes {
    edge: [0; LANES],
    d: [0.0; LANES],
    sa: [0.0; LANES],
    ra: [1.0; LANES],
    sb: [0.0; LANES],
    rb: [1.0; LANES],
};

impl Lanes {
    #[inline(always)]
    pub(super) fn set(&mut self, l: usize, edge: usize, d: Real, a: End, b: End) {
        self.edge[l] = edge;
        self.d[l] = d;
        self.sa[l] = a.s;
        self.ra[l] = a.rho;
        self.sb[l] = b.s;
        self.rb[l] = b.rho;
    }
}

/// Pieces evaluated side by side (in [`F4`] lanes).
pub(super) const LANES: usize = 4;

/// Inside pieces of one triangle: each edge crosses each of at most `ZONES − 1` circles at
/// most twice.
pub(super) const MAX_PIECES: usize = 3 * (2 * (ZONES - 1) - 1);

/// Edge-frame sums of [`LANES`] pieces, one per lane: `M0`, `M1` and `G0` in `(ν, e)`, `G1`
/// in `(νν, νe, ee)`.
#[derive(Clone, Copy)]
pub(super) struct LaneSums {
    pub(super) m0: F4,
    pub(super) m1: [F4; 2],
    pub(super) g0: [F4; 2],
    pub(super) g1: [F4; 3],
}

/// `Δ ln(s + ρ)` over the pieces `[a, b]` of four lanes, each argument formed without
/// cancellation (`ln((b + ρ_b)/(a + ρ_a))` for `a ≥ 0`, `ln((ρ_a − a)/(ρ_b − b))` for `b ≤ 0`,
/// else `ln((b + ρ_b)(ρ_a − a)/d²)`, by selects); an empty lane (`a = b = 0`, `ρ = 1`) gives 0.
#[inline(always)]
pub(super) fn delta_log4(d2: F4, sa: F4, ra: F4, sb: F4, rb: F4) -> F4 {
    let zero = F4::splat(0.0);
    let (pos, neg) = (sa.simd_ge(zero), sb.simd_le(zero));
    let (up, down) = (sb + rb, ra - sa);
    let num = pos.select(up, neg.select(down, up * down));
    let den = pos.select(sa + ra, neg.select(rb - sb, d2));
    simd::ln_ratio4(num, den)
}

/// The polynomial part (powers `m ≥ −1`) of the integrals over [`LANES`] pieces of zone `Z`
/// (signed distances `d`, ends `sa`, `sb` with their `ρ`), in their edge frames.
///
/// The steps ([`recurrence!`]) are guarded by `t < steps`, a constant of the monomorphised
/// code ([`Plan`]), like the coefficients: each kernel gets straight-line code, and a zero
/// coefficient costs nothing.
#[inline(always)]
pub(super) fn poly_f4<K: Kernel, const TM: u8, const Z: usize>(
    d: F4,
    sa: F4,
    ra: F4,
    sb: F4,
    rb: F4,
) -> LaneSums {
    let terms = Terms::from_bits(TM);
    let tb = &<K as FastPlan>::TABLES[Z];
    let steps = Plan::<K, TM, Z>::STEPS;
    let z = F4::splat(0.0);
    if steps == 0 {
        return LaneSums {
            m0: z,
            m1: [z; 2],
            g0: [z; 2],
            g1: [z; 3],
        };
    }
    let d2 = d * d;
    let lg = if Plan::<K, TM, Z>::LOG {
        delta_log4(d2, sa, ra, sb, rb)
    } else {
        z
    };
    // t = 0: ΔI₋₁.
    let (mut m0, mut vn0, mut vn1, mut nn, mut ee) = (
        tb.m0[0] * lg,
        tb.vn[0][0] * lg,
        tb.vn[1][0] * lg,
        tb.nn[0] * lg,
        tb.ee[0] * lg,
    );
    let (mut ve0, mut ve1, mut ne) = (z, z, z);
    recurrence!(steps, (d2, sa, ra, sb, rb, lg), |t, j1, dr| {
        // ΔI_{t−1} = β_{t−1} ΔJ_{t−1}, the scale folded into the (constant) coefficients.
        let b = BETA[t];
        mac(&mut m0, tb.m0[t] * b, j1);
        if terms.m1 {
            mac(&mut vn0, tb.vn[0][t] * b, j1);
            mac(&mut ve0, tb.ve[0][t], dr);
        }
        if terms.g0 {
            mac(&mut vn1, tb.vn[1][t] * b, j1);
            mac(&mut ve1, tb.ve[1][t], dr);
        }
        if terms.g1 {
            mac(&mut nn, tb.nn[t] * b, j1);
            mac(&mut ne, tb.ne[t], dr);
            mac(&mut ee, tb.ee[t] * b, j1);
        }
    });
    let nn = d2 * d * nn;
    LaneSums {
        m0: d * m0,
        m1: [d2 * vn0, d * ve0],
        g0: [d2 * vn1, d * ve1],
        g1: [nn, d2 * ne, d * ee - nn],
    }
}

/// `acc += c x`; nothing for a zero coefficient (a constant of the unrolled code).
#[inline(always)]
pub(super) fn mac(acc: &mut F4, c: Real, x: F4) {
    if c != 0.0 {
        *acc += c * x;
    }
}

/// [`poly_f4`] over the pieces of `p`, one [`EdgeSum`] per lane.
#[inline(always)]
pub(super) fn poly_lanes<K: Kernel, const TM: u8, const Z: usize>(p: &Lanes) -> [EdgeSum; LANES] {
    let terms = Terms::from_bits(TM);
    let s = poly_f4::<K, TM, Z>(
        F4::from(p.d),
        F4::from(p.sa),
        F4::from(p.ra),
        F4::from(p.sb),
        F4::from(p.rb),
    );
    let mut out = [EdgeSum::default(); LANES];
    let m0 = s.m0.to_array();
    let a = |v: [F4; 2]| [v[0].to_array(), v[1].to_array()];
    let (m1, g0) = (a(s.m1), a(s.g0));
    let g1 = [s.g1[0].to_array(), s.g1[1].to_array(), s.g1[2].to_array()];
    for l in 0..LANES {
        let o = &mut out[l];
        o.m0 = m0[l];
        if terms.m1 {
            o.m1 = [m1[0][l], m1[1][l]];
        }
        if terms.g0 {
            o.g0 = [g0[0][l], g0[1][l]];
        }
        if terms.g1 {
            o.g1 = [g1[0][l], g1[1][l], g1[2][l]];
        }
    }
    out
}

/// The recurrence's length and whether it starts from `ΔI₋₁` (a log), for zone `Z` and the
/// primitives `TM`: constants of the monomorphised code.
pub(super) struct Plan<K, const TM: u8, const Z: usize>(std::marker::PhantomData<K>);

impl<K: Kernel, const TM: u8, const Z: usize> Plan<K, TM, Z> {
    pub(super) const USED: [bool; 4] = Terms::from_bits(TM).used();
    pub(super) const STEPS: usize = {
        let tb = &<K as FastPlan>::TABLES[Z];
        let (mut n, mut p) = (0, 0);
        while p < 4 {
            if Self::USED[p] && tb.steps[p] > n {
                n = tb.steps[p];
            }
            p += 1;
        }
        if n < WIDTH {
            n
        } else {
            WIDTH
        }
    };
    pub(super) const LOG: bool = {
        let tb = &<K as FastPlan>::TABLES[Z];
        let (mut any, mut p) = (false, 0);
        while p < 4 {
            any |= Self::USED[p] && tb.log[p];
            p += 1;
        }
        any
    };
}

/// The recurrence on the differences over four pieces: runs `$body` with `$t`, `$j1 = ΔJ_{t−1}`
/// and `$dr = Δρᵗ` for `t = 1 … steps − 1`, starting from `$lg = ΔI₋₁`. The integrals are
/// `ΔIₘ = βₘ ΔJₘ` ([`BETA`]`[m + 1]`, a constant the callers fold into their coefficients):
/// `ΔIₘ = (Δ(s ρᵐ) + m d² ΔIₘ₋₂) / (m + 1)` becomes
/// ```text
/// ΔJₘ = βₘ₋₁ Δ(s ρᵐ) + d² ΔJₘ₋₂,   ΔJ₋₁ = ΔI₋₁,  ΔJ₀ = Δs
/// ```
/// (`m βₘ₋₂ / ((m + 1) βₘ) = 1`, `1/((m + 1) βₘ) = βₘ₋₁`): two products and a sum a step
/// instead of four products and a sum. Unrolled, with `t` a constant in each copy: with
/// `steps` and the coefficients the body reads constants too, each kernel gets straight-line
/// code. (A macro, not a function taking a closure: the closure's 25 calls were not all
/// inlined, which cost a quarter more instructions.)
macro_rules! recurrence {
    ($steps:expr, ($d2:expr, $sa:expr, $ra:expr, $sb:expr, $rb:expr, $lg:expr),
     |$t:ident, $j1:ident, $dr:ident| $body:block) => {{
        let (d2, ra, rb) = ($d2, $ra, $rb);
        let (mut j3, mut j2) = (F4::splat(0.0), $lg);
        // s ρᵐ and ρᵗ at both ends (the powers are dead code where `$dr` is not read).
        let (mut qa, mut qb) = ($sa, $sb);
        let (mut pa, mut pb) = (F4::splat(1.0), F4::splat(1.0));
        $crate::fast::unrolled!($t => {
            if $t < $steps {
                let delta = qb - qa;
                // (β₋₁ = β₀ = 1: no product in the first two steps.)
                let delta = if $t > 2 { BETA[$t - 1] * delta } else { delta };
                let $j1 = if $t > 1 { delta + d2 * j3 } else { delta };
                qa *= ra;
                qb *= rb;
                pa *= ra;
                pb *= rb;
                let $dr = pb - pa;
                $body
                j3 = j2;
                j2 = $j1;
            }
        });
        // (The last step's shift is never read.)
        let _ = (j2, j3, qa, qb);
    }};
}
pub(super) use recurrence;

/// Runs `$body` with `$t = 1 … WIDTH − 1`, in order, each copy with its own constant `$t`.
macro_rules! unrolled {
    ($t:ident => $body:block) => {
        $crate::fast::unrolled!(@ $t $body; 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25)
    };
    (@ $t:ident $body:block; $($n:literal)*) => {
        $({
            let $t: usize = $n;
            $body
        })*
    };
}
pub(crate) use unrolled;
const _: () = assert!(WIDTH == 26, "unrolled! covers t = 1 … WIDTH − 1");

impl std::ops::AddAssign for EdgeSum {
    #[inline(always)]
    fn add_assign(&mut self, o: EdgeSum) {
        self.m0 += o.m0;
        for c in 0..2 {
            self.m1[c] += o.m1[c];
            self.g0[c] += o.g0[c];
        }
        for c in 0..3 {
            self.g1[c] += o.g1[c];
        }
    }
}

/// Adds the polynomial parts of the first `n` lanes to their edges' sums.
#[inline(always)]
pub(super) fn add_lanes<K: Kernel, const TM: u8>(
    acc: &mut [EdgeSum],
    zone: usize,
    p: &Lanes,
    n: usize,
) {
    let sums = match zone {
        0 => poly_lanes::<K, TM, 0>(p),
        1 => poly_lanes::<K, TM, 1>(p),
        2 => poly_lanes::<K, TM, 2>(p),
        3 => poly_lanes::<K, TM, 3>(p),
        4 => poly_lanes::<K, TM, 4>(p),
        5 => poly_lanes::<K, TM, 5>(p),
        6 => poly_lanes::<K, TM, 6>(p),
        _ => poly_lanes::<K, TM, 7>(p),
    };
    for l in 0..n {
        acc[p.edge[l]] += sums[l];
    }
}
