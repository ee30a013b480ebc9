//! Criterion benches of the closed forms: every built-in kernel through `integrate`, and every
//! entry point (both precisions) for `wendland4`, in each geometric situation of the report's
//! suite (outside the support, fully inside, straddling the circle, containing the support,
//! particle on an edge). Fixed seeds; each bench loops over a batch of 16 cases (throughput is
//! per case). Short by default: `cargo bench -p integrals` runs in about two minutes.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use integrals::kernels::BuiltIn;
use integrals::math::{Point, Real};
use integrals::report::suite::{geometries, SITUATIONS};
use integrals::{with_builtin, Kernel, Precision, Triangle};
use std::hint::black_box;
use std::time::Duration;

const BATCH: usize = 16;
const SEED: u64 = 0xbe9c_4e55;

type Geometry = (Triangle, Point, Real);

fn cases(situation: &str) -> Vec<Geometry> {
    geometries(situation, BATCH, SEED)
}

fn full<K: Kernel>(cases: &[Geometry], p: Precision) {
    for (t, x, h) in cases {
        let _ = black_box(integrals::integrate_with::<K>(
            black_box(t),
            black_box(*x),
            black_box(*h),
            p,
        ));
    }
}

fn value<K: Kernel>(cases: &[Geometry], p: Precision) {
    for (t, x, h) in cases {
        let _ = black_box(integrals::value_with::<K>(
            black_box(t),
            black_box(*x),
            black_box(*h),
            p,
        ));
    }
}

fn gradient<K: Kernel>(cases: &[Geometry], p: Precision) {
    for (t, x, h) in cases {
        let _ = black_box(integrals::value_and_gradient_with::<K>(
            black_box(t),
            black_box(*x),
            black_box(*h),
            p,
        ));
    }
}

/// All kernels, the full barycentric set, `Precision::Exact`.
fn all_kernels(c: &mut Criterion) {
    for s in SITUATIONS {
        let cases = cases(s);
        let mut g = c.benchmark_group(format!("integrate/{s}"));
        g.throughput(Throughput::Elements(BATCH as u64));
        for k in BuiltIn::ALL {
            g.bench_with_input(
                BenchmarkId::new(k.info().name, "exact"),
                &cases,
                |b, cs| with_builtin!(k, K => b.iter(|| full::<K>(cs, Precision::Exact))),
            );
        }
        g.finish();
    }
}

/// `wendland4`: every entry point in both precisions.
fn wendland4_entries(c: &mut Criterion) {
    type K = integrals::kernels::Wendland4;
    for s in SITUATIONS {
        let cases = cases(s);
        let mut g = c.benchmark_group(format!("wendland4/{s}"));
        g.throughput(Throughput::Elements(BATCH as u64));
        for (pname, p) in [("exact", Precision::Exact), ("fast", Precision::Fast)] {
            g.bench_with_input(BenchmarkId::new("value", pname), &cases, |b, cs| {
                b.iter(|| value::<K>(cs, p))
            });
            g.bench_with_input(BenchmarkId::new("gradient", pname), &cases, |b, cs| {
                b.iter(|| gradient::<K>(cs, p))
            });
            g.bench_with_input(BenchmarkId::new("full", pname), &cases, |b, cs| {
                b.iter(|| full::<K>(cs, p))
            });
        }
        g.finish();
    }
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(700))
}

criterion_group! {
    name = kernels;
    config = config();
    targets = all_kernels, wendland4_entries
}
criterion_main!(kernels);
