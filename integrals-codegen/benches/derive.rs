//! What one `kernel!` expansion costs at compile time: `derive` (validation, exact
//! normalisation, every edge antiderivative, each verified by differentiation) then `render`
//! (rounding and Rust tokens), per built-in kernel. Issue 2 requires < 1 s for the largest.
//!
//! Run with `cargo bench -p integrals-codegen --bench derive`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use integrals_codegen::rational::{q, qi};
use integrals_codegen::{derive, render, EmitOptions, KernelSpec, PieceSpec};
use std::hint::black_box;

/// A piece: `(from, to, text)` with breakpoints as `(numerator, denominator)`.
type Piece<'a> = ((i64, i64), (i64, i64), &'a str);

/// The six built-in kernels, texts as in `integrals/src/kernels/*.rs`.
fn builtins() -> Vec<KernelSpec> {
    let piecewise = |name: &str, pieces: &[Piece]| KernelSpec {
        type_name: name.to_string(),
        name: name.to_lowercase(),
        docs: Vec::new(),
        pieces: pieces
            .iter()
            .map(|&((a, b), (c, d), text)| PieceSpec {
                from: q(a, b),
                to: q(c, d),
                text: text.to_string(),
            })
            .collect(),
    };
    vec![
        KernelSpec::single("Wendland2", "(1 - q)^4 (1 + 4q)"),
        KernelSpec::single("Wendland4", "(1 - q)^6 (1 + 6q + 35/3 q^2)"),
        KernelSpec::single("Wendland6", "(1 - q)^8 (1 + 8q + 25q^2 + 32q^3)"),
        piecewise(
            "Cubic",
            &[
                ((0, 1), (1, 2), "(1 - q)^3 - 4(1/2 - q)^3"),
                ((1, 2), (1, 1), "(1 - q)^3"),
            ],
        ),
        piecewise(
            "Quintic",
            &[
                ((0, 1), (1, 3), "(1 - q)^5 - 6(2/3 - q)^5 + 15(1/3 - q)^5"),
                ((1, 3), (2, 3), "(1 - q)^5 - 6(2/3 - q)^5"),
                ((2, 3), (1, 1), "(1 - q)^5"),
            ],
        ),
        KernelSpec::single("Poly6", "(1 - q^2)^3"),
    ]
}

fn bench_expand(c: &mut Criterion) {
    let opts = EmitOptions::default();
    let mut group = c.benchmark_group("derive_render");
    for spec in builtins() {
        assert!(spec.pieces.last().is_some_and(|p| p.to == qi(1)));
        group.bench_with_input(BenchmarkId::from_parameter(&spec.name), &spec, |b, spec| {
            b.iter(|| {
                let plan = derive(black_box(spec)).expect("a built-in kernel is valid");
                render(&plan, &opts)
            })
        });
    }
    group.finish();
    // The parts separately, for the largest kernels.
    let mut group = c.benchmark_group("parts");
    for spec in builtins()
        .into_iter()
        .filter(|s| s.name == "quintic" || s.name == "wendland6")
    {
        group.bench_with_input(BenchmarkId::new("derive", &spec.name), &spec, |b, spec| {
            b.iter(|| derive(black_box(spec)).expect("valid"))
        });
        let plan = derive(&spec).expect("valid");
        group.bench_with_input(BenchmarkId::new("render", &spec.name), &plan, |b, plan| {
            b.iter(|| render(black_box(plan), &opts))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_expand);
criterion_main!(benches);
