//! fmi2DoStep of the case-study FMUs through the C ABI, each against the
//! same computation done in process in the same run:
//! - the Aircraft at a fixed step vs `x <- Phi x + Psi u` (with the dynamic
//!   matrices the FMU uses, and with fixed-size 4x4 ones);
//! - the ADC (4 channels, 12 bits) vs the core quantiser on 4 values;
//! - one frame of the MultirateController vs the law's two products.
//!
//! Needs the FMUs in `target/fmu` (`cargo xtask fmu`). The fmpy peer,
//! `tests/python/bench_fmpy_step.py`, times fmpy's ctypes doStep loop on the
//! same FMU; BENCHMARKS.md has the command that runs both.

use criterion::{criterion_group, criterion_main, Criterion};
use master::import::Fmu;
use nalgebra::{DMatrix, DVector, Matrix4, Matrix4x2, Vector2, Vector4};
use std::hint::black_box;
use std::path::PathBuf;

fn fmu_path(name: &str) -> PathBuf {
    std::env::var_os("DFC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"))
        .join(name)
}

fn converters(c: &mut Criterion) {
    use sampled_data::quantise::{Overflow, Quantiser, Rounding};
    let h = 0.0125;
    let adc = Fmu::open(&fmu_path("ADC.fmu"))
        .unwrap_or_else(|e| panic!("{e} (run `cargo xtask fmu` first)"));
    let mut inst = integration_tests::started(&adc, "bench");
    let vrs: Vec<u32> = ["u", "w", "q", "theta"]
        .iter()
        .map(|n| {
            adc.description
                .model_variables
                .iter()
                .find(|v| v.name == *n)
                .map(|v| v.value_reference)
                .unwrap_or(0)
        })
        .collect();
    inst.set_real(&vrs, &[1.0, -3.0, 0.1, 0.05])
        .unwrap_or_else(|e| panic!("{e}"));
    let mut t = 0.0;
    c.bench_function("adc_do_step_4_channels/c_abi", |b| {
        b.iter(|| {
            inst.do_step(black_box(t), h)
                .unwrap_or_else(|e| panic!("{e}"));
            t += h;
        })
    });
    let qs: Vec<Quantiser> = [(-50.0, 50.0), (-100.0, 100.0), (-2.0, 2.0), (-1.0, 1.0)]
        .iter()
        .map(|&(lo, hi)| {
            Quantiser::new(12, lo, hi, Rounding::Nearest, Overflow::Saturate)
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    let x = [1.0, -3.0, 0.1, 0.05];
    let mut held = [0.0; 4];
    c.bench_function("adc_do_step_4_channels/in_process", |b| {
        b.iter(|| {
            for ((q, v), o) in qs.iter().zip(black_box(&x)).zip(held.iter_mut()) {
                *o = q.quantise(*v).map(|s| s.value).unwrap_or(0.0);
            }
        })
    });
    black_box(held);

    let ctrl = Fmu::open(&fmu_path("MultirateController.fmu")).unwrap_or_else(|e| panic!("{e}"));
    let mut inst = integration_tests::started(&ctrl, "bench");
    let ins: Vec<u32> = ["u", "w", "q", "theta", "eta_cmd"]
        .iter()
        .map(|n| {
            ctrl.description
                .model_variables
                .iter()
                .find(|v| v.name == *n)
                .map(|v| v.value_reference)
                .unwrap_or(0)
        })
        .collect();
    inst.set_real(&ins, &[1.0, -3.0, 0.1, 0.05, 0.1])
        .unwrap_or_else(|e| panic!("{e}"));
    let mut t = 0.0;
    c.bench_function("controller_frame/c_abi", |b| {
        b.iter(|| {
            inst.do_step(black_box(t), h)
                .unwrap_or_else(|e| panic!("{e}"));
            t += h;
        })
    });
    let h1 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let h2 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.034, -1.27, 0.23, 0.0, 0.0, 0.0]);
    let g2 = DMatrix::<f64>::identity(2, 2);
    let (y, v) = (
        DVector::from_vec(vec![1.0, -3.0, 0.1, 0.05]),
        DVector::from_vec(vec![0.1, 0.0]),
    );
    let (mut c1, mut c2, mut u) = (DVector::zeros(2), DVector::zeros(2), DVector::zeros(2));
    let mut frame = 0usize;
    c.bench_function("controller_frame/in_process", |b| {
        b.iter(|| {
            c1.gemv(-1.0, black_box(&h1), &y, 0.0);
            if frame.is_multiple_of(4) {
                c2.gemv(1.0, &g2, &v, 0.0);
                c2.gemv(-1.0, &h2, &y, 1.0);
            }
            u.copy_from(&c1);
            u += &c2;
            frame += 1;
        })
    });
    black_box(u);
}

