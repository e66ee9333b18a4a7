//! The FMI 3.0 reader: what the description data holds is read, what it
//! cannot hold yet is refused at its element with the reason, and the
//! model structure's value references become indices.

#![allow(clippy::unwrap_used)]

use fmi2::description::{Causality, VariableKind};
use fmi3::description::from_xml;

fn doc(variables: &str, structure: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"3.0\" modelName=\"M\" instantiationToken=\"tok\">\n<CoSimulation modelIdentifier=\"M\" canHandleVariableCommunicationStepSize=\"true\" hasEventMode=\"true\"/>\n<ModelVariables>\n{variables}\n</ModelVariables>\n<ModelStructure>{structure}</ModelStructure>\n</fmiModelDescription>\n"
    )
}

const TIME: &str =
    r#"<Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>"#;

fn refused(variables: &str, structure: &str) -> String {
    let e = from_xml(&doc(variables, structure)).unwrap_err();
    format!("{}:{}: {}", e.line, e.column, e.message)
}

#[test]
fn variables_structure_and_aliases_read_into_the_data() {
    let d = from_xml(&doc(
        &format!(
            r#"{TIME}
<Float64 name="x" valueReference="7" causality="local" variability="continuous" initial="exact" start="1.5" unit="m"/>
<Float64 name="der(x)" valueReference="8" causality="local" variability="continuous" derivative="7"/>
<Int32 name="n" valueReference="9" causality="parameter" variability="fixed" start="3"/>
<Boolean name="on" valueReference="10" causality="input" start="true"/>
<String name="label" valueReference="11" causality="parameter" variability="fixed"><Start value="a &lt; b"/></String>
<Float64 name="y" valueReference="12" causality="output" variability="continuous"><Alias name="y_alias" description="the same"/></Float64>"#
        ),
        r#"<Output valueReference="12" dependencies="7 10" dependenciesKind="dependent dependent"/><ContinuousStateDerivative valueReference="8" dependencies="7"/><InitialUnknown valueReference="12"/>"#,
    ))
    .unwrap();
    assert_eq!(d.fmi_version, "3.0");
    assert_eq!(d.guid, "tok");
    let names: Vec<&str> = d.model_variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        ["time", "x", "der(x)", "n", "on", "label", "y", "y_alias"]
    );
    assert_eq!(d.model_variables[0].causality, Causality::Independent);
    // A Boolean's variability defaults to discrete in FMI 3.0.
    assert_eq!(
        d.model_variables[4].variability,
        fmi2::description::Variability::Discrete
    );
    match &d.model_variables[2].kind {
        VariableKind::Real { derivative, .. } => assert_eq!(*derivative, Some(2)),
        k => panic!("{k:?}"),
    }
    match &d.model_variables[5].kind {
        VariableKind::String { start, .. } => assert_eq!(start.as_deref(), Some("a < b")),
        k => panic!("{k:?}"),
    }
    // The alias is a variable of its own on its original's reference.
    assert_eq!(d.model_variables[7].value_reference, 12);
    assert_eq!(
        d.model_variables[7].description.as_deref(),
        Some("the same")
    );
    let out = &d.model_structure.outputs[0];
    assert_eq!((out.index, out.dependencies.clone()), (7, Some(vec![2, 5])));
    assert_eq!(d.model_structure.derivatives[0].index, 3);
    assert_eq!(d.model_structure.initial_unknowns[0].index, 7);
    assert!(
        d.co_simulation
            .unwrap()
            .can_handle_variable_communication_step_size
    );
}

