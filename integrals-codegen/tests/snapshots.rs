//! Snapshot tests of the generated code, formatted with prettyplease. Regenerate with
//! `UPDATE_SNAPSHOTS=1 cargo test -p integrals-codegen --test snapshots`.

use integrals_codegen::rational::qi;
use integrals_codegen::{derive, render, EmitOptions, KernelSpec, PieceSpec};
use std::path::PathBuf;

fn pretty(spec: &KernelSpec) -> String {
    let plan = derive(spec).expect("valid kernel");
    let tokens = render(&plan, &EmitOptions::default());
    let file: syn::File = syn::parse2(tokens).expect("generated code parses as a Rust file");
    prettyplease::unparse(&file)
}

fn check(name: &str, spec: &KernelSpec) {
    let text = pretty(spec);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots")
        .join(format!("{name}.rs.snap"));
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, &text).expect("write snapshot");
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        panic!("missing snapshot {path:?}; run with UPDATE_SNAPSHOTS=1 to create it")
    });
    assert!(
        expected == text,
        "generated code for {name} changed; review and bless with UPDATE_SNAPSHOTS=1"
    );
}

fn cubic() -> KernelSpec {
    KernelSpec {
        type_name: "Cubic".into(),
        name: "cubic".into(),
        docs: vec![" Cubic B-spline.".into()],
        pieces: vec![
            PieceSpec {
                from: qi(0),
                to: integrals_codegen::rational::q(1, 2),
                text: "(1-q)^3 - 4(1/2-q)^3".into(),
            },
            PieceSpec {
                from: integrals_codegen::rational::q(1, 2),
                to: qi(1),
                text: "(1-q)^3".into(),
            },
        ],
    }
}

#[test]
fn wendland2_snapshot() {
    check(
        "wendland2",
        &KernelSpec::single("Wendland2", "(1 - q)^4 (1 + 4q)"),
    );
}

#[test]
fn cubic_snapshot() {
    check("cubic", &cubic());
}

#[test]
fn rendering_is_deterministic() {
    let spec = cubic();
    let a = render(&derive(&spec).unwrap(), &EmitOptions::default()).to_string();
    let b = render(&derive(&spec).unwrap(), &EmitOptions::default()).to_string();
    assert_eq!(a, b);
}
