//! Closed forms (`integrals::integrate`) against the independent reference quadrature
//! (`integrals::quadrature`) on property-generated ordinary triangles, for every built-in kernel.
//!
//! Configurations: `tests::strategies::ordinary` — triangles of diameter `0.05 h … 3 h` whose
//! centroid is within `1.5 h` of the particle (inside, outside, straddling the support and the
//! breakpoint circles), `h ∈ [0.1, 10]`, coordinates in `[−5, 5]²`, both orientations.
//!
//! Tolerances (absolute, docs/design.md §3 measures): the closed forms must meet the bars,
//! `|ΔV| ≤ 1e-14` and `h|ΔG| ≤ 1e-13` (also for `M0`, `G0`); the quadrature is itself accurate
//! to ~1.2e-15 on such triangles (`quadrature_vs_fixtures.rs`), so we allow the bar plus
//! `2e-15`. A failure here is a closed-form accuracy bug, not noise.

use approx::abs_diff_eq;
use integrals::kernels::{Cubic, Poly6, Quintic, Wendland2, Wendland4, Wendland6};
use integrals::{quadrature, Kernel};
use proptest::prelude::*;
use tests::strategies::{ordinary, Config};

const TOL_V: f64 = 1e-14 + 2e-15;
const TOL_G: f64 = 1e-13 + 2e-15;

fn agree<K: Kernel>(c: Config) -> Result<(), TestCaseError> {
    let (tri, x, h) = (c.triangle(), c.particle(), c.h);
    let r = integrals::integrate::<K>(&tri, x, h).expect("valid input");
    let q = quadrature::integrate::<K>(&tri, x, h, 1e-15).expect("valid input");
    // Rare near-tangent caps with answers ~1e-18 stop at the ray budget (`converged` false)
    // with error estimates ~1e-26: still far inside the tolerances below.
    prop_assert!(
        q.converged || q.error_estimate < 1e-20,
        "quadrature did not converge (estimate {:e}) at {c:?}",
        q.error_estimate
    );
    let (v, g) = (r.value_weights(), r.gradient_weights());
    for i in 0..3 {
        prop_assert!(
            abs_diff_eq!(v[i], q.v[i], epsilon = TOL_V),
            "{}: V{i} closed {:e} vs quadrature {:e} (Δ {:e}) at {c:?}",
            K::INFO.name,
            v[i],
            q.v[i],
            v[i] - q.v[i]
        );
        for (k, (a, b)) in g[i].iter().zip(q.g[i].iter()).enumerate() {
            prop_assert!(
                abs_diff_eq!(h * a, h * b, epsilon = TOL_G),
                "{}: h·G{i}[{k}] closed {:e} vs quadrature {:e} (Δ {:e}) at {c:?}",
                K::INFO.name,
                h * a,
                h * b,
                h * (a - b)
            );
        }
    }
    prop_assert!(
        abs_diff_eq!(r.value(), q.m0, epsilon = TOL_V),
        "{}: M0 closed {:e} vs quadrature {:e} at {c:?}",
        K::INFO.name,
        r.value(),
        q.m0
    );
    for k in 0..2 {
        prop_assert!(
            abs_diff_eq!(h * r.gradient()[k], h * q.g0[k], epsilon = TOL_G),
            "{}: h·G0[{k}] closed {:e} vs quadrature {:e} at {c:?}",
            K::INFO.name,
            h * r.gradient()[k],
            h * q.g0[k]
        );
    }
    Ok(())
}

fn configs() -> impl Strategy<Value = Config> {
    prop::array::uniform14(0.0..1.0f64).prop_map(ordinary)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn wendland2_matches_quadrature(c in configs()) { agree::<Wendland2>(c)?; }

    #[test]
    fn wendland4_matches_quadrature(c in configs()) { agree::<Wendland4>(c)?; }

    #[test]
    fn wendland6_matches_quadrature(c in configs()) { agree::<Wendland6>(c)?; }

    #[test]
    fn cubic_matches_quadrature(c in configs()) { agree::<Cubic>(c)?; }

    #[test]
    fn quintic_matches_quadrature(c in configs()) { agree::<Quintic>(c)?; }

    #[test]
    fn poly6_matches_quadrature(c in configs()) { agree::<Poly6>(c)?; }
}

/// A few fixed configurations in the same family, so that a failure is reproducible without
/// proptest's persistence file.
#[test]
fn fixed_ordinary_cases_match_quadrature() {
    let mut rng = tests::strategies::SplitMix64(0x5eed);
    for _ in 0..16 {
        let c = ordinary(rng.units());
        for f in [
            agree::<Wendland2> as fn(Config) -> Result<(), TestCaseError>,
            agree::<Wendland4>,
            agree::<Wendland6>,
            agree::<Cubic>,
            agree::<Quintic>,
            agree::<Poly6>,
        ] {
            if let Err(e) = f(c) {
                panic!("{e}");
            }
        }
    }
}
