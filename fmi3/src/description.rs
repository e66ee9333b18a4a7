//! The FMI 3.0 modelDescription.xml, written from the description data.
//!
//! What changes from FMI 2.0's text, and what this writer does about it:
//! - `fmiVersion="3.0"`; the GUID is the `instantiationToken`;
//! - a variable is an element named by its type (`<Float64>`, `<Int32>`,
//!   `<Boolean>`, `<String>` with a `<Start>` child, `<Enumeration>`), with
//!   its reference in FMI 3.0's single space: the FMI 2.0 one mapped
//!   ([`crate::refs`]), or its own when the data was read from FMI 3.0
//!   (`fmi_version` 3.x);
//! - FMI 3.0 requires exactly one independent variable: a description
//!   without one gets `time` (continuous Float64, reference
//!   [`crate::refs::TIME`]), first among the variables;
//! - the model structure names variables by value reference (`<Output>`,
//!   `<ContinuousStateDerivative>`, `<InitialUnknown>`, dependencies), as
//!   does a derivative's `derivative` attribute; FMI 2.0 used indices;
//! - type definitions are `<Float64Type>`, `<Int32Type>` and so on;
//! - the interface elements lose what FMI 3.0 dropped
//!   (`canNotUseMemoryManagementFunctions`, `canInterpolateInputs`,
//!   `canRunAsynchronuously`) and spell the rest its way
//!   (`canGetAndSetFMUState`, `providesDirectionalDerivatives`,
//!   `needsCompletedIntegratorStep`, the inverse of FMI 2.0's
//!   `completedIntegratorStepNotNeeded`);
//! - our sample schedules go into `<Annotations><Annotation type="dfc">`,
//!   the element FMI 3.0 has in place of `<VendorAnnotations>`, last in
//!   the document as its schema orders.
//!
//! Aliases (two FMI 2.0 variables of one type and reference) and event
//! indicators (counted in FMI 2.0, listed in FMI 3.0) cannot be written
//! from this data: each is an error naming what is at fault.

use std::fmt::Write as _;

use fmi2::description::write::{
    variable_attrs, write_default_experiment, write_log_categories, write_schedules, write_type,
    write_units, Attrs,
};
use fmi2::description::{
    Causality, ModelDescription, TypeKind, Unknown, VariableKind, ANNOTATION_TOOL,
};
use thiserror::Error;

use crate::refs;

pub use crate::read::from_xml;

/// Why a description cannot be written as FMI 3.0.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum WriteError {
    /// A value reference beyond what the mapping carries.
    #[error(
        "variable '{name}': value reference {vr} is above {max}, the largest with an FMI 3.0 twin"
    )]
    ReferenceTooLarge {
        /// The variable.
        name: String,
        /// Its FMI 2.0 reference.
        vr: u32,
        /// [`refs::MAX_FMI2`].
        max: u32,
    },
    /// Two variables share a type and reference (an FMI 2.0 alias).
    #[error("variables '{first}' and '{second}' share value reference {vr} (an FMI 2.0 alias): FMI 3.0 writes aliases as <Alias> elements, which this writer does not")]
    Alias {
        /// The first variable.
        first: String,
        /// The second.
        second: String,
        /// Their reference.
        vr: u32,
    },
    /// A model structure entry or a derivative names no variable.
    #[error("{what}: index {index} names no variable (there are {count})")]
    BadIndex {
        /// Where the index is.
        what: String,
        /// The 1-based index.
        index: u32,
        /// How many variables there are.
        count: usize,
    },
    /// The name FMI 3.0's independent variable needs is taken.
    #[error("the description has no independent variable and its variable 'time' is not one: FMI 3.0 needs exactly one, and its name is taken")]
    TimeTaken,
    /// Event indicators that FMI 2.0 counts but does not list.
    #[error("the description declares {0} event indicators, which FMI 3.0 lists as <EventIndicator> variables and FMI 2.0 does not name")]
    EventIndicators(u32),
}

/// The FMI 3.0 reference of the variable at 1-based `index`.
fn reference_at(
    d: &ModelDescription,
    index: u32,
    what: impl Fn() -> String,
) -> Result<u32, WriteError> {
    let v = index
        .checked_sub(1)
        .and_then(|i| d.model_variables.get(i as usize))
        .ok_or_else(|| WriteError::BadIndex {
            what: what(),
            index,
            count: d.model_variables.len(),
        })?;
    reference_of(d, v)
}

