//! The FMI 3.0 modelDescription.xml read into the description data, over
//! the same well-formed, bounded element tree as the FMI 2.0 reader
//! (`fmi2::xml`: linear time, depth and size limits, line and column in
//! every error).
//!
//! Every variable element is read (`variable.rs`): each of FMI 3.0's
//! types as the class of the data that holds its values exactly, each
//! array as one scalar per element, with the table of how each scalar
//! reaches its variable in the description's `access`
//! (`fmi2::description::access`). A variable or model structure element
//! FMI 3.0 does not have is refused (a misspelling must not drop a
//! variable), as is a description without exactly one independent
//! variable; what is not supported is refused at the element, with the
//! reason, never dropped: clocked states (`previous`, `<ClockedState>`),
//! clock types, structural parameters and the dimensions that name them.
//! A `<Clock>` is read by `clock.rs` into the description's clocks: it is
//! no scalar, so it takes a value reference and no index, and a model
//! structure element or dependency that names it names no scalar. Value
//! references are kept as the file gives them (unique across types in FMI
//! 3.0, so unique per class as the data asks); the model structure and
//! `derivative`, which FMI 3.0 writes by value reference, become the
//! data's 1-based indices, an array's unknown one per element. An
//! `<Alias>` becomes a variable of its own with its original's reference,
//! which is what an alias is in FMI 2.0.
//! `<ScheduledExecution>` is kept with its capabilities; the
//! Co-Simulation attributes of intermediate updates are not (event mode
//! and early return are).

use std::collections::HashMap;

use fmi2::description::access::{Access, Class, ValueType};

use fmi2::description::clocks::{Clocked, Clocks};
use fmi2::description::read::{default_experiment, log_categories, schedules, type_kind, units};
use fmi2::description::{
    CoSimulation, DependencyKind, ModelDescription, ModelExchange, ModelStructure, ReadError,
    ScalarVariable, SimpleType, Unknown, VariableKind, ANNOTATION_TOOL,
};
use fmi2::xml::{parse_tree, Element};

mod clock;
mod variable;

/// The elements the FMI 3.0 schema allows once, refused when repeated.
fn at_most_once(root: &Element) -> Result<(), ReadError> {
    const ROOT: [&str; 10] = [
        "ModelExchange",
        "CoSimulation",
        "ScheduledExecution",
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "ModelVariables",
        "ModelStructure",
        "Annotations",
    ];
    for name in ROOT {
        if let Some(second) = root.children_named(name).nth(1) {
            return Err(second.err(format!(
                "a second <{name}> in <fmiModelDescription>; the schema allows one"
            )));
        }
    }
    Ok(())
}

/// The FMI 2.0 name of the class that holds an FMI 3.0 type's values, as
/// the shared readers take it; `None` for the types whose class is String
/// and whose type definitions hold nothing a text needs.
fn fmi2_name(fmi3: &str) -> Option<&'static str> {
    Some(match ValueType::from_name(fmi3)? {
        ValueType::Enumeration => "Enumeration",
        ValueType::Boolean => "Boolean",
        ValueType::String => "String",
        t => match t.class() {
            Class::Real => "Real",
            Class::Integer => "Integer",
            _ => return None,
        },
    })
}

fn type_definition(t: &Element) -> Result<Option<SimpleType>, ReadError> {
    let Some(base) = t.name.strip_suffix("Type") else {
        return Ok(None);
    };
    if base == "Clock" {
        return Err(t.err(format!(
            "<{} name=\"{}\">: the type Clock is not supported yet",
            t.name,
            t.attr("name").unwrap_or("?")
        )));
    }
    let Some(kind) = fmi2_name(base) else {
        return Ok(None);
    };
    let Some(kind) = type_kind(t, kind)? else {
        return Ok(None);
    };
    Ok(Some(SimpleType {
        name: t.required("name")?,
        description: t.string("description"),
        kind,
    }))
}

/// Where each FMI 3.0 reference's scalars are: the 1-based index of the
/// first and how many (an array's elements are consecutive).
type ByVr = HashMap<u32, (u32, u32)>;

/// The 1-based indices of the scalars of the variable with FMI 3.0
/// reference `vr` (one per element of an array).
fn indices_of(
    at: &Element,
    by_vr: &ByVr,
    vr: u32,
    what: &str,
) -> Result<std::ops::Range<u32>, ReadError> {
    by_vr
        .get(&vr)
        .map(|&(first, n)| first..first + n)
        .ok_or_else(|| {
            at.err(format!(
                "{what} names value reference {vr}, which no variable has"
            ))
        })
}

