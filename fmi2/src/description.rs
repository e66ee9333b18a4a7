//! The modelDescription.xml of FMI 2.0 as data: a model of the whole
//! schema that matters to a master (units, types, log categories, default
//! experiment, variables, model structure, capability flags), a writer and
//! a reader. Writing then reading gives back the same value (tested).
//!
//! The reader keeps the line and column of every element, so an error in a
//! description written by another tool points at the offending place.

use std::fmt::Write as _;
use std::str::FromStr;

use thiserror::Error;

use crate::xml::{parse_tree, Element};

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

const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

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
}

// ---------------------------------------------------------------- writer

/// Escapes text for an attribute value.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            '\t' => out.push_str("&#9;"),
            '\r' => out.push_str("&#13;"),
            c => out.push(c),
        }
    }
    out
}

/// Formats a double so it parses back to the same bits.
fn real(v: f64) -> String {
    if v.is_finite() {
        format!("{v:?}")
    } else if v.is_nan() {
        "NaN".to_string()
    } else if v > 0.0 {
        "INF".to_string()
    } else {
        "-INF".to_string()
    }
}

/// Builds one element's attribute list.
struct Attrs(String);

impl Attrs {
    fn new() -> Self {
        Attrs(String::new())
    }
    fn s(mut self, name: &str, v: &str) -> Self {
        let _ = write!(self.0, " {name}=\"{}\"", escape(v));
        self
    }
    fn opt(self, name: &str, v: &Option<String>) -> Self {
        match v {
            Some(v) => self.s(name, v),
            None => self,
        }
    }
    fn f(self, name: &str, v: Option<f64>) -> Self {
        match v {
            Some(v) => self.s(name, &real(v)),
            None => self,
        }
    }
    fn i<T: std::fmt::Display>(self, name: &str, v: Option<T>) -> Self {
        match v {
            Some(v) => self.s(name, &v.to_string()),
            None => self,
        }
    }
    /// A boolean written only when it differs from the schema default.
    fn b(self, name: &str, v: bool, default: bool) -> Self {
        if v == default {
            self
        } else {
            self.s(name, if v { "true" } else { "false" })
        }
    }
}

fn real_attrs(a: Attrs, r: &RealAttributes) -> Attrs {
    a.opt("quantity", &r.quantity)
        .opt("unit", &r.unit)
        .opt("displayUnit", &r.display_unit)
        .b("relativeQuantity", r.relative_quantity, false)
        .f("min", r.min)
        .f("max", r.max)
        .f("nominal", r.nominal)
        .b("unbounded", r.unbounded, false)
}

fn indices(v: &[u32]) -> String {
    v.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
}

fn write_unknowns(out: &mut String, tag: &str, list: &[Unknown]) {
    if list.is_empty() {
        return;
    }
    let _ = writeln!(out, "    <{tag}>");
    for u in list {
        let mut a = Attrs::new().s("index", &u.index.to_string());
        if let Some(d) = &u.dependencies {
            a = a.s("dependencies", &indices(d));
        }
        if let Some(k) = &u.dependencies_kind {
            a = a.s(
                "dependenciesKind",
                &k.iter().map(|k| k.as_str()).collect::<Vec<_>>().join(" "),
            );
        }
        let _ = writeln!(out, "      <Unknown{}/>", a.0);
    }
    let _ = writeln!(out, "    </{tag}>");
}

