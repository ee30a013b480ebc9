//! The default precision's path for kernels of one piece (the Wendland functions, `poly6`):
//! [`super::one_zone`]'s chords with every quantity in double-double, so that the result is
//! right to the last digit at a fraction of the general path's cost.
//!
//! The checks are the fast path's own ([`super::prepare`], [`super::one_zone::meets`]: the
//! same outcomes for triangles beyond the support, containing it, small elements, slivers
//! and particles on an edge's line, which go to the general path). For a triangle with
//! chords, everything the `f64` fast path rounds is kept to about 106 bits:
//! - the frame `u = (v − x)/h`, `w = (vⱼ − vᵢ)/h` from the input coordinates (no
//!   `vertex_crosses` needed for huge triangles: the cross products are double-double
//!   anyway);
//! - each chord's line distance `d`, its ends `a`, `b` (clipped at `±√(1 − d²)`), its
//!   direction and its angle's `(y, x)`;
//! - the chord sums, by [`super::compensated::chord_sums`];
//! - the assembly of [`super::one_zone::assemble`], the angle sum by the complex product of
//!   the chords' `(x + iy)` and one double-double `atan2` ([`atan2_dd`]), and the barycentric
//!   weights (by the caller, `crate::integrate`).
//!
//! What is left at `f64` precision is below `1e-18` absolute (the tails of the `ln` and
//! `atan` series). The result also carries the magnitudes of the terms it was summed from
//! ([`Checked::scale`]): the caller's check that the double-double cancellation left the
//! digits it promises (it fails only for results below ~1e-16, the deepest grazing caps,
//! which the general path's direct forms take).

use super::compensated::{chord_sums, Two};
use super::one_zone::{edge_lanes, meets, Meets, Whole};
use super::simd::half_turns;
use super::{prepare, Status, F4};
use crate::dd::DD;
use crate::edge::{Primitives, Terms, V2};
use crate::geometry::Triangle;
use crate::kernel::Kernel;
use crate::math::{Point, Real};

/// The outcome of [`checked`]: its [`Status`]; for [`Status::Edges`] the primitives
/// (orientation applied), the frame (for the barycentric weights), and the magnitudes of the
/// terms of the values and of the gradients (`h·G`).
pub(crate) struct Checked {
    pub status: Status,
    pub p: Primitives<DD>,
    pub u: [V2<DD>; 3],
    pub w: [V2<DD>; 3],
    pub scale: [Real; 2],
}

/// `1/(2π)` and `2π` in double-double.
const INV_TAU: DD = DD::new(0.15915494309189535, -9.839338337591243e-18);
const TAU: DD = DD::new(std::f64::consts::TAU, 2.4492935982947064e-16);

/// `atan(k/32)`, `k = 0 … 32`, in double-double (computed with mpmath at 200 bits).
const ATAN_32NDS: [DD; 33] = [
    DD::new(0.0, 0.0),
    DD::new(0.031239833430268277, -1.188442711587748e-18),
    DD::new(0.06241880999595735, -1.5490756308295046e-18),
    DD::new(0.09347678115858947, -6.2844725995420954e-18),
    DD::new(0.12435499454676144, -3.1253241424539383e-18),
    DD::new(0.15499674192394097, 9.585415594114324e-18),
    DD::new(0.18534794999569476, 4.180692268843079e-18),
    DD::new(0.21535769969773805, 4.738160130078733e-19),
    DD::new(0.24497866312686414, 1.0698755618734451e-17),
    DD::new(0.2741674511196588, 8.261353575163773e-18),
    DD::new(0.3028848683749714, -1.1010827903001369e-17),
    DD::new(0.3310960767041321, -7.952610375793799e-18),
    DD::new(0.35877067027057225, -2.4623815582638635e-17),
    DD::new(0.38588266939807375, 2.378822732491941e-17),
    DD::new(0.4124104415973873, -1.587652227770689e-17),
    DD::new(0.43833655985795783, -2.494277030626541e-17),
    DD::new(0.4636476090008061, 2.2698777452961687e-17),
    DD::new(0.48833395105640554, -1.1373236189329585e-17),
    DD::new(0.5123894603107377, -2.5462781472855804e-17),
    DD::new(0.5358112379604637, -4.0637956834825575e-18),
    DD::new(0.5585993153435624, -5.4556305485916264e-18),
    DD::new(0.5807563535676704, -1.441464378193067e-17),
    DD::new(0.6022873461349642, 2.950430737228402e-17),
    DD::new(0.6231993299340659, 2.672403885140095e-17),
    DD::new(0.6435011087932844, 1.5834785051444286e-17),
    DD::new(0.6632029927060933, -3.076054864429649e-17),
    DD::new(0.6823165548747481, 6.943223671560008e-18),
    DD::new(0.7008544078844502, -1.987626234335816e-17),
    DD::new(0.7188299996216245, -2.1478388444456983e-17),
    DD::new(0.7362574289814281, 3.473937648299457e-17),
    DD::new(0.7531512809621944, -2.4256934659182068e-17),
    DD::new(0.7695264804056583, -3.704991905602721e-17),
    DD::new(std::f64::consts::FRAC_PI_4, 3.061616997868383e-17),
];