/// The unknowns `tag` lists, one per scalar: an array's element depends
/// on every element of the arrays its variable depends on (FMI 3.0 does
/// not say which element depends on which).
fn unknowns(structure: &Element, tag: &str, by_vr: &ByVr) -> Result<Vec<Unknown>, ReadError> {
    let mut out = Vec::new();
    for u in structure.children_named(tag) {
        let vr = u.parse::<u32>("valueReference")?.ok_or_else(|| {
            u.err(format!(
                "<{tag}> lacks the required attribute 'valueReference'"
            ))
        })?;
        let indices = indices_of(u, by_vr, vr, &format!("<{tag}>"))?;
        let mut dependencies = None;
        let mut spans = Vec::new();
        if let Some(text) = u.attr("dependencies") {
            let mut list = Vec::new();
            for t in text.split_whitespace() {
                let d = t.parse::<u32>().map_err(|_| {
                    u.err(format!("'{t}' in dependencies is not a value reference"))
                })?;
                let r = indices_of(u, by_vr, d, &format!("the dependencies of <{tag}> {vr}"))?;
                spans.push(r.len());
                list.extend(r);
            }
            dependencies = Some(list);
        }
        let dependencies_kind = u
            .attr("dependenciesKind")
            .map(|v| {
                let kinds = v
                    .split_whitespace()
                    .map(|t| t.parse::<DependencyKind>().map_err(|e| u.err(e)))
                    .collect::<Result<Vec<_>, _>>()?;
                if kinds.len() != spans.len() {
                    return Err(u.err(format!(
                        "<{tag}> {vr} has {} dependenciesKind for {} dependencies",
                        kinds.len(),
                        spans.len()
                    )));
                }
                Ok(kinds
                    .into_iter()
                    .zip(&spans)
                    .flat_map(|(k, &n)| std::iter::repeat_n(k, n))
                    .collect())
            })
            .transpose()?;
        for index in indices {
            out.push(Unknown {
                index,
                dependencies: dependencies.clone(),
                dependencies_kind: dependencies_kind.clone(),
            });
        }
    }
    Ok(out)
}

/// Whether `v` is an FMI 3 version as the schema writes them: `3.` and a
/// minor number, optionally `.` and a patch number, optionally `-` and
/// anything (numbers without leading zeros).
fn is_fmi3_version(v: &str) -> bool {
    let number = |t: &str| {
        !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()) && (t == "0" || !t.starts_with('0'))
    };
    let Some(rest) = v.strip_prefix("3.") else {
        return false;
    };
    let (numbers, suffix) = rest
        .split_once('-')
        .map_or((rest, None), |(n, s)| (n, Some(s)));
    if suffix.is_some_and(str::is_empty) {
        return false;
    }
    let mut parts = numbers.split('.');
    let minor = parts.next().is_some_and(number);
    let patch = parts.next().is_none_or(number);
    minor && patch && parts.next().is_none()
}

