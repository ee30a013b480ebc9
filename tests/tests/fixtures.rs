//! Agreement with the high-precision fixtures (`tests/data`, described in its README;
//! 25-digit references from an independent arbitrary-precision integration).
//!
//! Error measures are those of docs/design.md §3: absolute `|ΔV|` and `h|ΔG|`, and scaled (divided
//! by `max(∫_T |W|, 1e-20)` resp. `max(∫_T |∇W|, 1e-20)`).

use std::collections::BTreeMap;
use tests::{errors, evaluate, load_fixtures, Errors};

type Table = BTreeMap<(String, String), (usize, Errors)>;

fn table() -> Table {
    let mut t: Table = BTreeMap::new();
    for c in load_fixtures() {
        let r = evaluate(&c).unwrap_or_else(|e| panic!("{}: {e}", c.id));
        let e = errors(&c, &r);
        let entry = t
            .entry((c.category.clone(), c.kernel.info().name.to_string()))
            .or_default();
        entry.0 += 1;
        entry.1.abs_v = entry.1.abs_v.max(e.abs_v);
        entry.1.abs_g = entry.1.abs_g.max(e.abs_g);
        entry.1.scaled_v = entry.1.scaled_v.max(e.scaled_v);
        entry.1.scaled_g = entry.1.scaled_g.max(e.scaled_g);
    }
    t
}

#[test]
fn every_fixture_line_is_evaluated() {
    let cases = load_fixtures();
    assert_eq!(cases.len(), 1880);
    for c in &cases {
        let r = evaluate(c).unwrap_or_else(|e| panic!("{}: {e}", c.id));
        let g = r.gradient_weights();
        let all = r
            .value_weights()
            .into_iter()
            .chain(g.iter().flat_map(|g| [g.x, g.y]))
            .chain([r.value(), r.gradient().x, r.gradient().y]);
        for v in all {
            assert!(v.is_finite(), "{}: non-finite output", c.id);
        }
    }
}

/// Issue 3's bar on the ordinary categories: |ΔV| ≤ 1e-14, h|ΔG| ≤ 1e-13, for all six kernels.
#[test]
fn ordinary_categories_meet_the_triangle_integral_bar() {
    let t = table();
    let ordinary = [
        "random",
        "inside",
        "outside",
        "straddle",
        "contains_disc",
        "scaled",
    ];
    let mut kernels_seen = std::collections::BTreeSet::new();
    for ((cat, k), (n, e)) in &t {
        if !ordinary.contains(&cat.as_str()) {
            continue;
        }
        kernels_seen.insert(k.clone());
        assert!(*n > 0);
        assert!(e.abs_v <= 1e-14, "{cat}/{k}: |ΔV| = {:e}", e.abs_v);
        assert!(e.abs_g <= 1e-13, "{cat}/{k}: h|ΔG| = {:e}", e.abs_g);
    }
    assert_eq!(kernels_seen.len(), 6);
}

/// The stricter absolute bar (|ΔV| ≤ 2e-15, h|ΔG| ≤ 1e-14) on every category, hard cases
/// included (vertex on the circle, tangent edges, particle on a vertex or an edge, tiny,
/// degenerate, huge, breakpoint circles, far coordinates).
#[test]
fn every_category_meets_the_strict_absolute_bar() {
    for ((cat, k), (_, e)) in table() {
        assert!(e.abs_v <= 2e-15, "{cat}/{k}: |ΔV| = {:e}", e.abs_v);
        assert!(e.abs_g <= 1e-14, "{cat}/{k}: h|ΔG| = {:e}", e.abs_g);
    }
}

/// Triangles outside the support give exact zeros.
#[test]
fn outside_is_exactly_zero() {
    for c in load_fixtures()
        .into_iter()
        .filter(|c| c.category == "outside")
    {
        let r = evaluate(&c).expect("valid");
        assert_eq!(r.value(), 0.0, "{}", c.id);
        assert_eq!(r.value_weights(), [0.0; 3], "{}", c.id);
        for g in r.gradient_weights() {
            assert_eq!((g.x, g.y), (0.0, 0.0), "{}", c.id);
        }
    }
}