/// `(−1)ⁿ/(2n + 1)`, `n = 1 … 9`, in double-double (mpmath, 200 bits): the Taylor
/// coefficients of `atan`.
const ATAN_TAYLOR: [DD; 9] = [
    DD::new(-0.3333333333333333, -1.850371707708594e-17),
    DD::new(0.2, -1.1102230246251566e-17),
    DD::new(-0.14285714285714285, -7.93016446160826e-18),
    DD::new(0.1111111111111111, 6.1679056923619804e-18),
    DD::new(-0.09090909090909091, 2.523234146875356e-18),
    DD::new(0.07692307692307693, -4.270088556250602e-18),
    DD::new(-0.06666666666666667, -9.251858538542971e-19),
    DD::new(0.058823529411764705, 8.163404592832033e-19),
    DD::new(-0.05263157894736842, -2.921639538487254e-18),
];

/// `atan2(y, x)` in `(−π, π]` to about 106 bits, for `(x, y) ≠ 0`: folded into the first
/// octant (`z = min/max ≤ 1`), reduced by the nearest 32nd `c` (`atan z = atan c + atan r`,
/// `r = (z − c)/(1 + zc)`, `|r| ≤ 1/64`), and the Taylor series of `atan r` to `r¹⁹` in
/// double-double (the next term is below `1e-39`).
pub(crate) fn atan2_dd(y: DD, x: DD) -> DD {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ax.lt(ay);
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    let z = num / den;
    let k = (z.hi * 32.0).round().clamp(0.0, 32.0);
    let c = k / 32.0;
    let r = (z - DD::from_f64(c)) / (DD::ONE + z.mul_f64(c));
    let r2 = r * r;
    let series = ATAN_TAYLOR
        .iter()
        .rev()
        .fold(DD::ZERO, |acc, &t| acc * r2 + t);
    let mut a = ATAN_32NDS[k as usize] + (r + series * r2 * r);
    if swap {
        a = DD::FRAC_PI_2 - a;
    }
    if x.hi < 0.0 {
        a = DD::PI - a;
    }
    if y.hi < 0.0 {
        -a
    } else {
        a
    }
}

/// `u = (v − x)/h` and `w = (vⱼ − vᵢ)/h` (edges `(0, 1)`, `(1, 2)`, `(2, 0)`) in
/// double-double: the differences exact, the divisions to about 106 bits.
fn frame_dd(tri: &Triangle, x: Point, h: Real) -> ([V2<DD>; 3], [V2<DD>; 3]) {
    let v = &tri.vertices;
    let u = v.map(|p| [DD::diff(p.x, x.x).div_f64(h), DD::diff(p.y, x.y).div_f64(h)]);
    let w = [0, 1, 2].map(|i| {
        let (a, b) = (v[i], v[(i + 1) % 3]);
        [DD::diff(b.x, a.x).div_f64(h), DD::diff(b.y, a.y).div_f64(h)]
    });
    (u, w)
}

fn cross(a: V2<DD>, b: V2<DD>) -> DD {
    a[0] * b[1] - a[1] * b[0]
}

fn dot(a: V2<DD>, b: V2<DD>) -> DD {
    a[0] * b[0] + a[1] * b[1]
}

/// `v` clamped to `[−t, t]`.
fn clamp(v: DD, t: DD) -> DD {
    if v.lt(-t) {
        -t
    } else if t.lt(v) {
        t
    } else {
        v
    }
}

/// One chord in double-double: its line's signed distance `d`, its ends `a`, `b`, the
/// edge's direction `e` and the chord's angle `(y, x) = (d (b − a), d² + ab)`.
#[derive(Clone, Copy)]
struct ChordDD {
    d: DD,
    a: DD,
    b: DD,
    e: V2<DD>,
    y: DD,
    x: DD,
}

