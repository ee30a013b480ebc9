//! `integrals::mesh::region_value_and_gradient_with`: the summed `M0` and `G0` of a set of
//! mesh triangles, evaluated as one region (shared edges cancel, the constant part is the
//! winding number), against the sum of the triangles' own double-double results.
//!
//! Tolerance: `8 · fast_error_scale::<K>()` absolute (`M0`, `h·G0`) for `Fast`, `1e-15` for
//! `Exact` (which sums the triangles itself).

use integrals::kernels::BuiltIn;
use integrals::mesh::{region_value_and_gradient_with, Mesh, MeshError};
use integrals::{with_builtin, IntegralError, Precision, ValueGradient};
use nalgebra::Point2;
use tests::strategies::{fan, jittered_square, SplitMix64};

/// A mesh from a triangle soup, vertices shared by exact coordinates.
fn mesh_of(tris: &[[[f64; 2]; 3]]) -> Mesh {
    let mut verts: Vec<[f64; 2]> = Vec::new();
    let mut index = |p: [f64; 2]| -> u32 {
        match verts.iter().position(|q| *q == p) {
            Some(i) => i as u32,
            None => {
                verts.push(p);
                (verts.len() - 1) as u32
            }
        }
    };
    let tri: Vec<[u32; 3]> = tris.iter().map(|t| t.map(&mut index)).collect();
    let v = verts.iter().map(|p| Point2::new(p[0], p[1])).collect();
    Mesh::new(v, tri).expect("valid mesh")
}

/// The sum of the triangles' own double-double results.
fn each(k: BuiltIn, mesh: &Mesh, which: &[u32], x: Point2<f64>, h: f64) -> ValueGradient {
    each_with(k, mesh, which, x, h, Precision::Exact)
}

/// The sum of the triangles' own results at `precision`, in the order named.
fn each_with(
    k: BuiltIn,
    mesh: &Mesh,
    which: &[u32],
    x: Point2<f64>,
    h: f64,
    precision: Precision,
) -> ValueGradient {
    with_builtin!(k, K => {
        let mut s = ValueGradient { value: 0.0, gradient: nalgebra::Vector2::zeros() };
        for &t in which {
            let tri = mesh.triangle(t as usize);
            let r = integrals::value_and_gradient_with::<K>(&tri, x, h, precision).unwrap();
            s.value += r.value;
            s.gradient += r.gradient;
        }
        s
    })
}

fn check(k: BuiltIn, mesh: &Mesh, which: &[u32], x: Point2<f64>, h: f64) {
    let reference = each(k, mesh, which, x, h);
    with_builtin!(k, K => {
        for (precision, tol) in [
            (Precision::Fast, 8.0 * integrals::fast_error_scale::<K>()),
            (Precision::Exact, 1e-15),
        ] {
            let r = region_value_and_gradient_with::<K>(mesh, which, x, h, precision).unwrap();
            let e = (r.value - reference.value)
                .abs()
                .max((r.gradient - reference.gradient).norm() * h);
            assert!(e <= tol, "{k:?} {precision:?}: error {e:.2e} > {tol:.1e} at x={x:?} h={h}");
        }
    });
}

/// Random jittered meshes of random orientations; particles inside, outside and near the
/// boundary; all triangles, and only those whose bounding box meets the support square (as a
/// simulation passes them).
#[test]
fn region_equals_the_sum_of_its_triangles() {
    let mut r = SplitMix64(0x0E61_0001);
    for _ in 0..12 {
        let mesh = mesh_of(&jittered_square([0.3, -0.2], 1.0, 7, &mut r));
        let all: Vec<u32> = (0..mesh.triangles().len() as u32).collect();
        for k in BuiltIn::ALL {
            for _ in 0..6 {
                let x = Point2::new(0.3 + 3.0 * (r.unit() - 0.5), -0.2 + 3.0 * (r.unit() - 0.5));
                let h = 0.05 + 0.8 * r.unit();
                check(k, &mesh, &all, x, h);
                let near: Vec<u32> = all
                    .iter()
                    .copied()
                    .filter(|&t| {
                        let v = mesh.triangle(t as usize).vertices;
                        let lo = |c: usize| v.iter().map(|p| p[c]).fold(f64::MAX, f64::min);
                        let hi = |c: usize| v.iter().map(|p| p[c]).fold(f64::MIN, f64::max);
                        lo(0) < x.x + h && hi(0) > x.x - h && lo(1) < x.y + h && hi(1) > x.y - h
                    })
                    .collect();
                check(k, &mesh, &near, x, h);
            }
        }
    }
}

