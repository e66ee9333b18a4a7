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
//! - a clock is a `<Clock>`, written after the independent variable with
//!   its own reference (clocks are FMI 3.0's alone), a clocked variable
//!   carries `clocks`, and an output clock is an `<Output>` and an
//!   `<InitialUnknown>` of the model structure, after the scalars';
//! - our sample schedules go into `<Annotations><Annotation type="dfc">`,
//!   the element FMI 3.0 has in place of `<VendorAnnotations>`, last in
//!   the document as its schema orders.
//!
//! Aliases (two FMI 2.0 variables of one type and reference) and event
//! indicators (counted in FMI 2.0, listed in FMI 3.0) cannot be written
//! from this data: each is an error naming what is at fault.

use std::fmt::Write as _;

use fmi2::description::write::{
    common_attrs, variable_attrs, write_default_experiment, write_log_categories, write_schedules,
    write_type, write_units, Attrs,
};
use fmi2::description::{
    Causality, ModelDescription, TypeKind, Unknown, VariableKind, ANNOTATION_TOOL,
};
use thiserror::Error;

use fmi2::description::clocks::Timing;

use crate::refs;

use crate::arrays::{arrays, Array};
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
    /// Data read from an FMI 3.0 description whose types or arrays the
    /// data holds in FMI 2.0's classes.
    #[error("variable '{0}' was read from an FMI 3.0 description as a type or array element the data holds in an FMI 2.0 class; this writer cannot give it its own type back")]
    ReadTypes(String),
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

/// The element list of one model structure section. `merged[i]` is the
/// 1-based index of the array (of more than one entry) whose entry the
/// variable at 1-based index `i + 1` is, and `None` for any other
/// variable: the entries of one array are one unknown, and a dependency on
/// several of them one dependency; anything else is written as the data
/// has it (repeated, should it be: the checks judge).
fn write_unknowns(
    out: &mut String,
    d: &ModelDescription,
    tag: &str,
    list: &[Unknown],
    merged: &[Option<u32>],
) -> Result<(), WriteError> {
    let merged_into = |i: u32| {
        (i as usize)
            .checked_sub(1)
            .and_then(|k| merged.get(k).copied().flatten())
    };
    let mut written = std::collections::HashSet::new();
    for u in list {
        let array = merged_into(u.index);
        if array.is_some_and(|a| !written.insert(a)) {
            continue;
        }
        let index = array.unwrap_or(u.index);
        let vr = reference_at(d, index, || format!("<{tag}>"))?;
        let mut a = Attrs::new().i("valueReference", Some(vr));
        let mut kept = Vec::new();
        if let Some(deps) = &u.dependencies {
            let mut text = String::new();
            let mut seen = std::collections::HashSet::new();
            for (k, &i) in deps.iter().enumerate() {
                let array = merged_into(i);
                if array.is_some_and(|a| !seen.insert(a)) {
                    continue;
                }
                kept.push(k);
                if !text.is_empty() {
                    text.push(' ');
                }
                let dep = reference_at(d, array.unwrap_or(i), || {
                    format!("the dependencies of <{tag}> {vr}")
                })?;
                let _ = write!(text, "{dep}");
            }
            a = a.s("dependencies", &text);
        }
        if let Some(kinds) = &u.dependencies_kind {
            let text: Vec<&str> = kinds
                .iter()
                .enumerate()
                .filter(|(k, _)| u.dependencies.is_none() || kept.contains(k))
                .map(|(_, k)| k.as_str())
                .collect();
            a = a.s("dependenciesKind", &text.join(" "));
        }
        let _ = writeln!(out, "    <{tag}{}/>", a.0);
    }
    Ok(())
}

/// For each scalar (0-based), the references of its clocks, if it is
/// clocked.
fn clocked_scalars(d: &ModelDescription) -> Vec<Option<&[u32]>> {
    let mut out = vec![None; d.model_variables.len()];
    for c in &d.clocks.clocked {
        for slot in &mut out[c.range(d.model_variables.len())] {
            *slot = Some(c.clocks.as_slice());
        }
    }
    out
}

