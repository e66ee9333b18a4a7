//! The Aircraft FMU as fmpy sees it: `fmpy validate` on the default FMU and
//! on one packaged from a non-default configuration, and `simulate_fmu`
//! with an elevator doublet against the core's exact discrete response.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::description::ModelDescription;
use integration_tests::{doublet, fmu_binaries, fmu_dir, run_python, scratch};
use sampled_data::c2d::phi_psi;
use sampled_data::DVector;

const SMALL: &str = r#"
name = "SmallPlant"
description = "A 3-state, 1-input plant with direct feedthrough"
step = 0.01
states = [{ name = "x1" }, { name = "x2", unit = "m/s" }, { name = "x3", unit = "rad", display_unit = "deg" }]
inputs = [{ name = "force", unit = "N" }]
outputs = [{ name = "pos", unit = "m" }, { name = "rate", unit = "rad/s", display_unit = "deg/s" }]
A = [[0.0, 1.0, 0.0], [-4.0, -0.8, 0.5], [0.0, 0.0, -3.0]]
B = [[0.0], [1.0], [2.0]]
C = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
D = [[0.0], [0.25]]
x0 = [0.1, 0.0, 0.0]
"#;

#[test]
fn fmpy_validate_accepts_the_default_and_a_non_default_plant() {
    let dir = scratch("validate");
    let cfg = dir.join("small.toml");
    std::fs::write(&cfg, SMALL).unwrap();
    let small = packaging::package_plant(Some(&cfg), None, &fmu_binaries(), &dir).unwrap();
    let aircraft = fmu_dir().join("Aircraft.fmu");
    let out = run_python(
        "fmpy_plant.py",
        &[
            "validate",
            aircraft.to_str().unwrap(),
            small.to_str().unwrap(),
        ],
    );
    assert_eq!(out, "", "fmpy found problems");
    // D != 0 only for (rate, force): rate depends directly on the input
    // (index 1), pos does not; for Model Exchange each output also depends
    // on the states C reads (pos on x[1], rate on x[3]).
    let fmu = master::import::Fmu::open(&small).unwrap();
    let d: &ModelDescription = &fmu.description;
    let deps: Vec<(String, Vec<u32>)> = d
        .model_structure
        .outputs
        .iter()
        .map(|u| {
            (
                d.model_variables[u.index as usize - 1].name.clone(),
                u.dependencies.clone().unwrap(),
            )
        })
        .collect();
    let x = |n: &str| d.index_of(n).unwrap();
    assert_eq!(
        deps,
        vec![
            ("pos".to_string(), vec![x("x[1]")]),
            ("rate".to_string(), vec![1, x("x[3]")])
        ]
    );
    // der(x) = A x + B u: der(x[2]) reads x[1], x[2], x[3] and the force.
    let der2 = d
        .model_structure
        .derivatives
        .iter()
        .find(|u| d.model_variables[u.index as usize - 1].name == "der(x[2])")
        .unwrap();
    assert_eq!(
        der2.dependencies.clone().unwrap(),
        vec![1, x("x[1]"), x("x[2]"), x("x[3]")]
    );
}

#[test]
fn fmpy_simulate_fmu_matches_the_exact_discrete_response() {
    let (a, b) = integration_tests::f4e_matrices();
    let dir = scratch("simulate");
    for h in [0.0005, 0.0125, 0.05] {
        let csv = dir.join(format!("h{h}.csv"));
        run_python(
            "fmpy_plant.py",
            &[
                "simulate",
                fmu_dir().join("Aircraft.fmu").to_str().unwrap(),
                &h.to_string(),
                csv.to_str().unwrap(),
            ],
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        // The reference from scipy's matrix exponential, not the core's.
        let (phi, psi) = integration_tests::scipy_zoh(h);
        let (p2, _) = phi_psi(&a, &b, h).unwrap();
        assert!((&p2 - &phi).amax() < 1e-12);
        // fmpy records the outputs at t_k, then sets the input of t_k
        // (after any jump at t_k) and steps: x(k+1) = Phi x(k) + Psi u(t_k).
        let mut x = DVector::<f64>::zeros(4);
        let mut reference = Vec::new();
        for k in 0..rows.len() {
            reference.push(x.clone());
            let u = DVector::from_vec(vec![doublet(k as f64 * h), 0.0]);
            x = &phi * &x + &psi * u;
        }
        let scale = reference.iter().map(|x| x.amax()).fold(0.0, f64::max);
        assert!(scale > 0.1, "the doublet must excite the plant");
        let mut worst: f64 = 0.0;
        for (k, (row, want)) in rows.iter().zip(&reference).enumerate() {
            assert!(
                (row[0] - k as f64 * h).abs() < 1e-9,
                "time stamps at h = {h}"
            );
            for i in 0..4 {
                worst = worst.max((row[i + 1] - want[i]).abs() / scale);
            }
        }
        assert!(worst < 1e-10, "h = {h}: relative difference {worst:e}");
        assert_eq!(rows.len(), (3.0 / h).round() as usize + 1);
    }
}