/// Inside a fan that covers the support, the region is the whole disc: `M0 = 1`, `G0 = 0`,
/// with no edge evaluated (every edge is shared or beyond the support).
#[test]
fn a_covering_fan_is_the_whole_disc() {
    // `fan` computes the last rim point again; close the fan on the first one exactly.
    let mut tris = fan([0.0, 0.0], 3.0, 12, 0.3);
    tris[11][2] = tris[0][1];
    let mesh = mesh_of(&tris);
    let all: Vec<u32> = (0..12).collect();
    let x = Point2::new(0.2, -0.1);
    type K = integrals::kernels::Wendland4;
    let r = region_value_and_gradient_with::<K>(&mesh, &all, x, 1.0, Precision::Fast).unwrap();
    assert_eq!(r.value, 1.0);
    assert_eq!(r.gradient, nalgebra::Vector2::zeros());
}

/// A triangle named twice counts twice; either orientation counts positively; a particle on
/// a shared edge or at a vertex (the fallback path) still gets the sum.
#[test]
fn multiplicity_orientation_and_boundary_particles() {
    let v = vec![
        Point2::new(0.0, 0.0),
        Point2::new(1.0, 0.0),
        Point2::new(1.0, 1.0),
        Point2::new(0.0, 1.0),
    ];
    let ccw = Mesh::new(v.clone(), vec![[0, 1, 2], [0, 2, 3]]).unwrap();
    let mixed = Mesh::new(v, vec![[0, 2, 1], [0, 2, 3]]).unwrap();
    for k in BuiltIn::ALL {
        for x in [
            Point2::new(0.7, 0.2),
            Point2::new(0.5, 0.5), // on the shared diagonal
            Point2::new(1.0, 1.0), // at a vertex
            Point2::new(0.5, 0.0), // on the boundary
            Point2::new(0.5, 1.3),
        ] {
            for h in [0.2, 0.9] {
                check(k, &ccw, &[0, 1], x, h);
                check(k, &mixed, &[0, 1], x, h);
                check(k, &ccw, &[0, 0, 1], x, h);
                let once = each(k, &ccw, &[0], x, h);
                let twice = each(k, &ccw, &[0, 0], x, h);
                assert!((twice.value - 2.0 * once.value).abs() <= 1e-15);
            }
        }
    }
}

#[test]
fn bad_input_is_an_error() {
    let v = vec![
        Point2::new(0.0, 0.0),
        Point2::new(1.0, 0.0),
        Point2::new(0.0, 1.0),
    ];
    assert_eq!(
        Mesh::new(v.clone(), vec![[0, 1, 3]]),
        Err(MeshError::VertexOutOfRange {
            triangle: 0,
            vertex: 3,
            vertices: 3
        })
    );
    assert_eq!(
        Mesh::new(v.clone(), vec![[0, 1, 1]]),
        Err(MeshError::RepeatedVertex { triangle: 0 })
    );
    let mut bad = v.clone();
    bad[1].x = f64::NAN;
    assert_eq!(
        Mesh::new(bad, vec![[0, 1, 2]]),
        Err(MeshError::NonFiniteVertex { vertex: 1 })
    );
    let mesh = Mesh::new(v, vec![[0, 1, 2]]).unwrap();
    type K = integrals::kernels::Wendland4;
    let x = Point2::new(0.2, 0.2);
    for p in [Precision::Fast, Precision::Exact] {
        assert_eq!(
            region_value_and_gradient_with::<K>(&mesh, &[1], x, 1.0, p),
            Err(IntegralError::TriangleIndex {
                index: 1,
                triangles: 1
            })
        );
        assert!(region_value_and_gradient_with::<K>(&mesh, &[0], x, -1.0, p).is_err());
        let nan = Point2::new(f64::NAN, 0.0);
        assert!(region_value_and_gradient_with::<K>(&mesh, &[0], nan, 1.0, p).is_err());
    }
}

