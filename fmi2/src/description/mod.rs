//! The modelDescription.xml of FMI 2.0 as data: a model of the whole
//! schema that matters to a master (units, types, log categories, default
//! experiment, variables, model structure, capability flags), a writer and
//! a reader. Writing then reading gives back the same value (tested).
//!
//! The reader keeps the line and column of every element, so an error in a
//! description written by another tool points at the offending place.
//!
//! This file holds the data model and the helpers that build parts of it;
//! `write.rs` the deterministic writer, `read.rs` the reader.

use std::str::FromStr;

use thiserror::Error;

pub mod access;
pub mod clocks;
pub mod codec;
pub mod read;
pub mod write;

/// Why a description could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("modelDescription.xml, line {line}, column {column}: {message}")]
pub struct ReadError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// `causality` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    /// Set before initialisation, fixed or tunable.
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the master.
    Input,
    /// Read by the master.
    Output,
    /// Internal, readable.
    Local,
    /// The independent variable (time).
    Independent,
}

/// `variability` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Set before initialisation only.
    Fixed,
    /// May change at event instants (between steps for Co-Simulation).
    Tunable,
    /// Changes only at events.
    Discrete,
    /// Changes continuously.
    Continuous,
}

/// `initial` of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    /// The start value is used as it is.
    Exact,
    /// The start value is a guess.
    Approx,
    /// Computed during initialisation.
    Calculated,
}

macro_rules! string_enum {
    ($t:ty, $what:literal, $($v:ident = $s:literal),+ $(,)?) => {
        impl $t {
            /// The attribute value of the schema.
            pub fn as_str(&self) -> &'static str {
                match self { $(Self::$v => $s),+ }
            }
        }
        impl FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($s => Ok(Self::$v),)+
                    _ => Err(format!("unknown {} '{}'", $what, s)),
                }
            }
        }
    };
}

string_enum!(
    Causality,
    "causality",
    Parameter = "parameter",
    CalculatedParameter = "calculatedParameter",
    Input = "input",
    Output = "output",
    Local = "local",
    Independent = "independent"
);
string_enum!(
    Variability,
    "variability",
    Constant = "constant",
    Fixed = "fixed",
    Tunable = "tunable",
    Discrete = "discrete",
    Continuous = "continuous"
);
string_enum!(
    Initial,
    "initial",
    Exact = "exact",
    Approx = "approx",
    Calculated = "calculated"
);

/// Kind of a dependency in the model structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DependencyKind {
    /// Depends linearly with a constant factor.
    Constant,
    /// Depends linearly with a factor fixed after initialisation.
    Fixed,
    /// Depends linearly with a tunable factor.
    Tunable,
    /// Depends linearly with a factor that changes at events.
    Discrete,
    /// Depends in any way.
    Dependent,
}

string_enum!(
    DependencyKind,
    "dependenciesKind",
    Constant = "constant",
    Fixed = "fixed",
    Tunable = "tunable",
    Discrete = "discrete",
    Dependent = "dependent"
);

/// The `<CoSimulation>` element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CoSimulation {
    /// Name of the binary, without extension.
    pub model_identifier: String,
    /// The FMU needs an external tool.
    pub needs_execution_tool: bool,
    /// Steps of any size are accepted.
    pub can_handle_variable_communication_step_size: bool,
    /// Input derivatives are used.
    pub can_interpolate_inputs: bool,
    /// Highest output derivative provided.
    pub max_output_derivative_order: u32,
    /// `fmi2DoStep` may return fmi2Pending (the schema's spelling).
    pub can_run_asynchronuously: bool,
    /// Only one instance per process.
    pub can_be_instantiated_only_once_per_process: bool,
    /// The master's allocator is never called.
    pub can_not_use_memory_management_functions: bool,
    /// `fmi2GetFMUstate` and `fmi2SetFMUstate` work.
    pub can_get_and_set_fmu_state: bool,
    /// FMU states can be serialized.
    pub can_serialize_fmu_state: bool,
    /// `fmi2GetDirectionalDerivative` works.
    pub provides_directional_derivative: bool,
    /// FMI 3.0 only (`hasEventMode`): the FMU can hand its events to the
    /// importer in Event Mode.
    pub has_event_mode: bool,
    /// FMI 3.0 only (`mightReturnEarlyFromDoStep`): fmi3DoStep may stop
    /// before the end of the step when the importer allows it.
    pub might_return_early_from_do_step: bool,
}