#[test]
fn every_type_reads_into_the_class_that_holds_it_and_arrays_into_elements() {
    use fmi2::description::access::{Class, ValueType};
    let d = from_xml(&doc(
        &format!(
            r#"{TIME}
<Float32 name="f" valueReference="1" causality="parameter" variability="tunable" start="0.1" unit="m"/>
<Int8 name="i8" valueReference="2" causality="parameter" variability="fixed" start="-128"/>
<UInt8 name="u8" valueReference="3" causality="parameter" variability="fixed" start="255"/>
<Int16 name="i16" valueReference="4" causality="parameter" variability="fixed" start="-32768"/>
<UInt16 name="u16" valueReference="5" causality="parameter" variability="fixed" start="65535"/>
<UInt32 name="u32" valueReference="6" causality="parameter" variability="fixed" start="4294967295" max="4294967295"/>
<Int64 name="i64" valueReference="7" causality="parameter" variability="fixed" start="-9223372036854775808"/>
<UInt64 name="u64" valueReference="8" causality="parameter" variability="fixed" start="+18446744073709551615"/>
<Binary name="b" valueReference="9" causality="parameter" variability="fixed"><Start value="0A1bfF"/></Binary>
<Float64 name="A" valueReference="20" causality="parameter" variability="fixed" start="1 2 3 4 5 6"><Dimension start="2"/><Dimension start="3"/><Alias name="M"/></Float64>
<Boolean name="flags" valueReference="21" causality="input" start="true 0"><Dimension start="2"/></Boolean>
<Float64 name="y" valueReference="22" causality="output"><Dimension start="2"/></Float64>"#
        ),
        r#"<Output valueReference="22" dependencies="21 1" dependenciesKind="dependent fixed"/>"#,
    ))
    .unwrap();
    let names: Vec<&str> = d.model_variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "time", "f", "i8", "u8", "i16", "u16", "u32", "i64", "u64", "b", "A[1,1]", "A[1,2]",
            "A[1,3]", "A[2,1]", "A[2,2]", "A[2,3]", "M[1,1]", "M[1,2]", "M[1,3]", "M[2,1]",
            "M[2,2]", "M[2,3]", "flags[1]", "flags[2]", "y[1]", "y[2]"
        ]
    );
    let var = |n: &str| d.model_variables.iter().find(|v| v.name == n).unwrap();
    let real = |n: &str| match &var(n).kind {
        VariableKind::Real { start, .. } => *start,
        k => panic!("{n}: {k:?}"),
    };
    let integer = |n: &str| match &var(n).kind {
        VariableKind::Integer { start, .. } => *start,
        k => panic!("{n}: {k:?}"),
    };
    let text = |n: &str| match &var(n).kind {
        VariableKind::String { start, .. } => start.clone(),
        k => panic!("{n}: {k:?}"),
    };
    // A Float32 start is the f32 nearest the text, not the f64.
    assert_eq!(real("f"), Some(f64::from(0.1f32)));
    assert_ne!(real("f"), Some(0.1));
    assert_eq!(
        [integer("i8"), integer("u8"), integer("i16"), integer("u16")],
        [Some(-128), Some(255), Some(-32768), Some(65535)]
    );
    assert_eq!(real("u32"), Some(4294967295.0));
    assert_eq!(text("i64").as_deref(), Some("-9223372036854775808"));
    assert_eq!(text("u64").as_deref(), Some("18446744073709551615"));
    assert_eq!(text("b").as_deref(), Some("0a1bff"));
    assert_eq!(real("A[2,1]"), Some(4.0));
    assert_eq!(real("M[2,3]"), Some(6.0));
    assert!(matches!(
        var("flags[2]").kind,
        VariableKind::Boolean {
            start: Some(false),
            ..
        }
    ));
    // Scalars of a direct type keep their reference and need no entry;
    // elements get references above the FMU's largest (22), an alias's
    // elements its original's.
    assert_eq!(var("time").value_reference, 0);
    assert!(d.access.get(0).is_none());
    let f = d.access.get(1).unwrap();
    assert_eq!((f.ty, f.vr, f.index, f.len), (ValueType::Float32, 1, 0, 1));
    let refs: Vec<u32> = names[10..].iter().map(|n| var(n).value_reference).collect();
    assert_eq!(
        refs,
        [23, 24, 25, 26, 27, 28, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32]
    );
    let a = d.access.get(26).unwrap();
    assert_eq!((a.ty, a.vr, a.index, a.len), (ValueType::Float64, 20, 3, 6));
    assert_eq!(a.variable, "A");
    assert!(d.access.has(Class::Real) && d.access.has(Class::String));
    assert_eq!(d.access.len(), 9 + 6 + 2 + 2);
    // An array output is one unknown per element, each depending on every
    // element its variable depends on, with the kinds repeated.
    let outs = &d.model_structure.outputs;
    assert_eq!(outs.len(), 2);
    assert_eq!(outs[1].index, 26);
    assert_eq!(outs[1].dependencies, Some(vec![23, 24, 2]));
    assert_eq!(
        outs[1].dependencies_kind,
        Some(vec![
            fmi2::description::DependencyKind::Dependent,
            fmi2::description::DependencyKind::Dependent,
            fmi2::description::DependencyKind::Fixed
        ])
    );
}

