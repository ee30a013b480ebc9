//! The reference quadrature (`integrals::quadrature`) against the high-precision fixtures
//! (`tests/data`): how accurate is the yardstick itself?
//!
//! Measured (docs/design.md §3 measures, worst over each category and all six kernels): absolute
//! errors ≤ 1.2e-15 on `V` and `h·G` in every category, exact zeros for `outside`. Scaled
//! errors ≤ 6e-14 on the ordinary categories, ≤ 2e-13 on most hard ones; the exceptions are
//! answers far below 1e-15 whose size is set by the rounding of the input geometry or by a kink
//! inside a tiny cell (`degenerate` slivers: 2e-2 scaled at answers ~4e-17, absolute 7e-19;
//! `tiny` straddling the support circle: 2e-8 scaled on `G` at answers ~1e-20, and one case
//! there stops at the ray budget). Those are printed, not asserted.
//!
//! Asserted bars: absolute `5e-15` (V and h·G) on every category — a factor ~4 above the
//! measured worst, far below the closed forms' own bars (1e-14 / 1e-13) so that the quadrature
//! can referee them — and, on the ordinary categories, scaled `1e-12` and convergence.

use integrals::{quadrature, with_builtin};
use std::collections::BTreeMap;
use tests::{load_fixtures, Case};

#[derive(Debug, Default, Clone)]
struct Worst {
    n: usize,
    abs_v: (f64, String),
    abs_g: (f64, String),
    scaled_v: (f64, String),
    scaled_g: (f64, String),
    not_converged: usize,
    rays: usize,
}

fn bump(slot: &mut (f64, String), e: f64, id: &str) {
    if e > slot.0 || (slot.1.is_empty() && e >= slot.0) {
        *slot = (e, id.to_string());
    }
}

fn reference(c: &Case) -> quadrature::Reference {
    let (tri, x) = (
        integrals::Triangle::from(c.tri),
        nalgebra::Point2::from(c.x),
    );
    with_builtin!(c.kernel, K => quadrature::integrate::<K>(&tri, x, c.h, 1e-15))
        .unwrap_or_else(|e| panic!("{}: {e}", c.id))
}

/// `(|ΔV|, h|ΔG|)` maxima over components (including `M0`, `G0`), absolute and scaled.
fn errors(c: &Case, r: &quadrature::Reference) -> [f64; 4] {
    let mut dv = (r.m0 - c.m0).abs();
    let mut dg: f64 = 0.0;
    for i in 0..3 {
        dv = dv.max((r.v[i] - c.v[i]).abs());
        for k in 0..2 {
            dg = dg.max(c.h * (r.g[i][k] - c.g[i][k]).abs());
        }
    }
    for k in 0..2 {
        dg = dg.max(c.h * (r.g0[k] - c.g0[k]).abs());
    }
    [
        dv,
        dg,
        dv / c.abs_v.max(1e-20),
        dg / (c.h * c.abs_g).max(1e-20),
    ]
}

fn table() -> BTreeMap<String, Worst> {
    let mut t: BTreeMap<String, Worst> = BTreeMap::new();
    for c in load_fixtures() {
        let r = reference(&c);
        let e = errors(&c, &r);
        let w = t.entry(c.category.clone()).or_default();
        w.n += 1;
        w.rays += r.rays;
        w.not_converged += usize::from(!r.converged);
        bump(&mut w.abs_v, e[0], &c.id);
        bump(&mut w.abs_g, e[1], &c.id);
        bump(&mut w.scaled_v, e[2], &c.id);
        bump(&mut w.scaled_g, e[3], &c.id);
        if c.category == "outside" {
            assert_eq!(
                (r.v, r.m0, [r.g0.x, r.g0.y]),
                ([0.0; 3], 0.0, [0.0; 2]),
                "{}: not exact zeros",
                c.id
            );
        }
        // The quadrature's own estimate must not be fooled: it bounds the real error.
        assert!(
            e[0].max(e[1]) <= 10.0 * r.error_estimate + 2e-15,
            "{}: error {:e} above the estimate {:e}",
            c.id,
            e[0].max(e[1]),
            r.error_estimate
        );
    }
    t
}

const ORDINARY: [&str; 6] = [
    "random",
    "inside",
    "outside",
    "straddle",
    "contains_disc",
    "scaled",
];

#[test]
fn quadrature_matches_fixtures() {
    let t = table();
    for (cat, w) in &t {
        println!(
            "{cat:<17} n={:<4} absV={:.1e} ({}) h·absG={:.1e} ({}) scV={:.1e} ({}) scG={:.1e} ({}) \
             rays/case={} not converged={}",
            w.n,
            w.abs_v.0,
            w.abs_v.1,
            w.abs_g.0,
            w.abs_g.1,
            w.scaled_v.0,
            w.scaled_v.1,
            w.scaled_g.0,
            w.scaled_g.1,
            w.rays / w.n,
            w.not_converged
        );
    }
    for (cat, w) in &t {
        assert!(
            w.abs_v.0 <= 5e-15,
            "{cat}: |ΔV| = {:e} at {}",
            w.abs_v.0,
            w.abs_v.1
        );
        assert!(
            w.abs_g.0 <= 5e-15,
            "{cat}: h|ΔG| = {:e} at {}",
            w.abs_g.0,
            w.abs_g.1
        );
        if ORDINARY.contains(&cat.as_str()) {
            assert_eq!(w.not_converged, 0, "{cat}: some cases did not converge");
            assert!(
                w.scaled_v.0 <= 1e-12,
                "{cat}: scaled V {:e} at {}",
                w.scaled_v.0,
                w.scaled_v.1
            );
            assert!(
                w.scaled_g.0 <= 1e-12,
                "{cat}: scaled G {:e} at {}",
                w.scaled_g.0,
                w.scaled_g.1
            );
        }
    }
    for cat in ORDINARY {
        assert!(t.contains_key(cat), "fixture category {cat} missing");
    }
}