/// The FMI 3.0 reference of a variable of `d`: its own when the data was
/// read from FMI 3.0 (`fmi_version` 3.x), else the FMI 2.0 one mapped.
fn reference_of(d: &ModelDescription, v: &fmi2::ScalarVariable) -> Result<u32, WriteError> {
    if d.fmi_version.starts_with("3.") {
        return Ok(v.value_reference);
    }
    refs::to_fmi3(v.kind.base_type(), v.value_reference).ok_or_else(|| {
        WriteError::ReferenceTooLarge {
            name: v.name.clone(),
            vr: v.value_reference,
            max: refs::MAX_FMI2,
        }
    })
}

/// The attributes FMI 3.0's interface elements share, in its spelling.
fn interface_attrs(
    model_identifier: &str,
    needs_execution_tool: bool,
    only_once_per_process: bool,
    get_and_set_state: bool,
    serialize_state: bool,
    directional_derivatives: bool,
) -> Attrs {
    Attrs::new()
        .s("modelIdentifier", model_identifier)
        .b("needsExecutionTool", needs_execution_tool, false)
        .b(
            "canBeInstantiatedOnlyOncePerProcess",
            only_once_per_process,
            false,
        )
        .b("canGetAndSetFMUState", get_and_set_state, false)
        .b("canSerializeFMUState", serialize_state, false)
        .b(
            "providesDirectionalDerivatives",
            directional_derivatives,
            false,
        )
}

/// The element list of one model structure section.
fn write_unknowns(
    out: &mut String,
    d: &ModelDescription,
    tag: &str,
    list: &[Unknown],
) -> Result<(), WriteError> {
    for u in list {
        let vr = reference_at(d, u.index, || format!("<{tag}>"))?;
        let mut a = Attrs::new().i("valueReference", Some(vr));
        if let Some(deps) = &u.dependencies {
            let mut text = String::new();
            for (k, &i) in deps.iter().enumerate() {
                if k > 0 {
                    text.push(' ');
                }
                let dep = reference_at(d, i, || format!("the dependencies of <{tag}> {vr}"))?;
                let _ = write!(text, "{dep}");
            }
            a = a.s("dependencies", &text);
        }
        if let Some(kinds) = &u.dependencies_kind {
            let text: Vec<&str> = kinds.iter().map(|k| k.as_str()).collect();
            a = a.s("dependenciesKind", &text.join(" "));
        }
        let _ = writeln!(out, "    <{tag}{}/>", a.0);
    }
    Ok(())
}

