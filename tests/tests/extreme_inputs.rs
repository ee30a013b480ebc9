//! Property tests over extreme magnitudes (docs/design.md §3, issue "numerical stability"):
//! coordinates up to 1e300, `h` from 1e-300 to 1e300, huge and tiny triangles. Never a panic,
//! never a non-finite output for finite input, invariance under vertex order, continuity as a
//! vertex crosses the support circle.
//!
//! The case count defaults to 20 000 (debug-mode CI); the full run is
//! `EXTREME_CASES=1000000 cargo test --release -p tests --test extreme_inputs`.

use integrals::kernels::BuiltIn;
use integrals::{with_builtin, IntegralError, Triangle, TriangleIntegrals};
use nalgebra::Point2;

/// xorshift64*: a fixed-seed generator, so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
    fn pow10(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.range(lo, hi))
    }
}

fn cases() -> usize {
    std::env::var("EXTREME_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000)
}

struct Case {
    kernel: BuiltIn,
    tri: [[f64; 2]; 3],
    x: [f64; 2],
    h: f64,
}

fn case(rng: &mut Rng) -> Case {
    loop {
        let c = candidate(rng);
        if c.tri.iter().flatten().chain(&c.x).all(|v| v.is_finite()) {
            return c;
        }
    }
}

fn candidate(rng: &mut Rng) -> Case {
    let kernel = BuiltIn::ALL[(rng.next() % 6) as usize];
    let h = rng.pow10(-300.0, 300.0);
    // Particle position: anywhere up to 1e300, but representable relative to h often enough.
    let xs = if rng.unit() < 0.5 {
        rng.pow10(-300.0, 300.0)
    } else {
        h * rng.pow10(-3.0, 6.0)
    };
    let x = [rng.range(-1.0, 1.0) * xs, rng.range(-1.0, 1.0) * xs];
    // Triangle: a centre near the particle (in units of h), a size from tiny to huge.
    let centre_r = h * rng.pow10(-16.0, 1.5);
    // (One case in ten far beyond: up to 1e200 h, where reaching beyond 1e150 h is an
    // overflow error, never a wrong answer.)
    let size = if rng.unit() < 0.1 {
        h * rng.pow10(9.0, 200.0)
    } else {
        h * rng.pow10(-13.0, 9.0)
    };
    let c = [
        x[0] + rng.range(-1.0, 1.0) * centre_r,
        x[1] + rng.range(-1.0, 1.0) * centre_r,
    ];
    let mut tri = [[0.0; 2]; 3];
    for v in &mut tri {
        *v = [
            c[0] + rng.range(-1.0, 1.0) * size,
            c[1] + rng.range(-1.0, 1.0) * size,
        ];
    }
    if rng.unit() < 0.05 {
        // Slivers and repeated vertices.
        let t = rng.unit();
        tri[2] = [
            tri[0][0] + t * (tri[1][0] - tri[0][0]),
            tri[0][1] + t * (tri[1][1] - tri[0][1]),
        ];
    }
    Case { kernel, tri, x, h }
}

fn eval(c: &Case, tri: [[f64; 2]; 3]) -> Result<TriangleIntegrals, IntegralError> {
    let t = Triangle::from(tri);
    let x = Point2::new(c.x[0], c.x[1]);
    with_builtin!(c.kernel, K => integrals::integrate::<K>(&t, x, c.h))
}

/// The value-only and value-and-gradient entry points on the same input: finite, or an
/// overflow error.
fn other_entry_points_are_finite(c: &Case) -> bool {
    let t = Triangle::from(c.tri);
    let x = Point2::new(c.x[0], c.x[1]);
    let v = with_builtin!(c.kernel, K => integrals::value::<K>(&t, x, c.h));
    let vg = with_builtin!(c.kernel, K => integrals::value_and_gradient::<K>(&t, x, c.h));
    let v_ok = match v {
        Ok(m0) => m0.is_finite(),
        Err(e) => matches!(e, IntegralError::Overflow),
    };
    let vg_ok = match vg {
        Ok(r) => r.value.is_finite() && r.gradient.x.is_finite() && r.gradient.y.is_finite(),
        Err(e) => matches!(e, IntegralError::Overflow),
    };
    v_ok && vg_ok
}

fn finite(r: &TriangleIntegrals) -> bool {
    let g = r.gradient_weights();
    r.value_weights().iter().all(|v| v.is_finite())
        && g.iter().all(|g| g.x.is_finite() && g.y.is_finite())
        && r.value().is_finite()
        && r.gradient().x.is_finite()
        && r.gradient().y.is_finite()
}

#[test]
fn never_a_panic_or_a_non_finite_output_and_vertex_order_does_not_matter() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let n = cases();
    let (mut ok, mut overflow) = (0usize, 0usize);
    for i in 0..n {
        let c = case(&mut rng);
        assert!(
            other_entry_points_are_finite(&c),
            "case {i}: value or value_and_gradient not finite for {:?} x={:?} h={}",
            c.tri,
            c.x,
            c.h
        );
        match eval(&c, c.tri) {
            Ok(r) => {
                ok += 1;
                assert!(
                    finite(&r),
                    "case {i}: non-finite output for {:?} x={:?} h={}",
                    c.tri,
                    c.x,
                    c.h
                );
                // Reversed orientation and a rotation of the vertex list permute the weights
                // (slivers included).
                let [a, b, d] = c.tri;
                for (perm, map) in [([b, d, a], [1, 2, 0]), ([a, d, b], [0, 2, 1])] {
                    let s = eval(&c, perm).expect("same input, permuted");
                    let scale_v = r.value().abs().max(1e-300);
                    for (j, &m) in map.iter().enumerate() {
                        let dv = (s.value_weights()[j] - r.value_weights()[m]).abs();
                        // Each evaluation is right to its own size, or to far below the
                        // absolute bar where the answer is tiny.
                        assert!(
                            dv <= 1e-13 * scale_v + 1e-28,
                            "case {i}: V not permutation invariant ({dv:e}) for {:?} x={:?} h={}",
                            c.tri,
                            c.x,
                            c.h
                        );
                    }
                }
            }
            Err(IntegralError::Overflow) => overflow += 1,
            Err(e) => panic!("case {i}: unexpected error {e}"),
        }
    }
    // Overflow is only for (v − x)/h beyond the f64 range or beyond 1e150; most cases are
    // evaluated.
    assert!(ok > n * 8 / 10, "{ok} evaluated, {overflow} overflowed");
}