fn benches(c: &mut Criterion) {
    let h = 0.0005;
    let fmu = Fmu::open(&fmu_path("Aircraft.fmu"))
        .unwrap_or_else(|e| panic!("{e} (run `cargo xtask fmu` first)"));
    let eta = fmu
        .description
        .model_variables
        .iter()
        .find(|v| v.name == "eta")
        .map(|v| v.value_reference)
        .unwrap_or(0);
    let mut inst = integration_tests::started(&fmu, "bench");
    inst.set_real(&[eta], &[0.001])
        .unwrap_or_else(|e| panic!("{e}"));
    let mut t = 0.0;
    c.bench_function("plant_do_step/c_abi", |b| {
        b.iter(|| {
            // The status is checked, as a master would.
            inst.do_step(black_box(t), h)
                .unwrap_or_else(|e| panic!("{e}"));
            t += h;
        })
    });

    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0, 0.0,
            1.0, 0.0,
        ],
    );
    let bm = DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]);
    let (phi, psi) = sampled_data::c2d::phi_psi(&a, &bm, h).unwrap_or_else(|e| panic!("{e}"));
    let (mut x, mut tmp, u) = (
        DVector::<f64>::zeros(4),
        DVector::<f64>::zeros(4),
        DVector::from_vec(vec![0.001, 0.0]),
    );
    c.bench_function("plant_do_step/in_process_dynamic", |b| {
        b.iter(|| {
            tmp.gemv(1.0, black_box(&phi), &x, 0.0);
            tmp.gemv(1.0, black_box(&psi), &u, 1.0);
            std::mem::swap(&mut x, &mut tmp);
        })
    });
    let phi4 = Matrix4::from_iterator(phi.iter().copied());
    let psi4 = Matrix4x2::from_iterator(psi.iter().copied());
    let (mut x4, u2) = (Vector4::zeros(), Vector2::new(0.001, 0.0));
    c.bench_function("plant_do_step/in_process_fixed", |b| {
        b.iter(|| x4 = black_box(&phi4) * x4 + black_box(&psi4) * u2)
    });
    black_box((x, x4));
}

/// The same FMU's step as FMI 2.0 and as FMI 3.0 (the archives of
/// `target/fmu` and `target/fmu/fmi3`: one binary, both standards),
/// through our importer, side by side: what a step costs a master in
/// either standard.
fn standards(c: &mut Criterion) {
    for (name, h, inputs) in [
        ("Aircraft", 0.0005, &["eta"][..]),
        ("ADC", 0.0125, &["u", "w", "q", "theta"][..]),
        (
            "MultirateController",
            0.0125,
            &["u", "w", "q", "theta", "eta_cmd"][..],
        ),
    ] {
        for (standard, dir) in [("fmi2", ""), ("fmi3", "fmi3/")] {
            let fmu = Fmu::open(&fmu_path(&format!("{dir}{name}.fmu")))
                .unwrap_or_else(|e| panic!("{e} (run `cargo xtask fmu` first)"));
            let vrs = fmu
                .value_references(inputs)
                .unwrap_or_else(|e| panic!("{e}"));
            let mut inst = integration_tests::started(&fmu, "bench");
            let values: Vec<f64> = (0..vrs.len()).map(|k| 0.01 * (k + 1) as f64).collect();
            inst.set_real(&vrs, &values)
                .unwrap_or_else(|e| panic!("{e}"));
            let mut t = 0.0;
            c.bench_function(&format!("standard_do_step/{name}_{standard}"), |b| {
                b.iter(|| {
                    inst.do_step(black_box(t), h)
                        .unwrap_or_else(|e| panic!("{e}"));
                    t += h;
                })
            });
        }
    }
}

