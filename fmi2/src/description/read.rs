//! The reader of modelDescription.xml, over the well-formed element tree
//! of [`crate::xml`]: required attributes, values and enumeration strings
//! checked, errors with the line and column of their element. The parts
//! both standards write alike (units, log categories, the default
//! experiment, a real's attributes, our schedules) are public functions,
//! which the FMI 3.0 reader in `fmi3` uses too.

use super::*;
use crate::xml::{parse_tree, Element};

/// A real type's or variable's unit, bounds and nominal value (the same
/// attributes in both standards).
pub fn read_real_attrs(e: &Element) -> Result<RealAttributes, ReadError> {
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

// What both standards' descriptions write alike, for this reader and the
// FMI 3.0 one (`fmi3::description::from_xml`).

/// `<UnitDefinitions>`, empty when absent.
pub fn units(root: &Element) -> Result<Vec<Unit>, ReadError> {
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
                    // FMI 3.0's inverse display units (display = factor /
                    // value + offset) have no place in this data.
                    if d.boolean("inverse", false)? {
                        return Err(d.err(format!(
                            "<DisplayUnit name=\"{}\"> is inverse, which is not supported",
                            d.attr("name").unwrap_or("?")
                        )));
                    }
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
    Ok(unit_definitions)
}

/// `<LogCategories>`, empty when absent.
pub fn log_categories(root: &Element) -> Result<Vec<LogCategory>, ReadError> {
    Ok(root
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
        .unwrap_or_default())
}

/// `<DefaultExperiment>`.
pub fn default_experiment(root: &Element) -> Result<Option<DefaultExperiment>, ReadError> {
    root.child("DefaultExperiment")
        .map(|d| -> Result<_, ReadError> {
            Ok(DefaultExperiment {
                start_time: d.real("startTime")?,
                stop_time: d.real("stopTime")?,
                tolerance: d.real("tolerance")?,
                step_size: d.real("stepSize")?,
            })
        })
        .transpose()
}

/// The sample schedules inside our annotation element (FMI 2.0's `<Tool
/// name="dfc">`, FMI 3.0's `<Annotation type="dfc">`).
pub fn schedules(annotation: &Element) -> Result<Vec<Sampling>, ReadError> {
    let mut sampling = Vec::new();
    for e in annotation
        .children_local("Schedules")
        .flat_map(|w| w.children_local("Sampling"))
    {
        let period = e.real("period")?.unwrap_or(f64::NAN);
        let offset = e.real("offset")?.unwrap_or(0.0);
        if !(period > 0.0 && period.is_finite() && offset >= 0.0 && offset.is_finite()) {
            return Err(ReadError {
                line: e.line,
                column: e.column,
                message: format!(
                    "Sampling needs period > 0 and offset >= 0 (period {period}, offset {offset})"
                ),
            });
        }
        sampling.push(Sampling { period, offset });
    }
    Ok(sampling)
}

/// A type definition's kind from its element `e`, by the FMI 2.0 name of
/// its type (`Real`, `Integer`, `Boolean`, `String`, `Enumeration`; the
/// FMI 3.0 reader maps its own names onto these); `None` for any other.
pub fn type_kind(e: &Element, kind: &str) -> Result<Option<TypeKind>, ReadError> {
    Ok(Some(match kind {
        "Real" => TypeKind::Real(read_real_attrs(e)?),
        "Integer" => TypeKind::Integer {
            quantity: e.string("quantity"),
            min: e.parse("min")?,
            max: e.parse("max")?,
        },
        "Boolean" => TypeKind::Boolean,
        "String" => TypeKind::String,
        "Enumeration" => TypeKind::Enumeration {
            quantity: e.string("quantity"),
            items: e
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
        _ => return Ok(None),
    }))
}

/// A variable's type-specific part from the element `e` holding its
/// attributes, by the FMI 2.0 name of its type (anything else is an
/// Enumeration). `derivative` is read as it is written (an index in FMI
/// 2.0; the FMI 3.0 reader resolves its value reference itself), and a
/// String's start is its `start` attribute (FMI 3.0 has a `<Start>` child,
/// which its reader puts in).
pub fn variable_kind(e: &Element, kind: &str) -> Result<VariableKind, ReadError> {
    Ok(match kind {
        "Real" => VariableKind::Real {
            declared_type: e.string("declaredType"),
            attributes: read_real_attrs(e)?,
            start: e.real("start")?,
            derivative: e.parse("derivative")?,
            reinit: e.boolean("reinit", false)?,
        },
        "Integer" => VariableKind::Integer {
            declared_type: e.string("declaredType"),
            quantity: e.string("quantity"),
            min: e.parse("min")?,
            max: e.parse("max")?,
            start: e.parse("start")?,
        },
        "Boolean" => VariableKind::Boolean {
            declared_type: e.string("declaredType"),
            start: e
                .attr("start")
                .map(|_| e.boolean("start", false))
                .transpose()?,
        },
        "String" => VariableKind::String {
            declared_type: e.string("declaredType"),
            start: e.string("start"),
        },
        _ => VariableKind::Enumeration {
            declared_type: e.required("declaredType")?,
            quantity: e.string("quantity"),
            min: e.parse("min")?,
            max: e.parse("max")?,
            start: e.parse("start")?,
        },
    })
}

/// Whether an element of a `<ScalarVariable>` is its type.
fn is_type_element(name: &str) -> bool {
    matches!(
        name,
        "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
    )
}

/// The elements the FMI 2.0 schema allows once (`maxOccurs` 1): a second
/// one is an error at its place, never silently ignored (which of two
/// `<CoSimulation>` elements would a master believe?).
fn at_most_once(root: &Element) -> Result<(), ReadError> {
    const ROOT: [&str; 9] = [
        "ModelExchange",
        "CoSimulation",
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "VendorAnnotations",
        "ModelVariables",
        "ModelStructure",
    ];
    let once = |parent: &Element, names: &[&str]| -> Result<(), ReadError> {
        for name in names {
            if let Some(second) = parent.children_named(name).nth(1) {
                return Err(second.err(format!(
                    "a second <{name}> in <{}>; the schema allows one",
                    parent.name
                )));
            }
        }
        Ok(())
    };
    once(root, &ROOT)?;
    if let Some(s) = root.child("ModelStructure") {
        once(s, &["Outputs", "Derivatives", "InitialUnknowns"])?;
    }
    if let Some(units) = root.child("UnitDefinitions") {
        for u in units.children_named("Unit") {
            once(u, &["BaseUnit"])?;
        }
    }
    Ok(())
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
        at_most_once(&root)?;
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
                    ..CoSimulation::default()
                })
            })
            .transpose()?;
        let unit_definitions = units(&root)?;
        let mut type_definitions = Vec::new();
        if let Some(types) = root.child("TypeDefinitions") {
            for t in types.children_named("SimpleType") {
                let inner = t
                    .children
                    .first()
                    .ok_or_else(|| t.err("<SimpleType> has no type element"))?;
                let kind = type_kind(inner, &inner.name)?
                    .ok_or_else(|| inner.err(format!("unknown type element <{}>", inner.name)))?;
                type_definitions.push(SimpleType {
                    name: t.required("name")?,
                    description: t.string("description"),
                    kind,
                });
            }
        }
        let log_categories = log_categories(&root)?;
        let default_experiment = default_experiment(&root)?;
        let mut sampling = Vec::new();
        if let Some(va) = root.child("VendorAnnotations") {
            for tool in va.children_named("Tool") {
                if tool.attr("name") == Some(ANNOTATION_TOOL) {
                    sampling.extend(schedules(tool)?);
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
                    .find(|c| is_type_element(&c.name))
                    .ok_or_else(|| {
                        v.err(format!(
                            "<ScalarVariable name=\"{}\"> has no type element",
                            v.attr("name").unwrap_or("?")
                        ))
                    })?;
                if let Some(second) = v
                    .children
                    .iter()
                    .filter(|c| is_type_element(&c.name))
                    .nth(1)
                {
                    return Err(second.err(format!(
                        "<ScalarVariable name=\"{}\"> has a second type element <{}> (after <{}>); a variable has exactly one",
                        v.attr("name").unwrap_or("?"),
                        second.name,
                        inner.name
                    )));
                }
                let kind = variable_kind(inner, &inner.name)?;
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
            return Err(
                root.err("<fmiModelDescription> lacks the required element <ModelStructure>")
            );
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
            scheduled_execution: None,
            unit_definitions,
            type_definitions,
            log_categories,
            default_experiment,
            sampling,
            model_variables,
            model_structure,
            access: Default::default(),
            clocks: Default::default(),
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
