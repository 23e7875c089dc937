//! Speed of `check` (parse + check + lower), and of parsing alone, on generated graphs
//! of 1,000 and 10,000 control nodes: both should grow about linearly.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use egc::check::{check_file, check_source};
use egc_syntax::testgen;

fn bench_check(c: &mut Criterion) {
    let mut group = c.benchmark_group("check");
    group.sample_size(10);
    for n in [1_000usize, 10_000] {
        let source = testgen::graph(n);
        // The generated graph must be valid, or the benchmark measures error paths.
        let checked = check_source(&source);
        assert!(
            checked.diagnostics.is_empty(),
            "{:?}",
            checked.diagnostics.first()
        );
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("parse+check+lower", n), &source, |b, s| {
            b.iter(|| check_source(s))
        });
        // The checker's own share: the same on an already parsed file.
        let file = egc::syntax::parse(&source);
        group.bench_with_input(BenchmarkId::new("check+lower", n), &file, |b, f| {
            b.iter(|| check_file(f, None))
        });
    }
    group.finish();
}

fn bench_parse(c: &mut Criterion) {
    let mut group = c.benchmark_group("parse");
    group.sample_size(10);
    for n in [1_000usize, 10_000] {
        let source = testgen::graph(n);
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("parse", n), &source, |b, s| {
            b.iter(|| egc::syntax::parse(s))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_check, bench_parse);
criterion_main!(benches);
