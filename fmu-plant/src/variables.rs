//! The one variable table of the Aircraft FMU. It is built from a validated
//! [`Plant`] and is the source of BOTH the modelDescription.xml (through
//! [`description`]) and the get/set dispatch (each entry's [`Slot`] says
//! where its value lives), so the two cannot disagree.
//!
//! Value references: Reals are numbered in table order from 0 (inputs,
//! outputs, then the parameters `A[i,j]`, `B[i,j]`, `C[i,j]`, `D[i,j]`,
//! `x0[i]`, with noise `B_N[i,j]`, `Qc[i,j]`, then the continuous states
//! `x[i]` and their derivatives `der(x[i])`, which Model Exchange needs);
//! the noise seed is the Integer 0, last in the table. Indices in names are
//! 1-based, as FMI structured names are.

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
    /// Continuous state `i` (`x[i+1]`).
    State(usize),
    /// Its derivative (`der(x[i+1])`).
    Derivative(usize),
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
    if let Some((bn, qc, _)) = &plant.noise {
        push_matrix(
            &mut out,
            &mut vr,
            Matrix::BN,
            "B_N",
            "noise input matrix",
            bn,
        );
        push_matrix(&mut out, &mut vr, Matrix::Qc, "Qc", "noise intensity", qc);
    }
    // The continuous states and their derivatives (Model Exchange reads
    // them; Co-Simulation shows them too).
    let first_state = out.len() as u32 + 1;
    for (i, st) in cfg.states.iter().enumerate() {
        push(
            &mut out,
            real(
                format!("x[{}]", i + 1),
                vr,
                Some(format!("state {} ({})", i + 1, st.name)),
                Causality::Local,
                Variability::Continuous,
                Some(Initial::Calculated),
                Some(st),
                None,
            ),
            Slot::State(i),
        );
        vr += 1;
    }
    for (i, st) in cfg.states.iter().enumerate() {
        let mut v = real(
            format!("der(x[{}])", i + 1),
            vr,
            Some(format!("time derivative of state {} ({})", i + 1, st.name)),
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Calculated),
            None,
            None,
        );
        if let VariableKind::Real { derivative, .. } = &mut v.kind {
            *derivative = Some(first_state + i as u32);
        }
        push(&mut out, v, Slot::Derivative(i));
        vr += 1;
    }
    if let Some((_, _, seed)) = &plant.noise {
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
    // 1-based positions in the variable list: inputs first, states where
    // the table put them.
    let index_of = |want: Slot| {
        entries
            .iter()
            .position(|e| e.slot == want)
            .map_or(0, |k| k as u32 + 1)
    };
    // The knowns an unknown depends on: the inputs with a non-zero entry
    // of the feedthrough (D for outputs, B for derivatives), then the
    // states with a non-zero entry of C or A. A Co-Simulation master
    // reads only the inputs among them (the states are not its knowns).
    let deps = |x: &sampled_data::DMatrix<f64>, u: &sampled_data::DMatrix<f64>, i: usize| {
        let mut d: Vec<u32> = (0..n_in)
            .filter(|&j| u[(i, j)] != 0.0)
            .map(|j| j as u32 + 1)
            .collect();
        d.extend(
            (0..x.ncols())
                .filter(|&j| x[(i, j)] != 0.0)
                .map(|j| index_of(Slot::State(j))),
        );
        d
    };
    let unknown = |k: usize, dependencies: Vec<u32>| Unknown {
        index: k as u32 + 1,
        dependencies: Some(dependencies),
        dependencies_kind: None,
    };
    let outputs: Vec<Unknown> = entries
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match e.slot {
            Slot::Output(i) => Some(unknown(k, deps(sys.c(), sys.d(), i))),
            _ => None,
        })
        .collect();
    let derivatives: Vec<Unknown> = entries
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match e.slot {
            Slot::Derivative(i) => Some(unknown(k, deps(sys.a(), sys.b(), i))),
            _ => None,
        })
        .collect();
    let states: Vec<u32> = (0..sys.states())
        .map(|i| index_of(Slot::State(i)))
        .collect();
    fmi_export::Parts {
        name: cfg.name.clone(),
        description: cfg.description.clone(),
        units: plant.units.clone(),
        variables: entries.iter().map(|e| e.variable.clone()).collect(),
        outputs,
        stop_time: cfg.stop_time,
        step: Some(cfg.step),
        // A continuous model: any grid holds it exactly.
        sampling: Vec::new(),
        // A noisy plant is Co-Simulation only: its process noise is a
        // realisation drawn per communication step, exact in covariance
        // for that step (Van Loan), which an integrator of the master's
        // choosing cannot reproduce (white noise has no derivative to give
        // it); declaring Model Exchange would promise what it cannot do.
        model_exchange: plant.noise.is_none().then_some(fmi_export::MeParts {
            derivatives,
            initial_unknowns: states,
        }),
        clocks: Default::default(),
        scheduled_execution: false,
    }
    .build()
}
