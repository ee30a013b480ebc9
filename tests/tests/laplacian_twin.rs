//! The Laplacian twins (`integrals::Laplacian`): the twin's closed-form integrals, scaled,
//! against an independent polar quadrature of the SPH Laplacian's weight
//! `F(r) = −w'(q)/(q h⁴)` computed from the kernel's own `w'` (never the twin), and against
//! the exact integral of `F` over the whole support, `2π w(0)/h²`.

use integrals::kernels::{BuiltIn, LaplacianWeights};
use integrals::{with_builtin, Kernel, Precision, Triangle};
use nalgebra::Point2;
use proptest::prelude::*;

/// Gauss–Legendre nodes and weights on [−1, 1], 8 points (exact to degree 15).
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_48),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_48),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
];

fn gl(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
    GL8.iter().map(|(t, w)| w * f(m + r * t)).sum::<f64>() * r
}

/// `h² ∫_T λₖ F` (k = 0, 1, 2) and `h² ∫_T F` by polar quadrature about `x` (`dw` = `w'`): along each ray the
/// triangle ∩ support is one interval, on which `F r dr = −w'(q) dq / h²` times the affine
/// `λₖ` is a polynomial (8-point Gauss, exact for these kernels); in the angle, composite
/// Gauss on the pieces between the vertices' directions and the edges' crossings of the
/// support circle, where the interval's ends are smooth.
fn polar(dw: fn(f64) -> f64, tri: [[f64; 2]; 3], x: [f64; 2], h: f64) -> [f64; 4] {
    // In units of h, particle at the origin.
    let v: Vec<[f64; 2]> = tri
        .iter()
        .map(|p| [(p[0] - x[0]) / h, (p[1] - x[1]) / h])
        .collect();
    let area2 =
        (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
    let s = area2.signum();
    // λₖ(p) = (edge opposite k) × p / area2, affine.
    let lam = |k: usize, p: [f64; 2]| {
        let (a, b) = (v[(k + 1) % 3], v[(k + 2) % 3]);
        ((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / area2
    };
    // Angles where the interval's ends are not smooth.
    let mut cuts: Vec<f64> = v.iter().map(|p| p[1].atan2(p[0])).collect();
    for k in 0..3 {
        let (a, b) = (v[k], v[(k + 1) % 3]);
        let d = [b[0] - a[0], b[1] - a[1]];
        // |a + t d| = 1
        let (qa, qb, qc) = (
            d[0] * d[0] + d[1] * d[1],
            2.0 * (a[0] * d[0] + a[1] * d[1]),
            a[0] * a[0] + a[1] * a[1] - 1.0,
        );
        let disc = qb * qb - 4.0 * qa * qc;
        if disc > 0.0 {
            for t in [
                (-qb - disc.sqrt()) / (2.0 * qa),
                (-qb + disc.sqrt()) / (2.0 * qa),
            ] {
                if (0.0..=1.0).contains(&t) {
                    cuts.push((a[1] + t * d[1]).atan2(a[0] + t * d[0]));
                }
            }
        }
    }
    cuts.sort_by(f64::total_cmp);
    cuts.push(cuts[0] + std::f64::consts::TAU);
    let mut out = [0.0; 4];
    for w in cuts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let n = 1024;
        for j in 0..n {
            let (a, b) = (
                t0 + (t1 - t0) * j as f64 / n as f64,
                t0 + (t1 - t0) * (j + 1) as f64 / n as f64,
            );
            for (c, wt) in GL8 {
                let th = 0.5 * (a + b) + 0.5 * (b - a) * c;
                let wth = 0.5 * (b - a) * wt;
                let e = [th.cos(), th.sin()];
                // r ∈ [0, 1] with s · (edge k) × (r e − a) ≥ 0 for every edge.
                let (mut lo, mut hi) = (0.0f64, 1.0f64);
                for k in 0..3 {
                    let (p, q) = (v[k], v[(k + 1) % 3]);
                    let d = [q[0] - p[0], q[1] - p[1]];
                    // s (d × (r e − p)) = s (r (d × e) − d × p) ≥ 0
                    let slope = s * (d[0] * e[1] - d[1] * e[0]);
                    let off = -s * (d[0] * p[1] - d[1] * p[0]);
                    if slope > 0.0 {
                        lo = lo.max(-off / slope);
                    } else if slope < 0.0 {
                        hi = hi.min(-off / slope);
                    } else if off < 0.0 {
                        hi = -1.0;
                    }
                }
                if hi <= lo {
                    continue;
                }
                for (k, o) in out.iter_mut().enumerate() {
                    let f = |r: f64| {
                        let l = if k < 3 {
                            lam(k, [r * e[0], r * e[1]])
                        } else {
                            1.0
                        };
                        -dw(r) * l
                    };
                    *o += wth * gl(lo, hi, f);
                }
            }
        }
    }
    out
}

/// `k'(q)` in factored form, derived by hand (Dehnen & Aly 2012 for the Wendland functions):
/// accurate to rounding near `q = 1`, where the monomial form the kernels evaluate loses
/// digits.
fn k_prime(k: BuiltIn, q: f64) -> f64 {
    let m = 1.0 - q;
    match k {
        BuiltIn::Wendland2 => -20.0 * q * m.powi(3),
        BuiltIn::Wendland4 => -(56.0 / 3.0) * q * m.powi(5) * (1.0 + 5.0 * q),
        BuiltIn::Wendland6 => -22.0 * q * m.powi(7) * (1.0 + 7.0 * q + 16.0 * q * q),
        BuiltIn::Poly6 => -6.0 * q * (1.0 - q * q).powi(2),
        _ => unreachable!("no twin"),
    }
}

/// `w'(q) = C k'(q)` from the factored form.
fn w_prime(k: BuiltIn) -> fn(f64) -> f64 {
    match k {
        BuiltIn::Wendland2 => |q| {
            integrals::kernels::Wendland2::INFO.normalization_f64 * k_prime(BuiltIn::Wendland2, q)
        },
        BuiltIn::Wendland4 => |q| {
            integrals::kernels::Wendland4::INFO.normalization_f64 * k_prime(BuiltIn::Wendland4, q)
        },
        BuiltIn::Wendland6 => |q| {
            integrals::kernels::Wendland6::INFO.normalization_f64 * k_prime(BuiltIn::Wendland6, q)
        },
        BuiltIn::Poly6 => {
            |q| integrals::kernels::Poly6::INFO.normalization_f64 * k_prime(BuiltIn::Poly6, q)
        }
        _ => unreachable!("no twin"),
    }
}

#[test]
fn the_factored_derivatives_are_the_kernels() {
    for (k, _) in twins() {
        let f = w_prime(k);
        for q in [0.05, 0.3, 0.6, 0.95] {
            let dw = with_builtin!(k, K => K::dw(q));
            assert!((f(q) - dw).abs() <= 1e-10, "{k:?} at {q}: {} vs {dw}", f(q));
        }
    }
}

fn twins() -> Vec<(BuiltIn, LaplacianWeights)> {
    BuiltIn::ALL
        .into_iter()
        .filter_map(|k| k.laplacian().map(|l| (k, l)))
        .collect()
}

#[test]
fn the_wendland_functions_and_poly6_have_twins_and_the_b_splines_do_not() {
    let names: Vec<_> = twins().iter().map(|(k, _)| k.info().name).collect();
    assert_eq!(names, ["wendland2", "wendland4", "wendland6", "poly6"]);
}

/// Over a square that holds the whole support, `∫ F = 2π ∫₀¹ (−w'(q)/q) q dq / h² = 2π w(0)/h²`.
#[test]
fn the_weight_integrates_to_two_pi_w0_over_the_support() {
    for (k, lap) in twins() {
        let h = 0.7;
        let x = Point2::new(0.2, -0.1);
        let s = 1.5 * h;
        let c = [
            Point2::new(x.x - s, x.y - s),
            Point2::new(x.x + s, x.y - s),
            Point2::new(x.x + s, x.y + s),
            Point2::new(x.x - s, x.y + s),
        ];
        let tris = [
            Triangle::new(c[0], c[1], c[2]),
            Triangle::new(c[0], c[2], c[3]),
        ];
        let w0 = with_builtin!(k, K => K::w(0.0));
        let want = std::f64::consts::TAU * w0 / (h * h);
        let got: f64 = tris
            .iter()
            .map(|t| {
                lap.scale * lap.integrate(t, x, h, Precision::Exact).unwrap().value() / (h * h)
            })
            .sum();
        assert!((got - want).abs() <= 1e-14 * want, "{k:?}: {got} vs {want}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Triangles inside, across and around the support circle, the particle inside some.
    #[test]
    fn the_twins_integrals_are_the_weights_integrals(
        a in prop::array::uniform2(-1.3f64..1.3),
        b in prop::array::uniform2(-1.3f64..1.3),
        c in prop::array::uniform2(-1.3f64..1.3),
        h in 0.3f64..3.0,
    ) {
        let x = [0.05, -0.02];
        let tri = [
            [x[0] + a[0] * h, x[1] + a[1] * h],
            [x[0] + b[0] * h, x[1] + b[1] * h],
            [x[0] + c[0] * h, x[1] + c[1] * h],
        ];
        let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        prop_assume!(area2.abs() > 0.05);
        // (The polar reference resolves the angle in fixed pieces: a particle within a few
        // hundredths of h of an edge's line makes the ray's exit distance change over a tiny
        // angle, which it would miss. Such cases are the fixtures' business.)
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let d = [q[0] - p[0], q[1] - p[1]];
            let dist = (p[0] * d[1] - p[1] * d[0]).abs() / (d[0] * d[0] + d[1] * d[1]).sqrt();
            prop_assume!(dist > 0.03);
        }
        for (k, lap) in twins() {
            let dw = w_prime(k);
            let want = polar(dw, tri, x, h);
            for precision in [Precision::Exact, Precision::Fast] {
                let r = lap
                    .integrate(&Triangle::from(tri), Point2::new(x[0], x[1]), h, precision)
                    .unwrap();
                let got = [
                    r.value_weights()[0],
                    r.value_weights()[1],
                    r.value_weights()[2],
                    r.value(),
                ]
                .map(|v| lap.scale * v);
                // (The polar reference converges to about 1e-13 with 1024 pieces of 8 points
                // per angular interval; `F h²` is at most scale·w_ψ(0), 3–60 for these
                // kernels. A wrong scale, sign, piece or vertex would be off by O(1).)
                let tol = if precision == Precision::Exact { 1e-12 } else { 1e-10 };
                for i in 0..4 {
                    prop_assert!(
                        (got[i] - want[i]).abs() <= tol * (1.0 + want[i].abs()),
                        "{:?} {:?} component {}: {} vs {}", k, precision, i, got[i], want[i]
                    );
                }
            }
        }
    }
}