/// FMI 3.0's `<ScheduledExecution>` element: the FMU's input clocks are
/// model partitions the importer activates (fmi3ActivateModelPartition)
/// at their ticks, in priority order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScheduledExecution {
    /// Name of the binary, without extension.
    pub model_identifier: String,
    /// The FMU needs an external tool.
    pub needs_execution_tool: bool,
    /// Only one instance per process.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `fmi3GetFMUState` and `fmi3SetFMUState` work.
    pub can_get_and_set_fmu_state: bool,
    /// FMU states can be serialized.
    pub can_serialize_fmu_state: bool,
}

/// The `<ModelExchange>` element (read from other vendors' FMUs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelExchange {
    /// Name of the binary, without extension.
    pub model_identifier: String,
    /// The FMU needs an external tool.
    pub needs_execution_tool: bool,
    /// `fmi2CompletedIntegratorStep` need not be called.
    pub completed_integrator_step_not_needed: bool,
    /// Only one instance per process.
    pub can_be_instantiated_only_once_per_process: bool,
    /// The master's allocator is never called.
    pub can_not_use_memory_management_functions: bool,
    /// FMU state get/set works.
    pub can_get_and_set_fmu_state: bool,
    /// FMU states can be serialized.
    pub can_serialize_fmu_state: bool,
    /// Directional derivatives work.
    pub provides_directional_derivative: bool,
}

/// SI base-unit exponents and the conversion to them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BaseUnit {
    /// Exponents of kg, m, s, A, K, mol, cd, rad, in that order.
    pub exponents: [i32; 8],
    /// `value_in_base = factor * value + offset`.
    pub factor: f64,
    /// See `factor`.
    pub offset: f64,
}

/// The SI base units of `<BaseUnit>`, in the order of `BaseUnit::exponents`.
pub const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// A display unit of a unit: `display = factor * value + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    /// Its name, e.g. `deg`.
    pub name: String,
    /// Scale.
    pub factor: f64,
    /// Offset.
    pub offset: f64,
}

/// One `<Unit>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// Its name, e.g. `rad/s`.
    pub name: String,
    /// Its SI decomposition, if given.
    pub base_unit: Option<BaseUnit>,
    /// Display units.
    pub display_units: Vec<DisplayUnit>,
}

/// Attributes shared by Real variables and Real types.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RealAttributes {
    /// Physical quantity.
    pub quantity: Option<String>,
    /// Unit name.
    pub unit: Option<String>,
    /// Default display unit.
    pub display_unit: Option<String>,
    /// Whether the value is relative (offset of units ignored).
    pub relative_quantity: bool,
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
    /// Nominal value.
    pub nominal: Option<f64>,
    /// Whether the value may grow without bound.
    pub unbounded: bool,
}

/// What a `<SimpleType>` defines.
#[derive(Debug, Clone, PartialEq)]
pub enum TypeKind {
    /// A real type.
    Real(RealAttributes),
    /// An integer type.
    Integer {
        /// Physical quantity.
        quantity: Option<String>,
        /// Lower bound.
        min: Option<i32>,
        /// Upper bound.
        max: Option<i32>,
    },
    /// A boolean type.
    Boolean,
    /// A string type.
    String,
    /// An enumeration with its items `(name, value, description)`.
    Enumeration {
        /// Physical quantity.
        quantity: Option<String>,
        /// Items.
        items: Vec<(String, i32, Option<String>)>,
    },
}

/// One `<SimpleType>`.
#[derive(Debug, Clone, PartialEq)]
pub struct SimpleType {
    /// Its name.
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// What it is.
    pub kind: TypeKind,
}

/// One `<Category>` of `<LogCategories>`.
#[derive(Debug, Clone, PartialEq)]
pub struct LogCategory {
    /// Name passed to the logger and to `fmi2SetDebugLogging`.
    pub name: String,
    /// What it logs.
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DefaultExperiment {
    /// Start time.
    pub start_time: Option<f64>,
    /// Stop time.
    pub stop_time: Option<f64>,
    /// Tolerance.
    pub tolerance: Option<f64>,
    /// Communication step.
    pub step_size: Option<f64>,
}

/// A sample schedule `offset + k period` (seconds) that an FMU declares in
/// its `<VendorAnnotations><Tool name="dfc">` block, so that a master can
/// put every sample instant on its communication grid. FMI 2.0 has no
/// standard place for this; the annotation is ignored by other tools.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sampling {
    /// Period, seconds (> 0).
    pub period: f64,
    /// Offset of the first sample, seconds (>= 0).
    pub offset: f64,
}

/// The tool name of our vendor annotation.
pub const ANNOTATION_TOOL: &str = "dfc";

/// The XML namespace of the elements inside our vendor annotation.
pub const ANNOTATION_NAMESPACE: &str = "urn:dfc:annotations:1";

