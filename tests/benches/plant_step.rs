//! fmi2DoStep of the F-4E Aircraft FMU at a fixed step through the C ABI,
//! against the same update `x <- Phi x + Psi u` done in process (with the
//! dynamic matrices the FMU uses, and with fixed-size 4x4 ones).
//!
//! Needs `target/fmu/Aircraft.fmu` (`cargo xtask fmu`). The fmpy peer,
//! `tests/python/bench_fmpy_step.py`, times fmpy's ctypes doStep loop on the
//! same FMU; BENCHMARKS.md has the command that runs both.

use criterion::{criterion_group, criterion_main, Criterion};
use master::import::Fmu;
use nalgebra::{DMatrix, DVector, Matrix4, Matrix4x2, Vector2, Vector4};
use std::hint::black_box;
use std::path::PathBuf;

fn fmu_path() -> PathBuf {
    std::env::var_os("DFC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"))
        .join("Aircraft.fmu")
}

fn benches(c: &mut Criterion) {
    let h = 0.0005;
    let fmu =
        Fmu::open(&fmu_path()).unwrap_or_else(|e| panic!("{e} (run `cargo xtask fmu` first)"));
    let eta = fmu
        .description
        .model_variables
        .iter()
        .find(|v| v.name == "eta")
        .map(|v| v.value_reference)
        .unwrap_or(0);
    let mut inst = fmu
        .instantiate("bench", false)
        .unwrap_or_else(|e| panic!("{e}"));
    let init = inst
        .setup_experiment(0.0, None)
        .and_then(|()| inst.enter_initialization_mode())
        .and_then(|()| inst.exit_initialization_mode())
        .and_then(|()| inst.set_real(&[eta], &[0.001]));
    init.unwrap_or_else(|e| panic!("{e}"));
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

criterion_group!(plant, benches);
criterion_main!(plant);
