//! Triangles outside the support (at least `h` from the particle) give exact zeros from every
//! entry point, per pair and in batches, at every precision; triangles that reach into the
//! support by a little are still integrated (the reject's threshold is tight: issue 16's
//! cheap rejection of every triangle outside the support, not only those beyond its square).
//!
//! References: the geometry itself (a triangle built at a stated distance from the particle)
//! and the fixtures' `outside` category (exact zeros by construction); "reaches in" is
//! checked against the exact `M0` sign: a kernel positive inside its support gives `M0 > 0`
//! on any triangle of positive area that overlaps it.

use integrals::kernels::BuiltIn;
use integrals::{with_builtin, Pair, Precision, Triangle};
use nalgebra::Point2;
use tests::strategies::SplitMix64;

/// A triangle whose nearest point to the particle (at `x`) is at distance `dist · h`, on an
/// edge's interior (`Edge`) or at a vertex (`Vertex`), in a random direction.
fn at_distance(rng: &mut SplitMix64, x: [f64; 2], h: f64, dist: f64, vertex: bool) -> Triangle {
    let [a, s, t, u] = rng.units();
    let angle = std::f64::consts::TAU * a;
    let (n, e) = ([angle.cos(), angle.sin()], [-angle.sin(), angle.cos()]);
    let p = |along: f64, out: f64| {
        [
            x[0] + h * (n[0] * out + e[0] * along),
            x[1] + h * (n[1] * out + e[1] * along),
        ]
    };
    let tri = if vertex {
        // The nearest vertex on the ray; the other two beyond, within a cone that keeps
        // the vertex nearest.
        let w = 0.2 + 0.6 * s;
        [
            p(0.0, dist),
            p(-w, dist + 0.5 + t),
            p(w * 0.7, dist + 0.3 + u),
        ]
    } else {
        [
            p(-(0.2 + 1.5 * s), dist),
            p(0.2 + 1.5 * t, dist),
            p(u - 0.5, dist + 0.1 + 2.0 * u),
        ]
    };
    Triangle::from(tri)
}

/// All three entry points, per pair and batched, at both precisions, for pairs of one kernel.
fn all_zero(k: BuiltIn, pairs: &[Pair]) -> bool {
    with_builtin!(k, K => {
        let mut ok = true;
        for precision in [Precision::Exact, Precision::Fast] {
            let (mut v, mut vg, mut full) = (Vec::new(), Vec::new(), Vec::new());
            integrals::value_many::<K>(pairs, precision, &mut v);
            integrals::value_and_gradient_many::<K>(pairs, precision, &mut vg);
            integrals::integrate_many::<K>(pairs, precision, &mut full);
            for (i, p) in pairs.iter().enumerate() {
                let one = integrals::integrate_with::<K>(&p.tri, p.x, p.h, precision).unwrap();
                let r = full[i].as_ref().unwrap();
                let g = vg[i].as_ref().unwrap();
                ok &= *v[i].as_ref().unwrap() == 0.0
                    && g.value == 0.0
                    && g.gradient == nalgebra::Vector2::zeros()
                    && r.value() == 0.0
                    && r.value_weights() == [0.0; 3]
                    && r.gradient_weights().iter().all(|g| g.x == 0.0 && g.y == 0.0)
                    && one.value() == 0.0
                    && one.value_weights() == [0.0; 3]
                    && one.gradient_weights().iter().all(|g| g.x == 0.0 && g.y == 0.0);
            }
        }
        ok
    })
}

#[test]
fn triangles_just_outside_the_support_give_exact_zeros_everywhere() {
    let mut rng = SplitMix64(16);
    for k in BuiltIn::ALL {
        for dist in [1.0 + 1e-12, 1.0 + 1e-9, 1.0 + 1e-6, 1.001, 1.3] {
            let pairs: Vec<Pair> = (0..64)
                .map(|i| {
                    let [a, b, c] = rng.units();
                    let h = 10f64.powf(-3.0 + 5.0 * c);
                    // Coordinates within 20 h where the distance is within 1e-8 h of h, so
                    // that the vertices' rounding (ε |x| at most) keeps them outside.
                    let reach = if dist - 1.0 < 1e-8 { 20.0 * h } else { 100.0 };
                    let x = [reach * (2.0 * a - 1.0), reach * b];
                    let tri = at_distance(&mut rng, x, h, dist, i % 2 == 0);
                    Pair::new(tri, Point2::new(x[0], x[1]), h)
                })
                .collect();
            assert!(all_zero(k, &pairs), "{k:?} at distance {dist} h");
        }
    }
}

#[test]
fn triangles_reaching_into_the_support_are_integrated() {
    let mut rng = SplitMix64(61);
    for k in BuiltIn::ALL {
        with_builtin!(k, K => {
            for dist in [1.0 - 1e-3, 1.0 - 1e-2, 0.9] {
                let mut pairs = Vec::new();
                for i in 0..64 {
                    let [a, b, c] = rng.units();
                    let x = [20.0 * a - 10.0, 3.0 * b];
                    let h = 10f64.powf(-1.0 + 2.0 * c);
                    let tri = at_distance(&mut rng, x, h, dist, i % 2 == 0);
                    pairs.push(Pair::new(tri, Point2::new(x[0], x[1]), h));
                }
                let mut v = Vec::new();
                integrals::value_many::<K>(&pairs, Precision::Exact, &mut v);
                for (p, m0) in pairs.iter().zip(&v) {
                    let m0 = *m0.as_ref().unwrap();
                    assert!(m0 > 0.0, "{k:?} at {dist} h: {:?} {:?} {}: M0 = {m0}", p.tri, p.x, p.h);
                }
            }
        });
    }
}

#[test]
fn the_outside_fixtures_are_exact_zeros_in_batches() {
    for k in BuiltIn::ALL {
        let pairs: Vec<Pair> = tests::load_fixtures()
            .into_iter()
            .filter(|c| c.category == "outside" && c.kernel == k)
            .map(|c| Pair::new(Triangle::from(c.tri), Point2::new(c.x[0], c.x[1]), c.h))
            .collect();
        assert!(!pairs.is_empty(), "{k:?}");
        assert!(all_zero(k, &pairs), "{k:?}");
    }
}
