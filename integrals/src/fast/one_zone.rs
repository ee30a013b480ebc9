//! Kernels of one piece (one zone inside the support: the Wendland functions, `poly6`), and
//! piecewise kernels as sums of such parts (the B-splines): the fast path with each edge in
//! its own lane and no branch on how the triangle falls across the support circle.
//!
//! # Formula
//! On edge `i` (signed distance `d`, abscissae `[s₀, s₁]`, direction `e`, outward normal `ν`,
//! `u = d ν + s e`, `ρ = |u|`) only the chord inside the unit circle contributes,
//! ```text
//! [a, b] = [s₀, s₁] ∩ [−t, t],   t = √(1 − d²),   ρ = 1 at a clipped end,
//! ```
//! empty when `|d| ≥ 1` or the edge misses the circle, because every integrand below vanishes
//! outside the support. With `F(ρ) = ∫₀^ρ r w(r) dr = Σₖ cₖ ρᵏ` (the `M0` row of
//! [`Kernel::PHI_POLY`]) and `Iₘ = ∫ ρᵐ ds` over the chord:
//! ```text
//! M0 = n + Σ d Σₖ cₖ ΔI_{k−2} − F(1) Θ     Ψ = Φ − Φ_outside: winding number n (0, ±1),
//!                                          Θ the chords' angles (docs/design.md §2)
//! M1 = ∫ u w     = Σ ν ∫ (F − F(1)) ds       u w = ∇F(|u|), and ∮ ν ds = 0
//! G0 = −∫ ∇w     = −Σ ν ∫ w ds               divergence theorem, w = 0 outside
//! G1 = −∫ u⊗∇w   = M0 I − Σ (d ν⊗ν ∫ w ds + e⊗ν ∫ s w ds),   ∫ s w ds = ΔF
//! ∫ w ds = Σₖ k cₖ ΔI_{k−2}
//! ```
//! (`e⊗ν` symmetrised: the sum is symmetric). So the full set needs four sums per chord, all
//! from one recurrence on `ΔIₘ` (that of [`super::poly_f4`]), and one `atan2`-like angle per
//! chord for `M0`; the per-edge Φ form needs eight and the constants of the outside zone.
//!
//! Random triangles cross the circle in every way, so everything is done with selects, not
//! branches: for one pair, edge `i` in lane `i` (lane 3 is a dummy edge far away) from the
//! clipping through the recurrence and the logs ([`super::simd::ln_ratio4`]); then the
//! chords' angles, summed with one `atan2` of their complex product ([`angle_sum`]), and
//! the rotation into the plane's frame ([`assemble`]), both generic over
//! [`crate::lane::Lane`] and shared with the pairs in lanes ([`super::pairs`]).
//!
//! # Piecewise kernels in parts
//! A kernel continuous at its breakpoints `b₀ < … < b_{Z−1} = 1`, with polynomial `P_j` in
//! zone `j`, is `w(r) = Σ_j q_j(r) [r < b_j]` with `q_j = P_j − P_{j+1}` (`q_{Z−1} = P_{Z−1}`;
//! the sum telescopes to `P_z` in zone `z`), and each `q_j(b_j) = 0`. In the coordinates
//! `v = u/b_j`, part `j` is a kernel of one piece, `Q(ρ) = b_j² q_j(b_j ρ)` with
//! `F_Q(ρ) = F_{q_j}(b_j ρ)` ([`Part`]); its primitives scale back as `M0`, `b_j M1`, `G0/b_j`,
//! `G1`, and `M0` takes the winding number times its own disc, `2π F_Q(1)`
//! ([`fast_in_parts`]). A cubic spline is then two one-zone evaluations instead of the
//! eight-sum `Φ` form per annulus piece.
//!
//! # References
//! R. Winchenbach, A. Kolb, N. Thuerey, "Fully Analytic Higher-Order Boundary Integrals for
//! Two-Dimensional SPH", §IV (edge reduction), eqs. 27–33, for `M0`; `M1`, `G0`, `G1` by the
//! divergence theorem on `∇F`, `∇w` and `∇(u w)` (docs/design.md §1 definitions).

use super::simd::angle_sum;
use super::{
    cross_exact, delta_log4, hi, lo, mac, needs_direct_forms, oriented, recurrence, Corners, Fast,
    FastPlan, Status, BETA, F4, WIDTH,
};
use crate::edge::{Primitives, Terms};
use crate::kernel::Kernel;
use crate::lane::Lane;
use crate::math::Real;

/// Whether the one-zone form applies to `K`: one zone inside the support, and `w`
/// continuous at the support radius (`w(1) = Σ k cₖ = 0`, to rounding: the boundary forms of
/// `G0` and `G1` would otherwise miss the jump).
pub(super) const fn applies<K: Kernel>() -> bool {
    K::BREAKPOINTS.len() == 1 && <K as FastPlan>::SUPPORTED && continuous(&<Whole<K>>::C)
}

/// Whether the sum of one-zone parts ([`Part`]) serves `K`: two or three zones, each part
/// continuous at its radius (a kernel continuous at its breakpoints and support radius).
pub(super) const fn applies_in_parts<K: Kernel>() -> bool {
    let n = K::BREAKPOINTS.len();
    (n == 2 || n == 3)
        && <K as FastPlan>::SUPPORTED
        && continuous(&<Part<K, 0>>::C)
        && continuous(&<Part<K, 1>>::C)
        && continuous(&<Part<K, 2>>::C)
}