/// `a` with the `clocks` of a clocked variable.
fn with_clocks(a: Attrs, clocks: Option<&[u32]>) -> Attrs {
    match clocks {
        Some(refs) => {
            let text: Vec<String> = refs.iter().map(u32::to_string).collect();
            a.s("clocks", &text.join(" "))
        }
        None => a,
    }
}

/// An element `tag` of the model structure for each output clock.
fn write_output_clocks(out: &mut String, d: &ModelDescription, tag: &str) {
    for c in d
        .clocks
        .clocks
        .iter()
        .filter(|c| c.causality == Causality::Output)
    {
        let a = Attrs::new().i("valueReference", Some(c.value_reference));
        let _ = writeln!(out, "    <{tag}{}/>", a.0);
    }
}

/// Every `<Clock>` of the description, with its own reference.
fn write_clocks(out: &mut String, d: &ModelDescription) {
    for c in &d.clocks.clocks {
        let mut a = Attrs::new()
            .s("name", &c.name)
            .i("valueReference", Some(c.value_reference))
            .opt("description", &c.description)
            .s("causality", c.causality.as_str())
            .s("intervalVariability", c.interval_variability.as_str())
            .b("canBeDeactivated", c.can_be_deactivated, false)
            .i("priority", c.priority);
        match c.timing {
            Timing::Decimal { interval, shift } => {
                a = a.f("intervalDecimal", interval);
                if shift != 0.0 {
                    a = a.f("shiftDecimal", Some(shift));
                }
            }
            Timing::Fraction {
                interval,
                shift,
                resolution,
            } => {
                a = a
                    .s("supportsFraction", "true")
                    .i("resolution", Some(resolution))
                    .i("intervalCounter", interval)
                    .i("shiftCounter", (shift != 0).then_some(shift));
            }
        }
        let _ = writeln!(out, "    <Clock{}/>", a.0);
    }
}

/// One array's variable element: the first entry's attributes with the
/// array's name and description, every entry's start in row-major order,
/// and a `<Dimension>` per index.
fn write_array(
    out: &mut String,
    d: &ModelDescription,
    array: &Array,
    clocks: Option<&[u32]>,
) -> Result<(), WriteError> {
    let entries = &d.model_variables[array.first..array.first + array.len];
    let v = &entries[0];
    let common = with_clocks(
        common_attrs(&array.name, reference_of(d, v)?, &array.description, v),
        clocks,
    );
    let mut kind = v.kind.clone();
    let mut starts = String::new();
    let mut all = true;
    for e in entries {
        if !starts.is_empty() {
            starts.push(' ');
        }
        match &e.kind {
            VariableKind::Real { start: Some(x), .. } => {
                fmi2::xml_write::real_into(&mut starts, *x)
            }
            VariableKind::Integer { start: Some(n), .. } => {
                let _ = write!(starts, "{n}");
            }
            VariableKind::Boolean { start: Some(b), .. } => {
                let _ = write!(starts, "{b}");
            }
            _ => all = false,
        }
    }
    match &mut kind {
        VariableKind::Real { start, .. } => *start = None,
        VariableKind::Integer { start, .. } => *start = None,
        VariableKind::Boolean { start, .. } => *start = None,
        _ => {}
    }
    let mut a = variable_attrs(common, &kind, None, false);
    if all {
        a = a.s("start", &starts);
    }
    let tag = match &kind {
        VariableKind::Integer { .. } => "Int32",
        VariableKind::Boolean { .. } => "Boolean",
        _ => "Float64",
    };
    let _ = writeln!(out, "    <{tag}{}>", a.0);
    for n in &array.dims {
        let _ = writeln!(out, "      <Dimension start=\"{n}\"/>");
    }
    let _ = writeln!(out, "    </{tag}>");
    Ok(())
}

