//! [`Precision::Fast`](crate::Precision::Fast): the edge reduction of [`crate::edge`] in plain
//! `f64`, built from the monomial coefficients of the radial antiderivatives
//! ([`Kernel::PHI_POLY`]) and one recurrence per edge piece.
//!
//! # Formula
//! On an edge in its own frame (signed distance `d`, coordinate `s`, `ρ = √(d² + s²)`), in a
//! zone where `Φ_P(ρ) = Σₖ cₖ ρᵏ`, the edge integrands of DESIGN.md §2 (see [`crate::edge`])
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
//! `O(1)`. Only pieces that need them call `ln` (odd powers) and `atan2` (a constant in `Φ`).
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
use crate::geometry::Triangle;
use crate::kernel::Kernel;
use crate::math::{Point, Real};
use crate::{sliver, small_element};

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

/// Per-zone tables of a kernel's `Φ` coefficients, computed at compile time.
trait FastPlan: Kernel {
    /// Whether every `Φ` has at most [`MAX_POWER`] + 1 coefficients and the zones fit.
    const SUPPORTED: bool = supported(Self::PHI_POLY);
    /// One [`ZoneTable`] per zone.
    const TABLES: [ZoneTable; ZONES] = tables(Self::PHI_POLY);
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
/// antiderivatives `Φ` (the terms the fast path adds up). `M0` and `h·G0` are within a small
/// multiple of it (measured: at most 1.5×); the barycentric weights `Vᵢ`, `h·Gᵢ` within the same
/// times `max(1, (1 + r)/η)`, with `r` the largest vertex distance from the particle and `η`
/// the smallest height of the triangle, in units of `h` (they are `αᵢ M0 + βᵢ·M1` with
/// `|αᵢ| ≲ r/η` and `|βᵢ| ≤ 1/η`). Small elements and slivers are evaluated by the
/// double-double direct forms instead, right to their own size.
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

/// `1/(n + 1)`.
const INV: [Real; WIDTH + 2] = {
    let mut t = [0.0; WIDTH + 2];
    let mut n = 0;
    while n < t.len() {
        t[n] = 1.0 / (n as Real + 1.0);
        n += 1;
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
/// summed over a triangle with one `atan2` per zone: the product of the unit complex
/// numbers `e^{iΔθ}` gives the sum modulo 2π, and a sum of cheap approximations (each within
/// 0.0015 rad) picks the branch.
struct Angles {
    used: u32,
    re: [Real; ZONES],
    im: [Real; ZONES],
    approx: [Real; ZONES],
}

impl Angles {
    #[inline]
    fn new() -> Self {
        Angles {
            used: 0,
            re: [1.0; ZONES],
            im: [0.0; ZONES],
            approx: [0.0; ZONES],
        }
    }

    /// Adds `Δθ = atan(b/d) − atan(a/d)`, i.e. `e^{iΔθ} = (d² + ab + i d(b − a))/(ρ_a ρ_b)`.
    #[inline]
    fn add(&mut self, zone: usize, d: Real, a: End, b: End) {
        let k = 1.0 / (a.rho * b.rho);
        let (c, s) = ((d * d + a.s * b.s) * k, d * (b.s - a.s) * k);
        let (re, im) = (self.re[zone], self.im[zone]);
        self.re[zone] = re * c - im * s;
        self.im[zone] = re * s + im * c;
        self.approx[zone] += approx_atan2(s, c);
        self.used |= 1 << zone;
    }

    /// The sum of the angles of `zone`.
    #[inline]
    fn total(&self, zone: usize) -> Real {
        let t = self.im[zone].atan2(self.re[zone]);
        let tau = 2.0 * std::f64::consts::PI;
        // Nearest whole number of turns (|·| ≤ a few; a truncating cast is cheaper than
        // `round` on baseline x86-64).
        let turns = (((self.approx[zone] - t) / tau + 64.5) as i64 - 64) as Real;
        t + tau * turns
    }
}

/// `atan2(y, x)` within 0.0015 rad (branch selection only), for `(x, y) ≠ 0`.
#[inline]
fn approx_atan2(y: Real, x: Real) -> Real {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (num, den) = if ay <= ax { (ay, ax) } else { (ax, ay) };
    let z = num / den;
    let mut a = FRAC_PI_4 * z - z * (z - 1.0) * (0.2447 + 0.0663 * z);
    if ay > ax {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    if y < 0.0 {
        -a
    } else {
        a
    }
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

/// `ln(b + ρ_b) − ln(a + ρ_a)`, each argument formed without cancellation (`d ≠ 0`).
#[inline]
fn delta_log(d: Real, a: End, b: End) -> Real {
    if a.s >= 0.0 {
        ((b.s + b.rho) / (a.s + a.rho)).ln()
    } else if b.s <= 0.0 {
        ((a.rho - a.s) / (b.rho - b.s)).ln()
    } else {
        ((b.s + b.rho) * (a.rho - a.s) / (d * d)).ln()
    }
}

/// Adds the integral over the piece `[a, b]` of `zone` to `acc`.
#[inline(always)]
fn add_piece<K: Kernel, const TM: u8>(
    acc: &mut EdgeSum,
    angles: &mut Angles,
    zone: usize,
    d: Real,
    a: End,
    b: End,
) {
    let terms = terms_of(TM);
    let tb = &<K as FastPlan>::TABLES[zone];
    let used = [true, terms.m1, terms.g0, terms.g1];
    let (mut steps, mut log) = (0, false);
    let mut low = [[0.0; 3]; 4];
    for p in 0..4 {
        if used[p] {
            steps = steps.max(tb.steps[p]);
            log |= tb.log[p];
            low[p] = tb.low[p];
        }
    }
    let steps = steps.min(WIDTH);
    let d2 = d * d;
    // Recurrence: at step t, `i1 = ΔI_{t−1}`, `i2 = ΔI_{t−2}`, `i3 = ΔI_{t−3}`; `dr = Δρᵗ`.
    let (mut m0, mut vn, mut ve, mut nn, mut ne, mut ee) = (0.0, [0.0; 2], [0.0; 2], 0.0, 0.0, 0.0);
    if steps >= 1 {
        let l = if log { delta_log(d, a, b) } else { 0.0 };
        // t = 0: ΔI₋₁.
        m0 += tb.m0[0] * l;
        ee += tb.ee[0] * l;
        nn += tb.nn[0] * l;
        vn[0] += tb.vn[0][0] * l;
        vn[1] += tb.vn[1][0] * l;
        let (mut i3, mut i2) = (0.0, l);
        let (mut pa, mut pb) = (1.0, 1.0);
        for t in 1..steps {
            // ΔI_{t−1} = (Δ(s ρ^{t−1}) + (t − 1) d² ΔI_{t−3}) / t, with ΔI₀ = Δs.
            let i1 = if t == 1 {
                b.s - a.s
            } else {
                (b.s * pb - a.s * pa + (t - 1) as Real * d2 * i3) * INV[t - 1]
            };
            pa *= a.rho;
            pb *= b.rho;
            let dr = pb - pa;
            m0 += tb.m0[t] * i1;
            if terms.m1 {
                vn[0] += tb.vn[0][t] * i1;
                ve[0] += tb.ve[0][t] * dr;
            }
            if terms.g0 {
                vn[1] += tb.vn[1][t] * i1;
                ve[1] += tb.ve[1][t] * dr;
            }
            if terms.g1 {
                nn += tb.nn[t] * i1;
                ne += tb.ne[t] * dr;
                ee += tb.ee[t] * i1;
            }
            i3 = i2;
            i2 = i1;
        }
    }
    let mut m0 = d * m0;
    let mut vec = [[d2 * vn[0], d * ve[0]], [d2 * vn[1], d * ve[1]]];
    let mut nn = d2 * d * nn;
    let mut ne = d2 * ne;
    let mut ee = d * ee - nn;
    // The negative powers (constant, linear and quadratic Φ terms: zones away from the
    // particle, and the outside zone).
    // Δθ = atan(b/d) − atan(a/d): where only the constant terms of M0 and G1 need it, its
    // contribution (c₀ Δθ to M0, c₀ Δθ/2 · I to G1) is left to `angles`, which sums the
    // angles of a zone over the triangle with one atan2; linear terms need it here.
    let local = low[1][1] != 0.0 || low[2][1] != 0.0 || low[3][2] != 0.0;
    let deferred = !local && (low[0][0] != 0.0 || low[3][0] != 0.0);
    let any_sr = low[1][0] != 0.0 || low[2][0] != 0.0 || low[3][1] != 0.0;
    if deferred {
        angles.add(zone, d, a, b);
    }
    if local || deferred || any_sr {
        let th = if local {
            (d * (b.s - a.s)).atan2(d2 + a.s * b.s)
        } else {
            0.0
        };
        let sr = b.s / b.rho - a.s / a.rho;
        let (ira, irb) = (1.0 / a.rho, 1.0 / b.rho);
        if local {
            m0 += low[0][0] * th;
        }
        for (v, c) in vec.iter_mut().zip([low[1], low[2]]) {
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
            // d³ I₋₄ = (atan + d s/ρ²)/2,  d² J₋₄ = −d²/(2ρ²);  ee: d I₋₂ − d³ I₋₄.
            // (The isotropic part g₀ Δθ/2 · I is added here only when Δθ is local.)
            let ssq = b.s * irb * irb - a.s * ira * ira;
            let q = g0 * 0.5 * d * ssq;
            let iso = g0 * 0.5 * th;
            nn += iso + q;
            ne += g0 * 0.5 * d2 * (ira * ira - irb * irb);
            ee += iso - q;
        }
        if g1 != 0.0 {
            // d³ I₋₃ = d s/ρ,  d² J₋₃ = −d²/ρ;  ee: d I₋₁ (in the loop) − d³ I₋₃.
            nn += g1 * d * sr;
            ne += g1 * d2 * (ira - irb);
            ee -= g1 * d * sr;
        }
        if g2 != 0.0 {
            // d³ I₋₂ = d² atan,  d² J₋₂ = d² ln ρ;  ee: d I₀ (in the loop) − d³ I₋₂.
            nn += g2 * d2 * th;
            ne += g2 * d2 * (b.rho * ira).ln();
            ee -= g2 * d2 * th;
        }
    }
    acc.m0 += m0;
    if terms.m1 {
        acc.m1[0] += vec[0][0];
        acc.m1[1] += vec[0][1];
    }
    if terms.g0 {
        acc.g0[0] += vec[1][0];
        acc.g0[1] += vec[1][1];
    }
    if terms.g1 {
        acc.g1[0] += nn;
        acc.g1[1] += ne;
        acc.g1[2] += ee;
    }
}

/// The edge from `p` to `p + w` (normalised coordinates): its unit direction and sums.
#[inline]
fn edge<K: Kernel, const TM: u8>(
    p: V2<Real>,
    w: V2<Real>,
    angles: &mut Angles,
) -> Option<(V2<Real>, EdgeSum)> {
    let len2 = w[0] * w[0] + w[1] * w[1];
    if len2 == 0.0 {
        return None;
    }
    let len = len2.sqrt();
    let il = 1.0 / len;
    let e = [w[0] * il, w[1] * il];
    let d = (p[0] * w[1] - p[1] * w[0]) * il;
    // The integrand carries a factor d: an edge on (or within 1e-100 of) the particle's line
    // contributes nothing (O(d) at most).
    if d.is_nan() || d.abs() <= 1e-100 {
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
    let mut acc = EdgeSum::default();
    let ad = d.abs();
    if ad >= 1.0 {
        add_piece::<K, TM>(&mut acc, angles, nb, d, start, end);
        return Some((e, acc));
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
        add_piece::<K, TM>(&mut acc, angles, zone_of(a, c), d, a, c);
        a = c;
    }
    add_piece::<K, TM>(&mut acc, angles, zone_of(a, end), d, a, end);
    Some((e, acc))
}

/// The primitives of a normalised triangle (vertices `u`, edge vectors `w`), in `f64`.
#[inline]
fn triangle<K: Kernel, const TM: u8>(u: &[V2<Real>; 3], w: &[V2<Real>; 3]) -> Primitives<Real> {
    let terms = terms_of(TM);
    let mut angles = Angles::new();
    let mut out = Primitives {
        m0: 0.0,
        m1: [0.0; 2],
        g0: [0.0; 2],
        g1: [0.0; 3],
    };
    for i in 0..3 {
        let Some((e, acc)) = edge::<K, TM>(u[i], w[i], &mut angles) else {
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
            let low = &<K as FastPlan>::TABLES[z].low;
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
    let v = &tri.vertices;
    let inv = 1.0 / h;
    // Quick reject, as in `normalize` (a margin far above the rounding of (v − x)/h).
    const MARGIN: Real = 1.0 + 1e-9;
    let ux = [
        (v[0].x - x.x) * inv,
        (v[1].x - x.x) * inv,
        (v[2].x - x.x) * inv,
    ];
    let uy = [
        (v[0].y - x.y) * inv,
        (v[1].y - x.y) * inv,
        (v[2].y - x.y) * inv,
    ];
    let all = |c: &[Real; 3], f: fn(Real) -> bool| f(c[0]) && f(c[1]) && f(c[2]);
    if all(&ux, |c| c > MARGIN)
        || all(&ux, |c| c < -MARGIN)
        || all(&uy, |c| c > MARGIN)
        || all(&uy, |c| c < -MARGIN)
    {
        // NaN fails every comparison, so invalid input never gets here.
        return (h.is_finite() && h > 0.0 && x.x.is_finite() && x.y.is_finite() && {
            v.iter().all(|p| p.x.is_finite() && p.y.is_finite())
        })
        .then_some(Fast::Zero);
    }
    const LIMIT: Real = 1e150;
    let ok =
        h.is_finite() && h > 0.0 && h >= 1e-150 && ux.iter().chain(&uy).all(|c| c.abs() <= LIMIT);
    if !ok {
        return None;
    }
    let u = [[ux[0], uy[0]], [ux[1], uy[1]], [ux[2], uy[2]]];
    let w = [0, 1, 2].map(|i| {
        let j = (i + 1) % 3;
        [(v[j].x - v[i].x) * inv, (v[j].y - v[i].y) * inv]
    });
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
    // Squared distance from the particle to each edge (segment), and squared lengths.
    let mut r2_min = Real::INFINITY;
    let mut l2_max: Real = 0.0;
    for i in 0..3 {
        let (a, e) = (u[i], w[i]);
        let l2 = e[0] * e[0] + e[1] * e[1];
        l2_max = l2_max.max(l2);
        let t = if l2 > 0.0 {
            (-(a[0] * e[0] + a[1] * e[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (qx, qy) = (a[0] + t * e[0], a[1] + t * e[1]);
        r2_min = r2_min.min(qx * qx + qy * qy);
    }
    if r2_min >= 1.0 {
        // No edge reaches into the support: the disc is wholly inside or wholly outside.
        let s = area2.signum();
        let inside = (0..3).all(|i| {
            let (a, b) = (u[i], u[(i + 1) % 3]);
            s * (a[0] * b[1] - a[1] * b[0]) > 0.0
        });
        return Some(if inside { Fast::Disc(u, w) } else { Fast::Zero });
    }
    // Small elements and slivers: answers far below the absolute accuracy of the closed forms
    // in f64; the general path has locally accurate direct forms for them (the tests are
    // those of `small_element` and `sliver`, squared, with a margin).
    let small = small_element::SMALL_ELEMENT;
    let thin = 2.0 * sliver::THIN;
    if l2_max <= small * small * r2_min || area2 * area2 <= thin * thin * l2_max * l2_max.min(1.0) {
        return None;
    }
    let mut p = triangle::<K, TM>(&u, &w);
    if area2 < 0.0 {
        p.m0 = -p.m0;
        p.m1 = p.m1.map(|c| -c);
        p.g0 = p.g0.map(|c| -c);
        p.g1 = p.g1.map(|c| -c);
    }
    Some(Fast::Edges(p, u, w))
}