impl ModelDescription {
    /// The description as modelDescription.xml text (UTF-8, indented).
    /// Deterministic: the same value always gives the same bytes, which the
    /// GUID, a hash of this text, relies on.
    pub fn to_xml(&self) -> String {
        let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let top = Attrs::new()
            .s("fmiVersion", &self.fmi_version)
            .s("modelName", &self.model_name)
            .s("guid", &self.guid)
            .opt("description", &self.description)
            .opt("author", &self.author)
            .opt("version", &self.version)
            .opt("copyright", &self.copyright)
            .opt("license", &self.license)
            .opt("generationTool", &self.generation_tool)
            .opt("generationDateAndTime", &self.generation_date_and_time)
            .opt("variableNamingConvention", &self.variable_naming_convention)
            .i("numberOfEventIndicators", self.number_of_event_indicators);
        let _ = writeln!(out, "<fmiModelDescription{}>", top.0);
        if let Some(me) = &self.model_exchange {
            let a = Attrs::new()
                .s("modelIdentifier", &me.model_identifier)
                .b("needsExecutionTool", me.needs_execution_tool, false)
                .b(
                    "completedIntegratorStepNotNeeded",
                    me.completed_integrator_step_not_needed,
                    false,
                )
                .b(
                    "canBeInstantiatedOnlyOncePerProcess",
                    me.can_be_instantiated_only_once_per_process,
                    false,
                )
                .b(
                    "canNotUseMemoryManagementFunctions",
                    me.can_not_use_memory_management_functions,
                    false,
                )
                .b("canGetAndSetFMUstate", me.can_get_and_set_fmu_state, false)
                .b("canSerializeFMUstate", me.can_serialize_fmu_state, false)
                .b(
                    "providesDirectionalDerivative",
                    me.provides_directional_derivative,
                    false,
                );
            let _ = writeln!(out, "  <ModelExchange{}/>", a.0);
        }
        if let Some(cs) = &self.co_simulation {
            let a = Attrs::new()
                .s("modelIdentifier", &cs.model_identifier)
                .b("needsExecutionTool", cs.needs_execution_tool, false)
                .b(
                    "canHandleVariableCommunicationStepSize",
                    cs.can_handle_variable_communication_step_size,
                    false,
                )
                .b("canInterpolateInputs", cs.can_interpolate_inputs, false)
                .i(
                    "maxOutputDerivativeOrder",
                    (cs.max_output_derivative_order != 0).then_some(cs.max_output_derivative_order),
                )
                .b("canRunAsynchronuously", cs.can_run_asynchronuously, false)
                .b(
                    "canBeInstantiatedOnlyOncePerProcess",
                    cs.can_be_instantiated_only_once_per_process,
                    false,
                )
                .b(
                    "canNotUseMemoryManagementFunctions",
                    cs.can_not_use_memory_management_functions,
                    false,
                )
                .b("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state, false)
                .b("canSerializeFMUstate", cs.can_serialize_fmu_state, false)
                .b(
                    "providesDirectionalDerivative",
                    cs.provides_directional_derivative,
                    false,
                );
            let _ = writeln!(out, "  <CoSimulation{}/>", a.0);
        }
        if !self.unit_definitions.is_empty() {
            out.push_str("  <UnitDefinitions>\n");
            for u in &self.unit_definitions {
                let _ = writeln!(out, "    <Unit{}>", Attrs::new().s("name", &u.name).0);
                if let Some(b) = &u.base_unit {
                    let mut a = Attrs::new();
                    for (name, e) in BASE_NAMES.iter().zip(b.exponents) {
                        a = a.i(name, (e != 0).then_some(e));
                    }
                    a = a
                        .f("factor", (b.factor != 1.0).then_some(b.factor))
                        .f("offset", (b.offset != 0.0).then_some(b.offset));
                    let _ = writeln!(out, "      <BaseUnit{}/>", a.0);
                }
                for d in &u.display_units {
                    let a = Attrs::new()
                        .s("name", &d.name)
                        .f("factor", (d.factor != 1.0).then_some(d.factor))
                        .f("offset", (d.offset != 0.0).then_some(d.offset));
                    let _ = writeln!(out, "      <DisplayUnit{}/>", a.0);
                }
                out.push_str("    </Unit>\n");
            }
            out.push_str("  </UnitDefinitions>\n");
        }
        if !self.type_definitions.is_empty() {
            out.push_str("  <TypeDefinitions>\n");
            for t in &self.type_definitions {
                let _ = writeln!(
                    out,
                    "    <SimpleType{}>",
                    Attrs::new()
                        .s("name", &t.name)
                        .opt("description", &t.description)
                        .0
                );
                match &t.kind {
                    TypeKind::Real(r) => {
                        let _ = writeln!(out, "      <Real{}/>", real_attrs(Attrs::new(), r).0);
                    }
                    TypeKind::Integer { quantity, min, max } => {
                        let a = Attrs::new()
                            .opt("quantity", quantity)
                            .i("min", *min)
                            .i("max", *max);
                        let _ = writeln!(out, "      <Integer{}/>", a.0);
                    }
                    TypeKind::Boolean => out.push_str("      <Boolean/>\n"),
                    TypeKind::String => out.push_str("      <String/>\n"),
                    TypeKind::Enumeration { quantity, items } => {
                        let _ = writeln!(
                            out,
                            "      <Enumeration{}>",
                            Attrs::new().opt("quantity", quantity).0
                        );
                        for (name, value, description) in items {
                            let a = Attrs::new()
                                .s("name", name)
                                .s("value", &value.to_string())
                                .opt("description", description);
                            let _ = writeln!(out, "        <Item{}/>", a.0);
                        }
                        out.push_str("      </Enumeration>\n");
                    }
                }
                out.push_str("    </SimpleType>\n");
            }
            out.push_str("  </TypeDefinitions>\n");
        }
        if !self.log_categories.is_empty() {
            out.push_str("  <LogCategories>\n");
            for c in &self.log_categories {
                let _ = writeln!(
                    out,
                    "    <Category{}/>",
                    Attrs::new()
                        .s("name", &c.name)
                        .opt("description", &c.description)
                        .0
                );
            }
            out.push_str("  </LogCategories>\n");
        }
        if let Some(d) = &self.default_experiment {
            let a = Attrs::new()
                .f("startTime", d.start_time)
                .f("stopTime", d.stop_time)
                .f("tolerance", d.tolerance)
                .f("stepSize", d.step_size);
            let _ = writeln!(out, "  <DefaultExperiment{}/>", a.0);
        }
        if !self.sampling.is_empty() {
            out.push_str("  <VendorAnnotations>\n");
            // The schema allows one element inside <Tool>: a wrapper in
            // our namespace holds the schedules.
            let _ = writeln!(out, "    <Tool name=\"{ANNOTATION_TOOL}\">");
            let _ = writeln!(
                out,
                "      <dfc:Schedules xmlns:dfc=\"{ANNOTATION_NAMESPACE}\">"
            );
            for sm in &self.sampling {
                let a = Attrs::new()
                    .f("period", Some(sm.period))
                    .f("offset", Some(sm.offset));
                let _ = writeln!(out, "        <dfc:Sampling{}/>", a.0);
            }
            out.push_str("      </dfc:Schedules>\n    </Tool>\n  </VendorAnnotations>\n");
        }
        out.push_str("  <ModelVariables>\n");
        for (i, v) in self.model_variables.iter().enumerate() {
            let a = Attrs::new()
                .s("name", &v.name)
                .s("valueReference", &v.value_reference.to_string())
                .opt("description", &v.description)
                .s("causality", v.causality.as_str())
                .s("variability", v.variability.as_str())
                .i("initial", v.initial.map(|i| i.as_str()))
                .i(
                    "canHandleMultipleSetPerTimeInstant",
                    v.can_handle_multiple_set_per_time_instant,
                );
            let _ = writeln!(out, "    <!-- index {} -->", i + 1);
            let _ = writeln!(out, "    <ScalarVariable{}>", a.0);
            let inner = match &v.kind {
                VariableKind::Real {
                    declared_type,
                    attributes,
                    start,
                    derivative,
                    reinit,
                } => {
                    let a = real_attrs(Attrs::new().opt("declaredType", declared_type), attributes)
                        .f("start", *start)
                        .i("derivative", *derivative)
                        .b("reinit", *reinit, false);
                    format!("<Real{}/>", a.0)
                }
                VariableKind::Integer {
                    declared_type,
                    quantity,
                    min,
                    max,
                    start,
                } => {
                    let a = Attrs::new()
                        .opt("declaredType", declared_type)
                        .opt("quantity", quantity)
                        .i("min", *min)
                        .i("max", *max)
                        .i("start", *start);
                    format!("<Integer{}/>", a.0)
                }
                VariableKind::Boolean {
                    declared_type,
                    start,
                } => {
                    let a = Attrs::new()
                        .opt("declaredType", declared_type)
                        .i("start", *start);
                    format!("<Boolean{}/>", a.0)
                }
                VariableKind::String {
                    declared_type,
                    start,
                } => {
                    let a = Attrs::new()
                        .opt("declaredType", declared_type)
                        .opt("start", start);
                    format!("<String{}/>", a.0)
                }
                VariableKind::Enumeration {
                    declared_type,
                    quantity,
                    min,
                    max,
                    start,
                } => {
                    let a = Attrs::new()
                        .s("declaredType", declared_type)
                        .opt("quantity", quantity)
                        .i("min", *min)
                        .i("max", *max)
                        .i("start", *start);
                    format!("<Enumeration{}/>", a.0)
                }
            };
            let _ = writeln!(out, "      {inner}");
            out.push_str("    </ScalarVariable>\n");
        }
        out.push_str("  </ModelVariables>\n");
        out.push_str("  <ModelStructure>\n");
        write_unknowns(&mut out, "Outputs", &self.model_structure.outputs);
        write_unknowns(&mut out, "Derivatives", &self.model_structure.derivatives);
        write_unknowns(
            &mut out,
            "InitialUnknowns",
            &self.model_structure.initial_unknowns,
        );
        out.push_str("  </ModelStructure>\n");
        out.push_str("</fmiModelDescription>\n");
        out
    }
}

// ---------------------------------------------------------------- reader

fn read_real_attrs(e: &Element) -> Result<RealAttributes, ReadError> {
    Ok(RealAttributes {
        quantity: e.string("quantity"),
        unit: e.string("unit"),
        display_unit: e.string("displayUnit"),
        relative_quantity: e.boolean("relativeQuantity", false)?,
        min: e.real("min")?,
        max: e.real("max")?,
        nominal: e.real("nominal")?,
        unbounded: e.boolean("unbounded", false)?,
    })
}

fn read_indices(e: &Element, name: &str) -> Result<Option<Vec<u32>>, ReadError> {
    e.attr(name)
        .map(|v| {
            v.split_whitespace()
                .map(|t| {
                    t.parse::<u32>()
                        .map_err(|_| e.err(format!("'{t}' in {name} is not an index")))
                })
                .collect()
        })
        .transpose()
}

fn read_unknowns(parent: Option<&Element>) -> Result<Vec<Unknown>, ReadError> {
    let Some(parent) = parent else {
        return Ok(Vec::new());
    };
    parent
        .children_named("Unknown")
        .map(|u| {
            let kinds = u
                .attr("dependenciesKind")
                .map(|v| {
                    v.split_whitespace()
                        .map(|t| t.parse::<DependencyKind>().map_err(|e| u.err(e)))
                        .collect::<Result<Vec<_>, _>>()
                })
                .transpose()?;
            Ok(Unknown {
                index: u
                    .parse("index")?
                    .ok_or_else(|| u.err("<Unknown> lacks the required attribute 'index'"))?,
                dependencies: read_indices(u, "dependencies")?,
                dependencies_kind: kinds,
            })
        })
        .collect()
}

impl ModelDescription {
    /// Reads modelDescription.xml text. Unknown elements (annotations,
    /// vendor extensions) are skipped; missing required attributes, bad
    /// values and unknown enumeration strings are errors with the line and
    /// column of their element.
    pub fn from_xml(text: &str) -> Result<Self, ReadError> {
        let root = parse_tree(text)?;
        if root.name != "fmiModelDescription" {
            return Err(root.err(format!(
                "the root element is <{}>, not <fmiModelDescription>",
                root.name
            )));
        }
        let fmi_version = root.required("fmiVersion")?;
        if fmi_version.trim() != "2.0" {
            return Err(root.err(format!(
                "fmiVersion is \"{fmi_version}\"; only FMI 2.0 is supported"
            )));
        }
        let model_exchange = root
            .child("ModelExchange")
            .map(|e| -> Result<_, ReadError> {
                Ok(ModelExchange {
                    model_identifier: e.required("modelIdentifier")?,
                    needs_execution_tool: e.boolean("needsExecutionTool", false)?,
                    completed_integrator_step_not_needed: e
                        .boolean("completedIntegratorStepNotNeeded", false)?,
                    can_be_instantiated_only_once_per_process: e
                        .boolean("canBeInstantiatedOnlyOncePerProcess", false)?,
                    can_not_use_memory_management_functions: e
                        .boolean("canNotUseMemoryManagementFunctions", false)?,
                    can_get_and_set_fmu_state: e.boolean("canGetAndSetFMUstate", false)?,
                    can_serialize_fmu_state: e.boolean("canSerializeFMUstate", false)?,
                    provides_directional_derivative: e
                        .boolean("providesDirectionalDerivative", false)?,
                })
            })
            .transpose()?;
        let co_simulation = root
            .child("CoSimulation")
            .map(|e| -> Result<_, ReadError> {
                Ok(CoSimulation {
                    model_identifier: e.required("modelIdentifier")?,
                    needs_execution_tool: e.boolean("needsExecutionTool", false)?,
                    can_handle_variable_communication_step_size: e
                        .boolean("canHandleVariableCommunicationStepSize", false)?,
                    can_interpolate_inputs: e.boolean("canInterpolateInputs", false)?,
                    max_output_derivative_order: e.parse("maxOutputDerivativeOrder")?.unwrap_or(0),
                    can_run_asynchronuously: e.boolean("canRunAsynchronuously", false)?,
                    can_be_instantiated_only_once_per_process: e
                        .boolean("canBeInstantiatedOnlyOncePerProcess", false)?,
                    can_not_use_memory_management_functions: e
                        .boolean("canNotUseMemoryManagementFunctions", false)?,
                    can_get_and_set_fmu_state: e.boolean("canGetAndSetFMUstate", false)?,
                    can_serialize_fmu_state: e.boolean("canSerializeFMUstate", false)?,
                    provides_directional_derivative: e
                        .boolean("providesDirectionalDerivative", false)?,
                })
            })
            .transpose()?;
        let mut unit_definitions = Vec::new();
        if let Some(units) = root.child("UnitDefinitions") {
            for u in units.children_named("Unit") {
                let base_unit = u
                    .child("BaseUnit")
                    .map(|b| -> Result<_, ReadError> {
                        let mut exponents = [0; 8];
                        for (e, name) in exponents.iter_mut().zip(BASE_NAMES) {
                            *e = b.parse(name)?.unwrap_or(0);
                        }
                        Ok(BaseUnit {
                            exponents,
                            factor: b.real("factor")?.unwrap_or(1.0),
                            offset: b.real("offset")?.unwrap_or(0.0),
                        })
                    })
                    .transpose()?;
                let display_units = u
                    .children_named("DisplayUnit")
                    .map(|d| {
                        Ok(DisplayUnit {
                            name: d.required("name")?,
                            factor: d.real("factor")?.unwrap_or(1.0),
                            offset: d.real("offset")?.unwrap_or(0.0),
                        })
                    })
                    .collect::<Result<_, ReadError>>()?;
                unit_definitions.push(Unit {
                    name: u.required("name")?,
                    base_unit,
                    display_units,
                });
            }
        }
        let mut type_definitions = Vec::new();
        if let Some(types) = root.child("TypeDefinitions") {
            for t in types.children_named("SimpleType") {
                let inner = t
                    .children
                    .first()
                    .ok_or_else(|| t.err("<SimpleType> has no type element"))?;
                let kind = match inner.name.as_str() {
                    "Real" => TypeKind::Real(read_real_attrs(inner)?),
                    "Integer" => TypeKind::Integer {
                        quantity: inner.string("quantity"),
                        min: inner.parse("min")?,
                        max: inner.parse("max")?,
                    },
                    "Boolean" => TypeKind::Boolean,
                    "String" => TypeKind::String,
                    "Enumeration" => TypeKind::Enumeration {
                        quantity: inner.string("quantity"),
                        items: inner
                            .children_named("Item")
                            .map(|i| {
                                Ok((
                                    i.required("name")?,
                                    i.parse("value")?
                                        .ok_or_else(|| i.err("<Item> lacks 'value'"))?,
                                    i.string("description"),
                                ))
                            })
                            .collect::<Result<_, ReadError>>()?,
                    },
                    other => return Err(inner.err(format!("unknown type element <{other}>"))),
                };
                type_definitions.push(SimpleType {
                    name: t.required("name")?,
                    description: t.string("description"),
                    kind,
                });
            }
        }
        let log_categories = root
            .child("LogCategories")
            .map(|c| {
                c.children_named("Category")
                    .map(|e| {
                        Ok(LogCategory {
                            name: e.required("name")?,
                            description: e.string("description"),
                        })
                    })
                    .collect::<Result<Vec<_>, ReadError>>()
            })
            .transpose()?
            .unwrap_or_default();
        let default_experiment = root
            .child("DefaultExperiment")
            .map(|d| -> Result<_, ReadError> {
                Ok(DefaultExperiment {
                    start_time: d.real("startTime")?,
                    stop_time: d.real("stopTime")?,
                    tolerance: d.real("tolerance")?,
                    step_size: d.real("stepSize")?,
                })
            })
            .transpose()?;
        let mut sampling = Vec::new();
        if let Some(va) = root.child("VendorAnnotations") {
            for tool in va.children_named("Tool") {
                if tool.attr("name") != Some(ANNOTATION_TOOL) {
                    continue;
                }
                for e in tool
                    .children_local("Schedules")
                    .flat_map(|w| w.children_local("Sampling"))
                {
                    let period = e.real("period")?.unwrap_or(f64::NAN);
                    let offset = e.real("offset")?.unwrap_or(0.0);
                    if !(period > 0.0 && period.is_finite() && offset >= 0.0 && offset.is_finite())
                    {
                        return Err(ReadError {
                            line: e.line,
                            column: e.column,
                            message: format!("Sampling needs period > 0 and offset >= 0 (period {period}, offset {offset})"),
                        });
                    }
                    sampling.push(Sampling { period, offset });
                }
            }
        }
        let mut model_variables = Vec::new();
        if let Some(vars) = root.child("ModelVariables") {
            let limit = crate::limits::MAX_VARIABLES;
            if vars.children.len() > limit {
                return Err(vars.err(format!(
                    "{} variables is more than the limit of {limit}",
                    vars.children.len()
                )));
            }
            for v in vars.children_named("ScalarVariable") {
                let inner = v
                    .children
                    .iter()
                    .find(|c| {
                        matches!(
                            c.name.as_str(),
                            "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
                        )
                    })
                    .ok_or_else(|| {
                        v.err(format!(
                            "<ScalarVariable name=\"{}\"> has no type element",
                            v.attr("name").unwrap_or("?")
                        ))
                    })?;
                let kind = match inner.name.as_str() {
                    "Real" => VariableKind::Real {
                        declared_type: inner.string("declaredType"),
                        attributes: read_real_attrs(inner)?,
                        start: inner.real("start")?,
                        derivative: inner.parse("derivative")?,
                        reinit: inner.boolean("reinit", false)?,
                    },
                    "Integer" => VariableKind::Integer {
                        declared_type: inner.string("declaredType"),
                        quantity: inner.string("quantity"),
                        min: inner.parse("min")?,
                        max: inner.parse("max")?,
                        start: inner.parse("start")?,
                    },
                    "Boolean" => VariableKind::Boolean {
                        declared_type: inner.string("declaredType"),
                        start: inner
                            .attr("start")
                            .map(|_| inner.boolean("start", false))
                            .transpose()?,
                    },
                    "String" => VariableKind::String {
                        declared_type: inner.string("declaredType"),
                        start: inner.string("start"),
                    },
                    _ => VariableKind::Enumeration {
                        declared_type: inner.required("declaredType")?,
                        quantity: inner.string("quantity"),
                        min: inner.parse("min")?,
                        max: inner.parse("max")?,
                        start: inner.parse("start")?,
                    },
                };
                model_variables.push(ScalarVariable {
                    name: v.required("name")?,
                    value_reference: v.parse("valueReference")?.ok_or_else(|| {
                        v.err("<ScalarVariable> lacks the required attribute 'valueReference'")
                    })?,
                    description: v.string("description"),
                    causality: v.enumerated("causality")?.unwrap_or(Causality::Local),
                    variability: v
                        .enumerated("variability")?
                        .unwrap_or(Variability::Continuous),
                    initial: v.enumerated("initial")?,
                    can_handle_multiple_set_per_time_instant: v
                        .attr("canHandleMultipleSetPerTimeInstant")
                        .map(|_| v.boolean("canHandleMultipleSetPerTimeInstant", false))
                        .transpose()?,
                    kind,
                });
            }
        }
        let structure = root.child("ModelStructure");
        if structure.is_none() {
            return Err(root.err(
                "<fmiModelDescription> lacks the required element <ModelStructure>",
            ));
        }
        let model_structure = ModelStructure {
            outputs: read_unknowns(structure.and_then(|s| s.child("Outputs")))?,
            derivatives: read_unknowns(structure.and_then(|s| s.child("Derivatives")))?,
            initial_unknowns: read_unknowns(structure.and_then(|s| s.child("InitialUnknowns")))?,
        };
        let count = model_variables.len() as u32;
        for u in model_structure
            .outputs
            .iter()
            .chain(&model_structure.derivatives)
            .chain(&model_structure.initial_unknowns)
        {
            if u.index == 0 || u.index > count {
                let s = structure.map(|s| (s.line, s.column)).unwrap_or((1, 1));
                return Err(ReadError { line: s.0, column: s.1, message: format!("ModelStructure refers to variable index {} but there are {count} variables", u.index) });
            }
        }
        Ok(ModelDescription {
            fmi_version,
            model_name: root.required("modelName")?,
            guid: root.required("guid")?,
            description: root.string("description"),
            author: root.string("author"),
            version: root.string("version"),
            copyright: root.string("copyright"),
            license: root.string("license"),
            generation_tool: root.string("generationTool"),
            generation_date_and_time: root.string("generationDateAndTime"),
            variable_naming_convention: root.string("variableNamingConvention"),
            number_of_event_indicators: root.parse("numberOfEventIndicators")?,
            model_exchange,
            co_simulation,
            unit_definitions,
            type_definitions,
            log_categories,
            default_experiment,
            sampling,
            model_variables,
            model_structure,
        })
    }

    /// The 1-based index of the variable named `name`.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        self.model_variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32 + 1)
    }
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

/// A reproducible GUID for a description: a 128-bit FNV-1a hash of its XML
/// written with an empty `guid`, formatted as `{8-4-4-4-12}` hex digits.
/// Any change to the description (a variable, a start value, a flag)
/// changes it.
pub fn guid_of(description: &ModelDescription) -> String {
    let mut d = description.clone();
    d.guid = String::new();
    let text = d.to_xml();
    // Two independent 64-bit FNV-1a streams (different offset bases).
    let mut a: u64 = 0xcbf2_9ce4_8422_2325;
    let mut b: u64 = 0x6c62_272e_07bb_0142;
    for &byte in text.as_bytes() {
        a = (a ^ byte as u64).wrapping_mul(0x0000_0100_0000_01b3);
        b = (b ^ byte as u64)
            .wrapping_mul(0x0000_0100_0000_01b3)
            .rotate_left(5);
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
