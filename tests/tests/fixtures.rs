//! Agreement with the high-precision fixtures (`tests/data`, copied from `shared/fixtures`).

use std::collections::BTreeMap;
use tests::{errors, evaluate, load_fixtures, Errors};

fn table() -> BTreeMap<(String, String), (usize, Errors)> {
    let mut t: BTreeMap<(String, String), (usize, Errors)> = BTreeMap::new();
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
fn print_error_table() {
    for ((cat, k), (n, e)) in table() {
        println!(
            "{cat:<18} {k:<10} n={n:<4} absV={:.1e} absG={:.1e} scV={:.1e} scG={:.1e}",
            e.abs_v, e.abs_g, e.scaled_v, e.scaled_g
        );
    }
}
