//! Tangent and grazing edges (docs/design.md §3): a triangle outside the support whose edge dips
//! into it by 1e-9 … 5e-2 holds answers down to 1e-80; they must be right to their own size
//! above 1e-20 and to 1e-32 absolute below (the scaled bar of issue 4).
//!
//! References: the fixtures' `tangent` category (`fixtures.rs`, independent 25-digit values)
//! and, here, the subdivision identity ([`tests::subdivision`]) with the triangle split at
//! the midpoints of its edges.

use integrals::kernels::BuiltIn;
use tests::strategies::SplitMix64;
use tests::subdivision::{assert_bisections_agree, eval, snap};

/// An edge at distance `1 − depth` (in h) from the particle at the origin, the third vertex
/// farther out; every vertex outside the support.
fn cap(s: [f64; 6], h: f64) -> [[f64; 2]; 3] {
    let depth = 10f64.powf(-9.0 + 7.7 * s[0]);
    let angle = std::f64::consts::TAU * s[1];
    let (n, e) = ([angle.cos(), angle.sin()], [-angle.sin(), angle.cos()]);
    let d = 1.0 - depth;
    let (t0, t1) = (-(0.3 + 1.5 * s[2]), 0.3 + 1.5 * s[3]);
    let far = d + 0.2 + 1.5 * s[4];
    let t2 = 2.0 * (s[5] - 0.5);
    // At most 50 significant bits for |coordinates| < 4h: the midpoints are exact and the
    // halves tile the triangle exactly (a cap's answer moves by ~1e-12 relative when its
    // edge moves by one ulp).
    let q = 2f64.powi((4.0 * h).log2().ceil() as i32 - 50);
    let at = |along: f64, out: f64| {
        [
            snap(h * (n[0] * out + e[0] * along), q),
            snap(h * (n[1] * out + e[1] * along), q),
        ]
    };
    [at(t0, d), at(t1, d), at(t2, far)]
}

#[test]
fn grazing_caps_agree_with_their_halves() {
    let mut rng = SplitMix64(21);
    let mut checked = 0;
    for k in BuiltIn::ALL {
        for _ in 0..30 {
            let [s0, s1, s2, s3, s4, s5, s6, _] = rng.units();
            let h = 10f64.powf(-1.0 + 2.0 * s6);
            let tri = cap([s0, s1, s2, s3, s4, s5], h);
            if eval(k, tri, [0.0, 0.0], h).value() == 0.0 {
                continue; // rounding put the edge outside
            }
            // Halves across the cutting edge (children reach in on both sides of the cut)
            // and across the other edges.
            assert_bisections_agree(k, tri, h, 1e-12, "cap");
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} caps checked");
}
