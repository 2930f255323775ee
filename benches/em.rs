//! EM on LASA-sized data (the first 7 demos of the letter W, aligned to 1000 samples each,
//! D = 2) for K = 3, 6 and 10, from the time-bin initialisation to convergence. The throughput
//! is set to the fit's iteration count, so criterion's "elem/s" is EM iterations per second
//! (its inverse is the time per iteration). Data and settings: `benches/workload/mod.rs`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mkt_gmm::gmm::em;

mod workload;

fn em_fit(c: &mut Criterion) {
    let bytes = std::fs::read(workload::DEFAULT_LETTER).expect("data/letters/W.json");
    let set = mkt_gmm::import::import_bytes("W.json", &bytes).expect("the built-in letter imports");
    let set = workload::first_demos(&set, 7);
    let (_, samples) = workload::aligned(&set, 1000).expect("aligns");
    let params = workload::em_params(&samples);
    let mut group = c.benchmark_group("em_fit_7x1000");
    group.sample_size(10);
    for k in [3, 6, 10] {
        let (_, report) = em::fit(&samples, k, &params).expect("fits");
        eprintln!("K = {k}: {} iterations, converged: {}", report.iterations, report.converged);
        group.throughput(Throughput::Elements(report.iterations as u64));
        group.bench_with_input(BenchmarkId::from_parameter(k), &k, |b, &k| b.iter(|| black_box(em::fit(black_box(&samples), k, &params))));
    }
    group.finish();
}

criterion_group!(benches, em_fit);
criterion_main!(benches);