/// The type-specific part of a `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq)]
pub enum VariableKind {
    /// `<Real>`.
    Real {
        /// `declaredType`.
        declared_type: Option<String>,
        /// Unit, bounds, ...
        attributes: RealAttributes,
        /// Start value.
        start: Option<f64>,
        /// 1-based index of the state this is the derivative of.
        derivative: Option<u32>,
        /// Whether the state can be reinitialised at events.
        reinit: bool,
    },
    /// `<Integer>`.
    Integer {
        /// `declaredType`.
        declared_type: Option<String>,
        /// Physical quantity.
        quantity: Option<String>,
        /// Lower bound.
        min: Option<i32>,
        /// Upper bound.
        max: Option<i32>,
        /// Start value.
        start: Option<i32>,
    },
    /// `<Boolean>`.
    Boolean {
        /// `declaredType`.
        declared_type: Option<String>,
        /// Start value.
        start: Option<bool>,
    },
    /// `<String>`.
    String {
        /// `declaredType`.
        declared_type: Option<String>,
        /// Start value.
        start: Option<String>,
    },
    /// `<Enumeration>`.
    Enumeration {
        /// `declaredType` (required).
        declared_type: String,
        /// Physical quantity.
        quantity: Option<String>,
        /// Lower bound.
        min: Option<i32>,
        /// Upper bound.
        max: Option<i32>,
        /// Start value.
        start: Option<i32>,
    },
}

/// Which get/set functions a variable goes through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BaseType {
    /// fmi2GetReal/fmi2SetReal.
    Real,
    /// fmi2GetInteger/fmi2SetInteger (Integer and Enumeration).
    Integer,
    /// fmi2GetBoolean/fmi2SetBoolean.
    Boolean,
    /// fmi2GetString/fmi2SetString.
    String,
}

impl VariableKind {
    /// The get/set family of this kind.
    pub fn base_type(&self) -> BaseType {
        match self {
            VariableKind::Real { .. } => BaseType::Real,
            VariableKind::Integer { .. } | VariableKind::Enumeration { .. } => BaseType::Integer,
            VariableKind::Boolean { .. } => BaseType::Boolean,
            VariableKind::String { .. } => BaseType::String,
        }
    }

    /// Whether a start value is given.
    pub fn has_start(&self) -> bool {
        match self {
            VariableKind::Real { start, .. } => start.is_some(),
            VariableKind::Integer { start, .. } | VariableKind::Enumeration { start, .. } => {
                start.is_some()
            }
            VariableKind::Boolean { start, .. } => start.is_some(),
            VariableKind::String { start, .. } => start.is_some(),
        }
    }
}

/// One `<ScalarVariable>`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    /// Unique name.
    pub name: String,
    /// Value reference, unique per base type.
    pub value_reference: u32,
    /// Description.
    pub description: Option<String>,
    /// Causality (default local).
    pub causality: Causality,
    /// Variability (default continuous).
    pub variability: Variability,
    /// Initial, when given.
    pub initial: Option<Initial>,
    /// `canHandleMultipleSetPerTimeInstant`.
    pub can_handle_multiple_set_per_time_instant: Option<bool>,
    /// The typed part.
    pub kind: VariableKind,
}

/// One `<Unknown>` of the model structure.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    /// 1-based index into the model variables.
    pub index: u32,
    /// 1-based indices it depends on; `None` means "on everything".
    pub dependencies: Option<Vec<u32>>,
    /// Kind of each dependency.
    pub dependencies_kind: Option<Vec<DependencyKind>>,
}

/// `<ModelStructure>`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelStructure {
    /// Every output.
    pub outputs: Vec<Unknown>,
    /// State derivatives (Model Exchange).
    pub derivatives: Vec<Unknown>,
    /// Unknowns during initialisation.
    pub initial_unknowns: Vec<Unknown>,
}

