//! Reading an input table as its header grows: 1 000, 10 000 and 100 000
//! signal columns over two rows. Linear reading keeps the ratio of
//! neighbouring sizes near 10 (the pairwise duplicate search it replaced
//! made a 100 000-column header take seconds: a ratio near 100).

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use master::table::InputTable;

fn table(columns: usize) -> String {
    let mut t = String::from("time");
    for k in 0..columns {
        t.push_str(&format!(",s{k}"));
    }
    for row in 0..2 {
        t.push('\n');
        t.push_str(&row.to_string());
        for _ in 0..columns {
            t.push_str(",0.5");
        }
    }
    t.push('\n');
    t
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("input_table_read");
    g.sample_size(20);
    for n in [1_000, 10_000, 100_000] {
        let text = table(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            b.iter(|| InputTable::parse("bench.csv", text).unwrap());
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