/// The FMU's own cost of a step in each standard, without an importer:
/// fmi2DoStep and fmi3DoStep called raw on one binary (the Aircraft's,
/// loaded once, instantiated once per standard).
fn raw_standards(c: &mut Criterion) {
    use fmi2::types::*;
    use fmi3::types::*;
    let h = 0.0005;
    let v2 = Fmu::open(&fmu_path("Aircraft.fmu")).unwrap_or_else(|e| panic!("{e}"));
    let inst2 = integration_tests::started(&v2, "raw2");
    let do_step2 = v2.api().do_step;
    let c2 = inst2.raw();
    let mut t = 0.0;
    c.bench_function("raw_do_step/Aircraft_fmi2", |b| {
        b.iter(|| {
            // SAFETY: a live, initialised instance of this binary.
            let s = unsafe { do_step2(c2, black_box(t), h, fmi2False) };
            assert!(s == fmi2Status::fmi2OK);
            t += h;
        })
    });
    let v3 = Fmu::open(&fmu_path("fmi3/Aircraft.fmu")).unwrap_or_else(|e| panic!("{e}"));
    let resources = v3.resources();
    let binary = resources
        .join("../binaries")
        .join(master::import::HOST_TUPLE)
        .join("Aircraft.so");
    // SAFETY: our own FMU binary, already loaded by the importer.
    let lib = unsafe { libloading::Library::new(&binary) }.unwrap_or_else(|e| panic!("{e}"));
    // SAFETY: each symbol taken at the standard's type.
    let (instantiate, enter, exit, do_step3, free) = unsafe {
        (
            *lib.get::<fmi3::functions::fmi3InstantiateCoSimulationTYPE>(
                b"fmi3InstantiateCoSimulation",
            )
            .unwrap_or_else(|e| panic!("{e}")),
            *lib.get::<fmi3::functions::fmi3EnterInitializationModeTYPE>(
                b"fmi3EnterInitializationMode",
            )
            .unwrap_or_else(|e| panic!("{e}")),
            *lib.get::<fmi3::functions::fmi3ExitInitializationModeTYPE>(
                b"fmi3ExitInitializationMode",
            )
            .unwrap_or_else(|e| panic!("{e}")),
            *lib.get::<fmi3::functions::fmi3DoStepTYPE>(b"fmi3DoStep")
                .unwrap_or_else(|e| panic!("{e}")),
            *lib.get::<fmi3::functions::fmi3FreeInstanceTYPE>(b"fmi3FreeInstance")
                .unwrap_or_else(|e| panic!("{e}")),
        )
    };
    let token = std::ffi::CString::new(v3.description.guid.clone()).unwrap_or_default();
    let path = std::ffi::CString::new(format!("{}/", resources.display())).unwrap_or_default();
    // SAFETY: valid strings; no log callback (FMI 3.0 allows none).
    let c3 = unsafe {
        instantiate(
            c"raw3".as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            fmi3False,
            fmi3False,
            fmi3False,
            fmi3False,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!c3.is_null());
    // SAFETY: a live instance.
    unsafe {
        assert!(enter(c3, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3Status::fmi3OK);
        assert!(exit(c3) == fmi3Status::fmi3OK);
    }
    let mut t = 0.0;
    let (mut e, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    c.bench_function("raw_do_step/Aircraft_fmi3", |b| {
        b.iter(|| {
            // SAFETY: a live, initialised instance; valid out-arguments.
            let s = unsafe {
                do_step3(
                    c3,
                    black_box(t),
                    h,
                    fmi3False,
                    &mut e,
                    &mut term,
                    &mut early,
                    &mut last,
                )
            };
            assert!(s == fmi3Status::fmi3OK);
            t += h;
        })
    });
    // SAFETY: freed once; the importer's own instances are its business.
    unsafe { free(c3) };
    drop(inst2);
}

criterion_group!(fmus, benches, converters, standards, raw_standards);
criterion_main!(fmus);
