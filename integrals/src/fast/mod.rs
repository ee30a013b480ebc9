//! [`Precision::Fast`](crate::Precision::Fast): the edge reduction of [`crate::edge`] in plain
//! `f64`, built from the monomial coefficients of the radial antiderivatives
//! ([`Kernel::PHI_POLY`]) and one recurrence per edge piece.
//!
//! # Formula
//! On an edge in its own frame (signed distance `d`, coordinate `s`, `ρ = √(d² + s²)`), in a
//! zone where `Φ_P(ρ) = Σₖ cₖ ρᵏ`, the edge integrands of docs/design.md §2 (see [`crate::edge`])
//! are sums of `Iₘ = ∫ ρᵐ ds` and `Jₘ = ∫ s ρᵐ ds`:
//! ```text
//! M0      d Σ cₖ I_{k−2}
//! M1, G0  (ν) d² Σ cₖ I_{k−3},   (e) d Σ cₖ J_{k−3}
//! G1      (νν) d³ Σ cₖ I_{k−4},  (νe) d² Σ cₖ J_{k−4},  (ee) d Σ cₖ I_{k−2} − (νν)
//! Iₘ = (s ρᵐ + m d² I_{m−2}) / (m + 1),   I₀ = s,   I₋₁ = ln(s + ρ)
//! Jₘ = ρ^{m+2} / (m + 2),                 J₋₂ = ln ρ
//! d I₋₂ = atan(s/d),   d² I₋₃ = s/ρ,   d³ I₋₄ = (atan(s/d) + d s/ρ²) / 2
//! ```
//! The recurrence runs on the *differences* `ΔIₘ = Iₘ(b) − Iₘ(a)` over a piece `[a, b]`, so
//! every coefficient multiplies one difference (one dot product per component and piece,
//! instead of two evaluations of a closed form in `(s, d, ρ)`), and it is stable: inside the
//! support `m d²/(m + 1) < 1` damps the error of `ΔI_{m−2}`, and every term is at most
//! `O(1)`. Only pieces that need them call `ln` (odd powers); the angles that constant
//! `Φ` terms need (the outside zone) are summed per zone over the whole triangle with one
//! `atan2` ([`Angles`]). The inside pieces of a triangle run the recurrence side by side, in
//! [`LANES`] lanes ([`simd::F4`], [`poly_f4`]).
//!
//! Kernels of one piece (the Wendland functions, `poly6`) take a leaner form, [`one_zone`]:
//! the winding number plus the chords inside the support, four sums per chord instead of
//! eight, everything in lanes without branches. Piecewise kernels continuous at their
//! breakpoints (the B-splines) are sums of such one-zone parts, one per breakpoint circle
//! ([`one_zone::fast_in_parts`]); the per-piece `Φ` form below serves the rest.
//!
//! # Accuracy
//! Absolute: the terms are `O(cₖ)` and the result is their sum, so the error is a small
//! multiple of `ε Σₖ |cₖ|` ([`fast_error_scale`]; measured in `docs/speed-vs-error.md`). Triangles where absolute accuracy is not enough
//! — small elements and slivers, whose answers are far below 1 — are handed back to the
//! double-double path and its direct forms ([`fast_or_none`] returns `None`).
//!
//! # References
//! R. Winchenbach, A. Kolb, N. Thuerey, "Fully Analytic Higher-Order Boundary Integrals for
//! Two-Dimensional SPH", §IV (edge reduction), eqs. 27–33 (the powers of `ρ` on an edge).

use crate::edge::{Primitives, Terms, V2};
use crate::geometry::{dist2_to_segment, Triangle};
use crate::kernel::Kernel;
use crate::math::{Point, Real};
use crate::reject::{differences, hi, lo, REJECT_MARGIN};
use crate::scalar::cross;
use crate::{sliver, small_element};

mod one_zone;
pub(crate) mod pairs;
mod simd;

use simd::F4;

/// Largest power of `ρ` in any `Φ` the fast path handles (others take the general path).
const MAX_POWER: usize = 24;

/// Most zones (inside ones and the outside one) the fast path handles.
const ZONES: usize = 8;

/// Width of the coefficient tables: one entry per step `t` of the recurrence (`ΔI_{t−1}`,
/// `Δρᵗ`).
const WIDTH: usize = MAX_POWER + 2;

/// One zone's coefficients, laid out for the recurrence (computed at compile time from
/// [`Kernel::PHI_POLY`]): at step `t` the loop holds `ΔI_{t−1}` and `Δρᵗ`, and each component
/// multiplies them by one table entry (zero beyond the degree).
#[derive(Clone, Copy)]
struct ZoneTable {
    /// Steps needed per primitive (`M0`, `M1`, `G0`, `G1`).
    steps: [usize; 4],
    /// Whether a primitive uses an odd power, i.e. the chain from `ΔI₋₁ = Δ ln(s + ρ)`.
    log: [bool; 4],
    /// `M0`: `c[t + 1]` (the coefficient of `ΔI_{k−2}`).
    m0: [Real; WIDTH],
    /// `M1`, `G0` along `ν`: `c[t + 2]` (`ΔI_{k−3}`).
    vn: [[Real; WIDTH]; 2],
    /// `M1`, `G0` along `e`: `c[t + 1]/t` (`ΔJ_{k−3} = Δρ^{k−1}/(k − 1)`).
    ve: [[Real; WIDTH]; 2],
    /// `G1` `νν`: `c[t + 3]` (`ΔI_{k−4}`).
    nn: [Real; WIDTH],
    /// `G1` `νe`: `c[t + 2]/t` (`ΔJ_{k−4}`).
    ne: [Real; WIDTH],
    /// `G1` `ee`: `c[t + 1]` (`ΔI_{k−2}`, less `νν`).
    ee: [Real; WIDTH],
    /// `c₀, c₁, c₂` per primitive (the negative powers, zones away from the particle).
    low: [[Real; 3]; 4],
}

