//! Tiny triangles (docs/design.md §3): 1e-12 … 1e-4 of the support radius, anywhere, including
//! across the support circle and the breakpoint circles of the B-splines, must be right to
//! their own size.
//!
//! References: the fixtures' `tiny` category (`fixtures.rs`, independent 25-digit values) and,
//! here, on random triangles the fixtures do not have, the subdivision identity
//! ([`tests::subdivision`]) with the four midpoint children.

use integrals::kernels::BuiltIn;
use integrals::with_builtin;
use tests::strategies::SplitMix64;
use tests::subdivision::{disagreement, midpoint_children, snap};

/// Random tiny triangles straddling every circle of every kernel agree with their children to
/// 1e-13 of their own integral, or of 1e-20 for smaller answers (each side is right to ~1e-16
/// of that).
#[test]
fn tiny_triangles_across_the_support_and_breakpoint_circles() {
    let mut rng = SplitMix64(7);
    let mut checked = 0;
    for k in BuiltIn::ALL {
        let circles = with_builtin!(k, K => <K as integrals::Kernel>::BREAKPOINTS);
        for &b in circles {
            for _ in 0..12 {
                let [s1, s2, s3, s4, s5, s6, s7, s8] = rng.units();
                let size = 10f64.powf(-12.0 + 8.0 * s1);
                let h = 10f64.powf(-2.0 + 4.0 * s2);
                let angle = std::f64::consts::TAU * s3;
                // Centroid within a third of the size of the circle: it crosses.
                let r = b + size * (s4 - 0.5) / 1.5;
                let centre = [r * angle.cos() * h, r * angle.sin() * h];
                // Coordinates on a grid 2^-10 of the size: the midpoints are exact.
                let q = 2f64.powi((size * h).log2().floor() as i32 - 10);
                let tri = [s5, s6, s7].map(|s| {
                    let a = std::f64::consts::TAU * (s + s8);
                    [
                        snap(centre[0] + size * h * a.cos(), q),
                        snap(centre[1] + size * h * a.sin(), q),
                    ]
                });
                let (dv, dg) = disagreement(k, tri, &midpoint_children(tri), [0.0, 0.0], h);
                assert!(
                    dv <= 1e-13 && dg <= 1e-13,
                    "{} circle {b}, size {size:e}: ΔV {dv:e}, ΔG {dg:e} (scaled)",
                    k.info().name
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "{checked} cases checked");
}
