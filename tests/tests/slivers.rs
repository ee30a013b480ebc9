//! Slivers and zero-area triangles (DESIGN.md §3): a triangle of height 1e-16 … 1e-4 over an
//! edge of length O(1) must keep its barycentric weights right to its own size, wherever the
//! particle is (on the sliver's line, next to it, far from it).
//!
//! References: the fixtures' `degenerate` category (`fixtures.rs`, independent 25-digit
//! values) and, here, the subdivision identity ([`tests::subdivision`]): the sliver split at
//! the midpoint of each of its edges (two slivers each time, with other longest edges, feet
//! and circle crossings), and exact zeros for zero area.

use integrals::kernels::BuiltIn;
use integrals::{Triangle, TriangleIntegrals};
use tests::strategies::SplitMix64;
use tests::subdivision::{bisect, disagreement, eval, snap};

/// A sliver: a base of length 0.2 … 2 h, the apex at a random fraction along it and at a
/// relative height 1e-15 … 1e-4, the particle at the origin on the base's line, just off it
/// or well off it; coordinates on a binary grid (see below).
fn sliver(s: [f64; 7], h: f64) -> [[f64; 2]; 3] {
    let thin = 10f64.powf(-15.0 + 11.0 * s[0]);
    let len = h * (0.2 + 1.8 * s[1]);
    let angle = std::f64::consts::TAU * s[2];
    let (e, n) = ([angle.cos(), angle.sin()], [-angle.sin(), angle.cos()]);
    // Particle on the line (a quarter of the cases), just off it, or well off it.
    let off = match (s[3] * 4.0) as u32 {
        0 => 0.0,
        1 => h * thin * (s[4] - 0.5),
        _ => h * (s[4] - 0.5) * 1.6,
    };
    let start = -len * (0.2 + 0.6 * s[5]);
    // A grid fine for the height but with at most 50 significant bits for |coordinates| < 4h,
    // so that the midpoints stay exact (heights below the grid step become 0 or one step).
    let fine = (thin * len).log2().floor() as i32 - 4;
    let coarse = (4.0 * h).log2().ceil() as i32 - 50;
    let q = 2f64.powi(fine.max(coarse));
    let at = |along: f64, across: f64| {
        [
            snap(e[0] * along + n[0] * across, q),
            snap(e[1] * along + n[1] * across, q),
        ]
    };
    let a = at(start, off);
    let b = at(start + len, off);
    let c = at(start + len * s[6], off + thin * len);
    [a, b, c]
}

#[test]
fn slivers_agree_with_their_halves() {
    let mut rng = SplitMix64(11);
    let mut checked = 0;
    for k in BuiltIn::ALL {
        for _ in 0..40 {
            let [s0, s1, s2, s3, s4, s5, s6, s7] = rng.units();
            let h = 10f64.powf(-1.0 + 2.0 * s7);
            let tri = sliver([s0, s1, s2, s3, s4, s5, s6], h);
            if Triangle::from(tri).is_degenerate() {
                continue;
            }
            for edge in 0..3 {
                let (dv, dg) = disagreement(k, tri, &bisect(tri, edge), [0.0, 0.0], h);
                assert!(
                    dv <= 1e-13 && dg <= 1e-13,
                    "{} sliver {tri:?} h={h}, split at edge {edge}: ΔV {dv:e}, ΔG {dg:e}",
                    k.info().name
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 200, "{checked} slivers checked");
}

#[test]
fn slivers_do_not_depend_on_the_vertex_order() {
    let mut rng = SplitMix64(12);
    for k in BuiltIn::ALL {
        for _ in 0..40 {
            let [s0, s1, s2, s3, s4, s5, s6, s7] = rng.units();
            let h = 10f64.powf(-1.0 + 2.0 * s7);
            let tri = sliver([s0, s1, s2, s3, s4, s5, s6], h);
            let r = eval(k, tri, [0.0, 0.0], h);
            let scale = r.value().abs().max(1e-20);
            let gscale = (h * r.gradient().norm()).max(1e-20);
            for perm in [[1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0]] {
                let s = eval(k, perm.map(|i| tri[i]), [0.0, 0.0], h);
                for (j, &i) in perm.iter().enumerate() {
                    let dv = (s.value_weights()[j] - r.value_weights()[i]).abs() / scale;
                    let dg =
                        h * (s.gradient_weights()[j] - r.gradient_weights()[i]).norm() / gscale;
                    assert!(
                        dv <= 1e-13 && dg <= 1e-12,
                        "{} {tri:?}: {dv:e} {dg:e}",
                        k.info().name
                    );
                }
            }
        }
    }
}

#[test]
fn zero_area_triangles_give_exact_zeros() {
    let zero = |r: TriangleIntegrals| {
        r.value() == 0.0
            && r.value_weights() == [0.0; 3]
            && r.gradient_weights()
                .iter()
                .all(|g| g.x == 0.0 && g.y == 0.0)
    };
    // Collinear vertices (exactly: on a binary grid), a repeated vertex, a point.
    let cases = [
        [[-0.5, 0.25], [0.25, 0.0625], [0.75, -0.0625]],
        [[0.1, 0.2], [0.1, 0.2], [0.3, -0.1]],
        [[0.1, 0.2], [0.1, 0.2], [0.1, 0.2]],
    ];
    for k in BuiltIn::ALL {
        for tri in cases {
            assert!(
                zero(eval(k, tri, [0.0, 0.0], 1.0)),
                "{} {tri:?}",
                k.info().name
            );
        }
    }
}