/// `Q(1) = Σ k cₖ = 0` to rounding.
const fn continuous(c: &[Real]) -> bool {
    let (mut w1, mut scale) = (0.0, 0.0);
    let mut k = 0;
    while k < c.len() {
        let t = k as Real * c[k];
        w1 += t;
        scale += if t < 0.0 { -t } else { t };
        k += 1;
    }
    let w1 = if w1 < 0.0 { -w1 } else { w1 };
    w1 <= 1e-12 * scale
}

/// The chords' sums: `m0 = d Σ cₖ ΔI_{k−2}` (`M0`'s polynomial part), `m1 = Σ cₖ ΔIₖ − F(1) Δs`
/// (`∫ (F − F(1)) ds`, along `ν` for `M1`), `w = Σ k cₖ ΔI_{k−2}` (`∫ W ds`, for `G0`, `G1`)
/// and `f = Σ cₖ Δρᵏ` (`ΔF = ∫ s W ds`, for `G1`), with `cₖ` the coefficients of
/// `F(ρ) = ∫₀^ρ r w(r) dr` (`M0`'s row of [`Kernel::PHI_POLY`]).
#[derive(Clone, Copy)]
struct ChordSums {
    m0: F4,
    m1: F4,
    w: F4,
    f: F4,
}

/// One part `q(r)·[r < b]` of a kernel's radial profile, in the coordinates scaled by `1/b`
/// (where it is a kernel of one zone, `Q(ρ) = b² q(bρ)` on the unit disc): a kernel of one
/// piece is its own part ([`Whole`]); a piecewise kernel with zones `P₀ … P_{Z−1}` is the sum
/// of the parts `q_j = P_j − P_{j+1}` (`q_{Z−1} = P_{Z−1}`) truncated at the breakpoints `b_j`
/// ([`Part`]), each continuous at its own radius because the kernel is.
pub(super) trait Piece {
    /// The kernel (for the `Φ` form of the particle on an edge's line).
    type K: Kernel;
    /// The coefficients `cₖ` of `F_Q(ρ) = ∫₀^ρ r Q(r) dr = F_q(bρ)`, zero beyond the degree.
    const C: [Real; WIDTH + 2];
    /// `F_Q(1)`.
    const F1: Real;
    /// Whether the part is the whole kernel (`2π F_Q(1) = 1`).
    const WHOLE: bool;
    /// Whether the chords are summed in double-double (`super::checked`: the default
    /// precision), which the `Φ` form of a particle on an edge's line is not.
    const COMP: bool = false;
    /// The rounding errors of [`Piece::C`] and [`Piece::F1`] (each `hi + lo` to about 106
    /// bits), for the double-double sums.
    const C_LO: [Real; WIDTH + 2] = [0.0; WIDTH + 2];
    const F1_LO: Real = 0.0;
}

/// A kernel of one piece as its own part; `X`: its chords summed in double-double.
pub(super) struct Whole<K, const X: bool = false>(std::marker::PhantomData<K>);

impl<K: Kernel, const X: bool> Piece for Whole<K, X> {
    type K = K;
    const C: [Real; WIDTH + 2] = part_coefficients(K::PHI_POLY, &[1.0], 0);
    const F1: Real = K::PHI_ONE[0];
    const WHOLE: bool = true;
    const COMP: bool = X;
    // (At `b = 1` the coefficients are `Φ_M0`'s own.)
    const C_LO: [Real; WIDTH + 2] =
        part_coefficients(&[[K::PHI_POLY_LO[0], &[], &[], &[]]], &[1.0], 0);
    // F(1) = 1/(2π) (the normalisation), in double-double, less the rounded F1.
    const F1_LO: Real = (0.159_154_943_091_895_35 - Self::F1) + -9.839_338_337_591_243e-18;
}

/// Part `J` of a piecewise kernel (zone `J` less zone `J + 1`, truncated at `BREAKPOINTS[J]`).
pub(super) struct Part<K, const J: usize>(std::marker::PhantomData<K>);

impl<K: Kernel, const J: usize> Piece for Part<K, J> {
    type K = K;
    const C: [Real; WIDTH + 2] = part_coefficients(K::PHI_POLY, K::BREAKPOINTS, J);
    const F1: Real = {
        let mut f = 0.0;
        let mut k = 0;
        while k < WIDTH + 2 {
            f += Self::C[k];
            k += 1;
        }
        f
    };
    const WHOLE: bool = false;
}

/// Part `J` of a piecewise kernel as [`Part`], its coefficients and `F_Q(1)` formed in
/// double-double from the engine's `Φ_M0` rows ([`Kernel::PHI_POLY_LO`]) and breakpoints
/// ([`Kernel::BREAKPOINTS_LO`]), for the default precision's double-double chord sums.
pub(super) struct PartDD<K, const J: usize>(std::marker::PhantomData<K>);

impl<K: Kernel, const J: usize> PartDD<K, J> {
    const DD: [(Real, Real); WIDTH + 2] = part_coefficients_dd::<K>(J);
    const F1_DD: (Real, Real) = {
        let mut f = (0.0, 0.0);
        let mut k = 0;
        while k < WIDTH + 2 {
            f = dd_add_c(f, Self::DD[k]);
            k += 1;
        }
        f
    };
}

impl<K: Kernel, const J: usize> Piece for PartDD<K, J> {
    type K = K;
    const C: [Real; WIDTH + 2] = parts_of(&Self::DD, false);
    const F1: Real = Self::F1_DD.0;
    const WHOLE: bool = false;
    const COMP: bool = true;
    const C_LO: [Real; WIDTH + 2] = parts_of(&Self::DD, true);
    const F1_LO: Real = Self::F1_DD.1;
}

