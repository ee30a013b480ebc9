//! The batch entry points (`value_many`, `value_and_gradient_many`, `integrate_many`) against
//! the per-pair ones: the same result for every pair — the same number (as `f64`, so up to the
//! sign of a zero) or the same error — whatever the pairs beside it in its group of four.
//!
//! With `Precision::Fast` and a kernel of one piece (or the B-splines, as one-zone parts), and
//! with `Precision::Exact` and a kernel of one piece, four pairs share the SIMD lanes; the
//! lanes repeat the per-pair path's arithmetic operation for operation, so nothing looser
//! than equality is asked. The pairs mix every way a triangle can fall across the support
//! (outside, inside, straddling, containing it), the hard cases of the fast path's checks
//! (particles on edges' lines and at vertices, vertices on the support circle, small
//! elements, slivers, far coordinates that take exact cross products, zero areas) and invalid
//! input (non-finite coordinates, bad support radii), shuffled so that each group of four
//! holds different situations; and group tails of every length.

use integrals::kernels::BuiltIn;
use integrals::{with_builtin, IntegralError, Pair, Precision, Triangle};
use nalgebra::Point2;
use tests::strategies::SplitMix64;

fn pair(tri: [[f64; 2]; 3], x: [f64; 2], h: f64) -> Pair {
    Pair::new(Triangle::from(tri), Point2::new(x[0], x[1]), h)
}

