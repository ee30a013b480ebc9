//! Identities of the exact integrals (docs/design.md §3), checked on the closed forms.
//!
//! None of these compares the closed forms with themselves at the same input: each side is
//! either exact mathematics (1, 0, `x`, `I`, `λᵢ(x)`, `∇λᵢ`, `(2C/h)∫₀¹k dq` from exact
//! rationals) or the closed forms at a *different* input related by a symmetry (vertex
//! permutation, translation, rotation, reflection) or by finite differences.
//!
//! Tolerances. The closed forms are required to be within `BAR_V = 1e-14` (on `V`, `M0`) and
//! `BAR_G = 1e-13` (on `h·G`, `h·G0`) of the exact answer (issue 3), so:
//! - a sum over `n` triangles of weights times vertex coordinates of size `≤ L` is off by at most
//!   `3 n · BAR · L` (stated per test);
//! - two evaluations related by a symmetry differ by at most `2 BAR`, plus (translations,
//!   rotations, reflections) the effect of rounding the transformed coordinates, bounded by a
//!   Lipschitz constant times the displacement (`rounding_slack`); permutations round nothing;
//! - finite differences of `V` with step `δ = 1e-5 h` carry `BAR_V/δ ~ 1e-9` of rounding and
//!   `~δ²` of truncation, so `h·G` is compared to `1e-7`.

// Index loops over the three vertices read closer to the formulas than iterator chains.
#![allow(clippy::needless_range_loop)]

use integrals::kernels::{BuiltIn, Cubic, Poly6, Quintic, Wendland2, Wendland4, Wendland6};
use integrals::{with_builtin, Kernel, Triangle, TriangleIntegrals};
use integrals_codegen::parse::{parse_polynomial, parse_rational};
use integrals_codegen::rational::{qi, to_f64};
use nalgebra::{Matrix2, Point2, Vector2};
use proptest::prelude::*;
use tests::strategies::{fan, jittered_square, kernel_index, ordinary, Config, SplitMix64};

const BAR_V: f64 = 1e-14;
const BAR_G: f64 = 1e-13;

fn eval(k: BuiltIn, c: &Config) -> TriangleIntegrals {
    with_builtin!(k, K => integrals::integrate::<K>(&c.triangle(), c.particle(), c.h))
        .unwrap_or_else(|e| panic!("{k:?} {c:?}: {e}"))
}

fn eval_tri(k: BuiltIn, tri: [[f64; 2]; 3], x: [f64; 2], h: f64) -> TriangleIntegrals {
    eval(k, &Config { x, h, tri })
}

/// Barycentric coordinates of `p` in `tri` and their (constant) gradients, by sub-areas.
fn barycentric(tri: [[f64; 2]; 3], p: [f64; 2]) -> ([f64; 3], [Vector2<f64>; 3]) {
    let v = tri.map(|a| Vector2::new(a[0], a[1]));
    let p = Vector2::new(p[0], p[1]);
    let cross = |a: Vector2<f64>, b: Vector2<f64>| a.x * b.y - a.y * b.x;
    let area2 = cross(v[1] - v[0], v[2] - v[0]);
    let mut lam = [0.0; 3];
    let mut grad = [Vector2::zeros(); 3];
    for i in 0..3 {
        let (b, c) = (v[(i + 1) % 3], v[(i + 2) % 3]);
        lam[i] = cross(b - p, c - p) / area2;
        // ∇ₚ cross(b − p, c − p) = perp(c − b) rotated: (b.y − c.y, c.x − b.x).
        grad[i] = Vector2::new(b.y - c.y, c.x - b.x) / area2;
    }
    (lam, grad)
}

/// `(2C)·∫₀¹ k dq = ∫₀¹k / (π ∫₀¹ k q dq)` from the kernel's declared pieces, in exact
/// rationals (independent of the generated code).
fn half_plane_gradient_factor<K: Kernel>() -> f64 {
    let (mut int_k, mut int_kq) = (qi(0), qi(0));
    for p in K::INFO.pieces {
        let (a, b) = (
            parse_rational(p.from).unwrap(),
            parse_rational(p.to).unwrap(),
        );
        let k = parse_polynomial(p.k).unwrap();
        int_k += k.integrate(&a, &b);
        int_kq += k.shift(1).integrate(&a, &b);
    }
    to_f64(&(int_k / int_kq)).unwrap() / std::f64::consts::PI
}

