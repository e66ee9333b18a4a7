//! The one variable table of the Aircraft FMU. It is built from a validated
//! [`Plant`] and is the source of BOTH the modelDescription.xml (through
//! [`description`]) and the get/set dispatch (each entry's [`Slot`] says
//! where its value lives), so the two cannot disagree.
//!
//! Value references: Reals are numbered in table order from 0 (inputs,
//! outputs, then the parameters `A[i,j]`, `B[i,j]`, `C[i,j]`, `D[i,j]`,
//! `x0[i]`, and with noise `B_N[i,j]`, `Qc[i,j]`); the noise seed is the
//! Integer 0. Indices in names are 1-based, as FMI structured names are.

use fmi2::description::{
    Causality, Initial, ModelDescription, RealAttributes, ScalarVariable, Unknown, Variability,
    VariableKind,
};

use crate::config::{Channel, Plant};

/// Which matrix a parameter belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Matrix {
    /// State matrix.
    A,
    /// Input matrix.
    B,
    /// Output matrix.
    C,
    /// Feedthrough.
    D,
    /// Noise input matrix.
    BN,
    /// Noise intensity.
    Qc,
}

/// Where a variable's value lives in the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Input `i`.
    Input(usize),
    /// Output `i`.
    Output(usize),
    /// Entry `(i, j)` of a matrix (0-based).
    Entry(Matrix, usize, usize),
    /// Initial state entry `i`.
    X0(usize),
    /// The noise seed.
    Seed,
}

/// One row of the table.
#[derive(Debug, Clone)]
pub struct Entry {
    /// The FMI variable.
    pub variable: ScalarVariable,
    /// Where its value lives.
    pub slot: Slot,
}

#[allow(clippy::too_many_arguments)]
fn real(
    name: String,
    vr: u32,
    description: Option<String>,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    unit: Option<&Channel>,
    start: Option<f64>,
) -> ScalarVariable {
    ScalarVariable {
        name,
        value_reference: vr,
        description,
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant: None,
        kind: VariableKind::Real {
            declared_type: None,
            attributes: RealAttributes {
                unit: unit.and_then(|c| c.unit.clone()),
                display_unit: unit.and_then(|c| c.display_unit.clone()),
                ..RealAttributes::default()
            },
            start,
            derivative: None,
            reinit: false,
        },
    }
}

fn parameter(name: String, vr: u32, description: String, value: f64) -> ScalarVariable {
    real(
        name,
        vr,
        Some(description),
        Causality::Parameter,
        Variability::Fixed,
        Some(Initial::Exact),
        None,
        Some(value),
    )
}

/// Appends the structured parameters of one matrix.
fn push_matrix(
    out: &mut Vec<Entry>,
    vr: &mut u32,
    m: Matrix,
    name: &str,
    what: &str,
    mat: &sampled_data::DMatrix<f64>,
) {
    for (variable, (i, j)) in
        fmi2::description::matrix_parameters(name, what, mat.nrows(), mat.ncols(), *vr, |i, j| {
            mat[(i, j)]
        })
    {
        out.push(Entry {
            variable,
            slot: Slot::Entry(m, i, j),
        });
    }
    *vr += mat.len() as u32;
}

/// Builds the table for a validated plant.
pub fn table(plant: &Plant) -> Vec<Entry> {
    let cfg = &plant.config;
    let sys = &plant.system;
    let mut out: Vec<Entry> = Vec::new();
    let mut vr = 0u32;
    let push =
        |out: &mut Vec<Entry>, v: ScalarVariable, slot: Slot| out.push(Entry { variable: v, slot });
    for (i, c) in cfg.inputs.iter().enumerate() {
        push(
            &mut out,
            real(
                c.name.clone(),
                vr,
                c.description.clone(),
                Causality::Input,
                Variability::Continuous,
                None,
                Some(c),
                Some(0.0),
            ),
            Slot::Input(i),
        );
        vr += 1;
    }
    for (i, c) in cfg.outputs.iter().enumerate() {
        push(
            &mut out,
            real(
                c.name.clone(),
                vr,
                c.description.clone(),
                Causality::Output,
                Variability::Continuous,
                Some(Initial::Calculated),
                Some(c),
                None,
            ),
            Slot::Output(i),
        );
        vr += 1;
    }
    let mats: [(Matrix, &str, &sampled_data::DMatrix<f64>, &str); 4] = [
        (Matrix::A, "A", sys.a(), "state matrix"),
        (Matrix::B, "B", sys.b(), "input matrix"),
        (Matrix::C, "C", sys.c(), "output matrix"),
        (Matrix::D, "D", sys.d(), "feedthrough matrix"),
    ];
    for (m, name, mat, what) in mats {
        push_matrix(&mut out, &mut vr, m, name, what, mat);
    }
    for (i, s) in cfg.states.iter().enumerate() {
        let mut v = parameter(
            format!("x0[{}]", i + 1),
            vr,
            format!("initial value of state {} ({})", i + 1, s.name),
            plant.x0[i],
        );
        if let VariableKind::Real { attributes, .. } = &mut v.kind {
            attributes.unit = s.unit.clone();
        }
        push(&mut out, v, Slot::X0(i));
        vr += 1;
    }
    if let Some((bn, qc, seed)) = &plant.noise {
        push_matrix(
            &mut out,
            &mut vr,
            Matrix::BN,
            "B_N",
            "noise input matrix",
            bn,
        );
        push_matrix(&mut out, &mut vr, Matrix::Qc, "Qc", "noise intensity", qc);
        push(
            &mut out,
            ScalarVariable {
                name: "seed".to_string(),
                value_reference: 0,
                description: Some("seed of the process-noise generator".to_string()),
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Integer {
                    declared_type: None,
                    quantity: None,
                    min: Some(0),
                    max: None,
                    start: Some(*seed as i32),
                },
            },
            Slot::Seed,
        );
    }
    out
}

/// The modelDescription of a validated plant, GUID included.
pub fn description(plant: &Plant, entries: &[Entry]) -> ModelDescription {
    let cfg = &plant.config;
    let sys = &plant.system;
    let n_in = cfg.inputs.len();
    // Outputs depend directly on the inputs with a non-zero D entry; the
    // indices are 1-based positions in the variable list (inputs first).
    let outputs: Vec<Unknown> = entries
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match e.slot {
            Slot::Output(i) => Some(Unknown {
                index: k as u32 + 1,
                dependencies: Some(
                    (0..n_in)
                        .filter(|&j| sys.d()[(i, j)] != 0.0)
                        .map(|j| j as u32 + 1)
                        .collect(),
                ),
                dependencies_kind: None,
            }),
            _ => None,
        })
        .collect();
    fmi2::slave::Parts {
        name: cfg.name.clone(),
        description: cfg.description.clone(),
        units: plant.units.clone(),
        variables: entries.iter().map(|e| e.variable.clone()).collect(),
        outputs,
        stop_time: cfg.stop_time,
        step: Some(cfg.step),
        // A continuous model: any grid holds it exactly.
        sampling: Vec::new(),
    }
    .build()
}