const EMPTY: ZoneTable = ZoneTable {
    steps: [0; 4],
    log: [false; 4],
    m0: [0.0; WIDTH],
    vn: [[0.0; WIDTH]; 2],
    ve: [[0.0; WIDTH]; 2],
    nn: [0.0; WIDTH],
    ne: [0.0; WIDTH],
    ee: [0.0; WIDTH],
    low: [[0.0; 3]; 4],
};

const fn at(c: &[Real], k: usize) -> Real {
    if k < c.len() {
        c[k]
    } else {
        0.0
    }
}

/// Whether `c` has a non-zero coefficient of index `k ≥ from` with `k % 2 == parity`.
const fn any_parity(c: &[Real], from: usize, parity: usize) -> bool {
    let mut k = from;
    while k < c.len() {
        if k % 2 == parity && c[k] != 0.0 {
            return true;
        }
        k += 1;
    }
    false
}

const fn zone_table(z: &[&[Real]; 4]) -> ZoneTable {
    let mut t = EMPTY;
    let mut i = 0;
    while i < WIDTH {
        t.m0[i] = at(z[0], i + 1);
        t.vn[0][i] = at(z[1], i + 2);
        t.vn[1][i] = at(z[2], i + 2);
        if i >= 1 {
            t.ve[0][i] = at(z[1], i + 1) / i as Real;
            t.ve[1][i] = at(z[2], i + 1) / i as Real;
            t.ne[i] = at(z[3], i + 2) / i as Real;
        }
        t.nn[i] = at(z[3], i + 3);
        t.ee[i] = at(z[3], i + 1);
        i += 1;
    }
    let mut p = 0;
    while p < 4 {
        // Highest step: ΔI_{k−2} (M0, G1 ee) at t = k − 1, Δρ^{k−1} (M1, G0 e) at t = k − 1.
        t.steps[p] = if z[p].len() >= 2 { z[p].len() - 1 } else { 0 };
        t.low[p] = [at(z[p], 0), at(z[p], 1), at(z[p], 2)];
        p += 1;
    }
    // m = k − 2 (M0) and k − 2, k − 4 (G1) are odd for odd k ≥ 1; m = k − 3 (M1, G0) for
    // even k ≥ 2.
    t.log = [
        any_parity(z[0], 1, 1),
        any_parity(z[1], 2, 0),
        any_parity(z[2], 2, 0),
        any_parity(z[3], 1, 1),
    ];
    t
}

const fn tables(poly: &[[&[Real]; 4]]) -> [ZoneTable; ZONES] {
    let mut t = [EMPTY; ZONES];
    let mut z = 0;
    while z < poly.len() && z < ZONES {
        t[z] = zone_table(&poly[z]);
        z += 1;
    }
    t
}

const fn psi_tables(poly: &[[&[Real]; 4]]) -> [ZoneTable; ZONES] {
    let mut t = tables(poly);
    if poly.is_empty() || poly.len() > ZONES {
        return t;
    }
    let out = &poly[poly.len() - 1];
    let mut z = 0;
    while z < poly.len() {
        let mut p = 0;
        while p < 4 {
            t[z].low[p][0] -= at(out[p], 0);
            p += 1;
        }
        z += 1;
    }
    t
}

const fn supported(poly: &[[&[Real]; 4]]) -> bool {
    let mut z = 0;
    while z < poly.len() {
        let mut p = 0;
        while p < 4 {
            if poly[z][p].len() > MAX_POWER + 1 {
                return false;
            }
            p += 1;
        }
        z += 1;
    }
    poly.len() <= ZONES
}

/// Whether [`pairs::fast4`] serves `K`: a kernel of one piece ([`one_zone::applies`]) or
/// one in one-zone parts ([`one_zone::applies_in_parts`]).
pub(crate) const fn in_lanes<K: Kernel>() -> bool {
    <K as FastPlan>::ONE_ZONE || <K as FastPlan>::IN_PARTS
}

/// Per-zone tables of a kernel's `Φ` coefficients, computed at compile time.
trait FastPlan: Kernel {
    /// Whether every `Φ` has at most [`MAX_POWER`] + 1 coefficients and the zones fit.
    const SUPPORTED: bool = supported(Self::PHI_POLY);
    /// One [`ZoneTable`] per zone.
    const TABLES: [ZoneTable; ZONES] = tables(Self::PHI_POLY);
    /// The tables of `Ψ = Φ − Φ_outside` (the constant of the outside zone taken off every
    /// zone inside): what a closed region's edges integrate once its winding number has
    /// accounted for the constant ([`region`]).
    const PSI_TABLES: [ZoneTable; ZONES] = psi_tables(Self::PHI_POLY);
    /// Whether [`one_zone`] serves `Self`.
    const ONE_ZONE: bool = one_zone::applies::<Self>();
    /// Whether [`one_zone::fast_in_parts`] serves `Self`.
    const IN_PARTS: bool = one_zone::applies_in_parts::<Self>();
    /// `ε · maxₚ,zone Σₖ |cₖ|` (see [`fast_error_scale`]).
    const ERROR_SCALE: Real = error_scale(Self::PHI_POLY);
}

const fn error_scale(poly: &[[&[Real]; 4]]) -> Real {
    let mut worst: Real = 0.0;
    let mut z = 0;
    while z < poly.len() {
        let mut p = 0;
        while p < 4 {
            let c = poly[z][p];
            let mut sum = 0.0;
            let mut k = 0;
            while k < c.len() {
                sum += c[k].abs();
                k += 1;
            }
            worst = worst.max(sum);
            p += 1;
        }
        z += 1;
    }
    Real::EPSILON * worst
}