/// Reads FMI 3.0 modelDescription.xml text into the description data
/// (`fmi_version` "3.0", or what the file says within 3.x; the
/// `instantiationToken` in `guid`).
pub fn from_xml(text: &str) -> Result<ModelDescription, ReadError> {
    let root = parse_tree(text)?;
    if root.name != "fmiModelDescription" {
        return Err(root.err(format!(
            "the root element is <{}>, not <fmiModelDescription>",
            root.name
        )));
    }
    let fmi_version = root.required("fmiVersion")?;
    if !is_fmi3_version(fmi_version.trim()) {
        return Err(root.err(format!(
            "fmiVersion is \"{fmi_version}\", not an FMI 3.x version"
        )));
    }
    at_most_once(&root)?;
    let model_exchange = root
        .child("ModelExchange")
        .map(|e| -> Result<_, ReadError> {
            Ok(ModelExchange {
                model_identifier: e.required("modelIdentifier")?,
                needs_execution_tool: e.boolean("needsExecutionTool", false)?,
                completed_integrator_step_not_needed: !e
                    .boolean("needsCompletedIntegratorStep", false)?,
                can_be_instantiated_only_once_per_process: e
                    .boolean("canBeInstantiatedOnlyOncePerProcess", false)?,
                can_not_use_memory_management_functions: false,
                can_get_and_set_fmu_state: e.boolean("canGetAndSetFMUState", false)?,
                can_serialize_fmu_state: e.boolean("canSerializeFMUState", false)?,
                provides_directional_derivative: e
                    .boolean("providesDirectionalDerivatives", false)?,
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
                max_output_derivative_order: e.parse("maxOutputDerivativeOrder")?.unwrap_or(0),
                can_be_instantiated_only_once_per_process: e
                    .boolean("canBeInstantiatedOnlyOncePerProcess", false)?,
                can_get_and_set_fmu_state: e.boolean("canGetAndSetFMUState", false)?,
                can_serialize_fmu_state: e.boolean("canSerializeFMUState", false)?,
                provides_directional_derivative: e
                    .boolean("providesDirectionalDerivatives", false)?,
                has_event_mode: e.boolean("hasEventMode", false)?,
                might_return_early_from_do_step: e.boolean("mightReturnEarlyFromDoStep", false)?,
                ..CoSimulation::default()
            })
        })
        .transpose()?;
    let scheduled_execution = root
        .child("ScheduledExecution")
        .map(|e| -> Result<_, ReadError> {
            Ok(fmi2::description::ScheduledExecution {
                model_identifier: e.required("modelIdentifier")?,
                needs_execution_tool: e.boolean("needsExecutionTool", false)?,
                can_be_instantiated_only_once_per_process: e
                    .boolean("canBeInstantiatedOnlyOncePerProcess", false)?,
                can_get_and_set_fmu_state: e.boolean("canGetAndSetFMUState", false)?,
                can_serialize_fmu_state: e.boolean("canSerializeFMUState", false)?,
            })
        })
        .transpose()?;
    let mut type_definitions = Vec::new();
    if let Some(types) = root.child("TypeDefinitions") {
        for t in &types.children {
            type_definitions.extend(type_definition(t)?);
        }
    }
    let mut sampling = Vec::new();
    if let Some(annotations) = root.child("Annotations") {
        for a in annotations.children_named("Annotation") {
            if a.attr("type") == Some(ANNOTATION_TOOL) {
                sampling.extend(schedules(a)?);
            }
        }
    }
    let vars = root.child("ModelVariables").ok_or_else(|| {
        root.err("<fmiModelDescription> lacks the required element <ModelVariables>")
    })?;
    let limit = fmi2::limits::MAX_VARIABLES;
    if vars.children.len() > limit {
        return Err(vars.err(format!(
            "{} variables is more than the limit of {limit}",
            vars.children.len()
        )));
    }
    let mut model_variables: Vec<ScalarVariable> = Vec::with_capacity(vars.children.len());
    let mut access = Access::default();
    let mut refs = variable::Refs::above(variable::largest_reference(vars));
    let mut derivatives = Vec::new();
    // The scalars of each value reference's variable (an alias shares
    // them).
    let mut by_vr: ByVr = HashMap::with_capacity(vars.children.len());
    // The clocks, and the clocked variables with the references of their
    // clocks, checked once every clock is known.
    let mut clocks = Vec::new();
    let mut clocked = Vec::new();
    let duplicate = |vr: u32, e: &Element| {
        e.err(format!(
            "value reference {} is used by both '{}' and '{}' (FMI 3.0 gives every variable its own; an alias is an <Alias> element)",
            vr,
            // The first variable of that reference, looked for only
            // now: reading keeps no names for an error it rarely has.
            vars.children
                .iter()
                .find(|c| c.parse::<u32>("valueReference").ok().flatten() == Some(vr))
                .and_then(|c| c.attr("name"))
                .unwrap_or("?"),
            e.attr("name").unwrap_or("?")
        ))
    };
    for e in &vars.children {
        let first = model_variables.len() as u32 + 1;
        if e.name == "Clock" {
            let c = clock::read(e)?;
            if by_vr.contains_key(&c.value_reference) {
                return Err(duplicate(c.value_reference, e));
            }
            // A clock has no scalars: a model structure element or a
            // dependency that names it names none.
            by_vr.insert(c.value_reference, (first, 0));
            clocks.push(c);
            continue;
        }
        let v = variable::read(e, &mut refs, &mut access)?;
        if by_vr.contains_key(&v.vr) {
            return Err(duplicate(v.vr, e));
        }
        if v.scalars
            .first()
            .is_some_and(|s| s.causality == fmi2::description::Causality::Independent)
            && (!matches!(&*e.name, "Float64" | "Float32") || v.len != 1)
        {
            return Err(e.err(format!(
                "<{} name=\"{}\">: the independent variable of FMI 3.0 is a scalar Float64 or Float32",
                e.name,
                e.attr("name").unwrap_or("?")
            )));
        }
        by_vr.insert(v.vr, (first, v.len as u32));
        if let Some(refs) = v.clocks {
            clocked.push((first, v.scalars.len() as u32, refs, e));
        }
        if let Some(d) = v.derivative {
            derivatives.push((first, v.len as u32, d, e));
        }
        if model_variables.len() + v.scalars.len() > limit {
            return Err(vars.err(format!(
                "the variables have more scalars (array elements and aliases counted) than the limit of {limit}"
            )));
        }
        model_variables.extend(v.scalars);
    }
    let independent = model_variables
        .iter()
        .filter(|v| v.causality == fmi2::description::Causality::Independent)
        .count();
    if independent != 1 {
        return Err(vars.err(format!(
            "FMI 3.0 needs exactly one variable of causality independent; this description has {independent}"
        )));
    }
    for (first, n, vr, e) in derivatives {
        let states = indices_of(e, &by_vr, vr, "the derivative attribute")?;
        if states.len() != n as usize {
            return Err(e.err(format!(
                "<{} name=\"{}\">: {n} elements, but its state (value reference {vr}) has {}",
                e.name,
                e.attr("name").unwrap_or("?"),
                states.len()
            )));
        }
        for (k, state) in states.enumerate() {
            if let VariableKind::Real { derivative, .. } =
                &mut model_variables[(first as usize - 1) + k].kind
            {
                *derivative = Some(state);
            }
        }
    }
    let clocks = clocked_by(clocks, clocked)?;
    let structure = root.child("ModelStructure").ok_or_else(|| {
        root.err("<fmiModelDescription> lacks the required element <ModelStructure>")
    })?;
    if let Some(c) = structure.child("ClockedState") {
        return Err(c.err("<ClockedState>: clocked states are not supported yet"));
    }
    const STRUCTURE: [&str; 5] = [
        "Output",
        "ContinuousStateDerivative",
        "ClockedState",
        "InitialUnknown",
        "EventIndicator",
    ];
    if let Some(other) = structure
        .children
        .iter()
        .find(|c| !STRUCTURE.contains(&&*c.name))
    {
        return Err(other.err(format!(
            "<{}> is not an element of FMI 3.0's <ModelStructure> ({})",
            other.name,
            STRUCTURE.join(", ")
        )));
    }
    let model_structure = ModelStructure {
        outputs: unknowns(structure, "Output", &by_vr)?,
        derivatives: unknowns(structure, "ContinuousStateDerivative", &by_vr)?,
        initial_unknowns: unknowns(structure, "InitialUnknown", &by_vr)?,
    };
    let event_indicators = unknowns(structure, "EventIndicator", &by_vr)?.len() as u32;
    // An event indicator is a continuous-time float: the importer watches
    // its sign change between integrator steps.
    for e in structure.children_named("EventIndicator") {
        let Some(vr) = e.parse::<u32>("valueReference")? else {
            continue;
        };
        let Some(&(first, n)) = by_vr.get(&vr) else {
            continue;
        };
        for v in &model_variables[first as usize - 1..(first + n) as usize - 1] {
            let float = matches!(v.kind, VariableKind::Real { .. });
            if !float || v.variability != fmi2::description::Variability::Continuous {
                return Err(e.err(format!(
                    "<EventIndicator valueReference=\"{vr}\">: variable '{}' is {}{}; an event indicator is a continuous Float64 or Float32",
                    v.name,
                    v.variability.as_str(),
                    if float { "" } else { ", not a float" }
                )));
            }
        }
    }
    Ok(ModelDescription {
        fmi_version: fmi_version.trim().to_string(),
        model_name: root.required("modelName")?,
        guid: root.required("instantiationToken")?,
        description: root.string("description"),
        author: root.string("author"),
        version: root.string("version"),
        copyright: root.string("copyright"),
        license: root.string("license"),
        generation_tool: root.string("generationTool"),
        generation_date_and_time: root.string("generationDateAndTime"),
        variable_naming_convention: root.string("variableNamingConvention"),
        number_of_event_indicators: (event_indicators > 0).then_some(event_indicators),
        model_exchange,
        co_simulation,
        scheduled_execution,
        unit_definitions: units(&root)?,
        type_definitions,
        log_categories: log_categories(&root)?,
        default_experiment: default_experiment(&root)?,
        sampling,
        model_variables,
        model_structure,
        access,
        clocks,
    })
}

/// The clocks with the variables each one clocks (`(first index,
/// scalars, clock references, element)` of each clocked variable): every
/// reference must be a clock of the description.
fn clocked_by(
    clocks: Vec<fmi2::description::clocks::Clock>,
    clocked: Vec<(u32, u32, Vec<u32>, &Element)>,
) -> Result<Clocks, ReadError> {
    let known: std::collections::HashSet<u32> = clocks.iter().map(|c| c.value_reference).collect();
    let mut out = Vec::with_capacity(clocked.len());
    for (first, count, refs, e) in clocked {
        if let Some(r) = refs.iter().find(|r| !known.contains(r)) {
            return Err(e.err(format!(
                "<{} name=\"{}\">: clocks lists value reference {r}, which is not a <Clock> of this description",
                e.name,
                e.attr("name").unwrap_or("?")
            )));
        }
        out.push(Clocked {
            first,
            count,
            clocks: refs,
        });
    }
    Ok(Clocks {
        clocks,
        clocked: out,
    })
}