/// The description as FMI 3.0 modelDescription.xml text (UTF-8, indented,
/// deterministic).
pub fn to_xml(d: &ModelDescription) -> Result<String, WriteError> {
    if let Some(n) = d.number_of_event_indicators.filter(|&n| n > 0) {
        return Err(WriteError::EventIndicators(n));
    }
    if let Some(v) = d
        .model_variables
        .iter()
        .find(|v| d.access.get(v.value_reference).is_some())
    {
        return Err(WriteError::ReadTypes(v.name.clone()));
    }
    // Our matrices become arrays; data read from FMI 3.0 keeps its
    // variables as they were.
    let groups = if d.fmi_version.starts_with("3.") {
        Vec::new()
    } else {
        arrays(d)
    };
    // A one-entry array maps onto itself: nothing to merge.
    let mut merged: Vec<Option<u32>> = vec![None; d.model_variables.len()];
    for g in groups.iter().filter(|g| g.len > 1) {
        merged[g.first..g.first + g.len].fill(Some(g.first as u32 + 1));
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
        )
        .b("hasEventMode", cs.has_event_mode, false)
        .b(
            "mightReturnEarlyFromDoStep",
            cs.might_return_early_from_do_step,
            false,
        );
        let _ = writeln!(out, "  <CoSimulation{}/>", a.0);
    }
    if let Some(se) = &d.scheduled_execution {
        let a = interface_attrs(
            &se.model_identifier,
            se.needs_execution_tool,
            se.can_be_instantiated_only_once_per_process,
            se.can_get_and_set_fmu_state,
            se.can_serialize_fmu_state,
            false,
        );
        let _ = writeln!(out, "  <ScheduledExecution{}/>", a.0);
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
    // The clocks follow the independent variable, wherever the data has
    // it: a clock takes no index, so the written order of the others is
    // unchanged.
    let mut clocks_due = has_independent;
    if !has_independent {
        write_clocks(&mut out, d);
    }
    let clocked = clocked_scalars(d);
    let mut groups_left = groups.iter().peekable();
    for (i, v) in d.model_variables.iter().enumerate() {
        if let Some(g) = groups_left.next_if(|g| g.first == i) {
            write_array(&mut out, d, g, clocked[i])?;
            continue;
        }
        // The other entries of an array are in its element.
        if merged[i].is_some() {
            continue;
        }
        let vr = reference_of(d, v)?;
        let common = with_clocks(common_attrs(&v.name, vr, &v.description, v), clocked[i]);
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
        // An independent variable is a scalar, so it is written here.
        if clocks_due && v.causality == Causality::Independent {
            write_clocks(&mut out, d);
            clocks_due = false;
        }
    }
    out.push_str("  </ModelVariables>\n");
    out.push_str("  <ModelStructure>\n");
    let s = &d.model_structure;
    write_unknowns(&mut out, d, "Output", &s.outputs, &merged)?;
    write_output_clocks(&mut out, d, "Output");
    write_unknowns(
        &mut out,
        d,
        "ContinuousStateDerivative",
        &s.derivatives,
        &merged,
    )?;
    // A clocked variable is no initial unknown in FMI 3.0 (its value is
    // the first tick's, not the initialisation's), though FMI 2.0 lists
    // every output: fmpy's check of the model structure asks the same.
    let clocked = clocked_scalars(d);
    let initial: Vec<Unknown> = s
        .initial_unknowns
        .iter()
        .filter(|u| {
            (u.index as usize)
                .checked_sub(1)
                .and_then(|k| clocked.get(k))
                .is_none_or(|c| c.is_none())
        })
        .cloned()
        .collect();
    write_unknowns(&mut out, d, "InitialUnknown", &initial, &merged)?;
    // An output clock is also an initial unknown, as fmpy's check of the
    // model structure wants of every output that has no initial value.
    write_output_clocks(&mut out, d, "InitialUnknown");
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
