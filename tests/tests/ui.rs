//! The `kernel!` macro's compile errors (a trybuild UI suite): each bad declaration is rejected
//! with a clear message on the offending tokens, never a panic. One folder per category under
//! `tests/ui/`; bless the `.stderr` files with `TRYBUILD=overwrite cargo test -p tests --test ui`.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.pass("ui/pass/*.rs");
    for category in [
        "not_polynomial",
        "not_vanishing",
        "jump",
        "breakpoints",
        "syntax",
        "not_normalisable",
        "crate_path",
        "laplacian",
    ] {
        t.compile_fail(format!("ui/{category}/*.rs"));
    }
}