/// Issue 4's scaled bar on every category: scaled error ≤ 1e-12 (tiny triangles, grazing
/// caps and slivers included: their direct forms are right to their own size, or to 1e-32
/// absolute below the 1e-20 floor).
#[test]
fn every_category_meets_the_scaled_bar() {
    let t = table();
    let categories: std::collections::BTreeSet<&str> = t.keys().map(|(c, _)| c.as_str()).collect();
    assert_eq!(categories.len(), 16, "{categories:?}");
    for ((c, k), (_, e)) in &t {
        assert!(e.scaled_v <= 1e-12, "{c}/{k}: scaled V {:e}", e.scaled_v);
        assert!(e.scaled_g <= 1e-12, "{c}/{k}: scaled G {:e}", e.scaled_g);
    }
}

/// Median scaled error ≤ 1e-15 per category and kernel, every category.
#[test]
fn median_scaled_error_is_at_the_last_digit() {
    let mut by: BTreeMap<(String, String), (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for c in load_fixtures() {
        let r = evaluate(&c).expect("valid");
        let e = errors(&c, &r);
        let entry = by
            .entry((c.category.clone(), c.kernel.info().name.to_string()))
            .or_default();
        entry.0.push(e.scaled_v);
        entry.1.push(e.scaled_g);
    }
    for ((cat, k), (mut v, mut g)) in by {
        v.sort_by(f64::total_cmp);
        g.sort_by(f64::total_cmp);
        assert!(
            v[v.len() / 2] <= 1e-15,
            "{cat}/{k}: median scaled V {:e}",
            v[v.len() / 2]
        );
        assert!(
            g[g.len() / 2] <= 1e-15,
            "{cat}/{k}: median scaled G {:e}",
            g[g.len() / 2]
        );
    }
}

/// Issue 4's bars on one fixture category, all six kernels: absolute `|ΔV| ≤ 2e-15`,
/// `h|ΔG| ≤ 1e-14`; scaled ≤ 1e-12 worst and ≤ 1e-15 median.
fn trap(category: &str) {
    let mut by: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for c in load_fixtures()
        .into_iter()
        .filter(|c| c.category == category)
    {
        let r = evaluate(&c).unwrap_or_else(|e| panic!("{}: {e}", c.id));
        let e = errors(&c, &r);
        assert!(e.abs_v <= 2e-15 && e.abs_g <= 1e-14, "{}: {e:?}", c.id);
        assert!(
            e.scaled_v <= 1e-12 && e.scaled_g <= 1e-12,
            "{}: {e:?}",
            c.id
        );
        let entry = by.entry(c.kernel.info().name.to_string()).or_default();
        entry.0.push(e.scaled_v);
        entry.1.push(e.scaled_g);
    }
    // Only the B-splines (cubic, quintic) have breakpoint circles inside the support.
    let kernels = if category == "breakpoint" { 2 } else { 6 };
    assert_eq!(by.len(), kernels, "{category}: every kernel has cases");
    for (k, (mut v, mut g)) in by {
        v.sort_by(f64::total_cmp);
        g.sort_by(f64::total_cmp);
        let (mv, mg) = (v[v.len() / 2], g[g.len() / 2]);
        assert!(
            mv <= 1e-15 && mg <= 1e-15,
            "{category}/{k}: medians {mv:e} {mg:e}"
        );
    }
}

macro_rules! traps {
    ($($name:ident => $category:literal),* $(,)?) => {
        $(
            #[doc = concat!("The `", $category, "` trap of docs/design.md §3, on the fixtures.")]
            #[test]
            fn $name() {
                trap($category);
            }
        )*
    };
}

traps! {
    vertex_on_the_support_circle => "vertex_on_circle",
    tangent_and_grazing_edges => "tangent",
    particle_on_a_vertex => "origin_on_vertex",
    particle_on_an_edge => "origin_on_edge",
    particle_near_an_edge => "origin_near_edge",
    tiny_triangles => "tiny",
    slivers_and_zero_area => "degenerate",
    huge_triangles => "huge",
    breakpoint_circles => "breakpoint",
    large_coordinates_small_h => "far_coords",
    scaled_configurations => "scaled",
    triangles_containing_the_support => "contains_disc",
}