/// Far from the origin and at extreme scales (the mesh and the particle moved by up to 1e12
/// mesh sizes, everything scaled by 1e-200 … 1e200): finite, and the same sums.
#[test]
fn region_is_translation_and_scale_invariant() {
    let mut r = SplitMix64(0x0E61_0002);
    let base = jittered_square([0.0, 0.0], 1.0, 5, &mut r);
    for _ in 0..40 {
        let scale = 10f64.powf(400.0 * r.unit() - 200.0);
        let shift = [
            (r.unit() - 0.5) * 1e12 * scale,
            (r.unit() - 0.5) * 1e12 * scale,
        ];
        let tris: Vec<[[f64; 2]; 3]> = base
            .iter()
            .map(|t| t.map(|p| [p[0] * scale + shift[0], p[1] * scale + shift[1]]))
            .collect();
        let mesh = mesh_of(&tris);
        let all: Vec<u32> = (0..mesh.triangles().len() as u32).collect();
        let x = Point2::new(
            shift[0] + 2.4 * (r.unit() - 0.5) * scale,
            shift[1] + 2.4 * (r.unit() - 0.5) * scale,
        );
        let h = (0.1 + 0.6 * r.unit()) * scale;
        for k in [BuiltIn::Wendland4, BuiltIn::Cubic] {
            let reference = each(k, &mesh, &all, x, h);
            with_builtin!(k, K => {
                let f = region_value_and_gradient_with::<K>(&mesh, &all, x, h, Precision::Fast)
                    .unwrap();
                assert!(f.value.is_finite() && f.gradient.x.is_finite() && f.gradient.y.is_finite());
                // Both sides see the same (rounded) input; the vertices, up to ~15 h away, are
                // rounded again in the particle's frame (ε r each).
                let tol = 8.0 * integrals::fast_error_scale::<K>() + 64.0 * f64::EPSILON;
                let e = (f.value - reference.value)
                    .abs()
                    .max(((f.gradient - reference.gradient) * h).norm());
                assert!(e <= tol, "{k:?}: {e:.2e} > {tol:.1e} at scale {scale:e}");
            });
        }
    }
}

/// `python/tests/test_bitwise.py`'s `wall_mesh`: a strip of 2 × 20 triangles along `y = 0`
/// (a wall 0.3 thick), cells of 0.2, every third cell cut along the other diagonal.
fn wall_mesh() -> (Vec<Point2<f64>>, Vec<[u32; 3]>) {
    // numpy.linspace(0, 4, 21): i · 0.2, the last point exactly 4.
    let xs: Vec<f64> = (0..21)
        .map(|i| if i == 20 { 4.0 } else { i as f64 * 0.2 })
        .collect();
    let mut v: Vec<Point2<f64>> = xs.iter().map(|&a| Point2::new(a, 0.0)).collect();
    v.extend(xs.iter().map(|&a| Point2::new(a, -0.3)));
    let mut tris = Vec::new();
    for i in 0..20u32 {
        let (a, b, c, d) = (i, i + 1, 21 + i + 1, 21 + i);
        if i % 3 != 0 {
            tris.extend([[a, d, b], [b, d, c]]);
        } else {
            tris.extend([[a, b, d], [b, c, d]]);
        }
    }
    (v, tris)
}

