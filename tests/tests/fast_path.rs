//! `Precision::Fast` (the plain-`f64` recurrence of `integrals::fast`) against the default
//! double-double path, which shares no code with it beyond input validation: a different
//! algorithm (generated closed forms in `(s, d, ρ)` rather than a recurrence on the monomial
//! coefficients of `Φ`) in a different arithmetic.
//!
//! Tolerances: `4 · fast_error_scale::<K>()` absolute for `M0` and `h·G0`, the same times
//! `max(1, (1 + r)/η)` for the barycentric weights, with `r` the largest vertex distance and
//! `η` the smallest height of the triangle in units of `h` (see `integrals::fast_error_scale`). The case
//! count scales with `FAST_CASES` (default 6 000 per kernel).

use integrals::kernels::BuiltIn;
use integrals::{with_builtin, Precision, Triangle};
use nalgebra::Point2;
use tests::strategies::{ordinary, Config, SplitMix64};

fn cases() -> usize {
    std::env::var("FAST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(6000)
}

/// Vertices uniform in `[−s, s]²`, with `s` one of `scales` at random.
fn random_triangle(r: &mut SplitMix64, scales: [f64; 3]) -> [[f64; 2]; 3] {
    let scale = scales[(r.unit() * 3.0) as usize % 3];
    let mut p = || {
        [
            (r.unit() - 0.5) * 2.0 * scale,
            (r.unit() - 0.5) * 2.0 * scale,
        ]
    };
    [p(), p(), p()]
}

/// A harsher configuration than `ordinary`: vertices anywhere within `3h` (thin, obtuse and
/// grazing triangles included), and the particle anywhere within `0.5h` of the origin.
fn wild(r: &mut SplitMix64) -> Config {
    let tri = random_triangle(r, [0.3, 1.0, 3.0]);
    let x = [(r.unit() - 0.5) * 0.5, (r.unit() - 0.5) * 0.5];
    Config { x, h: 1.0, tri }
}

/// Worst error over the cases, in units of the tolerance (must stay ≤ 1).
fn worst_ratio(k: BuiltIn, configs: &[Config]) -> (f64, Config) {
    with_builtin!(k, K => {
        let scale = 4.0 * integrals::fast_error_scale::<K>();
        let mut worst = (0.0, configs[0]);
        for c in configs {
            let (tri, x, h) = (c.triangle(), c.particle(), c.h);
            let exact = integrals::integrate_with::<K>(&tri, x, h, Precision::Exact).unwrap();
            let fast = integrals::integrate_with::<K>(&tri, x, h, Precision::Fast).unwrap();
            let value = integrals::value_with::<K>(&tri, x, h, Precision::Fast).unwrap();
            let vg = integrals::value_and_gradient_with::<K>(&tri, x, h, Precision::Fast).unwrap();
            let [a, b, cc] = tri.vertices;
            let area2 = (b - a).perp(&(cc - a)).abs();
            let l = (b - a).norm().max((cc - b).norm()).max((a - cc).norm());
            let r = [a, b, cc].iter().map(|v| (v - x).norm()).fold(0.0, f64::max);
            let amp = ((h + r) / (area2 / l)).max(1.0);
            let mut r: f64 = 0.0;
            for m0 in [fast.value(), value, vg.value] {
                r = r.max((m0 - exact.value()).abs() / scale);
            }
            for g0 in [fast.gradient(), vg.gradient] {
                r = r.max((g0 - exact.gradient()).norm() * h / scale);
            }
            for i in 0..3 {
                r = r.max((fast.value_weights()[i] - exact.value_weights()[i]).abs() / (scale * amp));
                let dg = fast.gradient_weights()[i] - exact.gradient_weights()[i];
                r = r.max(dg.norm() * h / (scale * amp));
            }
            // Exact zeros stay exact zeros.
            if exact.value() == 0.0 {
                assert_eq!(fast.value(), 0.0, "{c:?}");
            }
            if r > worst.0 {
                worst = (r, *c);
            }
        }
        worst
    })
}

/// Every built-in kernel within tolerance on [`cases`] configurations drawn by `draw`.
fn assert_agrees(seed: u64, mut draw: impl FnMut(&mut SplitMix64) -> Config) {
    let mut r = SplitMix64(seed);
    let configs: Vec<Config> = (0..cases()).map(|_| draw(&mut r)).collect();
    for k in BuiltIn::ALL {
        let (ratio, c) = worst_ratio(k, &configs);
        assert!(ratio <= 1.0, "{k:?}: {ratio:.2} × tolerance at {c:?}");
    }
}

#[test]
fn fast_agrees_with_double_double_on_ordinary_configurations() {
    assert_agrees(0xFA57_0001, |r| ordinary(r.units()));
}

#[test]
fn fast_agrees_with_double_double_on_wild_configurations() {
    assert_agrees(0xFA57_0002, wild);
}

/// The particle right next to a vertex or an edge of a long triangle (from 1e-2 down to 1e-12
/// of `h`): the kernels of one piece integrate `Ψ = Φ − Φ_outside`, whose `1/ρ²` terms inside
/// the support make the chords' ends sensitive to rounding near the particle (a vertex's
/// abscissa formed as `s₀ + |w|` was off by `ε |s₀|` there: up to 5 × 10⁴ × the tolerance).
fn near_vertex_or_edge(r: &mut SplitMix64) -> Config {
    let tri = random_triangle(r, [1.0, 2.0, 3.0]);
    let gap = 10f64.powf(-2.0 - 10.0 * r.unit());
    let angle = std::f64::consts::TAU * r.unit();
    let (k, t) = ((r.unit() * 3.0) as usize % 3, r.unit());
    // A vertex, or a point on an edge, moved by `gap` in a random direction.
    let (a, b) = (tri[k], tri[(k + 1) % 3]);
    let on = if r.unit() < 0.5 {
        a
    } else {
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    };
    let x = [on[0] + gap * angle.cos(), on[1] + gap * angle.sin()];
    Config { x, h: 1.0, tri }
}

#[test]
fn fast_agrees_with_double_double_next_to_vertices_and_edges() {
    assert_agrees(0xFA57_0003, near_vertex_or_edge);
}

/// Vertices on and next to the circles where the kernels change piece (`h/3`, `h/2`, `2h/3`;
/// the splines' fast path integrates one part per circle) and the support circle, and edges
/// tangent to them: a relative offset of 0, ±1e-15, ±1e-9 or ±1e-3 from the radius. (Not an
/// edge within rounding of tangent to the support circle: there the fast path's chord is
/// decided to rounding, and may be `1e-8` long where the exact answer is zero, which the
/// exact-zero check below does not allow; its error is far inside the tolerance.)
fn on_or_near_a_circle(r: &mut SplitMix64) -> Config {
    let radius = [1.0 / 3.0, 0.5, 2.0 / 3.0, 1.0][(r.unit() * 4.0) as usize % 4];
    let offset: f64 = [0.0, 1e-15, -1e-15, 1e-9, -1e-9, 1e-3, -1e-3][(r.unit() * 7.0) as usize % 7];
    let vertex = r.unit() < 0.5;
    let offset = if !vertex && radius == 1.0 && offset.abs() < 1e-12 {
        1e-9
    } else {
        offset
    };
    let rho = radius * (1.0 + offset);
    let angle = std::f64::consts::TAU * r.unit();
    let (c, s) = (angle.cos(), angle.sin());
    let mut tri = random_triangle(r, [0.5, 1.0, 2.0]);
    if vertex {
        // A vertex on (or by) the circle.
        tri[0] = [rho * c, rho * s];
    } else {
        // An edge tangent to (or by) the circle, its foot inside the edge.
        let (t0, t1) = (0.1 + r.unit(), 0.1 + r.unit());
        tri[0] = [rho * c + t0 * s, rho * s - t0 * c];
        tri[1] = [rho * c - t1 * s, rho * s + t1 * c];
    }
    Config {
        x: [0.0, 0.0],
        h: 1.0,
        tri,
    }
}

#[test]
fn fast_agrees_with_double_double_on_and_near_the_piece_circles() {
    assert_agrees(0xFA57_0004, on_or_near_a_circle);
}

/// The particle exactly on an edge's line (inside the segment, beyond its ends, or on a
/// vertex), where the kernels of one piece hand the triangle to the `Φ` form, and exactly on
/// a vertex.
#[test]
fn fast_agrees_with_double_double_on_edge_lines_and_vertices() {
    let tri = [[-0.5, -0.25], [0.5, -0.25], [0.125, 0.625]];
    let mut configs = Vec::new();
    for x in [
        [0.0, -0.25],
        [0.375, -0.25],
        [0.75, -0.25],
        [-0.5, -0.25],
        [0.125, 0.625],
        [-0.1875, 0.1875],
    ] {
        for h in [0.25, 0.5, 1.0, 2.0] {
            configs.push(Config { x, h, tri });
        }
    }
    for k in BuiltIn::ALL {
        let (ratio, c) = worst_ratio(k, &configs);
        assert!(ratio <= 1.0, "{k:?}: {ratio:.2} × tolerance at {c:?}");
    }
}

/// Small elements and slivers leave the fast path for the double-double direct forms: their
/// answers (far below the fast path's absolute error) stay right to their own size.
#[test]
fn small_elements_and_slivers_stay_relatively_accurate() {
    let tiny = Triangle::from([[0.3, 0.2], [0.3 + 1e-7, 0.2], [0.3, 0.2 + 1e-7]]);
    let sliver = Triangle::from([[-0.8, 0.1], [0.9, 0.1], [0.05, 0.1 + 1e-9]]);
    for tri in [tiny, sliver] {
        for k in BuiltIn::ALL {
            with_builtin!(k, K => {
                let x = Point2::new(0.0, 0.0);
                let e = integrals::integrate_with::<K>(&tri, x, 1.0, Precision::Exact).unwrap();
                let f = integrals::integrate_with::<K>(&tri, x, 1.0, Precision::Fast).unwrap();
                assert!(e.value() > 0.0);
                assert!((f.value() - e.value()).abs() <= 1e-14 * e.value(), "{k:?}");
                for i in 0..3 {
                    let (a, b) = (f.value_weights()[i], e.value_weights()[i]);
                    assert!((a - b).abs() <= 1e-14 * e.value(), "{k:?}");
                }
            });
        }
    }
}

/// Bad input is an error under `Fast` too (never a NaN).
#[test]
fn fast_reports_bad_input() {
    let tri = Triangle::from([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let x = Point2::new(0.1, 0.1);
    type K = integrals::kernels::Wendland4;
    assert!(integrals::value_with::<K>(&tri, x, f64::NAN, Precision::Fast).is_err());
    assert!(integrals::value_with::<K>(&tri, x, 0.0, Precision::Fast).is_err());
    let bad = Triangle::from([[f64::NAN, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    assert!(integrals::integrate_with::<K>(&bad, x, 1.0, Precision::Fast).is_err());
    let far = Point2::new(f64::INFINITY, 0.0);
    assert!(integrals::value_and_gradient_with::<K>(&tri, far, 1.0, Precision::Fast).is_err());
}

/// The documented bound holds on every fixture category, `huge` included (issue 16), against
/// the 25-digit references: `M0` and `h·G0` within `4 · fast_error_scale::<K>()`, the weights
/// within that times `max(1, (1 + r)/η)` (as above); exact zeros stay exact zeros.
#[test]
fn fast_keeps_its_documented_bound_on_every_fixture_category() {
    let mut worst: std::collections::BTreeMap<String, f64> = Default::default();
    for c in tests::load_fixtures() {
        let r = tests::evaluate_with(&c, Precision::Fast).expect("valid");
        let scale = with_builtin!(c.kernel, K => 4.0 * integrals::fast_error_scale::<K>());
        let p = c
            .tri
            .map(|v| Point2::new((v[0] - c.x[0]) / c.h, (v[1] - c.x[1]) / c.h));
        let area2 = (p[1] - p[0]).perp(&(p[2] - p[0])).abs();
        let l = (p[1] - p[0])
            .norm()
            .max((p[2] - p[1]).norm())
            .max((p[0] - p[2]).norm());
        let rmax = p.iter().map(|v| v.coords.norm()).fold(0.0, f64::max);
        let amp = if area2 > 0.0 {
            ((1.0 + rmax) / (area2 / l)).max(1.0)
        } else {
            1.0
        };
        let mut ratio: f64 = (r.value() - c.m0).abs() / scale;
        for k in 0..2 {
            ratio = ratio.max(c.h * (r.gradient()[k] - c.g0[k]).abs() / scale);
        }
        for i in 0..3 {
            ratio = ratio.max((r.value_weights()[i] - c.v[i]).abs() / (scale * amp));
            for k in 0..2 {
                let dg = c.h * (r.gradient_weights()[i][k] - c.g[i][k]).abs();
                ratio = ratio.max(dg / (scale * amp));
            }
        }
        if c.category == "outside" {
            assert_eq!(r.value_weights(), [0.0; 3], "{}", c.id);
        }
        let w = worst.entry(c.category.clone()).or_default();
        *w = w.max(ratio);
    }
    assert_eq!(worst.len(), 16, "{worst:?}");
    for (cat, ratio) in &worst {
        assert!(
            *ratio <= 1.0,
            "{cat}: {ratio:.2} × the documented bound ({worst:?})"
        );
    }
}