/// Random triangles of every size around a particle near the origin, then the hard cases.
fn pairs(n: usize, seed: u64) -> Vec<Pair> {
    let mut r = SplitMix64(seed);
    let mut out = Vec::new();
    for i in 0..n {
        let scale = [0.01, 0.3, 1.0, 3.0, 40.0][i % 5];
        let mut p = || {
            [
                (r.unit() - 0.5) * 2.0 * scale,
                (r.unit() - 0.5) * 2.0 * scale,
            ]
        };
        let tri = [p(), p(), p()];
        let x = [(r.unit() - 0.5) * 0.5, (r.unit() - 0.5) * 0.5];
        let h = [1.0, 0.37, 2.5][i % 3];
        out.push(pair(tri, x, h));
    }
    let nan = f64::NAN;
    let s = 0.5f64.sqrt();
    let hard = [
        // The particle on an edge's line, at a vertex, inside and outside the edge.
        pair([[-0.5, 0.0], [0.5, 0.0], [0.0, 0.7]], [0.0, 0.0], 1.0),
        pair([[0.2, 0.0], [0.9, 0.0], [0.3, 0.5]], [0.0, 0.0], 1.0),
        pair([[0.0, 0.0], [0.6, 0.1], [0.2, 0.5]], [0.0, 0.0], 1.0),
        // Vertices on the support circle; a tangent edge.
        pair([[1.0, 0.0], [0.0, 1.0], [-s, -s]], [0.0, 0.0], 1.0),
        pair([[-2.0, 1.0], [2.0, 1.0], [0.0, 3.0]], [0.0, 0.0], 1.0),
        // Containing the support; beyond it; a small element; a sliver.
        pair([[-5.0, -5.0], [5.0, -5.0], [0.0, 5.0]], [0.0, 0.0], 1.0),
        pair([[3.0, 3.0], [4.0, 3.0], [3.0, 4.0]], [0.0, 0.0], 1.0),
        pair([[0.5, 0.5], [0.5001, 0.5], [0.5, 0.5001]], [0.0, 0.0], 1.0),
        pair(
            [[-0.9, 0.1], [0.9, 0.1], [0.0, 0.1 + 1e-9]],
            [0.0, 0.0],
            1.0,
        ),
        // Far coordinates (exact cross products), huge and tiny scales.
        pair([[-1e6, 0.3], [1e6, 0.3], [0.0, -1e6]], [0.0, 0.0], 1.0),
        pair(
            [[1e300, 1e300], [-1e300, 1e300], [0.0, -1e300]],
            [0.0, 0.0],
            1e299,
        ),
        pair(
            [[1e-300, 0.0], [0.0, 1e-300], [-1e-300, -1e-300]],
            [0.0, 0.0],
            1e-300,
        ),
        pair([[0.1, 0.0], [0.0, 0.1], [-0.1, -0.1]], [0.0, 0.0], 1e-200),
        // Zero areas: collinear, a repeated vertex, a point.
        pair([[-0.5, 0.0], [0.0, 0.0], [0.5, 0.0]], [0.1, 0.1], 1.0),
        pair([[0.2, 0.3], [0.2, 0.3], [0.5, -0.1]], [0.0, 0.0], 1.0),
        pair([[0.2, 0.3], [0.2, 0.3], [0.2, 0.3]], [0.0, 0.0], 1.0),
        // Invalid input.
        pair([[nan, 0.0], [1.0, 0.0], [0.0, 1.0]], [0.0, 0.0], 1.0),
        pair(
            [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            [f64::INFINITY, 0.0],
            1.0,
        ),
        pair([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [0.1, 0.1], 0.0),
        pair([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [0.1, 0.1], -1.0),
        pair(
            [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            [0.1, 0.1],
            f64::INFINITY,
        ),
        pair([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [0.1, 0.1], nan),
        pair(
            [[f64::MAX, 0.0], [-f64::MAX, 0.0], [0.0, 1.0]],
            [0.0, 0.5],
            1.0,
        ),
    ];
    // Each hard case in several positions among random pairs (lanes 0–3 of a group).
    for (k, c) in hard.iter().enumerate() {
        for lane in 0..4 {
            out.insert((k * 37 + lane * 5) % out.len().max(1), *c);
        }
    }
    out
}

fn same(a: f64, b: f64) -> bool {
    a == b
}

fn same_err<T>(a: &Result<T, IntegralError>, b: &Result<T, IntegralError>) -> Option<bool> {
    match (a, b) {
        // (By their text: an error may carry the offending NaN.)
        (Err(x), Err(y)) => Some(format!("{x:?}") == format!("{y:?}")),
        (Ok(_), Ok(_)) => None,
        _ => Some(false),
    }
}

/// Checks the three batch entry points against the per-pair ones for kernel `k`.
fn check(k: BuiltIn, pairs: &[Pair], precision: Precision) {
    with_builtin!(k, K => {
        let (mut v, mut g, mut f) = (Vec::new(), Vec::new(), Vec::new());
        integrals::value_many::<K>(pairs, precision, &mut v);
        integrals::value_and_gradient_many::<K>(pairs, precision, &mut g);
        integrals::integrate_many::<K>(pairs, precision, &mut f);
        assert_eq!((v.len(), g.len(), f.len()), (pairs.len(), pairs.len(), pairs.len()));
        for (i, p) in pairs.iter().enumerate() {
            let what = format!("{} {precision:?} pair {i}: {p:?}", k.info().name);
            let one = integrals::value_with::<K>(&p.tri, p.x, p.h, precision);
            let ok = same_err(&v[i], &one).unwrap_or_else(|| same(*v[i].as_ref().unwrap(), one.clone().unwrap()));
            assert!(ok, "value, {what}: {:?} against {:?}", v[i], one);
            let one = integrals::value_and_gradient_with::<K>(&p.tri, p.x, p.h, precision);
            let ok = same_err(&g[i], &one).unwrap_or_else(|| {
                let (a, b) = (g[i].as_ref().unwrap(), one.as_ref().unwrap());
                same(a.value, b.value) && same(a.gradient.x, b.gradient.x) && same(a.gradient.y, b.gradient.y)
            });
            assert!(ok, "value and gradient, {what}: {:?} against {:?}", g[i], one);
            let one = integrals::integrate_with::<K>(&p.tri, p.x, p.h, precision);
            let ok = same_err(&f[i], &one).unwrap_or_else(|| {
                let (a, b) = (f[i].as_ref().unwrap(), one.as_ref().unwrap());
                let (va, vb, ga, gb) = (a.value_weights(), b.value_weights(), a.gradient_weights(), b.gradient_weights());
                (0..3).all(|j| same(va[j], vb[j]) && same(ga[j].x, gb[j].x) && same(ga[j].y, gb[j].y))
                    && same(a.value(), b.value())
                    && same(a.gradient().x, b.gradient().x)
                    && same(a.gradient().y, b.gradient().y)
            });
            assert!(ok, "full set, {what}: {:?} against {:?}", f[i], one);
        }
    });
}

/// Every kernel, `Fast`: all six built-ins in lanes (the B-splines as one-zone parts).
#[test]
fn batches_equal_the_per_pair_entry_points() {
    let pairs = pairs(12_000, 17);
    for k in BuiltIn::ALL {
        check(k, &pairs, Precision::Fast);
    }
}

/// Every kernel, `Exact`: the kernels of one piece in double-double lanes
/// (`fast::checked::checked4`), the B-splines pair by pair.
#[test]
fn exact_batches_equal_the_per_pair_entry_points() {
    let pairs = pairs(6_000, 23);
    for k in BuiltIn::ALL {
        check(k, &pairs, Precision::Exact);
    }
}

/// Every tail length (0 to 9 pairs), and the in-repo fixtures with their own kernels.
#[test]
fn every_length_and_the_fixtures() {
    let pairs = pairs(9, 5);
    for n in 0..=9 {
        for k in [BuiltIn::Wendland2, BuiltIn::Poly6] {
            check(k, &pairs[..n], Precision::Fast);
        }
    }
    let cases = tests::load_fixtures();
    for k in BuiltIn::ALL {
        let pairs: Vec<Pair> = cases
            .iter()
            .filter(|c| c.kernel == k)
            .map(|c| pair(c.tri, c.x, c.h))
            .collect();
        assert!(!pairs.is_empty());
        check(k, &pairs, Precision::Fast);
    }
}