#[test]
fn an_array_state_has_its_derivative_element_by_element() {
    let d = from_xml(&doc(
        &format!(
            r#"{TIME}
<Float64 name="x" valueReference="1" start="1 2"><Dimension start="2"/></Float64>
<Float64 name="der(x)" valueReference="2" derivative="1"><Dimension start="2"/></Float64>"#
        ),
        r#"<ContinuousStateDerivative valueReference="2"/>"#,
    ))
    .unwrap();
    let derivatives: Vec<Option<u32>> = d.model_variables[3..]
        .iter()
        .map(|v| match v.kind {
            VariableKind::Real { derivative, .. } => derivative,
            _ => None,
        })
        .collect();
    assert_eq!(derivatives, [Some(2), Some(3)]);
    assert_eq!(d.model_structure.derivatives.len(), 2);
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Float64 name="x" valueReference="1" start="1 2"><Dimension start="2"/></Float64>
<Float64 name="der(x)" valueReference="2" derivative="1"/>"#
            ),
            ""
        ),
        "7:1: <Float64 name=\"der(x)\">: 1 elements, but its state (value reference 1) has 2"
    );
}

#[test]
fn what_is_not_supported_or_not_a_value_of_the_type_is_refused_at_its_element() {
    let cases = [
        (
            r#"<Float64 name="s" valueReference="1" variability="discrete" previous="1"/>"#,
            "6:1: <Float64 name=\"s\">: a clocked state (previous) is not supported yet",
        ),
        (
            r#"<UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="2"/>"#,
            "6:1: <UInt64 name=\"n\">: a structural parameter is not supported yet",
        ),
        (
            r#"<Float64 name="A" valueReference="1" start="0"><Dimension valueReference="2"/></Float64>"#,
            "6:1: <Float64 name=\"A\">: a dimension given by a structural parameter (<Dimension valueReference>) is not supported yet",
        ),
        (
            r#"<UInt32 name="k" valueReference="1" variability="continuous"/>"#,
            "6:1: <UInt32 name=\"k\">: variability continuous is for Float32 and Float64 variables only",
        ),
        (
            r#"<Int8 name="k" valueReference="1" start="300"/>"#,
            "6:1: <Int8 name=\"k\">: start value '300' is not a value of Int8 (-128 to 127)",
        ),
        (
            r#"<UInt32 name="k" valueReference="1" start="1.5"/>"#,
            "6:1: <UInt32 name=\"k\">: start value '1.5' is not a value of UInt32 (0 to 4294967295)",
        ),
        (
            r#"<UInt16 name="k" valueReference="1" max="70000"/>"#,
            "6:1: <UInt16 name=\"k\">: max '70000' is not a value of UInt16 (0 to 65535)",
        ),
        (
            r#"<Int64 name="k" valueReference="1" start="9223372036854775808"/>"#,
            "6:1: <Int64 name=\"k\">: start value '9223372036854775808' is not a value of Int64 (-9223372036854775808 to 9223372036854775807)",
        ),
        (
            r#"<Binary name="b" valueReference="1"><Start value="abc"/></Binary>"#,
            "6:1: <Binary name=\"b\">: start value 'abc' is not a value of Binary",
        ),
        (
            r#"<Float64 name="A" valueReference="1" start="1 2 3"><Dimension start="2"/></Float64>"#,
            "6:1: <Float64 name=\"A\">: 3 start values for 2 elements",
        ),
        (
            r#"<Float64 name="A" valueReference="1"><Dimension start="1000"/><Dimension start="1001"/></Float64>"#,
            "6:1: <Float64 name=\"A\">: the array has more elements than the limit of 1000000 variables",
        ),
        (
            r#"<Float64 name="A" valueReference="1"><Dimension/></Float64>"#,
            "6:38: <Dimension> has neither 'start' nor 'valueReference'",
        ),
        (
            r#"<Float64 name="A" valueReference="4294967295"><Dimension start="2"/></Float64>"#,
            "6:1: the array elements need more value references than remain above the FMU's largest (every element gets one of its own)",
        ),
    ];
    for (variable, message) in cases {
        assert_eq!(
            refused(&format!("{TIME}\n{variable}"), ""),
            message,
            "{variable}"
        );
    }
}