/// The absolute error scale of [`Precision::Fast`](crate::Precision::Fast) for kernel `K`:
/// `ε · Σₖ |cₖ|`, the largest sum of the magnitudes of the monomial coefficients of the radial
/// antiderivatives `Φ` (the terms the fast path adds up; for the kernels of one piece also
/// `k cₖ`, and the `O(1)` winding number and chord angles). `M0` and `h·G0` are within a small
/// multiple of it (tested: 4×); the barycentric weights `Vᵢ`, `h·Gᵢ` within the same
/// times `max(1, (1 + r)/η)`, with `r` the largest vertex distance from the particle and `η`
/// the smallest height of the triangle, in units of `h` (they are `αᵢ M0 + βᵢ·M1` with
/// `|αᵢ| ≲ r/η` and `|βᵢ| ≤ 1/η`). A triangle reaching `r h` from the particle adds about
/// `ε r` (its vertices are rounded to `f64` in the particle's frame). Small elements and
/// slivers are evaluated by the double-double direct forms instead, right to their own size.
///
/// | kernel | scale |
/// | --- | --- |
/// | `poly6` | 1.5e-15 |
/// | `cubic` | 3.5e-15 |
/// | `wendland2` | 1.8e-14 |
/// | `quintic` | 7.8e-14 |
/// | `wendland4` | 2.4e-13 |
/// | `wendland6` | 2.6e-12 |
///
/// # Example
/// ```
/// use integrals::kernels::Wendland4;
/// assert!(integrals::fast_error_scale::<Wendland4>() < 1e-12);
/// ```
pub fn fast_error_scale<K: Kernel>() -> Real {
    <K as FastPlan>::ERROR_SCALE
}

impl<K: Kernel> FastPlan for K {}

/// The zone tables of `Φ` or, with `PSI`, of `Ψ = Φ − Φ_outside`.
#[inline(always)]
fn tables_of<K: Kernel, const PSI: bool>() -> &'static [ZoneTable; ZONES] {
    if PSI {
        &<K as FastPlan>::PSI_TABLES
    } else {
        &<K as FastPlan>::TABLES
    }
}

/// `βₘ = ΔIₘ / ΔJₘ`, the scale of the recurrence's `ΔJₘ` ([`recurrence!`]), at index `m + 1`
/// (`β₋₁ = β₀ = 1`, `βₘ = βₘ₋₂ m/(m + 1)`; `βₘ ~ √(2/(π m))`, so `ΔJₘ` stays of the size
/// of `ΔIₘ`).
const BETA: [Real; WIDTH + 2] = {
    let mut t = [1.0; WIDTH + 2];
    let mut i = 2;
    while i < t.len() {
        // βₘ = Π m'/(m' + 1) over m' = m, m − 2, … ≥ 1: numerator and denominator exact
        // (below 2⁵³ for m ≤ 26), one rounding.
        let (mut num, mut den) = (1u64, 1u64);
        let mut m = i as u64 - 1;
        while m >= 1 {
            num *= m;
            den *= m + 1;
            m = m.saturating_sub(2);
        }
        t[i] = num as Real / den as Real;
        i += 1;
    }
    t
};

/// The primitives an entry point asks for, as a const generic bit set (`M0` always).
pub(crate) const VALUE: u8 = 0;
/// `M0` and `G0`.
pub(crate) const VALUE_GRADIENT: u8 = 2;
/// All four primitives.
pub(crate) const ALL: u8 = 7;

const fn terms_of(tm: u8) -> Terms {
    Terms {
        m1: tm & 1 != 0,
        g0: tm & 2 != 0,
        g1: tm & 4 != 0,
    }
}

/// Angles `Δθ` of the pieces of each zone whose only angular terms are constant ones,
/// summed over a triangle with one `atan2` per zone: the product of the complex numbers
/// `ρ_a ρ_b e^{iΔθ} = d² + ab + i d(b − a)` gives the sum modulo 2π, and the whole turns are
/// counted as the product crosses the negative real axis (each `|Δθ| < π`, so one factor
/// crosses it at most once, in the direction of the sign of `d(b − a)`).
struct Angles {
    used: u32,
    re: [Real; ZONES],
    im: [Real; ZONES],
    turns: [i32; ZONES],
}

impl Angles {
    #[inline]
    fn new() -> Self {
        Angles {
            used: 0,
            re: [1.0; ZONES],
            im: [0.0; ZONES],
            turns: [0; ZONES],
        }
    }

