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
//! - 10^5 steps of one one-state FMU (the C fixture, its exact step
//!   with an exponential) through `System::run`, two rows recorded,
//!   against the bare C loop of fmi2GetReal and fmi2DoStep on the same
//!   binary (`fixtures/host/bare_loop.c`, compiled here): the difference
//!   is what the master adds per FMU and step on a whole run.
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
    // The FMI 2.0 system (tick counting, `dfc_master`), then the FMI 3.0
    // one: its converters and law clocked (Event Mode at every tick), and
    // with the law through Scheduled Execution.
    let fmi3 = fmu_dir().join("fmi3/CaseStudy.ssp");
    for (name, file, scheduled) in [
        ("dfc_master", &ssp, false),
        ("fmi3_clocked", &fmi3, false),
        ("fmi3_scheduled", &fmi3, true),
    ] {
        group.bench_function(name, |b| {
            b.iter_batched(
                || {
                    let mut opened = master::ssp::open(file)
                        .unwrap_or_else(|e| panic!("{e} (run `cargo xtask fmu`)"));
                    if scheduled {
                        opened
                            .system
                            .set_interface(
                                "controller",
                                master::cosim::Interface::ScheduledExecution,
                            )
                            .unwrap_or_else(|e| panic!("{e}"));
                    }
                    opened
                },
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
    }
    group.finish();
}

/// The bare C loop: its shared object, compiled from the fixture.
fn bare_loop_library(dir: &std::path::Path) -> PathBuf {
    let so = dir.join("bare_loop.so");
    let out = std::process::Command::new("gcc")
        .args([
            "-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared", "-I",
        ])
        .arg(integration_tests::official_headers())
        .arg(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/host/bare_loop.c"))
        .arg("-o")
        .arg(&so)
        .arg("-ldl")
        .output()
        .unwrap_or_else(|e| panic!("gcc: {e}"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    so
}

type BareLoop = unsafe extern "C" fn(
    *const std::ffi::c_char,
    *const std::ffi::c_char,
    *const std::ffi::c_char,
    f64,
    std::ffi::c_long,
    std::ffi::c_uint,
    *mut f64,
) -> std::ffi::c_int;

const ONE_FMU_STEPS: u32 = 100_000;

fn one_fmu(c: &mut Criterion) {
    let dir = integration_tests::scratch("bench-one-fmu");
    let so = integration_tests::compile_lag(&dir, "Lag", &[]);
    let fmu = dir.join("Lag.fmu");
    let description = integration_tests::lag_description();
    integration_tests::lag_archive(
        &fmu,
        &description,
        Some(std::fs::read(&so).unwrap_or_default()),
    );
    let h = 1e-5;
    let stop = h * f64::from(ONE_FMU_STEPS);
    let mut group = c.benchmark_group("one_fmu_100k_steps");
    group.sample_size(20);
    group.bench_function("dfc_system_run", |b| {
        let opts = RunOptions {
            start: 0.0,
            stop,
            step: Some(h),
            interval: Some(stop),
            mode: Mode::GaussSeidel,
            record: vec!["lag.signalOut".to_string()],
            initial: master::cosim::Initial::Propagated,
        };
        b.iter_batched(
            || {
                let mut s = System::new();
                s.add("lag", &fmu).unwrap_or_else(|e| panic!("{e}"));
                s
            },
            |mut s| {
                let mut sink = NullSink::default();
                s.run(&opts, &mut |_, _| {}, &mut sink)
                    .unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(sink.rows, 2);
                s
            },
            BatchSize::PerIteration,
        )
    });
    let lib_path = bare_loop_library(&dir);
    // SAFETY: our own fixture, compiled just now; `bare_loop` has the
    // signature of `BareLoop`.
    let lib = unsafe { libloading::Library::new(&lib_path) }.unwrap_or_else(|e| panic!("{e}"));
    // SAFETY: as above.
    let bare: libloading::Symbol<BareLoop> =
        unsafe { lib.get(b"bare_loop") }.unwrap_or_else(|e| panic!("{e}"));
    let guid = description
        .split("guid=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap_or_default()
        .to_string();
    let cstr = |s: &str| std::ffi::CString::new(s).unwrap_or_default();
    let (binary, uri, guid) = (
        cstr(&so.to_string_lossy()),
        cstr("file:///tmp"),
        cstr(&guid),
    );
    group.bench_function("bare_c_loop", |b| {
        b.iter(|| {
            let mut last = 0.0;
            // SAFETY: NUL-terminated strings and a valid pointer for the
            // output, all living across the call.
            let r = unsafe {
                bare(
                    binary.as_ptr(),
                    uri.as_ptr(),
                    guid.as_ptr(),
                    h,
                    std::ffi::c_long::from(ONE_FMU_STEPS),
                    101,
                    &mut last,
                )
            };
            assert_eq!(r, 0, "bare_loop failed at call {r}");
            black_box(last)
        })
    });
    group.finish();
}

criterion_group!(benches, overhead, case_study, one_fmu);
criterion_main!(benches);