// ---------------------------------------------------------------------------------------------
// A triangle containing the whole support.

#[test]
fn triangle_containing_the_support() {
    // Vᵢ = ∫ λᵢ(x') W(x − x') dx' = λᵢ(x) (λᵢ is linear, W symmetric with unit mass), and
    // Gᵢ = ∇ₓ λᵢ(x); M0 = 1, G0 = 0.
    let mut rng = SplitMix64(1);
    for k in BuiltIn::ALL {
        for _ in 0..8 {
            let h = 0.1 + 2.0 * rng.unit();
            let x = [4.0 * rng.unit() - 2.0, 4.0 * rng.unit() - 2.0];
            // An equilateral triangle of circumradius 6 h (inradius 3 h) centred 0.36 h from
            // x: its edges are at least 2.6 h away, so it contains the whole support.
            let (s, phase) = (6.0 * h, rng.unit());
            let tri: [[f64; 2]; 3] = std::array::from_fn(|j| {
                let a = phase + std::f64::consts::TAU * j as f64 / 3.0;
                [x[0] + 0.3 * h + s * a.cos(), x[1] - 0.2 * h + s * a.sin()]
            });
            let r = eval_tri(k, tri, x, h);
            let (lam, grad) = barycentric(tri, x);
            assert!(
                (r.value() - 1.0).abs() <= BAR_V,
                "{k:?}: M0 = {}",
                r.value()
            );
            assert!(
                h * r.gradient().norm() <= BAR_G,
                "{k:?}: G0 = {:?}",
                r.gradient()
            );
            for i in 0..3 {
                let v = r.value_weights()[i];
                assert!(
                    (v - lam[i]).abs() <= BAR_V,
                    "{k:?}: V{i} = {v} vs λ = {}",
                    lam[i]
                );
                let g = r.gradient_weights()[i];
                assert!(
                    h * (g - grad[i]).norm() <= BAR_G,
                    "{k:?}: G{i} = {g:?} vs ∇λ = {:?}",
                    grad[i]
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Tilings of the support.

/// Checks Σ M0 = 1, Σ G0 = 0, Σ Vᵢ vᵢ = x, Σ vᵢ ⊗ Gᵢ = I over triangles covering the support.
fn check_tiling(k: BuiltIn, tris: &[[[f64; 2]; 3]], x: [f64; 2], h: f64, what: &str) {
    let mut m0 = 0.0;
    let mut g0 = Vector2::zeros();
    let mut first = Vector2::zeros();
    let mut second = Matrix2::zeros();
    let mut size: f64 = 0.0;
    for &t in tris {
        let r = eval_tri(k, t, x, h);
        m0 += r.value();
        g0 += r.gradient();
        for i in 0..3 {
            let v = Vector2::new(t[i][0], t[i][1]);
            size = size.max(v.abs().max());
            first += v * r.value_weights()[i];
            second += v * r.gradient_weights()[i].transpose();
        }
    }
    let n = tris.len() as f64;
    // Each triangle contributes at most BAR per weight; the moments multiply by |v| ≤ size.
    let (tol_m0, tol_g0) = (n * BAR_V, n * BAR_G);
    let (tol_first, tol_second) = (3.0 * n * BAR_V * size, 3.0 * n * BAR_G * size / h);
    assert!(
        (m0 - 1.0).abs() <= tol_m0,
        "{what} {k:?}: Σ M0 − 1 = {:e}",
        m0 - 1.0
    );
    assert!(
        h * g0.norm() <= tol_g0,
        "{what} {k:?}: h Σ G0 = {:e}",
        h * g0.norm()
    );
    let dx = first - Vector2::new(x[0], x[1]);
    assert!(
        dx.abs().max() <= tol_first,
        "{what} {k:?}: Σ Vᵢvᵢ − x = {dx:?} (tol {tol_first:e})"
    );
    let di = second - Matrix2::identity();
    assert!(
        di.abs().max() <= tol_second,
        "{what} {k:?}: Σ vᵢ⊗Gᵢ − I = {di:?} (tol {tol_second:e})"
    );
}

#[test]
fn fan_around_the_particle_tiles_the_support() {
    // The particle is the common vertex of all triangles ("origin on a vertex", docs/design.md §3).
    let (x, h) = ([0.7, -0.4], 0.8);
    for k in BuiltIn::ALL {
        for n in [3, 5, 8, 16, 64] {
            let radius = 1.2 * h / (std::f64::consts::PI / n as f64).cos();
            check_tiling(k, &fan(x, radius, n, 0.1), x, h, &format!("fan({n}) at x"));
        }
    }
}

#[test]
fn fan_around_a_nearby_point_tiles_the_support() {
    // The particle strictly inside one triangle of the fan, the fan's edges crossing the
    // support and (for the splines) the breakpoint circles in general position.
    let (x, h) = ([-1.3, 2.1], 1.7);
    let centre = [x[0] + 0.31 * h, x[1] - 0.17 * h];
    for k in BuiltIn::ALL {
        for n in [3, 7, 16, 40] {
            let radius = 1.6 * h / (std::f64::consts::PI / n as f64).cos();
            check_tiling(
                k,
                &fan(centre, radius, n, 0.37),
                x,
                h,
                &format!("fan({n}) near x"),
            );
        }
    }
}

#[test]
fn random_triangulated_square_tiles_the_support() {
    let mut rng = SplitMix64(7);
    for k in BuiltIn::ALL {
        for trial in 0..3 {
            let h = 0.2 + rng.unit();
            let centre = [6.0 * rng.unit() - 3.0, 6.0 * rng.unit() - 3.0];
            // The particle within 0.4 h of the centre: the square (half side 1.5 h) covers its
            // support.
            let x = [
                centre[0] + 0.4 * h * (2.0 * rng.unit() - 1.0) / 2f64.sqrt(),
                centre[1] + 0.4 * h * (2.0 * rng.unit() - 1.0) / 2f64.sqrt(),
            ];
            let n = 4 + 2 * trial;
            let tris = jittered_square(centre, 1.5 * h, n, &mut rng);
            check_tiling(k, &tris, x, h, &format!("square {n}×{n}"));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Half-planes through the particle.

fn half_plane<K: Kernel>() {
    let factor = half_plane_gradient_factor::<K>();
    let (x, h) = ([0.25, -0.5], 0.6);
    for j in 0..12 {
        // The half-plane on the left of the line through x with direction (cos a, sin a),
        // truncated to a big triangle; inward unit normal n = (−sin a, cos a).
        let a = 0.3 + std::f64::consts::TAU * j as f64 / 12.0;
        let (d, n) = ([a.cos(), a.sin()], [-a.sin(), a.cos()]);
        let far = 20.0 * h;
        let tri = [
            [x[0] - far * d[0], x[1] - far * d[1]],
            [x[0] + far * d[0], x[1] + far * d[1]],
            [x[0] + far * n[0], x[1] + far * n[1]],
        ];
        let r =
            integrals::integrate::<K>(&Triangle::from(tri), Point2::new(x[0], x[1]), h).unwrap();
        // Rounding the rotated vertices moves the edge off x by ~1e-15 h: a change of
        // ~2 w(0)·1e-15 in M0, well inside the bar.
        assert!(
            (r.value() - 0.5).abs() <= BAR_V,
            "{}: M0 = {}",
            K::INFO.name,
            r.value()
        );
        let g = r.gradient() * h;
        let want = Vector2::new(n[0], n[1]) * factor;
        assert!(
            (g - want).norm() <= BAR_G,
            "{}: h·G0 = {g:?}, want {want:?}",
            K::INFO.name
        );
    }
    // Axis-aligned, the particle exactly on the edge (no rounding at all).
    let tri = [[-8.0, 1.0], [8.0, 1.0], [0.0, 9.0]];
    let r = integrals::integrate::<K>(&Triangle::from(tri), Point2::new(0.5, 1.0), 1.0).unwrap();
    assert!((r.value() - 0.5).abs() <= BAR_V);
    assert!((r.gradient() - Vector2::new(0.0, factor)).norm() <= BAR_G);
}

#[test]
fn half_plane_through_the_particle() {
    half_plane::<Wendland2>();
    half_plane::<Wendland4>();
    half_plane::<Wendland6>();
    half_plane::<Cubic>();
    half_plane::<Quintic>();
    half_plane::<Poly6>();
}

#[test]
fn half_plane_factor_from_the_table() {
    // Cross-check of the test's own exact arithmetic: wendland2 has C = 7/π and ∫₀¹k = 1/3.
    let f = half_plane_gradient_factor::<Wendland2>();
    assert!((f - 2.0 * 7.0 / std::f64::consts::PI / 3.0).abs() < 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Symmetries, on property-generated ordinary configurations.

/// Both sides within the bar of the truth, plus `slack` for the rounding of transformed
/// coordinates (see [`rounding_slack`]).
fn close_v(a: f64, b: f64, slack: f64) -> bool {
    (a - b).abs() <= 2.0 * BAR_V + slack
}

fn close_g(h: f64, a: Vector2<f64>, b: Vector2<f64>, slack: f64) -> bool {
    h * (a - b).abs().max() <= 2.0 * BAR_G + slack
}

/// Rounding a transformed configuration moves each point by up to `2ε·M` (`M` the largest
/// coordinate magnitude of either configuration), i.e. `δ/h` in units of the support. `V` and
/// `h·G` are Lipschitz in the points' positions measured in `h` with constants of order
/// `C·max|k'|` and `C·max|k''|` (≤ 100 for the built-ins, four points moving), so the two
/// evaluations may differ by `100·δ/h` more than the bars.
fn rounding_slack(a: &Config, b: &Config) -> f64 {
    let m = [a, b]
        .iter()
        .flat_map(|c| c.tri.iter().chain(std::iter::once(&c.x)).flatten())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    100.0 * 2.0 * f64::EPSILON * m / a.h
}

const PERMUTATIONS: [[usize; 3]; 6] = [
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 0, 1],
    [2, 1, 0],
];

fn configs() -> impl Strategy<Value = (usize, Config)> {
    (0.0..1.0f64, prop::array::uniform14(0.0..1.0f64))
        .prop_map(|(k, s)| (kernel_index(k), ordinary(s)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// All 6 vertex orders (both orientations): the weights permute with the vertices.
    #[test]
    fn vertex_order_invariance((k, c) in configs()) {
        let k = BuiltIn::ALL[k];
        let base = eval(k, &c);
        for perm in PERMUTATIONS {
            let r = eval(k, &c.permuted(perm));
            prop_assert!(close_v(r.value(), base.value(), 0.0));
            prop_assert!(close_g(c.h, r.gradient(), base.gradient(), 0.0));
            for (j, &i) in perm.iter().enumerate() {
                prop_assert!(close_v(r.value_weights()[j], base.value_weights()[i], 0.0),
                    "{k:?} perm {perm:?}: V{j} {} vs V{i} {}", r.value_weights()[j], base.value_weights()[i]);
                prop_assert!(close_g(c.h, r.gradient_weights()[j], base.gradient_weights()[i], 0.0),
                    "{k:?} perm {perm:?}: G{j} vs G{i}");
            }
        }
    }

    /// Moving particle and triangle together changes nothing.
    #[test]
    fn translation_covariance((k, c) in configs(), t in prop::array::uniform2(-50.0..50.0f64)) {
        let k = BuiltIn::ALL[k];
        let moved = c.translated(t);
        let (a, b) = (eval(k, &c), eval(k, &moved));
        let sl = rounding_slack(&c, &moved);
        prop_assert!(close_v(a.value(), b.value(), sl), "{k:?}: M0 {} vs {}", a.value(), b.value());
        prop_assert!(close_g(c.h, a.gradient(), b.gradient(), sl));
        for i in 0..3 {
            prop_assert!(close_v(a.value_weights()[i], b.value_weights()[i], sl), "{k:?}: V{i}");
            prop_assert!(close_g(c.h, a.gradient_weights()[i], b.gradient_weights()[i], sl), "{k:?}: G{i}");
        }
    }

    /// Rotating everything keeps V and rotates G.
    #[test]
    fn rotation_covariance((k, c) in configs(), angle in 0.0..std::f64::consts::TAU) {
        let k = BuiltIn::ALL[k];
        let turned = c.rotated(angle, c.x);
        let (a, b) = (eval(k, &c), eval(k, &turned));
        let sl = rounding_slack(&c, &turned);
        let rot = nalgebra::Rotation2::new(angle);
        prop_assert!(close_v(a.value(), b.value(), sl));
        prop_assert!(close_g(c.h, rot * a.gradient(), b.gradient(), sl));
        for i in 0..3 {
            prop_assert!(close_v(a.value_weights()[i], b.value_weights()[i], sl), "{k:?}: V{i}");
            prop_assert!(close_g(c.h, rot * a.gradient_weights()[i], b.gradient_weights()[i], sl),
                "{k:?}: G{i} rotated {:?} vs {:?}", rot * a.gradient_weights()[i], b.gradient_weights()[i]);
        }
    }

    /// A mirror image flips the orientation (CW ↔ CCW): V unchanged, G mirrored.
    #[test]
    fn reflection_and_orientation((k, c) in configs()) {
        let k = BuiltIn::ALL[k];
        let mirror = c.mirrored(c.x[0]);
        let (a, b) = (eval(k, &c), eval(k, &mirror));
        let sl = rounding_slack(&c, &mirror);
        let m = |g: Vector2<f64>| Vector2::new(-g.x, g.y);
        prop_assert!(close_v(a.value(), b.value(), sl));
        prop_assert!(close_g(c.h, m(a.gradient()), b.gradient(), sl));
        for i in 0..3 {
            prop_assert!(close_v(a.value_weights()[i], b.value_weights()[i], sl), "{k:?}: V{i}");
            prop_assert!(close_g(c.h, m(a.gradient_weights()[i]), b.gradient_weights()[i], sl), "{k:?}: G{i}");
        }
    }

    /// Gᵢ = ∂Vᵢ/∂x (and G0 = ∂M0/∂x) by central differences with step δ = 1e-5 h.
    #[test]
    fn gradient_is_the_derivative_of_the_value((k, c) in configs()) {
        let k = BuiltIn::ALL[k];
        let r = eval(k, &c);
        let d = 1e-5 * c.h;
        let mut fd = [Vector2::zeros(); 3];
        let mut fd0 = Vector2::zeros();
        for axis in 0..2 {
            let mut e = [0.0; 2];
            e[axis] = d;
            let plus = eval(k, &c.with_particle_moved(e));
            let minus = eval(k, &c.with_particle_moved([-e[0], -e[1]]));
            for i in 0..3 {
                fd[i][axis] = (plus.value_weights()[i] - minus.value_weights()[i]) / (2.0 * d);
            }
            fd0[axis] = (plus.value() - minus.value()) / (2.0 * d);
        }
        const TOL_FD: f64 = 1e-7;
        for i in 0..3 {
            let g = r.gradient_weights()[i];
            prop_assert!(c.h * (g - fd[i]).abs().max() <= TOL_FD,
                "{k:?}: h·G{i} = {:?}, h·∂V{i}/∂x = {:?}", g * c.h, fd[i] * c.h);
        }
        prop_assert!(c.h * (r.gradient() - fd0).abs().max() <= TOL_FD);
    }
}

#[test]
fn clockwise_and_counter_clockwise_give_the_same_weights() {
    let (x, h) = ([0.1, 0.2], 0.9);
    let ccw = [[0.0, -0.3], [1.1, 0.4], [-0.2, 0.8]];
    let cw = [ccw[0], ccw[2], ccw[1]];
    for k in BuiltIn::ALL {
        let (a, b) = (eval_tri(k, ccw, x, h), eval_tri(k, cw, x, h));
        // Reordering the vertices rounds nothing: no slack.
        assert!(close_v(a.value(), b.value(), 0.0));
        assert!(a.value() > 0.0);
        for (i, j) in [(0, 0), (1, 2), (2, 1)] {
            assert!(
                close_v(a.value_weights()[i], b.value_weights()[j], 0.0),
                "{k:?}"
            );
            assert!(
                close_g(h, a.gradient_weights()[i], b.gradient_weights()[j], 0.0),
                "{k:?}"
            );
        }
    }
}