    /// Adds `Δθ = atan(b/d) − atan(a/d)`.
    #[inline(always)]
    fn add(&mut self, zone: usize, d: Real, a: End, b: End) {
        let (c, s) = (d * d + a.s * b.s, d * (b.s - a.s));
        let (re, im) = (self.re[zone], self.im[zone]);
        let (mut nre, mut nim) = (re * c - im * s, re * s + im * c);
        self.turns[zone] += half_turn(s, im, nim);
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
    fn total(&self, zone: usize) -> Real {
        let tau = 2.0 * std::f64::consts::PI;
        self.im[zone].atan2(self.re[zone]) + tau * self.turns[zone] as Real
    }
}

/// The whole turns gained as a product of angles moves from imaginary part `im` to `nim`
/// through a factor of angle within (−π, π) and imaginary part `s`: `+1` where it crosses the
/// negative real axis upwards in angle (`s > 0`, upper to lower half-plane), `−1` the other
/// way. The lower half-plane is `im < 0` or `im = −0` (where atan2 gives −π). No branch.
#[inline(always)]
fn half_turn(s: Real, im: Real, nim: Real) -> i32 {
    let (was_low, is_low) = (im.is_sign_negative(), nim.is_sign_negative());
    i32::from((s > 0.0) & !was_low & is_low) - i32::from((s < 0.0) & was_low & !is_low)
}

/// One end of a piece: abscissa `s`, `ρ = √(d² + s²)`.
#[derive(Clone, Copy)]
struct End {
    s: Real,
    rho: Real,
}

/// Edge-frame sums: `M0`, `M1`, `G0` in `(ν, e)`, `G1` in `(νν, νe, ee)`.
#[derive(Clone, Copy, Default)]
struct EdgeSum {
    m0: Real,
    m1: [Real; 2],
    g0: [Real; 2],
    g1: [Real; 3],
}

/// Up to [`LANES`] pieces of one zone in lanes (structure of arrays); unused lanes are
/// empty pieces (`a = b = 0`, `ρ = 1`, `d = 0`), which contribute nothing.
#[derive(Clone, Copy)]
struct Lanes {
    edge: [usize; LANES],
    d: [Real; LANES],
    sa: [Real; LANES],
    ra: [Real; LANES],
    sb: [Real; LANES],
    rb: [Real; LANES],
}

const EMPTY_LANES: Lanes = Lanes {
    edge: [0; LANES],
    d: [0.0; LANES],
    sa: [0.0; LANES],
    ra: [1.0; LANES],
    sb: [0.0; LANES],
    rb: [1.0; LANES],
};

impl Lanes {
    #[inline(always)]
    fn set(&mut self, l: usize, edge: usize, d: Real, a: End, b: End) {
        self.edge[l] = edge;
        self.d[l] = d;
        self.sa[l] = a.s;
        self.ra[l] = a.rho;
        self.sb[l] = b.s;
        self.rb[l] = b.rho;
    }
}

/// Pieces evaluated side by side (in [`F4`] lanes).
const LANES: usize = 4;

/// Inside pieces of one triangle: each edge crosses each of at most `ZONES − 1` circles at
/// most twice.
const MAX_PIECES: usize = 3 * (2 * (ZONES - 1) - 1);

/// Edge-frame sums of [`LANES`] pieces, one per lane: `M0`, `M1` and `G0` in `(ν, e)`, `G1`
/// in `(νν, νe, ee)`.
#[derive(Clone, Copy)]
struct LaneSums {
    m0: F4,
    m1: [F4; 2],
    g0: [F4; 2],
    g1: [F4; 3],
}

/// `Δ ln(s + ρ)` over the pieces `[a, b]` of four lanes, each argument formed without
/// cancellation (`ln((b + ρ_b)/(a + ρ_a))` for `a ≥ 0`, `ln((ρ_a − a)/(ρ_b − b))` for `b ≤ 0`,
/// else `ln((b + ρ_b)(ρ_a − a)/d²)`, by selects); an empty lane (`a = b = 0`, `ρ = 1`) gives 0.
#[inline(always)]
fn delta_log4(d2: F4, sa: F4, ra: F4, sb: F4, rb: F4) -> F4 {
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
fn poly_f4<K: Kernel, const TM: u8, const Z: usize>(
    d: F4,
    sa: F4,
    ra: F4,
    sb: F4,
    rb: F4,
) -> LaneSums {
    let terms = terms_of(TM);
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
fn mac(acc: &mut F4, c: Real, x: F4) {
    if c != 0.0 {
        *acc += c * x;
    }
}

/// [`poly_f4`] over the pieces of `p`, one [`EdgeSum`] per lane.
#[inline(always)]
fn poly_lanes<K: Kernel, const TM: u8, const Z: usize>(p: &Lanes) -> [EdgeSum; LANES] {
    let terms = terms_of(TM);
    let s = poly_f4::<K, TM, Z>(
        F4::new(p.d),
        F4::new(p.sa),
        F4::new(p.ra),
        F4::new(p.sb),
        F4::new(p.rb),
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
struct Plan<K, const TM: u8, const Z: usize>(std::marker::PhantomData<K>);

impl<K: Kernel, const TM: u8, const Z: usize> Plan<K, TM, Z> {
    const USED: [bool; 4] = {
        let t = terms_of(TM);
        [true, t.m1, t.g0, t.g1]
    };
    const STEPS: usize = {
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
    const LOG: bool = {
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
use recurrence;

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
fn add_lanes<K: Kernel, const TM: u8>(acc: &mut [EdgeSum], zone: usize, p: &Lanes, n: usize) {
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

/// Adds the negative powers of the piece `[a, b]` of `zone` (the constant, linear and
/// quadratic `Φ` terms: the outside zone, and zones away from the particle) to `acc`.
#[inline(always)]
fn low_piece<K: Kernel, const TM: u8, const PSI: bool>(
    acc: &mut EdgeSum,
    angles: &mut Angles,
    zone: usize,
    d: Real,
    a: End,
    b: End,
) {
    let terms = terms_of(TM);
    let tb = &tables_of::<K, PSI>()[zone];
    let used = [true, terms.m1, terms.g0, terms.g1];
    let mut low = [[0.0; 3]; 4];
    for p in 0..4 {
        if used[p] {
            low[p] = tb.low[p];
        }
    }
    let d2 = d * d;
    // Δθ = atan(b/d) − atan(a/d): where only the constant terms of M0 and G1 need it, its
    // contribution (c₀ Δθ to M0, c₀ Δθ/2 · I to G1) is left to `angles`, which sums the
    // angles of a zone over the triangle with one atan2; linear terms need it here.
    let local = low[1][1] != 0.0 || low[2][1] != 0.0 || low[3][2] != 0.0;
    let deferred = !local && (low[0][0] != 0.0 || low[3][0] != 0.0);
    let any_sr = low[1][0] != 0.0 || low[2][0] != 0.0 || low[3][1] != 0.0;
    if deferred {
        angles.add(zone, d, a, b);
    }
    if !(local || any_sr || (terms.g1 && low[3][0] != 0.0)) {
        return;
    }
    let th = if local {
        (d * (b.s - a.s)).atan2(d2 + a.s * b.s)
    } else {
        0.0
    };
    let sr = b.s / b.rho - a.s / a.rho;
    let (ira, irb) = (1.0 / a.rho, 1.0 / b.rho);
    acc.m0 += low[0][0] * th;
    for (v, c) in [&mut acc.m1, &mut acc.g0].into_iter().zip([low[1], low[2]]) {
        // c₀: d² I₋₃ = s/ρ, d J₋₃ = −d/ρ;  c₁: d² I₋₂ = d atan, d J₋₂ = d ln ρ.
        if c[0] != 0.0 {
            v[0] += c[0] * sr;
            v[1] += c[0] * d * (ira - irb);
        }
        if c[1] != 0.0 {
            v[0] += c[1] * d * th;
            v[1] += c[1] * d * (b.rho * ira).ln();
        }
    }
    let [g0, g1, g2] = low[3];
    if g0 != 0.0 {
        // d³ I₋₄ = (atan + d s/ρ²)/2,  d² J₋₄ = −d²/(2ρ²);  ee: d I₋₂ − d³ I₋₄. (The
        // isotropic part g₀ Δθ/2 · I is added here only when Δθ is local.)
        let ssq = b.s * irb * irb - a.s * ira * ira;
        let q = g0 * 0.5 * d * ssq;
        let iso = g0 * 0.5 * th;
        acc.g1[0] += iso + q;
        acc.g1[1] += g0 * 0.5 * d2 * (ira * ira - irb * irb);
        acc.g1[2] += iso - q;
    }
    if g1 != 0.0 {
        // d³ I₋₃ = d s/ρ,  d² J₋₃ = −d²/ρ;  ee: d I₋₁ (polynomial part) − d³ I₋₃.
        acc.g1[0] += g1 * d * sr;
        acc.g1[1] += g1 * d2 * (ira - irb);
        acc.g1[2] -= g1 * d * sr;
    }
    if g2 != 0.0 {
        // d³ I₋₂ = d² atan,  d² J₋₂ = d² ln ρ;  ee: d I₀ (polynomial part) − d³ I₋₂.
        acc.g1[0] += g2 * d2 * th;
        acc.g1[1] += g2 * d2 * (b.rho * ira).ln();
        acc.g1[2] -= g2 * d2 * th;
    }
}

/// Inside pieces of a triangle (kernels of several pieces), collected for [`poly_lanes`],
/// with their zones.
struct Pieces<const CAP: usize> {
    n: usize,
    zone: [usize; CAP],
    edge: [usize; CAP],
    d: [Real; CAP],
    a: [End; CAP],
    b: [End; CAP],
}

impl<const CAP: usize> Pieces<CAP> {
    #[inline(always)]
    fn new() -> Self {
        let e = End { s: 0.0, rho: 1.0 };
        Pieces {
            n: 0,
            zone: [0; CAP],
            edge: [0; CAP],
            d: [0.0; CAP],
            a: [e; CAP],
            b: [e; CAP],
        }
    }
}

/// Where the inside pieces of a triangle wait for [`poly_lanes`].
trait Sink {
    fn push(&mut self, edge: usize, zone: usize, d: Real, a: End, b: End);
}

impl<const CAP: usize> Sink for Pieces<CAP> {
    #[inline(always)]
    fn push(&mut self, edge: usize, zone: usize, d: Real, a: End, b: End) {
        // Each edge crosses each circle at most twice: CAP always suffices.
        debug_assert!(self.n < CAP);
        if self.n < CAP {
            let n = self.n;
            self.zone[n] = zone;
            self.edge[n] = edge;
            self.d[n] = d;
            self.a[n] = a;
            self.b[n] = b;
            self.n += 1;
        }
    }
}

/// A kernel of one piece has at most one inside piece per edge: edge `i` in lane `i`.
impl Sink for Lanes {
    #[inline(always)]
    fn push(&mut self, edge: usize, _zone: usize, d: Real, a: End, b: End) {
        self.set(edge, edge, d, a, b);
    }
}

/// One piece of edge `i`: its negative powers now, its polynomial part (inside zones) later.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_piece<K: Kernel, const TM: u8, const PSI: bool, S: Sink>(
    i: usize,
    zone: usize,
    d: Real,
    a: End,
    b: End,
    acc: &mut EdgeSum,
    angles: &mut Angles,
    pieces: &mut S,
) {
    if PSI && zone == K::BREAKPOINTS.len() {
        // Ψ vanishes outside the support.
        return;
    }
    low_piece::<K, TM, PSI>(acc, angles, zone, d, a, b);
    if zone < K::BREAKPOINTS.len() {
        pieces.push(i, zone, d, a, b);
    }
}

/// The edge `i` from `p` to `p + w` (normalised coordinates): its negative powers go to
/// `acc` and `angles`, its inside pieces to `pieces`; returns the unit direction.
#[inline(always)]
fn edge<K: Kernel, const TM: u8, const PSI: bool, S: Sink>(
    i: usize,
    p: V2<Real>,
    w: V2<Real>,
    acc: &mut EdgeSum,
    angles: &mut Angles,
    pieces: &mut S,
) -> Option<V2<Real>> {
    let len2 = w[0] * w[0] + w[1] * w[1];
    if len2 == 0.0 {
        return None;
    }
    let len = len2.sqrt();
    let il = 1.0 / len;
    let e = [w[0] * il, w[1] * il];
    // d = (p × w)/|w|: far from the particle (|p| > 2) the cross product is a difference of
    // large products, and rounding them would cost ε|p| absolute; take them exactly there.
    let cross = if p[0].abs().max(p[1].abs()) > 2.0 {
        cross_exact(p, w)
    } else {
        p[0] * w[1] - p[1] * w[0]
    };
    let d = cross * il;
    // The integrand carries a factor d: an edge on (or within 1e-100 of) the particle's line
    // contributes nothing (O(d) at most). Not so for Ψ across the particle (about ±π Φ(1)):
    // `region` hands edges within 1e-140 of the particle's line back to its caller.
    if d.is_nan() || d.abs() <= if PSI { 1e-140 } else { 1e-100 } {
        return None;
    }
    let s0 = p[0] * e[0] + p[1] * e[1];
    let s1 = s0 + len;
    let d2 = d * d;
    let start = End {
        s: s0,
        rho: (d2 + s0 * s0).sqrt(),
    };
    let end = End {
        s: s1,
        rho: (d2 + s1 * s1).sqrt(),
    };
    let nb = K::BREAKPOINTS.len();
    let mut add = |zone: usize, a: End, b: End| {
        add_piece::<K, TM, PSI, S>(i, zone, d, a, b, acc, angles, pieces);
    };
    let ad = d.abs();
    if ad >= 1.0 {
        add(nb, start, end);
        return Some(e);
    }
    if nb == 1 {
        // One zone inside: at most [s0, −t], [−t, t], [t, s1].
        let t = ((1.0 - ad) * (1.0 + ad)).sqrt();
        let (lo, hi) = (End { s: -t, rho: 1.0 }, End { s: t, rho: 1.0 });
        if s0 < -t {
            add(1, start, if s1 < -t { end } else { lo });
        }
        if s0 < t && s1 > -t {
            add(
                0,
                if s0 > -t { start } else { lo },
                if s1 < t { end } else { hi },
            );
        }
        if s1 > t {
            add(1, if s0 > t { start } else { hi }, end);
        }
        return Some(e);
    }
    // Crossings t_k of the circles ρ = b_k > |d|, zones k0 … nb − 1.
    let mut t = [0.0; crate::edge::MAX_ZONES];
    let mut k0 = nb;
    for k in (0..nb).rev() {
        let b = K::BREAKPOINTS[k];
        if ad < b {
            k0 = k;
            t[k] = ((b - ad) * (b + ad)).sqrt();
        }
    }
    let zone_of = |a: End, c: End| -> usize {
        let m = (0.5 * (a.s + c.s)).abs();
        (k0..nb).find(|&k| m < t[k]).unwrap_or(nb)
    };
    let mut a = start;
    let cuts = (k0..nb)
        .rev()
        .map(|k| End {
            s: -t[k],
            rho: K::BREAKPOINTS[k],
        })
        .chain((k0..nb).map(|k| End {
            s: t[k],
            rho: K::BREAKPOINTS[k],
        }));
    for c in cuts {
        if c.s <= a.s {
            continue;
        }
        if c.s >= s1 {
            break;
        }
        add(zone_of(a, c), a, c);
        a = c;
    }
    add(zone_of(a, end), a, end);
    Some(e)
}

/// The sum of three edge integrals, from `u[i]` to `u[i] + w[i]` (a zero `w` is no edge):
/// of `Φ` (a triangle), or with `PSI` of `Ψ = Φ − Φ_outside` (edges of a region).
#[inline(always)]
fn edges3<K: Kernel, const TM: u8, const PSI: bool>(
    u: &[V2<Real>; 3],
    w: &[V2<Real>; 3],
) -> Primitives<Real> {
    let mut angles = Angles::new();
    let mut acc = [EdgeSum::default(); 3];
    let mut dirs = [None; 3];
    if K::BREAKPOINTS.len() == 1 {
        let mut lanes = EMPTY_LANES;
        for i in 0..3 {
            dirs[i] = edge::<K, TM, PSI, _>(i, u[i], w[i], &mut acc[i], &mut angles, &mut lanes);
        }
        let sums = poly_lanes::<K, TM, 0>(&lanes);
        for (a, s) in acc.iter_mut().zip(sums) {
            *a += s;
        }
    } else {
        let mut pieces = Pieces::<MAX_PIECES>::new();
        for i in 0..3 {
            dirs[i] = edge::<K, TM, PSI, _>(i, u[i], w[i], &mut acc[i], &mut angles, &mut pieces);
        }
        // The polynomial parts, zone by zone, LANES pieces at a time.
        for zone in 0..K::BREAKPOINTS.len().min(ZONES) {
            let mut lanes = EMPTY_LANES;
            let mut n = 0;
            for k in 0..pieces.n {
                if pieces.zone[k] == zone {
                    lanes.set(n, pieces.edge[k], pieces.d[k], pieces.a[k], pieces.b[k]);
                    n += 1;
                    if n == LANES {
                        add_lanes::<K, TM>(&mut acc, zone, &lanes, n);
                        lanes = EMPTY_LANES;
                        n = 0;
                    }
                }
            }
            if n > 0 {
                add_lanes::<K, TM>(&mut acc, zone, &lanes, n);
            }
        }
    }
    finish::<K, TM, PSI>(&acc, &dirs, &angles)
}

/// `M0` and `G0` (normalised: `h·G0`) of a region given by its boundary edges (each from `p`
/// to `p + w`, the region on its left, in normalised coordinates) and the particle's winding
/// number in it, or `None` when the particle is (within 1e-140 of) an edge's line across the
/// support, where the caller sums triangles instead.
///
/// With `Ψ = Φ − Φ_outside` the constant part of every edge integrand sums, over a closed
/// boundary, to the winding number times the whole support disc (`M0 = 1`, `G0 = 0`), so only
/// the edges that reach the support are integrated, and of them only their pieces inside it.
pub(crate) fn region<K: Kernel>(edges: &[[V2<Real>; 2]], winding: i32) -> Option<(Real, V2<Real>)> {
    if !<K as FastPlan>::SUPPORTED {
        return None;
    }
    let mut m0 = winding as Real;
    let mut g0 = [0.0; 2];
    let mut chunk = ([[0.0; 2]; 3], [[0.0; 2]; 3]);
    let mut n = 0;
    let mut flush = |chunk: &mut ([V2<Real>; 3], [V2<Real>; 3]), n: &mut usize| {
        let p = edges3::<K, VALUE_GRADIENT, true>(&chunk.0, &chunk.1);
        m0 += p.m0;
        g0[0] += p.g0[0];
        g0[1] += p.g0[1];
        *chunk = ([[0.0; 2]; 3], [[0.0; 2]; 3]);
        *n = 0;
    };
    for &[p, w] in edges {
        let l2 = w[0] * w[0] + w[1] * w[1];
        if l2 == 0.0 {
            continue;
        }
        // Ψ vanishes outside the support: skip edges that do not reach it.
        if dist2_to_segment(p, w) >= 1.0 {
            continue;
        }
        let c = cross(p, w);
        if c * c <= 1e-280 * l2 {
            return None;
        }
        chunk.0[n] = p;
        chunk.1[n] = w;
        n += 1;
        if n == 3 {
            flush(&mut chunk, &mut n);
        }
    }
    if n > 0 {
        flush(&mut chunk, &mut n);
    }
    Some((m0, g0))
}

/// Rotates the edge sums to the plane's frame, adds them and the deferred angles.
#[inline(always)]
fn finish<K: Kernel, const TM: u8, const PSI: bool>(
    acc: &[EdgeSum],
    dirs: &[Option<V2<Real>>],
    angles: &Angles,
) -> Primitives<Real> {
    let terms = terms_of(TM);
    let mut out = Primitives::zero();
    for (acc, dir) in acc.iter().zip(dirs) {
        let Some(e) = *dir else {
            continue;
        };
        let nu = [e[1], -e[0]];
        out.m0 += acc.m0;
        if terms.m1 {
            for c in 0..2 {
                out.m1[c] += nu[c] * acc.m1[0] + e[c] * acc.m1[1];
            }
        }
        if terms.g0 {
            for c in 0..2 {
                out.g0[c] += nu[c] * acc.g0[0] + e[c] * acc.g0[1];
            }
        }
        if terms.g1 {
            let [a, b, c] = acc.g1;
            out.g1[0] += a * nu[0] * nu[0] + 2.0 * b * nu[0] * e[0] + c * e[0] * e[0];
            out.g1[1] += a * nu[0] * nu[1] + b * (nu[0] * e[1] + e[0] * nu[1]) + c * e[0] * e[1];
            out.g1[2] += a * nu[1] * nu[1] + 2.0 * b * nu[1] * e[1] + c * e[1] * e[1];
        }
    }
    // The deferred angles: c₀ Θ for M0 and c₀ Θ/2 · I for G1 per zone.
    for z in 0..ZONES {
        if angles.used & (1 << z) != 0 {
            let theta = angles.total(z);
            let low = &tables_of::<K, PSI>()[z].low;
            out.m0 += low[0][0] * theta;
            if terms.g1 {
                let iso = 0.5 * low[3][0] * theta;
                out.g1[0] += iso;
                out.g1[2] += iso;
            }
        }
    }
    out
}

/// The outcome of the fast path for one (particle, triangle) pair.
pub(crate) enum Fast {
    /// Every integral is exactly zero (outside the support, or a degenerate triangle).
    Zero,
    /// The triangle contains the whole support disc (vertices `u`, edge vectors `w`).
    Disc([V2<Real>; 3], [V2<Real>; 3]),
    /// The primitives (orientation applied), with the vertices `u` and edge vectors `w` in
    /// normalised coordinates (for the barycentric weights).
    Edges(Primitives<Real>, [V2<Real>; 3], [V2<Real>; 3]),
}

/// `p × w` as the exact difference of the two rounded products (their errors by `two_prod`
/// included): far from the particle the cross product is a difference of large products,
/// and rounding them would cost `ε |p| |w|` absolute.
#[inline(always)]
fn cross_exact(p: V2<Real>, w: V2<Real>) -> Real {
    let (x, ex) = crate::dd::two_prod(p[0], w[1]);
    let (y, ey) = crate::dd::two_prod(p[1], w[0]);
    (x - y) + (ex - ey)
}

/// Beyond this normalised coordinate the chords' cross products come from the input
/// coordinates in double-double ([`vertex_crosses`]): `(v − x)/h` rounded to `f64` moves a
/// vertex by `ε |u|`, and an edge's line, whose distance to the particle decides its chord,
/// with it (a huge triangle's chord then carries an error of `ε |u|`, 1e-10 at `|u| = 10⁶`).
pub(crate) const FAR_VERTEX: Real = 64.0;

/// `uᵢ × uⱼ` for the edges `(0, 1)`, `(1, 2)`, `(2, 0)`, and their sum (the doubled signed
/// area), with `u = (v − x)/h` in double-double (the shift exact, the division to about 106
/// bits) and the cross products in double-double, each rounded once: the particle's distance
/// to each edge's line, and its barycentric coordinates `λᵢ(x) = (uⱼ × uₖ)/(2A)`, as the
/// input defines them, for huge triangles ([`FAR_VERTEX`]).
#[inline(never)]
pub(crate) fn vertex_crosses(tri: &Triangle, x: Point, h: Real) -> ([Real; 3], Real) {
    use crate::dd::DD;
    let u = tri
        .vertices
        .map(|v| [DD::diff(v.x, x.x).div_f64(h), DD::diff(v.y, x.y).div_f64(h)]);
    let cross = |a: [DD; 2], b: [DD; 2]| a[0] * b[1] - a[1] * b[0];
    let c = [cross(u[0], u[1]), cross(u[1], u[2]), cross(u[2], u[0])];
    (c.map(DD::to_f64), (c[0] + c[1] + c[2]).to_f64())
}

/// Whether a normalised coordinate exceeds [`FAR_VERTEX`].
#[inline(always)]
pub(crate) fn is_huge(u: &[V2<Real>; 3]) -> bool {
    u.iter()
        .flatten()
        .fold(false, |f, c| f | (c.abs() > FAR_VERTEX))
}

/// Small elements and slivers: answers far below the absolute accuracy of the closed forms in
/// `f64`; the general path has locally accurate direct forms for them (the tests are those of
/// `small_element` and `sliver`, squared, with a margin). `l2_max` is the largest squared edge
/// length, `r2_min` the squared distance from the particle to the triangle's edges, `area2` the
/// doubled area.
#[inline(always)]
fn needs_direct_forms(l2_max: Real, r2_min: Real, area2: Real) -> bool {
    let small = small_element::SMALL_ELEMENT;
    let thin = 2.0 * sliver::THIN;
    l2_max <= small * small * r2_min || area2 * area2 <= thin * thin * l2_max * l2_max.min(1.0)
}

/// [`needs_direct_forms`] lane by lane (the same arithmetic).
#[inline(always)]
fn needs_direct_forms_lanes(l2_max: F4, r2_min: F4, area2: F4) -> F4 {
    let small = small_element::SMALL_ELEMENT;
    let thin = 2.0 * sliver::THIN;
    l2_max.simd_le(F4::splat(small * small) * r2_min)
        | (area2 * area2).simd_le(F4::splat(thin * thin) * l2_max * l2_max.fast_min(F4::splat(1.0)))
}

/// The fast path, or `None` when the pair needs the general path: invalid input (whose
/// error the general path reports), coordinates beyond the range the fast path keeps
/// finite, small elements and slivers (the double-double direct forms), or a kernel
/// beyond [`MAX_POWER`].
#[inline]
pub(crate) fn fast_or_none<K: Kernel, const TM: u8>(
    tri: &Triangle,
    x: Point,
    h: Real,
) -> Option<Fast> {
    if !<K as FastPlan>::SUPPORTED {
        return None;
    }
    // (The entry points have run `reject::outside_support` already.)
    let v = &tri.vertices;
    let (dx, dy) = differences(tri, x);
    let inv = 1.0 / h;
    let ux = dx.map(|c| c * inv);
    let uy = dy.map(|c| c * inv);
    let ok = ux
        .iter()
        .chain(&uy)
        .fold(h.is_finite() & (h >= 1e-150), |ok, c| {
            ok & (c.abs() <= crate::frame::U_LIMIT)
        });
    if !ok {
        return None;
    }
    let u = [[ux[0], uy[0]], [ux[1], uy[1]], [ux[2], uy[2]]];
    let edge = |i: usize, j: usize| [(v[j].x - v[i].x) * inv, (v[j].y - v[i].y) * inv];
    let w = [edge(0, 1), edge(1, 2), edge(2, 0)];
    // An edge vector beyond the f64 range (vertices near ±f64::MAX on both sides): the sum
    // of the components is then infinite or NaN.
    let sum = (w[0][0] + w[0][1]) + (w[1][0] + w[1][1]) + (w[2][0] + w[2][1]);
    if !sum.is_finite() {
        return None;
    }
    let area2 = w[0][0] * -w[2][1] - w[0][1] * -w[2][0];
    if area2 == 0.0 {
        // Exactly collinear input has every integral zero; a rounded zero is left to the
        // general path's exact predicate.
        return if tri.is_degenerate() {
            Some(Fast::Zero)
        } else {
            None
        };
    }
    if <K as FastPlan>::ONE_ZONE || <K as FastPlan>::IN_PARTS {
        let huge = is_huge(&u).then(|| vertex_crosses(tri, x, h).0);
        return if <K as FastPlan>::ONE_ZONE {
            one_zone::fast::<one_zone::Whole<K>, TM>(&u, &w, area2, huge.as_ref())
        } else {
            one_zone::fast_in_parts::<K, TM>(&u, &w, area2, huge.as_ref())
        };
    }
    // Cheap reject: the particle beyond one edge's line by more than the support radius
    // (`σ (u × w) < −|w|`, squared, with the same margin).
    let sigma = area2.signum();
    let beyond = (0..3).fold(false, |any, i| {
        let c = sigma * cross(u[i], w[i]);
        let l2 = w[i][0] * w[i][0] + w[i][1] * w[i][1];
        any | ((c < 0.0) & (c * c > l2 * (REJECT_MARGIN * REJECT_MARGIN)))
    });
    if beyond {
        return Some(Fast::Zero);
    }
    // Squared distance from the particle to each edge (segment), and squared lengths.
    let r2_min = (0..3).fold(Real::INFINITY, |r, i| r.min(dist2_to_segment(u[i], w[i])));
    let l2_max = w
        .iter()
        .fold(0.0, |l: Real, e| l.max(e[0] * e[0] + e[1] * e[1]));
    if r2_min >= 1.0 {
        // No edge reaches into the support: the disc is wholly inside or wholly outside.
        let inside = (0..3).all(|i| sigma * cross(u[i], u[(i + 1) % 3]) > 0.0);
        return Some(if inside { Fast::Disc(u, w) } else { Fast::Zero });
    }
    if needs_direct_forms(l2_max, r2_min, area2) {
        return None;
    }
    // The triangle's own edges, integrating Φ.
    let p = edges3::<K, TM, false>(&u, &w);
    Some(Fast::Edges(oriented(p, area2), u, w))
}

/// The primitives of edges taken in the orientation of `area2`'s sign, for the triangle.
#[inline(always)]
fn oriented(mut p: Primitives<Real>, area2: Real) -> Primitives<Real> {
    if area2 < 0.0 {
        p.m0 = -p.m0;
        p.m1 = p.m1.map(|c| -c);
        p.g0 = p.g0.map(|c| -c);
        p.g1 = p.g1.map(|c| -c);
    }
    p
}

#[cfg(test)]
mod tests {
    /// The recurrence's scales satisfy `βₘ βₘ₋₁ = 1/(m + 1)` (Wallis' product telescoped;
    /// [`super::BETA`] builds them from the odd and even products separately), to an ulp or two.
    #[test]
    fn beta_products_telescope() {
        let b = &super::BETA;
        assert_eq!((b[0], b[1]), (1.0, 1.0));
        for m in 1..b.len() - 1 {
            let p = b[m + 1] * b[m] * (m + 1) as f64;
            assert!((p - 1.0).abs() <= 4.0 * f64::EPSILON, "m = {m}: {p}");
        }
    }
}
