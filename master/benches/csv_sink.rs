//! Writing result rows: the CSV sink's cost per value, for a row of 24
//! values like the case study's (time and 23 outputs of every size and
//! sign), into a file in the temporary directory, and (Unix) into
//! `/dev/null`: the file's time includes the disk's write-back of a file
//! that grows by gigabytes over the bench, the other is the writer's own
//! cost (formatting, the line, the 64 KiB buffer and its write calls).

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use master::cosim::{CsvSink, Sink};

fn bench(c: &mut Criterion) {
    let columns: Vec<String> = (0..23).map(|k| format!("c.v{k}")).collect();
    let path = std::env::temp_dir().join(format!("dfc-bench-{}.csv", std::process::id()));
    let mut sink = CsvSink::create(&path).unwrap();
    sink.header(&columns, &[]).unwrap();
    let mut row: Vec<f64> = (0..24)
        .map(|k| (k as f64 * 0.37 + 0.1).sin() * 10f64.powi(k % 7 - 3))
        .collect();
    let mut g = c.benchmark_group("csv_sink");
    g.throughput(Throughput::Elements(row.len() as u64));
    g.bench_function("row_of_24_values", |b| {
        b.iter(|| {
            row[0] += 0.0005;
            sink.row(&row, &[]).unwrap();
        })
    });
    sink.finish().unwrap();
    let _ = std::fs::remove_file(&path);
    if cfg!(unix) {
        let mut sink = CsvSink::create(std::path::Path::new("/dev/null")).unwrap();
        sink.header(&columns, &[]).unwrap();
        g.bench_function("row_of_24_values_to_dev_null", |b| {
            b.iter(|| {
                row[0] += 0.0005;
                sink.row(&row, &[]).unwrap();
            })
        });
        sink.finish().unwrap();
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