/// The description as FMI 3.0 modelDescription.xml text (UTF-8, indented,
/// deterministic).
pub fn to_xml(d: &ModelDescription) -> Result<String, WriteError> {
    if let Some(n) = d.number_of_event_indicators.filter(|&n| n > 0) {
        return Err(WriteError::EventIndicators(n));
    }
    let mut seen = std::collections::HashMap::with_capacity(d.model_variables.len());
    for v in &d.model_variables {
        let vr = reference_of(d, v)?;
        if let Some(first) = seen.insert(vr, &v.name) {
            return Err(WriteError::Alias {
                first: first.clone(),
                second: v.name.clone(),
                vr: v.value_reference,
            });
        }
    }
    let has_independent = d
        .model_variables
        .iter()
        .any(|v| v.causality == Causality::Independent);
    if !has_independent && d.model_variables.iter().any(|v| v.name == "time") {
        return Err(WriteError::TimeTaken);
    }

    let mut out = String::with_capacity(4096 + 320 * d.model_variables.len());
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let top = Attrs::new()
        .s(
            "fmiVersion",
            // Data read from an FMI 3.x description keeps its version.
            if d.fmi_version.starts_with("3.") {
                &d.fmi_version
            } else {
                "3.0"
            },
        )
        .s("modelName", &d.model_name)
        .s("instantiationToken", &d.guid)
        .opt("description", &d.description)
        .opt("author", &d.author)
        .opt("version", &d.version)
        .opt("copyright", &d.copyright)
        .opt("license", &d.license)
        .opt("generationTool", &d.generation_tool)
        .opt("generationDateAndTime", &d.generation_date_and_time)
        .opt("variableNamingConvention", &d.variable_naming_convention);
    let _ = writeln!(out, "<fmiModelDescription{}>", top.0);
    if let Some(me) = &d.model_exchange {
        let a = interface_attrs(
            &me.model_identifier,
            me.needs_execution_tool,
            me.can_be_instantiated_only_once_per_process,
            me.can_get_and_set_fmu_state,
            me.can_serialize_fmu_state,
            me.provides_directional_derivative,
        )
        .b(
            "needsCompletedIntegratorStep",
            !me.completed_integrator_step_not_needed,
            false,
        );
        let _ = writeln!(out, "  <ModelExchange{}/>", a.0);
    }
    if let Some(cs) = &d.co_simulation {
        let a = interface_attrs(
            &cs.model_identifier,
            cs.needs_execution_tool,
            cs.can_be_instantiated_only_once_per_process,
            cs.can_get_and_set_fmu_state,
            cs.can_serialize_fmu_state,
            cs.provides_directional_derivative,
        )
        .b(
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
            false,
        )
        .i(
            "maxOutputDerivativeOrder",
            (cs.max_output_derivative_order != 0).then_some(cs.max_output_derivative_order),
        );
        let _ = writeln!(out, "  <CoSimulation{}/>", a.0);
    }
    write_units(&mut out, &d.unit_definitions);
    if !d.type_definitions.is_empty() {
        out.push_str("  <TypeDefinitions>\n");
        for t in &d.type_definitions {
            let a = Attrs::new()
                .s("name", &t.name)
                .opt("description", &t.description);
            let tag = match &t.kind {
                TypeKind::Real(_) => "Float64Type",
                TypeKind::Integer { .. } => "Int32Type",
                TypeKind::Boolean => "BooleanType",
                TypeKind::String => "StringType",
                TypeKind::Enumeration { .. } => "EnumerationType",
            };
            write_type(&mut out, "    ", tag, a, &t.kind);
        }
        out.push_str("  </TypeDefinitions>\n");
    }
    write_log_categories(&mut out, &d.log_categories);
    write_default_experiment(&mut out, d.default_experiment.as_ref());
    out.push_str("  <ModelVariables>\n");
    if !has_independent {
        let a = Attrs::new()
            .s("name", "time")
            .i("valueReference", Some(refs::TIME))
            .s("description", "Simulation time")
            .s("causality", "independent")
            .s("variability", "continuous");
        let _ = writeln!(out, "    <Float64{}/>", a.0);
    }
    for v in &d.model_variables {
        let vr = reference_of(d, v)?;
        let common = Attrs::new()
            .s("name", &v.name)
            .i("valueReference", Some(vr))
            .opt("description", &v.description)
            .s("causality", v.causality.as_str())
            .s("variability", v.variability.as_str())
            .i("initial", v.initial.map(|i| i.as_str()))
            .i(
                "canHandleMultipleSetPerTimeInstant",
                v.can_handle_multiple_set_per_time_instant,
            );
        let derivative = match &v.kind {
            VariableKind::Real {
                derivative: Some(i),
                ..
            } => Some(reference_at(d, *i, || {
                format!("the derivative attribute of '{}'", v.name)
            })?),
            _ => None,
        };
        let tag = match &v.kind {
            VariableKind::Real { .. } => "Float64",
            VariableKind::Integer { .. } => "Int32",
            VariableKind::Boolean { .. } => "Boolean",
            VariableKind::String { .. } => "String",
            VariableKind::Enumeration { .. } => "Enumeration",
        };
        let a = variable_attrs(common, &v.kind, derivative, false);
        match &v.kind {
            // FMI 3.0 writes a String's start as a <Start> child.
            VariableKind::String { start: Some(s), .. } => {
                let _ = writeln!(out, "    <String{}>", a.0);
                let _ = writeln!(out, "      <Start{}/>", Attrs::new().s("value", s).0);
                out.push_str("    </String>\n");
            }
            _ => {
                let _ = writeln!(out, "    <{tag}{}/>", a.0);
            }
        }
    }
    out.push_str("  </ModelVariables>\n");
    out.push_str("  <ModelStructure>\n");
    let s = &d.model_structure;
    write_unknowns(&mut out, d, "Output", &s.outputs)?;
    write_unknowns(&mut out, d, "ContinuousStateDerivative", &s.derivatives)?;
    write_unknowns(&mut out, d, "InitialUnknown", &s.initial_unknowns)?;
    out.push_str("  </ModelStructure>\n");
    if !d.sampling.is_empty() {
        out.push_str("  <Annotations>\n");
        let _ = writeln!(out, "    <Annotation type=\"{ANNOTATION_TOOL}\">");
        write_schedules(&mut out, &d.sampling);
        out.push_str("    </Annotation>\n  </Annotations>\n");
    }
    out.push_str("</fmiModelDescription>\n");
    Ok(out)
}