/// A whole modelDescription.xml.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModelDescription {
    /// Always "2.0" for what we write.
    pub fmi_version: String,
    /// Model name.
    pub model_name: String,
    /// GUID, checked at instantiation.
    pub guid: String,
    /// Description.
    pub description: Option<String>,
    /// Author.
    pub author: Option<String>,
    /// Model version.
    pub version: Option<String>,
    /// Copyright.
    pub copyright: Option<String>,
    /// License.
    pub license: Option<String>,
    /// Generating tool.
    pub generation_tool: Option<String>,
    /// Generation date (left out by us so the GUID is reproducible).
    pub generation_date_and_time: Option<String>,
    /// `flat` or `structured`.
    pub variable_naming_convention: Option<String>,
    /// Event indicators (Model Exchange).
    pub number_of_event_indicators: Option<u32>,
    /// Model Exchange capabilities, if provided.
    pub model_exchange: Option<ModelExchange>,
    /// Co-Simulation capabilities, if provided.
    pub co_simulation: Option<CoSimulation>,
    /// FMI 3.0's Scheduled Execution, if provided.
    pub scheduled_execution: Option<ScheduledExecution>,
    /// Units.
    pub unit_definitions: Vec<Unit>,
    /// Types.
    pub type_definitions: Vec<SimpleType>,
    /// Log categories.
    pub log_categories: Vec<LogCategory>,
    /// Default experiment.
    pub default_experiment: Option<DefaultExperiment>,
    /// Sample schedules from our vendor annotation (empty for FMUs that
    /// declare none: continuous models and other vendors' FMUs).
    pub sampling: Vec<Sampling>,
    /// Variables, in index order (index = position + 1).
    pub model_variables: Vec<ScalarVariable>,
    /// Outputs, derivatives, initial unknowns.
    pub model_structure: ModelStructure,
    /// How the scalars reach an FMI 3.0 FMU's variables of types and
    /// shapes FMI 2.0 lacks (empty for FMI 2.0, and for an FMI 3.0
    /// description of Float64, Int32, Boolean and String scalars only).
    pub access: access::Access,
    /// FMI 3.0's clocks and the variables they clock (empty for FMI 2.0).
    pub clocks: clocks::Clocks,
}

/// A sampled signal of a discrete-time FMU: an input (continuous
/// variability, start 0) or an output (discrete variability, calculated),
/// with its unit.
pub fn sampled_signal(
    name: &str,
    vr: u32,
    description: Option<String>,
    causality: Causality,
    (unit, display_unit): (Option<String>, Option<String>),
) -> ScalarVariable {
    let input = causality == Causality::Input;
    ScalarVariable {
        name: name.to_string(),
        value_reference: vr,
        description,
        causality,
        variability: if input {
            Variability::Continuous
        } else {
            Variability::Discrete
        },
        initial: (causality == Causality::Output).then_some(Initial::Calculated),
        can_handle_multiple_set_per_time_instant: None,
        kind: VariableKind::Real {
            declared_type: None,
            attributes: RealAttributes {
                unit,
                display_unit,
                ..RealAttributes::default()
            },
            start: input.then_some(0.0),
            derivative: None,
            reinit: false,
        },
    }
}

/// The fixed parameters `name[i,j]` (1-based, row by row) holding the
/// entries of a `rows x cols` matrix, with value references from
/// `first_vr` on; `entry(i, j)` gives each 0-based entry's start value and
/// `what` describes the matrix. Structured names like these let any master
/// change a matrix entry before initialisation.
pub fn matrix_parameters(
    name: &str,
    what: &str,
    rows: usize,
    cols: usize,
    first_vr: u32,
    entry: impl Fn(usize, usize) -> f64,
) -> Vec<(ScalarVariable, (usize, usize))> {
    let mut out = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            out.push((
                ScalarVariable {
                    name: format!("{name}[{},{}]", i + 1, j + 1),
                    value_reference: first_vr + (i * cols + j) as u32,
                    description: Some(format!("{what} entry ({}, {})", i + 1, j + 1)),
                    causality: Causality::Parameter,
                    variability: Variability::Fixed,
                    initial: Some(Initial::Exact),
                    can_handle_multiple_set_per_time_instant: None,
                    kind: VariableKind::Real {
                        declared_type: None,
                        attributes: RealAttributes::default(),
                        start: Some(entry(i, j)),
                        derivative: None,
                        reinit: false,
                    },
                },
                (i, j),
            ));
        }
    }
    out
}

/// A reproducible GUID for a description: a 128-bit hash of its binary
/// form ([`codec`]) with an empty `guid`, formatted as `{8-4-4-4-12}` hex
/// digits. Any change to the description (a variable, a start value, a
/// flag, a clock) changes it. (The binary form rather than the XML text:
/// an FMU computes its GUID at every instantiation, and writing the text
/// cost four times as much as the binary form and its hash.)
pub fn guid_of(description: &ModelDescription) -> String {
    let body = codec::body_without_guid(description);
    // Two independent 64-bit FNV-style streams over eight-byte words
    // (different offset bases), the tail padded and the length mixed in.
    let mut a: u64 = 0xcbf2_9ce4_8422_2325 ^ body.len() as u64;
    let mut b: u64 = 0x6c62_272e_07bb_0142;
    for w in codec::words(&body) {
        a = (a ^ w).wrapping_mul(0x0000_0100_0000_01b3);
        a ^= a >> 31;
        b = (b ^ w).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(23);
    }
    let h = ((a as u128) << 64) | b as u128;
    let hex = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}