/// [`ChordDD`] of the edge from `p` along `w` to `q` (the fast path's `edge_terms` and
/// `chord`: each end's abscissa from its own vertex, the cross product from the vertex nearer
/// the particle).
fn chord_dd(p: V2<DD>, w: V2<DD>, q: V2<DD>) -> ChordDD {
    let il = DD::ONE / dot(w, w).sqrt();
    let e = [w[0] * il, w[1] * il];
    let near = if dot(p, p).hi <= dot(q, q).hi { p } else { q };
    let d = cross(near, w) * il;
    let t = (DD::ONE - d * d).sqrt();
    let a = clamp(dot(p, e), t);
    let b = clamp(dot(q, e), t);
    ChordDD {
        d,
        a,
        b,
        e,
        y: d * (b - a),
        x: d * d + a * b,
    }
}

/// A lane's `(hi, lo)` as one double-double.
fn lane(v: &Two, k: usize) -> DD {
    DD::from_f64(v.0.to_array()[k]) + DD::from_f64(v.1.to_array()[k])
}

/// `Σ θₖ` of the chords' angles `atan2(yₖ, xₖ)`, as [`super::simd::angle_sum`] forms it (the
/// product of the `xₖ + i yₖ`, its half turns counted from the signs), in double-double;
/// `None` where the product underflows (the general path decides).
fn angle_sum_dd(c: &[ChordDD; 3]) -> Option<DD> {
    let (mut re, mut im) = (c[0].x, c[0].y);
    let mut turns = 0.0;
    for k in &c[1..] {
        let (nre, nim) = (re * k.x - im * k.y, re * k.y + im * k.x);
        turns = half_turns::<Real>(turns, k.y.hi, im.hi, nim.hi);
        (re, im) = (nre, nim);
    }
    if re.hi.abs() + im.hi.abs() < 1e-280 {
        return None;
    }
    Some(atan2_dd(im, re) + TAU.mul_f64(turns))
}