#[test]
fn continuous_as_a_vertex_crosses_the_support_circle() {
    let mut rng = Rng(7);
    for k in BuiltIn::ALL {
        for _ in 0..200 {
            let angle = rng.range(0.0, std::f64::consts::TAU);
            let dir = [angle.cos(), angle.sin()];
            let b = [rng.range(-0.8, 0.8), rng.range(-0.8, 0.8)];
            let c = [rng.range(-0.8, 0.8), rng.range(-0.8, 0.8)];
            let at = |r: f64| {
                let tri = Triangle::from([[r * dir[0], r * dir[1]], b, c]);
                with_builtin!(k, K => integrals::integrate::<K>(&tri, Point2::origin(), 1.0))
                    .expect("valid")
            };
            let (lo, mid, hi) = (at(1.0 - 1e-12), at(1.0), at(1.0 + 1e-12));
            for (p, q) in [(&lo, &mid), (&mid, &hi)] {
                // A vertex moved by 1e-12 changes the integrals by O(1e-12 · |∇W| · size).
                assert!((p.value() - q.value()).abs() < 1e-11);
                for j in 0..3 {
                    assert!((p.value_weights()[j] - q.value_weights()[j]).abs() < 1e-11);
                    assert!((p.gradient_weights()[j] - q.gradient_weights()[j]).norm() < 1e-10);
                }
            }
        }
    }
}

/// `Precision::Fast` on the same extreme inputs: every entry point finite (or an overflow
/// error, as the default path), and `M0`, `h·G0` within `8 · fast_error_scale + 4 ε r` of the
/// double-double answer, `r` the farthest vertex in units of `h` (absolute: `Fast` makes no
/// promise relative to tiny answers, and it rounds the vertices to `f64` in the particle's
/// frame, which moves a triangle reaching `r h` away by about `ε r h`).
#[test]
fn fast_is_finite_and_within_its_error_scale_on_extreme_inputs() {
    use integrals::Precision::{Exact, Fast};
    let mut rng = Rng(0x51ed_270b_2779_4f15);
    let n = cases();
    let mut compared = 0usize;
    for i in 0..n {
        let c = case(&mut rng);
        let t = Triangle::from(c.tri);
        let x = Point2::new(c.x[0], c.x[1]);
        let (v, vg, full, exact, tol) = with_builtin!(c.kernel, K => (
            integrals::value_with::<K>(&t, x, c.h, Fast),
            integrals::value_and_gradient_with::<K>(&t, x, c.h, Fast),
            integrals::integrate_with::<K>(&t, x, c.h, Fast),
            integrals::value_and_gradient_with::<K>(&t, x, c.h, Exact),
            8.0 * integrals::fast_error_scale::<K>(),
        ));
        let r = c
            .tri
            .iter()
            .map(|v| ((v[0] - c.x[0]) / c.h).hypot((v[1] - c.x[1]) / c.h))
            .fold(0.0, f64::max);
        let tol = tol + 4.0 * f64::EPSILON * r;
        let here = || {
            format!(
                "case {i}: {:?} x={:?} h={:e} {:?} (bits {:x?})",
                c.tri,
                c.x,
                c.h,
                c.kernel,
                c.tri
                    .iter()
                    .flatten()
                    .chain(&c.x)
                    .chain([&c.h])
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            )
        };
        let overflow = |e: &IntegralError| matches!(e, IntegralError::Overflow);
        match &v {
            Ok(m0) => assert!(m0.is_finite(), "{}", here()),
            Err(e) => assert!(overflow(e), "{}: {e}", here()),
        }
        match &full {
            Ok(r) => assert!(finite(r), "{}", here()),
            Err(e) => assert!(overflow(e), "{}: {e}", here()),
        }
        match (&vg, &exact) {
            (Ok(f), Ok(e)) => {
                compared += 1;
                let dv = (f.value - e.value).abs();
                let dg = ((f.gradient - e.gradient) * c.h).norm();
                assert!(
                    dv <= tol && dg <= tol,
                    "{}: |ΔM0| {dv:e}, |h ΔG0| {dg:e} (fast {f:?}, exact {e:?})",
                    here()
                );
                if let Ok(m0) = v {
                    assert!((m0 - e.value).abs() <= tol, "{}", here());
                }
            }
            (Err(e), _) => assert!(overflow(e), "{}: {e}", here()),
            (Ok(_), Err(_)) => {}
        }
    }
    assert!(compared > n * 8 / 10, "only {compared} compared");
}
