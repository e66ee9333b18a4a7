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
fn what_the_data_cannot_hold_yet_is_refused_at_its_element() {
    assert_eq!(
        refused(
            &format!(r#"{TIME}<Float32 name="f" valueReference="1"/>"#),
            ""
        ),
        "5:91: <Float32 name=\"f\">: the FMI 3.0 type Float32 is not supported yet"
    );
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Float64 name="A" valueReference="1" causality="parameter" variability="fixed" start="1 2"><Dimension start="2"/></Float64>"#
            ),
            ""
        ),
        "6:1: <Float64 name=\"A\">: an array variable (<Dimension>) is not supported yet"
    );
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Float64 name="s" valueReference="1" clocks="5"/>"#
            ),
            ""
        ),
        "6:1: <Float64 name=\"s\">: a clocked variable (clocks, previous) is not supported yet"
    );
    assert_eq!(
        refused(
            &format!(
                r#"{TIME}
<Int32 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="2"/>"#
            ),
            ""
        ),
        "6:1: <Int32 name=\"n\">: a structural parameter is not supported yet"
    );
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