/// The hi (or `lo`) parts of double-double coefficients.
const fn parts_of(c: &[(Real, Real); WIDTH + 2], lo: bool) -> [Real; WIDTH + 2] {
    let mut out = [0.0; WIDTH + 2];
    let mut k = 0;
    while k < WIDTH + 2 {
        out[k] = if lo { c[k].1 } else { c[k].0 };
        k += 1;
    }
    out
}

/// `a + b` exactly, as `(s, e)` (Knuth), at compile time.
const fn two_sum_c(a: Real, b: Real) -> (Real, Real) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a·b` exactly (Dekker's split; moderate magnitudes), at compile time.
const fn two_prod_c(a: Real, b: Real) -> (Real, Real) {
    const fn split(a: Real) -> (Real, Real) {
        let t = 134_217_729.0 * a;
        let hi = t - (t - a);
        (hi, a - hi)
    }
    let p = a * b;
    let ((ah, al), (bh, bl)) = (split(a), split(b));
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// Double-double `a + b`, at compile time.
const fn dd_add_c(a: (Real, Real), b: (Real, Real)) -> (Real, Real) {
    let (s, e) = two_sum_c(a.0, b.0);
    let (t, f) = two_sum_c(a.1, b.1);
    let (s, e) = two_sum_c(s, e + t);
    two_sum_c(s, e + f)
}

/// Double-double `a·b`, at compile time.
const fn dd_mul_c(a: (Real, Real), b: (Real, Real)) -> (Real, Real) {
    let (p, e) = two_prod_c(a.0, b.0);
    two_sum_c(p, e + (a.0 * b.1 + a.1 * b.0))
}

/// [`part_coefficients`] in double-double: `(x − y) bᵏ` with `x`, `y` zone `j`'s and zone
/// `j + 1`'s `Φ_M0` coefficients and `b` the breakpoint, each `hi + lo`.
const fn part_coefficients_dd<K: Kernel>(j: usize) -> [(Real, Real); WIDTH + 2] {
    let mut c = [(0.0, 0.0); WIDTH + 2];
    let (poly, lo, breaks) = (K::PHI_POLY, K::PHI_POLY_LO, K::BREAKPOINTS);
    if j >= breaks.len() || j >= poly.len() || j >= lo.len() {
        return c;
    }
    let b = (breaks[j], K::BREAKPOINTS_LO[j]);
    let outer = j + 1 < breaks.len() && j + 1 < lo.len();
    let mut bk = b;
    let mut k = 1;
    const fn at(h: &[Real], l: &[Real], k: usize) -> (Real, Real) {
        (
            if k < h.len() { h[k] } else { 0.0 },
            if k < l.len() { l[k] } else { 0.0 },
        )
    }
    while k < WIDTH + 2 {
        let x = at(poly[j][0], lo[j], k);
        let y = if outer {
            at(poly[j + 1][0], lo[j + 1], k)
        } else {
            (0.0, 0.0)
        };
        c[k] = dd_mul_c(dd_add_c(x, (-y.0, -y.1)), bk);
        bk = dd_mul_c(bk, b);
        k += 1;
    }
    c
}

/// `F_q(bρ)` of part `j` as coefficients in `ρ`: those of `Φ_M0` in zone `j` less zone
/// `j + 1`'s (inside the support), times `bᵏ`, without the constant. Zero for `j` beyond the
/// zones.
const fn part_coefficients(poly: &[[&[Real]; 4]], breaks: &[Real], j: usize) -> [Real; WIDTH + 2] {
    let mut c = [0.0; WIDTH + 2];
    if j >= breaks.len() || j >= poly.len() {
        return c;
    }
    let b = breaks[j];
    let (inner, outer) = (
        poly[j][0],
        if j + 1 < breaks.len() {
            poly[j + 1][0]
        } else {
            &[]
        },
    );
    let mut bk = b;
    let mut k = 1;
    while k < WIDTH + 2 {
        let x = if k < inner.len() { inner[k] } else { 0.0 };
        let y = if k < outer.len() { outer[k] } else { 0.0 };
        c[k] = (x - y) * bk;
        bk *= b;
        k += 1;
    }
    c
}

/// The recurrence's plan for part `P` and the primitives `TM`.
pub(super) struct Chord<P, const TM: u8>(std::marker::PhantomData<P>);

impl<P: Piece, const TM: u8> Chord<P, TM> {
    /// `cₖ`, zero beyond the degree.
    pub(super) const C: [Real; WIDTH + 2] = P::C;
    pub(super) const DEG: usize = {
        let mut n = 0;
        let mut k = 0;
        while k < WIDTH + 2 {
            if Self::C[k] != 0.0 {
                n = k;
            }
            k += 1;
        }
        n
    };
    /// Steps `t` (the loop holds `ΔI_{t−1}`): `m0`, `w` to `ΔI_{DEG−2}`, `m1` to `ΔI_DEG`
    /// (`f` is evaluated after the loop).
    pub(super) const STEPS: usize = {
        let n = if Terms::from_bits(TM).m1 {
            Self::DEG + 2
        } else {
            Self::DEG
        };
        if n < WIDTH {
            n
        } else {
            WIDTH
        }
    };
    /// Whether an odd power appears (the chain from `ΔI₋₁`).
    pub(super) const LOG: bool = {
        let mut any = false;
        let mut k = 1;
        while k < WIDTH + 2 {
            any |= Self::C[k] != 0.0;
            k += 2;
        }
        any
    };
}

/// [`ChordSums`] over four chords by the recurrence of [`super::poly_f4`]: chord `i` on
/// edge `i`, from vertex `i` to vertex `i + 1` (lane 3 a dummy), with `ρ_a`, `ρ_b` the
/// vertices' distances where inside the support and 1 where clipped.
#[inline(always)]
fn chord_sums<P: Piece, const TM: u8>(
    live: F4,
    d: F4,
    sa: F4,
    ra: F4,
    sb: F4,
    rb: F4,
) -> ChordSums {
    let (m0, m1, w) = recurrence_sums::<P, TM>(live, d, sa, ra, sb, rb);
    // ΔF = F(ρ_b) − F(ρ_a), with `F` by Horner once per vertex: lane `i` of `ρ_a` is vertex
    // `i`'s, and `ρ_b` that of the next vertex.
    let f = if Terms::from_bits(TM).g1 {
        let fa = vertex_f::<P, TM>(ra);
        live & (next_vertex(fa, fa.to_array()[3]) - fa)
    } else {
        F4::splat(0.0)
    };
    ChordSums { m0, m1, w, f }
}

/// `F(ρ)` by Horner (`F(0) = 0`: no constant term), lane by lane.
#[inline(always)]
pub(super) fn vertex_f<P: Piece, const TM: u8>(r: F4) -> F4 {
    let c = &Chord::<P, TM>::C;
    let mut f = F4::splat(c[Chord::<P, TM>::DEG]);
    for k in (1..Chord::<P, TM>::DEG).rev() {
        f = f * r + c[k];
    }
    f * r
}

/// The recurrence's sums of [`ChordSums`] (`m0`, `m1`, `w`; not `f`) over four chords, lane
/// by lane: whatever the lanes hold (edges of one triangle, or one edge of four triangles).
#[inline(always)]
pub(super) fn recurrence_sums<P: Piece, const TM: u8>(
    live: F4,
    d: F4,
    sa: F4,
    ra: F4,
    sb: F4,
    rb: F4,
) -> (F4, F4, F4) {
    let terms = Terms::from_bits(TM);
    let c = &Chord::<P, TM>::C;
    let steps = Chord::<P, TM>::STEPS;
    let g0 = terms.g0 || terms.g1;
    let z = F4::splat(0.0);
    let d2 = d * d;
    let lg = if Chord::<P, TM>::LOG {
        // (Empty lanes: zero, whatever their `ρ`.)
        live & delta_log4(d2, sa, ra, sb, rb)
    } else {
        z
    };
    // t = 0: ΔI₋₁ (`c₋₁ = 0` for m1).
    let (mut m0, mut m1, mut w) = (c[1] * lg, z, c[1] * lg);
    recurrence!(steps, (d2, sa, ra, sb, rb, lg), |t, j1, dr| {
        // ΔI_{t−1} = β_{t−1} ΔJ_{t−1}, the scale folded into the (constant) coefficients.
        let b = BETA[t];
        mac(&mut m0, c[t + 1] * b, j1);
        if terms.m1 {
            let c1 = if t == 1 { c[0] - P::F1 } else { c[t - 1] };
            mac(&mut m1, c1 * b, j1);
        }
        if g0 {
            mac(&mut w, (t + 1) as Real * c[t + 1] * b, j1);
        }
        // (The powers `Δρᵗ` go unused: `ΔF` is evaluated after the loop, which keeps the
        // loop's live state small: within the 16 registers of an SSE2 build.)
        let _ = dr;
    });
    (d * m0, m1, w)
}

/// A chord (lane by lane): `d = (u × w)/|w|` from `cr = u × w`, `l2 = |w|²`, `il = 1/|w|`,
/// the abscissae `s₀`, `s₁` clipped to `[a, b] = [s₀, s₁] ∩ [−t, t]`, `t = √(1 − d²)`, and
/// the mask of the non-empty chords.
#[inline(always)]
pub(super) fn chord(cr: F4, l2: F4, il: F4, s0: F4, s1: F4) -> (F4, F4, F4, F4) {
    let d = cr * il;
    // t = √(1 − d²) = √(|w|² − (u × w)²)/|w|: the square root does not wait for 1/|w|.
    let t = (l2 - cr * cr).fast_max(F4::splat(0.0)).sqrt() * il;
    let a = s0.fast_max(-t).fast_min(t);
    let b = s1.fast_max(-t).fast_min(t);
    (d, a, b, b.simd_gt(a))
}

/// The lanes of `v` shifted to the next edge's (lane `i` takes lane `i + 1` of edges 0–2;
/// lane 3, the dummy edge, takes `pad`): a quantity of each edge's far vertex from that of
/// its near vertex.
#[inline(always)]
fn next_vertex(v: F4, pad: Real) -> F4 {
    let a = v.to_array();
    F4::from([a[1], a[2], a[0], pad])
}

/// The fast path for part `P`: a kernel of one piece ([`applies`]) or one part of a
/// piecewise kernel ([`fast_in_parts`], in its scaled coordinates), after
/// [`super::fast_or_none`]'s input checks: vertices `u` and edge vectors `w` in normalised
/// coordinates, `area2` their (non-zero) doubled signed area. Small elements and slivers go
/// to the general path ([`super::needs_direct_forms`]), and so does a part's particle on an
/// edge's line.
#[inline(always)]
pub(super) fn fast<P: Piece, const TM: u8>(c: &Corners, area2: Real) -> Fast {
    match edge_lanes(c, area2, 2.0) {
        Some(g) => chords::<P, TM>(&g, c, area2, 1.0),
        None => Fast::of(Status::Fallback, *c),
    }
}

/// A triangle's edges in lanes, at the support radius: what [`chords`] needs at any radius.
/// Edge `i` in lane `i` (lane 3: the edge from (0, 2) to (1, 2), beyond the support).
#[derive(Clone, Copy)]
pub(super) struct EdgeLanes {
    /// `|u|` at each edge's first and second vertex, and its square at the first.
    r: F4,
    rb: F4,
    ra2: F4,
    /// `|w|²`, `1/|w|`, and the edge direction `e = w/|w|`.
    l2: F4,
    il: F4,
    ex: F4,
    ey: F4,
    /// `u × w` (from the vertex nearer the particle) and the vertices' abscissae `u·w/|w|`.
    cr: F4,
    s0: F4,
    s1: F4,
    /// Whether the particle is inside the triangle.
    pub(super) cross_in: bool,
}

/// [`EdgeLanes`] of the triangle `u`, `w` (doubled signed area `area2`); the cross products
/// exact where a coordinate exceeds `far` (`None` for an edge whose squared length
/// underflows).
#[inline(always)]
pub(super) fn edge_lanes(corners: &Corners, area2: Real, far: Real) -> Option<EdgeLanes> {
    let (u, w) = (&corners.u, &corners.w);
    let sigma = area2.signum();
    // Lane 3: the edge from (0, 2) to (1, 2), beyond the support.
    let px = F4::from([u[0][0], u[1][0], u[2][0], 0.0]);
    let py = F4::from([u[0][1], u[1][1], u[2][1], 2.0]);
    let vx = F4::from([w[0][0], w[1][0], w[2][0], 1.0]);
    let vy = F4::from([w[0][1], w[1][1], w[2][1], 0.0]);
    // The far end of each edge (lane 3: (1, 2)).
    let qx = F4::from([u[1][0], u[2][0], u[0][0], 1.0]);
    let qy = F4::from([u[1][1], u[2][1], u[0][1], 2.0]);
    // |u|² and |u| once per vertex (lane 3's far end, (1, 2), is 5 away squared; its distance
    // is never read: the lane is never live).
    let ra2 = px * px + py * py;
    let r = ra2.sqrt();
    let (rb2, rb) = (next_vertex(ra2, 5.0), next_vertex(r, 2.0));
    let e = edge_terms(
        [px, py, vx, vy, qx, qy],
        ra2,
        rb2,
        if u.iter().flatten().fold(false, |f, c| f | (c.abs() > far)) {
            0b1111
        } else {
            0
        },
        match corners.huge {
            Some((c, _)) => (0b111, F4::from([c[0], c[1], c[2], 0.0])),
            None => (0, F4::splat(0.0)),
        },
    );
    if e.l2.simd_gt(F4::splat(0.0)).to_bitmask() != 15 {
        // An edge whose squared length underflows: the general path (exact predicates).
        return None;
    }
    let EdgeTerms {
        l2, il, cr, s0, s1, ..
    } = e;
    let cross_in = (F4::splat(sigma) * cr).simd_gt(F4::splat(0.0)).to_bitmask() & 7 == 7;
    Some(EdgeLanes {
        r,
        rb,
        ra2,
        l2,
        il,
        ex: e.ex,
        ey: e.ey,
        cr,
        s0,
        s1,
        cross_in,
    })
}

/// What [`chords`] needs of an edge, lane by lane.
#[derive(Clone, Copy)]
pub(super) struct EdgeTerms {
    /// `|w|²`, `1/|w|`, and the edge direction `e = w/|w|`.
    pub l2: F4,
    pub il: F4,
    pub ex: F4,
    pub ey: F4,
    /// `u × w` (from the vertex nearer the particle) and the vertices' abscissae `u·w/|w|`.
    pub cr: F4,
    pub s0: F4,
    pub s1: F4,
}

/// [`EdgeTerms`] of the edges from `p = (px, py)` along `v = (vx, vy)` to `q = (qx, qy)`
/// (`|p|²`, `|q|²` given), lane by lane; the cross products exact in the lanes of the
/// bitmask `far`, and those of `exact` (`p × q` from the input coordinates,
/// [`super::vertex_crosses`]) in the lanes of the bitmask `huge`. (Callers decide the edges
/// whose squared length underflows: their lanes are not finite.)
#[inline(always)]
pub(super) fn edge_terms(
    [px, py, vx, vy, qx, qy]: [F4; 6],
    ra2: F4,
    rb2: F4,
    far: u32,
    (huge, exact): (u32, F4),
) -> EdgeTerms {
    let l2 = vx * vx + vy * vy;
    let len = l2.sqrt();
    let il = F4::splat(1.0) / len;
    // `Ψ` has `1/ρ²` terms inside the support, so the chords' ends must be consistent with
    // the vertex distances to the particle's own scale: each end's abscissa from its own
    // vertex (not `s₀ + |w|`, which loses `ε |s₀|`), and the cross product from the end
    // nearer the particle (its rounding is `ε |u| |w|`). Far vertices: the cross products as
    // exact differences of rounded products (as in `super::edge`).
    let near_a = ra2.simd_le(rb2);
    let (nx, ny) = (near_a.select(px, qx), near_a.select(py, qy));
    let plain = nx * vy - ny * vx;
    let cr = if far != 0 {
        let (nxa, nya, vxa, vya) = (nx.to_array(), ny.to_array(), vx.to_array(), vy.to_array());
        let pa = plain.to_array();
        F4::from(std::array::from_fn(|l| {
            if far >> l & 1 != 0 {
                cross_exact([nxa[l], nya[l]], [vxa[l], vya[l]])
            } else {
                pa[l]
            }
        }))
    } else {
        plain
    };
    let cr = if huge != 0 {
        let (ca, ea) = (cr.to_array(), exact.to_array());
        F4::from(std::array::from_fn(|l| {
            if huge >> l & 1 != 0 {
                ea[l]
            } else {
                ca[l]
            }
        }))
    } else {
        cr
    };
    EdgeTerms {
        l2,
        il,
        ex: vx * il,
        ey: vy * il,
        cr,
        s0: (px * vx + py * vy) * il,
        s1: (qx * vx + qy * vy) * il,
    }
}

/// How a triangle meets a part's disc ([`meets`]): settled without chords (the outcome), or
/// its chords to sum: lanes `d`, `a`, `b` (`chord`), the non-empty ones (`live`), `ρ` at
/// their ends (1 where clipped), and whether the triangle lies inside the disc (`whole`:
/// every edge a whole chord).
pub(super) enum Meets {
    Settled(Fast),
    Chords {
        d: F4,
        a: F4,
        b: F4,
        live: F4,
        ra: F4,
        rb: F4,
        whole: bool,
    },
}

/// `|u|²` (in the coordinates `u·ib`) below which a vertex is inside the disc in
/// double-double too, whatever the rounding of the `f64` frame: the default precision's
/// double-double chords skip the angles only where every vertex is ([`EdgeLanes::inside`]),
/// so that no chord the `f64` checks saw whole is clipped in double-double.
pub(super) const INSIDE: Real = 1.0 - 1e-12;

impl EdgeLanes {
    /// Whether every vertex is within [`INSIDE`] of the disc of radius `1/ib`.
    #[inline(always)]
    pub(super) fn inside(&self, ib: Real) -> bool {
        (self.ra2 * (ib * ib))
            .simd_le(F4::splat(INSIDE))
            .to_bitmask()
            & 7
            == 7
    }
}

/// The checks of [`chords`] at radius `1/ib` ([`Meets`]).
#[inline(always)]
pub(super) fn meets<P: Piece, const TM: u8>(
    g: &EdgeLanes,
    corners: &Corners,
    area2: Real,
    ib: Real,
) -> Meets {
    let (cross_in, l2, il) = (g.cross_in, g.l2, g.il);
    // (Exact at the support radius, `ib = 1`.)
    let cr = g.cr * ib;
    let (s0, s1, r, rb, ra2) = (g.s0 * ib, g.s1 * ib, g.r * ib, g.rb * ib, g.ra2 * (ib * ib));
    let one = F4::splat(1.0);
    let (d, a, b, live) = chord(cr, l2, il, s0, s1);
    if live.to_bitmask() & 7 == 0 {
        // (No chord: the decision needs neither the direct forms' test nor the lines'.)
        return Meets::Settled(Fast::of(
            Status::decide(false, true, false, cross_in, false),
            *corners,
        ));
    }
    let (l2a, ra2a) = (l2.to_array(), ra2.to_array());
    let direct = needs_direct_forms::<Real>(
        hi(hi(l2a[0], l2a[1]), l2a[2]) * (ib * ib),
        lo(lo(ra2a[0], ra2a[1]), ra2a[2]),
        area2,
    );
    let on_line = (live & on_edge_line(cr, l2)).any();
    match Status::decide(false, true, true, cross_in, direct | on_line) {
        Status::Edges => {}
        Status::Fallback if !direct && P::WHOLE && !P::COMP => {
            // The particle on an edge's line across the support: the Φ form.
            let p = super::edges3::<P::K, TM, false>(&corners.u, &corners.w);
            return Meets::Settled(Fast::edges(oriented(p, area2), *corners));
        }
        s => return Meets::Settled(Fast::of(s, *corners)),
    }
    // ρ at the chords' ends: 1 where clipped (the vertex outside the support), the vertex's
    // own distance where not.
    // (The empty lanes need no masks: there `a = b` exactly, the clamps being monotone, and
    // `ρ_a = ρ_b = 1` with both vertices outside, so every difference is zero; their log is
    // masked in `chord_sums`, their angle's `x` selected below.)
    Meets::Chords {
        d,
        a,
        b,
        live,
        ra: r.fast_min(one),
        rb: rb.fast_min(one),
        whole: ra2.simd_le(one).to_bitmask() & 7 == 7,
    }
}

/// The chords of the edges `g` inside the circle of radius `b` (`ib = 1/b`), for part `P`
/// (in its coordinates `u/b`: `area2` is theirs); `corners` as given to [`fast`]. The checks
/// and the assembly are those of the pairs in lanes ([`Status::decide`], [`assemble`]), on
/// one pair.
#[inline(always)]
fn chords<P: Piece, const TM: u8>(g: &EdgeLanes, corners: &Corners, area2: Real, ib: Real) -> Fast {
    let (sigma, cross_in) = (area2.signum(), g.cross_in);
    let one = F4::splat(1.0);
    let (d, a, b, live, ra, rb, whole) = match meets::<P, TM>(g, corners, area2, ib) {
        Meets::Settled(f) => return f,
        Meets::Chords {
            d,
            a,
            b,
            live,
            ra,
            rb,
            whole,
        } => (d, a, b, live, ra, rb, whole),
    };
    let c = chord_sums::<P, TM>(live, d, a, ra, b, rb);
    let (y, x) = (d * (b - a), live.select(d * d + a * b, one));
    let (m0, m1, w, f) = (
        c.m0.to_array(),
        c.m1.to_array(),
        c.w.to_array(),
        c.f.to_array(),
    );
    let (ex, ey, d, y, x) = (
        g.ex.to_array(),
        g.ey.to_array(),
        d.to_array(),
        y.to_array(),
        x.to_array(),
    );
    let edge = |k: usize| ChordTerms {
        m0: m0[k],
        m1: m1[k],
        w: w[k],
        f: f[k],
        ex: ex[k],
        ey: ey[k],
        d: d[k],
        y: y[k],
        x: x[k],
    };
    let terms = [edge(0), edge(1), edge(2)];
    // SAFETY: inlined into the lanes' paths only (`crate::simd`).
    let p = unsafe { assemble::<P, TM, Real>(&terms, whole, !whole, cross_in, sigma, area2 < 0.0) };
    Fast::edges(p, *corners)
}

/// Lanes whose chord's line passes (almost) through the particle: `(u × w)² ≤ 1e-280 |w|²`, where
/// the chord's angle loses its precision ([`chords`] takes the `Φ` form there).
#[inline(always)]
pub(super) fn on_edge_line(cr: F4, l2: F4) -> F4 {
    (cr * cr).simd_le(F4::splat(1e-280) * l2)
}

/// What the assembly of a part's primitives ([`assemble`]) needs of each of the three chords
/// (one pair's edges, or edge `k` of four pairs in lanes): the recurrence's sums `m0`, `m1`,
/// `w` and `ΔF` (`f`) of [`ChordSums`], the edge's direction `e`, its distance `d`, and the
/// chord's `(y, x)` for its angle (`(d (b − a), d² + a b)`, `x = 1` where empty).
#[derive(Clone, Copy)]
pub(super) struct ChordTerms<L> {
    pub m0: L,
    pub m1: L,
    pub w: L,
    pub f: L,
    pub ex: L,
    pub ey: L,
    pub d: L,
    pub y: L,
    pub x: L,
}

/// `(t₀ + t₁) + t₂` of the three chords' terms `t`: the edges in order.
#[inline(always)]
fn sum3<L: Lane>(c: &[ChordTerms<L>; 3], t: impl Fn(&ChordTerms<L>) -> L) -> L {
    (t(&c[0]) + t(&c[1])) + t(&c[2])
}

/// A part's primitives from its three chords, orientation applied (`neg`: the triangle
/// clockwise), for one pair or four: `M0` with the angle terms (`−F(1) Θ`, plus the part's
/// disc `2π F(1)` times the winding number `σ` where the particle is inside, `cross_in`) unless
/// the triangle lies inside the part's disc (`whole`; `angles` false where no pair needs
/// them); `M1`, `G0`, `G1` into the plane's frame (module docs).
#[inline]
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
pub(super) fn assemble<P: Piece, const TM: u8, L: Lane>(
    c: &[ChordTerms<L>; 3],
    whole: L::Mask,
    angles: bool,
    cross_in: L::Mask,
    sigma: L,
    neg: L::Mask,
) -> Primitives<L> {
    let terms = Terms::from_bits(TM);
    let zero = L::splat(0.0);
    let mut m0 = sum3(c, |e| e.m0);
    if angles {
        // M0: Ψ's constant `−F(1)` times the chords' angles, plus the winding number σ times
        // the part's disc, in the edges' orientation. For a triangle inside the support the
        // angles are the whole turn `2πn` and `2π F(1) = 1`: the two cancel exactly, and are
        // left out (so that small triangles around the particle keep their relative
        // accuracy).
        let theta = angle_sum([(c[0].y, c[0].x), (c[1].y, c[1].x), (c[2].y, c[2].x)]);
        let f1 = P::F1;
        // (2π F(1) = 1 for the whole kernel, exactly as declared.)
        let disc = if P::WHOLE {
            sigma
        } else {
            sigma * L::splat(std::f64::consts::TAU * f1)
        };
        let open = m0 - L::splat(f1) * theta;
        let open = L::select(cross_in, open + disc, open);
        m0 = L::select(whole, m0, open);
    }
    let flip = |v: L| L::select(neg, -v, v);
    let mut out = Primitives {
        m0: flip(m0),
        ..Primitives::splat(zero)
    };
    // Into the plane's frame: e = w/|w|, ν = (e_y, −e_x).
    if terms.m1 {
        out.m1 = [
            flip(sum3(c, |e| e.ey * e.m1)),
            flip(-sum3(c, |e| e.ex * e.m1)),
        ];
    }
    if terms.g0 {
        out.g0 = [
            flip(-sum3(c, |e| e.ey * e.w)),
            flip(sum3(c, |e| e.ex * e.w)),
        ];
    }
    if terms.g1 {
        // −Σ (d A ν⊗ν + ΔF e⊗ν) + M0 I, with e⊗ν symmetrised (the sum is symmetric), by the
        // double angle of ν = (e_y, −e_x): ν⊗ν = (I − C)/2 and (e⊗ν + ν⊗e)/2 = S/2 with
        // C = [c₂, s₂; s₂, −c₂], c₂ = e_x² − e_y², s₂ = 2 e_x e_y.
        let half = L::splat(0.5);
        let double = |e: &ChordTerms<L>| (e.ex * e.ex - e.ey * e.ey, (e.ex + e.ex) * e.ey);
        let p = sum3(c, |e| half * (e.d * e.w));
        let q = sum3(c, |e| {
            let (c2, s2) = double(e);
            half * (e.f * s2 - (e.d * e.w) * c2)
        });
        let r = sum3(c, |e| {
            let (c2, s2) = double(e);
            half * ((e.d * e.w) * s2 + e.f * c2)
        });
        out.g1 = [flip(m0 - (p + q)), flip(r), flip(m0 - (p - q))];
    }
    out
}

/// The fast path for a piecewise kernel as the sum of its one-zone parts ([`Part`],
/// [`applies_in_parts`]): the edges' lanes once ([`edge_lanes`]), part `j`'s chords by
/// [`chords`] in the coordinates scaled by `1/b_j` (the lanes scaled, not recomputed), added
/// by [`add_part`]. The outer part decides the triangles that miss the support or hold all
/// of it.
#[inline(always)]
pub(super) fn fast_in_parts<K: Kernel, const TM: u8>(c: &Corners, area2: Real) -> Fast {
    let n = K::BREAKPOINTS.len();
    let mut sum = Primitives::zero();
    // The edges once (the cross products exact from the inner radius's `2b`); the outer part
    // first (j = n − 1, b = 1: no scaling).
    let Some(g) = edge_lanes(c, area2, 2.0 * K::BREAKPOINTS[0]) else {
        return Fast::of(Status::Fallback, *c);
    };
    let outer = if n == 3 {
        part::<Part<K, 2>, TM>(&g, c, area2, 1.0, &mut sum)
    } else {
        part::<Part<K, 1>, TM>(&g, c, area2, 1.0, &mut sum)
    };
    if outer != Status::Edges {
        return Fast::of(outer, *c);
    }
    if part::<Part<K, 0>, TM>(&g, c, area2, K::BREAKPOINTS[0], &mut sum) == Status::Fallback {
        return Fast::of(Status::Fallback, *c);
    }
    if n == 3
        && part::<Part<K, 1>, TM>(&g, c, area2, K::BREAKPOINTS[1], &mut sum) == Status::Fallback
    {
        return Fast::of(Status::Fallback, *c);
    }
    Fast::edges(sum, *c)
}

/// Adds part `P` at radius `b` to `sum` ([`add_part`]); its [`Status`] tells how the
/// triangle meets the part's disc.
#[inline(always)]
fn part<P: Piece, const TM: u8>(
    g: &EdgeLanes,
    corners: &Corners,
    area2: Real,
    b: Real,
    sum: &mut Primitives<Real>,
) -> Status {
    let ib = 1.0 / b;
    let out = chords::<P, TM>(g, corners, area2 * ib * ib, ib);
    let (live, inside) = (out.status == Status::Edges, out.status == Status::Disc);
    add_part(sum, &out.p, b, P::F1, live, inside);
    out.status
}

/// Adds a part's primitives `p` at radius `b` to `sum`, for one pair or four: scaled back
/// where the part has chords (`live`: `M0`, `G1` unchanged, `M1` by `b`, `G0` by `1/b`), its
/// whole disc where the particle is inside the triangle and the part has no chord (`inside`:
/// `M0 = 2π F_Q(1)`, `G1 = M0 I` since `Q(1) = 0`), nothing elsewhere.
#[inline(always)]
pub(super) fn add_part<L: Lane>(
    sum: &mut Primitives<L>,
    p: &Primitives<L>,
    b: Real,
    f1: Real,
    live: L::Mask,
    inside: L::Mask,
) {
    let (zero, sb, sib) = (L::splat(0.0), L::splat(b), L::splat(1.0 / b));
    let m0 = L::splat(std::f64::consts::TAU * f1);
    let add = |acc: &mut L, v: L, disc: L| {
        let with = L::select(live, *acc + v, *acc + disc);
        *acc = L::select(live | inside, with, *acc);
    };
    add(&mut sum.m0, p.m0, m0);
    for c in 0..2 {
        add(&mut sum.m1[c], sb * p.m1[c], zero);
        add(&mut sum.g0[c], sib * p.g0[c], zero);
    }
    add(&mut sum.g1[0], p.g1[0], m0);
    add(&mut sum.g1[1], p.g1[1], zero);
    add(&mut sum.g1[2], p.g1[2], m0);
}

#[cfg(test)]
mod tests {
    use crate::kernels::{Cubic, Poly6, Quintic, Wendland2, Wendland4, Wendland6};

    /// The kernels of one piece take this path; the B-splines (several zones) do not.
    #[test]
    fn serves_the_kernels_of_one_piece() {
        assert!(super::applies::<Wendland2>());
        assert!(super::applies::<Wendland4>());
        assert!(super::applies::<Wendland6>());
        assert!(super::applies::<Poly6>());
        assert!(!super::applies::<Cubic>());
        assert!(!super::applies::<Quintic>());
        // The splines (two and three zones) as sums of one-zone parts.
        assert!(super::applies_in_parts::<Cubic>());
        assert!(super::applies_in_parts::<Quintic>());
        assert!(!super::applies_in_parts::<Wendland4>());
    }

    /// The double-double parts ([`super::PartDD`]) against two identities of the exact
    /// kernel: the parts' discs sum to the whole kernel's mass, `Σⱼ 2π F_{Qⱼ}(1) = 1`, and
    /// each part vanishes at its own radius, `Qⱼ(1) = Σ k cₖ = 0` (continuity), both to
    /// double-double rounding, 1e-28 (the `f64` parts, [`super::Part`], are off by 2e-16 and
    /// 3e-15).
    #[test]
    fn double_double_parts_keep_the_kernels_identities() {
        use super::{PartDD, Piece};
        use crate::dd::DD;
        fn part<P: Piece>() -> (DD, DD) {
            let c = |k: usize| DD::new(P::C[k], P::C_LO[k]);
            let w1 = (0..P::C.len()).fold(DD::ZERO, |a, k| a + c(k).mul_f64(k as f64));
            (DD::new(P::F1, P::F1_LO), w1)
        }
        let tau = DD::new(std::f64::consts::TAU, 2.4492935982947064e-16);
        let cubic = [part::<PartDD<Cubic, 0>>(), part::<PartDD<Cubic, 1>>()];
        let quintic = [
            part::<PartDD<Quintic, 0>>(),
            part::<PartDD<Quintic, 1>>(),
            part::<PartDD<Quintic, 2>>(),
        ];
        for parts in [&cubic[..], &quintic[..]] {
            let mass = parts.iter().fold(DD::ZERO, |a, p| a + tau * p.0);
            assert!((mass - DD::ONE).abs().hi < 1e-28, "{mass:?}");
            for p in parts {
                assert!(p.1.abs().hi < 1e-28, "Q(1) = {:?}", p.1);
            }
        }
    }
}
