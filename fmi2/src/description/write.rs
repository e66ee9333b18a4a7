//! The deterministic writer of modelDescription.xml: the same description
//! always gives the same text (the GUID is a hash of it). The parts both
//! standards write alike are public functions, which the FMI 3.0 writer in
//! `fmi3` uses too.

use std::fmt::Write as _;

use super::*;

use crate::xml_write::indices_into;
pub use crate::xml_write::Attrs;

/// A real type's or variable's unit, bounds and nominal value (the same
/// attributes in both standards).
pub fn real_attrs(a: Attrs, r: &RealAttributes) -> Attrs {
    a.opt("quantity", &r.quantity)
        .opt("unit", &r.unit)
        .opt("displayUnit", &r.display_unit)
        .b("relativeQuantity", r.relative_quantity, false)
        .f("min", r.min)
        .f("max", r.max)
        .f("nominal", r.nominal)
        .b("unbounded", r.unbounded, false)
}

// What both standards' descriptions write alike, for this writer and the
// FMI 3.0 one (`fmi3::description::to_xml`): the same bytes from both.

/// `<UnitDefinitions>`, nothing when there are no units.
pub fn write_units(out: &mut String, units: &[Unit]) {
    if units.is_empty() {
        return;
    }
    out.push_str("  <UnitDefinitions>\n");
    for u in units {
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

/// `<LogCategories>`, nothing when there are none.
pub fn write_log_categories(out: &mut String, categories: &[LogCategory]) {
    if categories.is_empty() {
        return;
    }
    out.push_str("  <LogCategories>\n");
    for c in categories {
        let a = Attrs::new()
            .s("name", &c.name)
            .opt("description", &c.description);
        let _ = writeln!(out, "    <Category{}/>", a.0);
    }
    out.push_str("  </LogCategories>\n");
}

/// `<DefaultExperiment>`, when there is one.
pub fn write_default_experiment(out: &mut String, d: Option<&DefaultExperiment>) {
    if let Some(d) = d {
        let a = Attrs::new()
            .f("startTime", d.start_time)
            .f("stopTime", d.stop_time)
            .f("tolerance", d.tolerance)
            .f("stepSize", d.step_size);
        let _ = writeln!(out, "  <DefaultExperiment{}/>", a.0);
    }
}

/// Our schedules, the one element inside the standard's annotation
/// element (FMI 2.0's `<Tool name="dfc">`, FMI 3.0's `<Annotation
/// type="dfc">`), at the depth both put it.
pub fn write_schedules(out: &mut String, sampling: &[Sampling]) {
    let _ = writeln!(
        out,
        "      <dfc:Schedules xmlns:dfc=\"{ANNOTATION_NAMESPACE}\">"
    );
    for sm in sampling {
        let a = Attrs::new()
            .f("period", Some(sm.period))
            .f("offset", Some(sm.offset));
        let _ = writeln!(out, "        <dfc:Sampling{}/>", a.0);
    }
    out.push_str("      </dfc:Schedules>\n");
}

/// One type definition's element, `<tag .../>` (with its items for an
/// enumeration), at `indent`: `a` holds what comes before the type's own
/// attributes (FMI 3.0 puts the name there; FMI 2.0 has it on the
/// `<SimpleType>` around).
pub fn write_type(out: &mut String, indent: &str, tag: &str, a: Attrs, kind: &TypeKind) {
    match kind {
        TypeKind::Real(r) => {
            let _ = writeln!(out, "{indent}<{tag}{}/>", real_attrs(a, r).0);
        }
        TypeKind::Integer { quantity, min, max } => {
            let a = a.opt("quantity", quantity).i("min", *min).i("max", *max);
            let _ = writeln!(out, "{indent}<{tag}{}/>", a.0);
        }
        TypeKind::Boolean | TypeKind::String => {
            let _ = writeln!(out, "{indent}<{tag}{}/>", a.0);
        }
        TypeKind::Enumeration { quantity, items } => {
            let _ = writeln!(out, "{indent}<{tag}{}>", a.opt("quantity", quantity).0);
            for (name, value, description) in items {
                let item = Attrs::new()
                    .s("name", name)
                    .i("value", Some(value))
                    .opt("description", description);
                let _ = writeln!(out, "{indent}  <Item{}/>", item.0);
            }
            let _ = writeln!(out, "{indent}</{tag}>");
        }
    }
}

/// The attributes a variable starts with in both standards' writers: its
/// name, reference and description (an FMI 3.0 array's own), then `v`'s
/// causality, variability, initial and set rule.
pub fn common_attrs(
    name: &str,
    vr: u32,
    description: &Option<String>,
    v: &ScalarVariable,
) -> Attrs {
    Attrs::new()
        .s("name", name)
        .i("valueReference", Some(vr))
        .opt("description", description)
        .s("causality", v.causality.as_str())
        .s("variability", v.variability.as_str())
        .i("initial", v.initial.map(|i| i.as_str()))
        .i(
            "canHandleMultipleSetPerTimeInstant",
            v.can_handle_multiple_set_per_time_instant,
        )
}

/// A variable's type-specific attributes appended to `a`, in both
/// standards' order: `derivative` as the caller's standard names the
/// state (an index in FMI 2.0, a value reference in FMI 3.0), and a
/// String's start as an attribute only when `string_start` (FMI 3.0
/// writes a `<Start>` child instead).
pub fn variable_attrs(
    a: Attrs,
    kind: &VariableKind,
    derivative: Option<u32>,
    string_start: bool,
) -> Attrs {
    match kind {
        VariableKind::Real {
            declared_type,
            attributes,
            start,
            reinit,
            ..
        } => real_attrs(a.opt("declaredType", declared_type), attributes)
            .f("start", *start)
            .i("derivative", derivative)
            .b("reinit", *reinit, false),
        VariableKind::Integer {
            declared_type,
            quantity,
            min,
            max,
            start,
        } => a
            .opt("declaredType", declared_type)
            .opt("quantity", quantity)
            .i("min", *min)
            .i("max", *max)
            .i("start", *start),
        VariableKind::Boolean {
            declared_type,
            start,
        } => a.opt("declaredType", declared_type).i("start", *start),
        VariableKind::String {
            declared_type,
            start,
        } => {
            let a = a.opt("declaredType", declared_type);
            if string_start {
                a.opt("start", start)
            } else {
                a
            }
        }
        VariableKind::Enumeration {
            declared_type,
            quantity,
            min,
            max,
            start,
        } => a
            .s("declaredType", declared_type)
            .opt("quantity", quantity)
            .i("min", *min)
            .i("max", *max)
            .i("start", *start),
    }
}

fn write_unknowns(out: &mut String, tag: &str, list: &[Unknown]) {
    if list.is_empty() {
        return;
    }
    let _ = writeln!(out, "    <{tag}>");
    for u in list {
        let mut a = Attrs::new().i("index", Some(u.index));
        if let Some(d) = &u.dependencies {
            a = a.with("dependencies", |out| indices_into(out, d));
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
        self.to_xml_with_guid(&self.guid)
    }

    /// [`ModelDescription::to_xml`] with `guid` in place of the
    /// description's own (the GUID is the hash of the text written with
    /// an empty one).
    pub(super) fn to_xml_with_guid(&self, guid: &str) -> String {
        let mut out = String::with_capacity(4096 + 320 * self.model_variables.len());
        out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        let top = Attrs::new()
            .s("fmiVersion", &self.fmi_version)
            .s("modelName", &self.model_name)
            .s("guid", guid)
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
        write_units(&mut out, &self.unit_definitions);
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
                let tag = match &t.kind {
                    TypeKind::Real(_) => "Real",
                    TypeKind::Integer { .. } => "Integer",
                    TypeKind::Boolean => "Boolean",
                    TypeKind::String => "String",
                    TypeKind::Enumeration { .. } => "Enumeration",
                };
                write_type(&mut out, "      ", tag, Attrs::new(), &t.kind);
                out.push_str("    </SimpleType>\n");
            }
            out.push_str("  </TypeDefinitions>\n");
        }
        write_log_categories(&mut out, &self.log_categories);
        write_default_experiment(&mut out, self.default_experiment.as_ref());
        if !self.sampling.is_empty() {
            out.push_str("  <VendorAnnotations>\n");
            // The schema allows one element inside <Tool>: a wrapper in
            // our namespace holds the schedules.
            let _ = writeln!(out, "    <Tool name=\"{ANNOTATION_TOOL}\">");
            write_schedules(&mut out, &self.sampling);
            out.push_str("    </Tool>\n  </VendorAnnotations>\n");
        }
        out.push_str("  <ModelVariables>\n");
        for (i, v) in self.model_variables.iter().enumerate() {
            let a = common_attrs(&v.name, v.value_reference, &v.description, v);
            let _ = writeln!(out, "    <!-- index {} -->", i + 1);
            let _ = writeln!(out, "    <ScalarVariable{}>", a.0);
            let derivative = match &v.kind {
                VariableKind::Real { derivative, .. } => *derivative,
                _ => None,
            };
            let a = variable_attrs(Attrs::new(), &v.kind, derivative, true);
            let tag = match &v.kind {
                VariableKind::Real { .. } => "Real",
                VariableKind::Integer { .. } => "Integer",
                VariableKind::Boolean { .. } => "Boolean",
                VariableKind::String { .. } => "String",
                VariableKind::Enumeration { .. } => "Enumeration",
            };
            let _ = writeln!(out, "      <{tag}{}/>", a.0);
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