#[test]
fn references_are_one_space_and_the_structure_must_name_real_ones() {
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Float64 name="a" valueReference="1"/>
<Int32 name="b" valueReference="1"/>"#
            ),
            ""
        ),
        "7:1: value reference 1 is used by both 'a' and 'b' (FMI 3.0 gives every variable its own; an alias is an <Alias> element)"
    );
    assert_eq!(
        refused(TIME, r#"<Output valueReference="4"/>"#),
        "7:17: <Output> names value reference 4, which no variable has"
    );
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Float64 name="d" valueReference="2" derivative="9"/>"#
            ),
            ""
        ),
        "6:1: the derivative attribute names value reference 9, which no variable has"
    );
    let two = doc(TIME, "").replace(
        "<ModelVariables>",
        "<CoSimulation modelIdentifier=\"N\"/>\n<ModelVariables>",
    );
    let e = from_xml(&two).unwrap_err();
    assert_eq!(
        (e.line, e.column, e.message.as_str()),
        (
            4,
            1,
            "a second <CoSimulation> in <fmiModelDescription>; the schema allows one"
        )
    );
    for bad in ["2.0", "3.I0", "3.", "3.01", "3.0.", "3.0-", "3.0.1.2"] {
        let v = doc(TIME, "").replace("fmiVersion=\"3.0\"", &format!("fmiVersion=\"{bad}\""));
        assert_eq!(
            from_xml(&v).unwrap_err().message,
            format!("fmiVersion is \"{bad}\", not an FMI 3.x version")
        );
    }
    // Versions the schema allows are kept, and written back as read.
    for good in ["3.0", "3.1", "3.0.2", "3.10-beta.1"] {
        let v = doc(TIME, "").replace("fmiVersion=\"3.0\"", &format!("fmiVersion=\"{good}\""));
        let d = from_xml(&v).unwrap();
        assert_eq!(d.fmi_version, good);
        let again = fmi3::description::to_xml(&d).unwrap();
        assert!(again.contains(&format!("fmiVersion=\"{good}\"")), "{again}");
    }
}

#[test]
fn an_element_fmi3_lacks_and_a_missing_independent_variable_are_refused() {
    // A misspelt variable element must not drop the variable.
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Float62 name="x" valueReference="1"/>"#
            ),
            ""
        ),
        "6:1: <Float62> is not an FMI 3.0 variable element (Float32, Float64, Int8 .. UInt64, Boolean, String, Binary, Clock, Enumeration)"
    );
    assert_eq!(
        refused(r#"<Float64 name="x" valueReference="1"/>"#, ""),
        "4:1: FMI 3.0 needs exactly one variable of causality independent; this description has 0"
    );
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Float64 name="t2" valueReference="1" causality="independent"/>"#
            ),
            ""
        ),
        "4:1: FMI 3.0 needs exactly one variable of causality independent; this description has 2"
    );
    assert_eq!(
        refused(TIME, r#"<Outputs/>"#),
        "7:17: <Outputs> is not an element of FMI 3.0's <ModelStructure> (Output, ContinuousStateDerivative, ClockedState, InitialUnknown, EventIndicator)"
    );
}

#[test]
fn the_independent_variable_is_a_scalar_float_and_an_event_indicator_a_continuous_one() {
    assert_eq!(
        refused(
            r#"<Int32 name="tick" valueReference="0" causality="independent" variability="discrete"/>"#,
            ""
        ),
        "5:1: <Int32 name=\"tick\">: the independent variable of FMI 3.0 is a scalar Float64 or Float32"
    );
    assert_eq!(
        refused(
            r#"<Float64 name="t" valueReference="0" causality="independent" variability="continuous"><Dimension start="2"/></Float64>"#,
            ""
        ),
        "5:1: <Float64 name=\"t\">: the independent variable of FMI 3.0 is a scalar Float64 or Float32"
    );
    // A Float32 independent variable is one.
    let d = from_xml(&doc(
        r#"<Float32 name="t" valueReference="0" causality="independent" variability="continuous"/>"#,
        "",
    ))
    .unwrap();
    assert_eq!(d.model_variables[0].causality, Causality::Independent);
    let vars = format!(
        r#"{TIME}
<Float64 name="z" valueReference="1" variability="continuous"/>
<Float64 name="level" valueReference="2" variability="discrete"/>
<Int32 name="count" valueReference="3" variability="discrete"/>"#
    );
    let d = from_xml(&doc(&vars, r#"<EventIndicator valueReference="1"/>"#)).unwrap();
    assert_eq!(d.number_of_event_indicators, Some(1));
    assert_eq!(
        refused(&vars, r#"<EventIndicator valueReference="2"/>"#),
        "10:17: <EventIndicator valueReference=\"2\">: variable 'level' is discrete; an event indicator is a continuous Float64 or Float32"
    );
    assert_eq!(
        refused(&vars, r#"<EventIndicator valueReference="3"/>"#),
        "10:17: <EventIndicator valueReference=\"3\">: variable 'count' is discrete, not a float; an event indicator is a continuous Float64 or Float32"
    );
}