/// A triangle list naming triangles more than once (twice, three times, two different ones
/// repeated, next to their neighbours or not, before or after them; a triangle and its
/// reversed copy; three triangles on one edge): the region is the sum of the triangles' own
/// results, each counted as often as it is named. The expected sums come from the
/// per-triangle entry point at the same precision, independent of the region code. Fast once
/// counted a triangle named twice after a neighbour three times: an edge whose net
/// orientation came back to zero and was touched again was emitted once per touch.
///
/// Tolerance, absolute: `Fast` `1e-12` on `M0`, `1e-10` on `G0` (python/tests' bound; seen:
/// at most 1.7e-13 and 1.0e-11, wendland6, every other kernel below 3e-14 and 1e-12);
/// `Exact` `1e-15` on `M0` and `h·G0` (it sums the triangles itself: seen equal).
#[test]
fn repeated_triangles_count_once_per_mention() {
    let (mut v, mut tris) = wall_mesh();
    // 40, 41: triangles 3 and 6 reversed; 42: a second copy of triangle 2; 43: a smaller
    // triangle inside triangle 2 on its edge shared with triangle 1 (three triangles on one
    // edge, none repeated).
    for t in [3, 6] {
        let [a, b, c] = tris[t];
        tris.push([a, c, b]);
    }
    tris.push(tris[2]);
    v.push(Point2::new(0.3, -0.1));
    tris.push([1, 22, 42]);
    let mesh = Mesh::new(v, tris).unwrap();
    let all: Vec<u32> = (0..40).collect();
    let twice: Vec<u32> = all.iter().chain(&all).copied().collect();
    let lists: Vec<Vec<u32>> = vec![
        vec![0, 1, 2, 3, 3], // python/tests' case
        vec![3, 3],
        vec![3, 3, 3],
        vec![2, 3, 3, 3, 4],
        vec![0, 1, 2, 2, 3, 3, 4],
        vec![3, 2, 3, 2, 1, 0, 1],
        vec![0, 1, 0, 2, 1, 3],
        vec![2, 3, 40],     // a triangle and its reversed copy
        vec![40, 3, 40, 4], // ... and the copy twice
        vec![5, 6, 41, 6, 7, 41],
        vec![1, 2, 42, 3], // a triangle and another mesh triangle with the same vertices
        vec![1, 2, 43],    // the edge shared by 1 and 2 cancelled, then touched again
        vec![43, 1, 2, 43, 2],
        twice,
    ];
    let particles = [
        Point2::new(0.05, -0.1),        // python/tests' case, inside triangle 0
        Point2::new(0.33, -0.05),       // inside triangle 2
        Point2::new(0.5, 0.1),          // outside, above the wall
        Point2::new(-0.1, -0.2),        // outside, left of it
        Point2::new(0.3 + 1e-9, -0.15), // just off the diagonal shared by triangles 2, 3
        Point2::new(0.3, -0.15),        // on that diagonal (rounded)
        Point2::new(0.2 - 1e-10, -0.1), // just off the edge shared by triangles 1, 2
        Point2::new(0.1, 1e-9),         // just above the wall's surface
        Point2::new(0.1, -1e-12),       // just below it
        Point2::new(0.2, 0.0),          // at a vertex
    ];
    for k in BuiltIn::ALL {
        with_builtin!(k, K => {
            for which in &lists {
                for &x in &particles {
                    for h in [0.25, 0.6] {
                        for (precision, tol_m0, tol_g0) in
                            [(Precision::Fast, 1e-12, 1e-10), (Precision::Exact, 1e-15, 1e-15 / h)]
                        {
                            let want = each_with(k, &mesh, which, x, h, precision);
                            let got =
                                region_value_and_gradient_with::<K>(&mesh, which, x, h, precision)
                                    .unwrap();
                            let em = (got.value - want.value).abs();
                            let eg = (got.gradient - want.gradient).norm();
                            assert!(
                                em <= tol_m0 && eg <= tol_g0,
                                "{k:?} {precision:?} {which:?} x={x:?} h={h}: M0 {} vs {} \
                                 ({em:.1e}), G0 error {eg:.1e}",
                                got.value, want.value
                            );
                        }
                    }
                }
            }
        });
    }
}

/// Random multisets of a jittered mesh's triangles (each named 0 to 3 times, in a random
/// order), particles anywhere: the region is the sum of the triangles named.
#[test]
fn random_multisets_of_triangles() {
    let mut r = SplitMix64(0x0E61_0003);
    for _ in 0..6 {
        let mesh = mesh_of(&jittered_square([0.0, 0.0], 0.5, 4, &mut r));
        let n = mesh.triangles().len();
        for _ in 0..4 {
            let mut which: Vec<u32> = (0..n as u32)
                .flat_map(|t| std::iter::repeat_n(t, (r.next_u64() % 4) as usize))
                .collect();
            // Fisher–Yates.
            for i in (1..which.len()).rev() {
                which.swap(i, (r.next_u64() % (i as u64 + 1)) as usize);
            }
            for k in BuiltIn::ALL {
                for _ in 0..3 {
                    let x = Point2::new(1.6 * (r.unit() - 0.5), 1.6 * (r.unit() - 0.5));
                    check(k, &mesh, &which, x, 0.1 + 0.5 * r.unit());
                }
            }
        }
    }
}
