//! The FMI 3.0 modelDescription.xml read into the description data, over
//! the same well-formed, bounded element tree as the FMI 2.0 reader
//! (`fmi2::xml`: linear time, depth and size limits, line and column in
//! every error).
//!
//! What the data holds is read; a variable or model structure element
//! FMI 3.0 does not have is refused (a misspelling must not drop a
//! variable), as is a description without exactly one independent
//! variable; what the data cannot hold yet is refused at the element, with
//! the reason, never dropped: the FMI 3.0 types beyond
//! Float64, Int32, Boolean, String and Enumeration, arrays (`<Dimension>`),
//! clocks and clocked variables (issue 24), structural parameters. Value
//! references are kept as the file gives them (unique across types in FMI
//! 3.0, so unique per type as the data asks); the model structure and
//! `derivative`, which FMI 3.0 writes by value reference, become the
//! data's 1-based indices. An `<Alias>` becomes a variable of its own with
//! its original's reference, which is what an alias is in FMI 2.0.
//! `<ScheduledExecution>` and the Co-Simulation attributes of event mode
//! and intermediate updates are not kept: a master offered nothing else
//! than Scheduled Execution finds neither `co_simulation` nor
//! `model_exchange` and refuses the FMU, as it does any FMU without them.

use std::collections::HashMap;

use fmi2::description::read::{
    default_experiment, log_categories, schedules, type_kind, units, variable_kind,
};
use fmi2::description::{
    CoSimulation, DependencyKind, ModelDescription, ModelExchange, ModelStructure, ReadError,
    ScalarVariable, SimpleType, Unknown, VariableKind, ANNOTATION_TOOL,
};
use fmi2::xml::{parse_tree, Element};

/// The FMI 3.0 variable elements this reader refuses, each with why.
const UNSUPPORTED_TYPES: [&str; 10] = [
    "Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32", "Int64", "UInt64", "Binary", "Clock",
];

fn unsupported(e: &Element, what: &str) -> ReadError {
    e.err(format!(
        "<{} name=\"{}\">: {what} is not supported yet",
        e.name,
        e.attr("name").unwrap_or("?")
    ))
}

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

/// The FMI 2.0 name of an FMI 3.0 type, as the shared readers take it.
fn fmi2_name(fmi3: &str) -> Option<&'static str> {
    Some(match fmi3 {
        "Float64" => "Real",
        "Int32" => "Integer",
        "Boolean" => "Boolean",
        "String" => "String",
        "Enumeration" => "Enumeration",
        _ => return None,
    })
}

