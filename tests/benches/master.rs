//! The master's cost, each against its peer in the same run:
//! - one Gauss-Seidel communication step of a chain of 8 trivial FMUs (the
//!   C fixture built with `-DLAG_TRIVIAL`: its doStep only advances time)
//!   through `System::step`, against the same fmi2SetReal / fmi2GetReal /
//!   fmi2DoStep calls made directly on the instances: the difference is
//!   the master's overhead, per FMU and step;
//! - the 10 s F-4E case study (CaseStudy.ssp: 4 FMUs, 20 000 steps of
//!   0.5 ms, the plant's four states recorded at every step into a sink
//!   that keeps nothing), whose peer is the Python loop over fmpy's
//!   FMU2Slave in the same order, `tests/python/bench_fmpy_loop.py`.
//!
//! Needs `cargo xtask fmu` (the FMUs) and DFC_PYTHON (fmpy's headers for
//! the fixture); BENCHMARKS.md has the command.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use master::cosim::{Mode, NullSink, RunOptions, System};

fn fmu_dir() -> PathBuf {
    std::env::var_os("DFC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"))
}

const CHAIN: usize = 8;

fn trivial_lag() -> PathBuf {
    let dir = integration_tests::scratch("bench-trivial-lag");
    let so = integration_tests::compile_lag(&dir, "Lag", &["LAG_TRIVIAL"]);
    let fmu = dir.join("TrivialLag.fmu");
    integration_tests::lag_archive(
        &fmu,
        &integration_tests::lag_description(),
        Some(std::fs::read(so).unwrap_or_default()),
    );
    fmu
}

fn overhead(c: &mut Criterion) {
    let fmu = trivial_lag();
    let mut s = System::new();
    for i in 0..CHAIN {
        s.add(&format!("l{i}"), &fmu)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    for i in 1..CHAIN {
        s.connect(&format!("l{}.signalOut", i - 1), &format!("l{i}.signalIn"))
            .unwrap_or_else(|e| panic!("{e}"));
    }
    let input = s
        .add_input("cmd", &["l0.signalIn"])
        .unwrap_or_else(|e| panic!("{e}"));
    s.initialize(0.0).unwrap_or_else(|e| panic!("{e}"));
    s.set_input(input, 1.0);
    let h = 0.001;
    let mut t = 0.0;
    c.bench_function("gauss_seidel_step_8_trivial_fmus/system", |b| {
        b.iter(|| {
            s.step(black_box(t), h, Mode::GaussSeidel)
                .unwrap_or_else(|e| panic!("{e}"));
            t += h;
        })
    });

    // The same FFI calls without the master: the floor.
    let opened = master::import::Fmu::open(&fmu).unwrap_or_else(|e| panic!("{e}"));
    let mut insts: Vec<_> = (0..CHAIN)
        .map(|i| integration_tests::started(&opened, &format!("raw{i}")))
        .collect();
    let (vin, vout) = ([100u32], [101u32]);
    let mut t = 0.0;
    c.bench_function("gauss_seidel_step_8_trivial_fmus/raw_calls", |b| {
        b.iter(|| {
            let mut v = [1.0];
            for inst in insts.iter_mut() {
                inst.set_real(&vin, &v).unwrap_or_else(|e| panic!("{e}"));
                inst.get_real(&vout, &mut v)
                    .unwrap_or_else(|e| panic!("{e}"));
            }
            for inst in insts.iter_mut() {
                inst.do_step(black_box(t), h)
                    .unwrap_or_else(|e| panic!("{e}"));
            }
            t += h;
        })
    });
}

fn case_study(c: &mut Criterion) {
    let ssp = fmu_dir().join("CaseStudy.ssp");
    let opts = RunOptions {
        start: 0.0,
        stop: 10.0,
        step: Some(0.0005),
        interval: None,
        mode: Mode::GaussSeidel,
        record: ["plant.u", "plant.w", "plant.q", "plant.theta"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        initial: master::cosim::Initial::Propagated,
    };
    let mut group = c.benchmark_group("case_study_10s");
    group.sample_size(20);
    group.bench_function("dfc_master", |b| {
        b.iter_batched(
            || master::ssp::open(&ssp).unwrap_or_else(|e| panic!("{e} (run `cargo xtask fmu`)")),
            |mut opened| {
                let eta = opened.system.input_index("eta_cmd").unwrap_or(0);
                let mut sink = NullSink::default();
                opened
                    .system
                    .run(
                        &opts,
                        &mut |t, v| v[eta] = if t < 1.0 { 0.1 } else { 0.0 },
                        &mut sink,
                    )
                    .unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(sink.rows, 20_001);
                opened
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

criterion_group!(benches, overhead, case_study);
criterion_main!(benches);
