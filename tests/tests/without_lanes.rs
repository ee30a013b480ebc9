//! The library on a CPU without the four-lane paths (x86-64 without AVX2 and FMA, simulated
//! with `INTEGRALS_SIMD=off`, which `integrals::simd_lanes` reads once per process: this file
//! is its own test binary, and its one test sets the variable before the first call). Every
//! pair then takes the general double-double path (`Precision::Fast` too: it has no fast path
//! there): it must still meet the strict absolute bars on every fixture category, at both
//! precisions, give exact zeros outside the support, and the batch entry points must give the
//! per-pair results.

use integrals::{with_builtin, Pair, Precision, Triangle};
use nalgebra::Point2;
use tests::{errors, evaluate_with, load_fixtures};

#[test]
fn without_the_lanes_every_pair_takes_the_general_path_to_the_same_digits() {
    std::env::set_var("INTEGRALS_SIMD", "off");
    assert!(!integrals::simd_lanes(), "INTEGRALS_SIMD=off is read");
    let cases = load_fixtures();
    assert!(cases.len() > 1000, "{} fixtures", cases.len());
    for precision in [Precision::Exact, Precision::Fast] {
        for c in &cases {
            let r = evaluate_with(c, precision).unwrap_or_else(|e| panic!("{}: {e}", c.id));
            let what = format!("{} ({}, {precision:?})", c.id, c.category);
            let e = errors(c, &r);
            assert!(e.abs_v <= 2e-15, "{what}: |ΔV| = {:e}", e.abs_v);
            assert!(e.abs_g <= 1e-14, "{what}: h|ΔG| = {:e}", e.abs_g);
            if c.category == "outside" {
                assert!(
                    r.value() == 0.0 && r.value_weights().iter().all(|&v| v == 0.0),
                    "{what}: {r:?}"
                );
            }
        }
        // The batch entry point: the per-pair results, pair by pair, bit for bit.
        for kernel in ["wendland4", "cubic"] {
            let group: Vec<_> = cases
                .iter()
                .filter(|c| c.kernel.info().name == kernel)
                .collect();
            assert!(!group.is_empty(), "{kernel}");
            let pairs: Vec<Pair> = group
                .iter()
                .map(|c| Pair::new(Triangle::from(c.tri), Point2::new(c.x[0], c.x[1]), c.h))
                .collect();
            let mut out = Vec::new();
            with_builtin!(group[0].kernel, K => integrals::integrate_many::<K>(&pairs, precision, &mut out));
            for (c, got) in group.iter().zip(&out) {
                let one = evaluate_with(c, precision).unwrap();
                assert_eq!(
                    format!("{:?}", got.as_ref().unwrap()),
                    format!("{one:?}"),
                    "{}",
                    c.id
                );
            }
        }
    }
}
