//! Criterion benches of the closed forms: every built-in kernel and the Gaussian `gaussian:2.5`
//! through `integrate`, and every entry point (both precisions) for `wendland4` and (its one
//! arithmetic) for the Gaussian, in each geometric situation of the report's suite (outside the
//! support, fully inside, straddling the circle, containing the support, particle on an edge;
//! for the Gaussian the same geometries, `h` a length scale). Fixed seeds; each bench loops
//! over a batch of 16 cases (throughput is per case). Short by default: `cargo bench -p
//! integrals` runs in about two and a half minutes.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use integrals::kernels::{BuiltIn, Gaussian};
use integrals::report::bench::{pass, BenchCase, Entry};
use integrals::report::rules::Compact;
use integrals::report::suite::{geometries, SITUATIONS};
use integrals::{with_builtin, Precision};
use std::time::Duration;

const BATCH: usize = 16;
const SEED: u64 = 0xbe9c_4e55;

/// The batch of `situation` (the `kernel` field is not read by [`pass`]).
fn cases(situation: &str) -> Vec<BenchCase> {
    geometries(situation, BATCH, SEED)
        .into_iter()
        .map(|(tri, x, h)| BenchCase {
            line: 0,
            kernel: BuiltIn::Wendland4.into(),
            tri,
            x,
            h,
        })
        .collect()
}

/// The Gaussian of the benches.
const GAUSSIAN: Gaussian = Gaussian::new(2.5);

/// All kernels, the full barycentric set, `Precision::Exact` (the Gaussian: its one arithmetic).
fn all_kernels(c: &mut Criterion) {
    for s in SITUATIONS {
        let cases = cases(s);
        let mut g = c.benchmark_group(format!("integrate/{s}"));
        g.throughput(Throughput::Elements(BATCH as u64));
        for k in BuiltIn::ALL {
            g.bench_with_input(BenchmarkId::new(k.info().name, "exact"), &cases, |b, cs| {
                with_builtin!(k, K => {
                    let k = Compact::<K>::default();
                    b.iter(|| pass(&k, cs, Entry::Full, Precision::Exact))
                })
            });
        }
        g.bench_with_input(
            BenchmarkId::new(GAUSSIAN.name(), "exact"),
            &cases,
            |b, cs| b.iter(|| pass(&GAUSSIAN, cs, Entry::Full, Precision::Exact)),
        );
        g.finish();
    }
}

/// `wendland4`: every entry point in both precisions.
fn wendland4_entries(c: &mut Criterion) {
    let k = Compact::<integrals::kernels::Wendland4>::default();
    for s in SITUATIONS {
        let cases = cases(s);
        let mut g = c.benchmark_group(format!("wendland4/{s}"));
        g.throughput(Throughput::Elements(BATCH as u64));
        for (pname, p) in [("exact", Precision::Exact), ("fast", Precision::Fast)] {
            for entry in Entry::ALL {
                g.bench_with_input(BenchmarkId::new(entry.name(), pname), &cases, |b, cs| {
                    b.iter(|| pass(&k, cs, entry, p))
                });
            }
        }
        g.finish();
    }
}

/// `gaussian:2.5`: every entry point.
fn gaussian_entries(c: &mut Criterion) {
    for s in SITUATIONS {
        let cases = cases(s);
        let mut g = c.benchmark_group(format!("{}/{s}", GAUSSIAN.name()));
        g.throughput(Throughput::Elements(BATCH as u64));
        for entry in Entry::ALL {
            g.bench_with_input(BenchmarkId::new(entry.name(), "exact"), &cases, |b, cs| {
                b.iter(|| pass(&GAUSSIAN, cs, entry, Precision::Exact))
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
    targets = all_kernels, wendland4_entries, gaussian_entries
}
criterion_main!(kernels);