/// The default precision's path for a kernel of one piece, for the primitives `TM`
/// (module docs).
pub(crate) fn checked<K: Kernel, const TM: u8>(tri: &Triangle, x: Point, h: Real) -> Checked {
    let zero = [[DD::ZERO; 2]; 3];
    let none = |status| Checked {
        status,
        p: Primitives::zero(),
        u: zero,
        w: zero,
        scale: [0.0; 2],
    };
    let (corners, area2) = match prepare(tri, x, h) {
        Ok(c) => c,
        Err(status) => return none(status),
    };
    let Some(g) = edge_lanes(&corners, area2, 2.0) else {
        return none(Status::Fallback);
    };
    let (live, whole) = match meets::<Whole<K, true>, TM>(&g, &corners, area2, 1.0) {
        Meets::Settled(f) if f.status == Status::Disc => {
            // (The frame for the barycentric weights of the whole disc.)
            let (u, w) = frame_dd(tri, x, h);
            return Checked {
                u,
                w,
                p: Primitives::full_support::<K>(),
                ..none(Status::Disc)
            };
        }
        Meets::Settled(f) => return none(f.status),
        Meets::Chords { live, whole, .. } => (live.to_bitmask(), whole),
    };
    let terms = Terms::from_bits(TM);
    let (u, w) = frame_dd(tri, x, h);
    // Whether the particle is inside the triangle, from the double-double cross products
    // (the winding number must agree with the chords' angles, which come from them): a
    // particle within `f64` rounding of an edge's line may fall on either side. Exactly on
    // a line, or a doubled area whose sign the rounding may have flipped: the general path.
    let sides: [DD; 3] = std::array::from_fn(|i| {
        let (p, q) = (u[i], u[(i + 1) % 3]);
        let near = if dot(p, p).hi <= dot(q, q).hi { p } else { q };
        cross(near, w[i])
    });
    let area_dd = cross(w[0], [-w[2][0], -w[2][1]]);
    if sides.iter().any(|c| c.hi == 0.0) || area_dd.hi * area2 <= 0.0 {
        return none(Status::Fallback);
    }
    let cross_in = sides.iter().all(|c| c.hi * area2 > 0.0);
    // Empty chords (and lane 3): `d = 0`, `a = b = 1`, which give zero sums (`ρ = 1`).
    let empty = ChordDD {
        d: DD::ZERO,
        a: DD::ONE,
        b: DD::ONE,
        e: [DD::ONE, DD::ZERO],
        y: DD::ZERO,
        x: DD::ONE,
    };
    let c: [ChordDD; 3] = std::array::from_fn(|i| {
        if live >> i & 1 != 0 {
            chord_dd(u[i], w[i], u[(i + 1) % 3])
        } else {
            empty
        }
    });
    let pack = |f: fn(&ChordDD) -> DD| -> Two {
        let v = [f(&c[0]), f(&c[1]), f(&c[2]), f(&empty)];
        (F4::from(v.map(|x| x.hi)), F4::from(v.map(|x| x.lo)))
    };
    let mask = F4::from(std::array::from_fn(|i| {
        if live >> i & 1 != 0 {
            f64::from_bits(u64::MAX)
        } else {
            0.0
        }
    }));
    let [m0s, m1s, ws, fs] =
        chord_sums::<Whole<K, true>, TM>(mask, pack(|c| c.d), pack(|c| c.a), pack(|c| c.b));
    let at = |v: &Two| -> [DD; 3] { std::array::from_fn(|k| lane(v, k)) };
    let (m0k, m1k, wk, fk) = (at(&m0s), at(&m1s), at(&ws), at(&fs));
    fn sum(f: impl Fn(usize) -> DD) -> DD {
        (f(0) + f(1)) + f(2)
    }
    let mut m0 = sum(|k| m0k[k]);
    // The magnitudes of the terms (their hi parts).
    let mut sv: Real = (0..3).map(|k| m0k[k].hi.abs() + m1k[k].hi.abs()).sum();
    let sg: Real = (0..3)
        .map(|k| wk[k].hi.abs() * (1.0 + c[k].d.hi.abs()) + fk[k].hi.abs())
        .sum();
    if !whole {
        // M0: −F(1) Θ plus the winding number times the disc (`2π F(1) = 1`).
        let Some(theta) = angle_sum_dd(&c) else {
            return none(Status::Fallback);
        };
        let open = m0 - INV_TAU * theta;
        sv += (INV_TAU * theta).hi.abs() + 1.0;
        m0 = if cross_in {
            open + DD::from_f64(area2.signum())
        } else {
            open
        };
    }
    let flip = |v: DD| if area2 < 0.0 { -v } else { v };
    let mut p = Primitives {
        m0: flip(m0),
        ..Primitives::zero()
    };
    if terms.m1 {
        p.m1 = [
            flip(sum(|k| c[k].e[1] * m1k[k])),
            flip(-sum(|k| c[k].e[0] * m1k[k])),
        ];
    }
    if terms.g0 {
        p.g0 = [
            flip(-sum(|k| c[k].e[1] * wk[k])),
            flip(sum(|k| c[k].e[0] * wk[k])),
        ];
    }
    if terms.g1 {
        // As `one_zone::assemble`: −Σ (d A ν⊗ν + ΔF e⊗ν) + M0 I by the double angle of ν.
        let double = |k: usize| {
            let [ex, ey] = c[k].e;
            (ex * ex - ey * ey, (ex + ex) * ey)
        };
        let dw = |k: usize| c[k].d * wk[k];
        let half = |v: DD| v.mul_f64(0.5);
        let pp = sum(|k| half(dw(k)));
        let q = sum(|k| {
            let (c2, s2) = double(k);
            half(fk[k] * s2 - dw(k) * c2)
        });
        let r = sum(|k| {
            let (c2, s2) = double(k);
            half(dw(k) * s2 + fk[k] * c2)
        });
        p.g1 = [flip(m0 - (pp + q)), flip(r), flip(m0 - (pp - q))];
    }
    Checked {
        status: Status::Edges,
        p,
        u,
        w,
        scale: [sv, sg + sv],
    }
}

#[cfg(test)]
mod tests {
    use super::atan2_dd;
    use crate::dd::DD;

    /// `atan2_dd` against `DD::atan2` (Newton on `sin`/`cos`, independent) over every octant
    /// and the table's half steps.
    #[test]
    fn atan2_agrees_with_the_newton_form() {
        let mut s = 12345u64;
        let mut next = || super::super::simd::tests::lcg(&mut s) * 2.0 - 1.0;
        for _ in 0..2000 {
            let (y, x) = (
                DD::from_f64(next()),
                DD::from_f64(next()) + DD::from_f64(1e-20),
            );
            let (a, b) = (atan2_dd(y, x), DD::atan2(y, x));
            let e = (a - b).abs().hi;
            assert!(
                e <= 1e-31 * a.hi.abs().max(1.0),
                "atan2({y:?}, {x:?}): {a:?} vs {b:?}"
            );
        }
        for k in 0..=64 {
            let (y, x) = (DD::from_f64(k as f64), DD::from_f64(64.0));
            let e = (atan2_dd(y, x) - DD::atan2(y, x)).abs().hi;
            assert!(e <= 1e-30, "k = {k}: {e:e}");
        }
    }
}