fn type_definition(t: &Element) -> Result<Option<SimpleType>, ReadError> {
    let Some(base) = t.name.strip_suffix("Type") else {
        return Ok(None);
    };
    let Some(kind) = fmi2_name(base) else {
        return Err(t.err(format!(
            "<{} name=\"{}\">: the type {base} is not supported yet",
            t.name,
            t.attr("name").unwrap_or("?")
        )));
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

/// One variable element as the data's variable, with its `derivative`
/// still a value reference (resolved once every variable is known).
fn variable(v: &Element) -> Result<(ScalarVariable, Option<u32>), ReadError> {
    let name = &*v.name;
    if UNSUPPORTED_TYPES.contains(&name) {
        return Err(unsupported(v, &format!("the FMI 3.0 type {name}")));
    }
    if v.child("Dimension").is_some() {
        return Err(unsupported(v, "an array variable (<Dimension>)"));
    }
    if v.attr("clocks").is_some() || v.attr("previous").is_some() {
        return Err(unsupported(v, "a clocked variable (clocks, previous)"));
    }
    if v.attr("causality") == Some("structuralParameter") {
        return Err(unsupported(v, "a structural parameter"));
    }
    let Some(fmi2_kind) = fmi2_name(name) else {
        // Every element FMI 3.0 allows here is a variable: a misspelt one
        // would otherwise drop a variable silently.
        return Err(v.err(format!(
            "<{name}> is not an FMI 3.0 variable element (Float32, Float64, Int8 .. UInt64, Boolean, String, Binary, Clock, Enumeration)"
        )));
    };
    let mut kind = variable_kind(v, fmi2_kind)?;
    // Two things FMI 3.0 writes its own way: a derivative names its state
    // by value reference (resolved once every variable is known), and a
    // String's start is a <Start> child.
    let mut derivative = None;
    match &mut kind {
        VariableKind::Real { derivative: d, .. } => derivative = d.take(),
        VariableKind::String { start, .. } => {
            let starts: Vec<&Element> = v.children_named("Start").collect();
            if starts.len() > 1 {
                return Err(unsupported(v, "more than one <Start> (an array's)"));
            }
            *start = starts.first().map(|s| s.required("value")).transpose()?;
        }
        _ => {}
    }
    Ok((
        ScalarVariable {
            name: v.required("name")?,
            value_reference: v.parse("valueReference")?.ok_or_else(|| {
                v.err(format!(
                    "<{name}> lacks the required attribute 'valueReference'"
                ))
            })?,
            description: v.string("description"),
            causality: v
                .enumerated("causality")?
                .unwrap_or(fmi2::description::Causality::Local),
            variability: v.enumerated("variability")?.unwrap_or(match name {
                "Float64" => fmi2::description::Variability::Continuous,
                _ => fmi2::description::Variability::Discrete,
            }),
            initial: v.enumerated("initial")?,
            can_handle_multiple_set_per_time_instant: v
                .attr("canHandleMultipleSetPerTimeInstant")
                .map(|_| v.boolean("canHandleMultipleSetPerTimeInstant", false))
                .transpose()?,
            kind,
        },
        derivative,
    ))
}

/// The 1-based index of the variable with FMI 3.0 reference `vr`.
fn index_of(
    at: &Element,
    by_vr: &HashMap<u32, u32>,
    vr: u32,
    what: &str,
) -> Result<u32, ReadError> {
    by_vr.get(&vr).copied().ok_or_else(|| {
        at.err(format!(
            "{what} names value reference {vr}, which no variable has"
        ))
    })
}

fn unknowns(
    structure: &Element,
    tag: &str,
    by_vr: &HashMap<u32, u32>,
) -> Result<Vec<Unknown>, ReadError> {
    structure
        .children_named(tag)
        .map(|u| {
            let vr = u.parse::<u32>("valueReference")?.ok_or_else(|| {
                u.err(format!(
                    "<{tag}> lacks the required attribute 'valueReference'"
                ))
            })?;
            let index = index_of(u, by_vr, vr, &format!("<{tag}>"))?;
            let dependencies = u
                .attr("dependencies")
                .map(|text| {
                    text.split_whitespace()
                        .map(|t| {
                            let d = t.parse::<u32>().map_err(|_| {
                                u.err(format!("'{t}' in dependencies is not a value reference"))
                            })?;
                            index_of(u, by_vr, d, &format!("the dependencies of <{tag}> {vr}"))
                        })
                        .collect::<Result<Vec<_>, _>>()
                })
                .transpose()?;
            let dependencies_kind = u
                .attr("dependenciesKind")
                .map(|v| {
                    v.split_whitespace()
                        .map(|t| t.parse::<DependencyKind>().map_err(|e| u.err(e)))
                        .collect::<Result<Vec<_>, _>>()
                })
                .transpose()?;
            Ok(Unknown {
                index,
                dependencies,
                dependencies_kind,
            })
        })
        .collect()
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
                ..CoSimulation::default()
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
    let mut derivatives = Vec::new();
    // 1-based index of each value reference's variable (its first: an
    // alias shares it).
    let mut by_vr: HashMap<u32, u32> = HashMap::with_capacity(vars.children.len());
    for e in &vars.children {
        let (v, derivative) = variable(e)?;
        if let Some(&first) = by_vr.get(&v.value_reference) {
            return Err(e.err(format!(
                "value reference {} is used by both '{}' and '{}' (FMI 3.0 gives every variable its own; an alias is an <Alias> element)",
                v.value_reference,
                model_variables[first as usize - 1].name,
                v.name
            )));
        }
        by_vr.insert(v.value_reference, model_variables.len() as u32 + 1);
        let aliases: Vec<ScalarVariable> = e
            .children_named("Alias")
            .map(|a| -> Result<_, ReadError> {
                let mut alias = v.clone();
                alias.name = a.required("name")?;
                alias.description = a.string("description");
                if let VariableKind::Real { attributes, .. } = &mut alias.kind {
                    if let Some(d) = a.string("displayUnit") {
                        attributes.display_unit = Some(d);
                    }
                }
                Ok(alias)
            })
            .collect::<Result<_, _>>()?;
        if let Some(d) = derivative {
            derivatives.push((model_variables.len(), d, e));
        }
        model_variables.push(v);
        model_variables.extend(aliases);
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
    for (i, vr, e) in derivatives {
        let index = index_of(e, &by_vr, vr, "the derivative attribute")?;
        if let VariableKind::Real { derivative, .. } = &mut model_variables[i].kind {
            *derivative = Some(index);
        }
    }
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
    let event_indicators = structure.children_named("EventIndicator").count() as u32;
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
        unit_definitions: units(&root)?,
        type_definitions,
        log_categories: log_categories(&root)?,
        default_experiment: default_experiment(&root)?,
        sampling,
        model_variables,
        model_structure,
    })
}
