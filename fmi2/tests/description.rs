//! modelDescription.xml: writing then reading is lossless (on a complete
//! hand-built description and on random ones), a description in another
//! tool's style reads correctly, and errors carry line and column.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::description::*;
use proptest::prelude::*;

fn full() -> ModelDescription {
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "Full & <Complete> \"model\"".into(),
        guid: "{1234}".into(),
        description: Some("line one\nline two".into()),
        author: Some("a".into()),
        version: Some("1.2".into()),
        copyright: Some("c".into()),
        license: Some("l".into()),
        generation_tool: Some("t".into()),
        generation_date_and_time: Some("2026-12-12T00:00:00Z".into()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(2),
        model_exchange: Some(ModelExchange {
            model_identifier: "full".into(),
            completed_integrator_step_not_needed: true,
            provides_directional_derivative: true,
            ..Default::default()
        }),
        scheduled_execution: None,
        co_simulation: Some(CoSimulation {
            model_identifier: "full".into(),
            can_handle_variable_communication_step_size: true,
            max_output_derivative_order: 2,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            can_not_use_memory_management_functions: true,
            ..Default::default()
        }),
        unit_definitions: vec![
            Unit {
                name: "rad".into(),
                base_unit: Some(BaseUnit {
                    exponents: [0, 0, 0, 0, 0, 0, 0, 1],
                    factor: 1.0,
                    offset: 0.0,
                }),
                display_units: vec![DisplayUnit {
                    name: "deg".into(),
                    factor: 57.29577951308232,
                    offset: 0.0,
                }],
            },
            Unit {
                name: "degC".into(),
                base_unit: Some(BaseUnit {
                    exponents: [0, 0, 0, 0, 1, 0, 0, 0],
                    factor: 1.0,
                    offset: 273.15,
                }),
                display_units: vec![],
            },
            Unit {
                name: "bare".into(),
                base_unit: None,
                display_units: vec![],
            },
        ],
        type_definitions: vec![
            SimpleType {
                name: "Angle".into(),
                description: Some("an angle".into()),
                kind: TypeKind::Real(RealAttributes {
                    quantity: Some("Angle".into()),
                    unit: Some("rad".into()),
                    display_unit: Some("deg".into()),
                    min: Some(-3.2),
                    max: Some(3.2),
                    nominal: Some(1.0),
                    ..Default::default()
                }),
            },
            SimpleType {
                name: "Count".into(),
                description: None,
                kind: TypeKind::Integer {
                    quantity: None,
                    min: Some(0),
                    max: Some(10),
                },
            },
            SimpleType {
                name: "Mode".into(),
                description: None,
                kind: TypeKind::Enumeration {
                    quantity: None,
                    items: vec![
                        ("off".into(), 1, Some("nothing".into())),
                        ("on".into(), 2, None),
                    ],
                },
            },
            SimpleType {
                name: "Flag".into(),
                description: None,
                kind: TypeKind::Boolean,
            },
            SimpleType {
                name: "Text".into(),
                description: None,
                kind: TypeKind::String,
            },
        ],
        log_categories: vec![LogCategory {
            name: "logAll".into(),
            description: Some("everything".into()),
        }],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            tolerance: Some(1e-6),
            step_size: Some(0.0125),
        }),
        sampling: vec![
            Sampling {
                period: 0.0125,
                offset: 0.0,
            },
            Sampling {
                period: 0.05,
                offset: 0.025,
            },
        ],
        model_variables: vec![
            ScalarVariable {
                name: "x".into(),
                value_reference: 0,
                description: None,
                causality: Causality::Local,
                variability: Variability::Continuous,
                initial: Some(Initial::Exact),
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Real {
                    declared_type: Some("Angle".into()),
                    attributes: RealAttributes::default(),
                    start: Some(0.1),
                    derivative: None,
                    reinit: true,
                },
            },
            ScalarVariable {
                name: "der(x)".into(),
                value_reference: 1,
                description: None,
                causality: Causality::Local,
                variability: Variability::Continuous,
                initial: None,
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Real {
                    declared_type: None,
                    attributes: RealAttributes {
                        unbounded: true,
                        relative_quantity: true,
                        ..Default::default()
                    },
                    start: None,
                    derivative: Some(1),
                    reinit: false,
                },
            },
            ScalarVariable {
                name: "u".into(),
                value_reference: 2,
                description: Some("input".into()),
                causality: Causality::Input,
                variability: Variability::Continuous,
                initial: None,
                can_handle_multiple_set_per_time_instant: Some(false),
                kind: VariableKind::Real {
                    declared_type: None,
                    attributes: RealAttributes {
                        min: Some(f64::NEG_INFINITY),
                        max: Some(1e300),
                        ..Default::default()
                    },
                    start: Some(-0.0),
                    derivative: None,
                    reinit: false,
                },
            },
            ScalarVariable {
                name: "n".into(),
                value_reference: 0,
                description: None,
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Integer {
                    declared_type: Some("Count".into()),
                    quantity: None,
                    min: None,
                    max: None,
                    start: Some(-3),
                },
            },
            ScalarVariable {
                name: "b".into(),
                value_reference: 0,
                description: None,
                causality: Causality::Output,
                variability: Variability::Discrete,
                initial: Some(Initial::Approx),
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Boolean {
                    declared_type: None,
                    start: Some(true),
                },
            },
            ScalarVariable {
                name: "s".into(),
                value_reference: 0,
                description: None,
                causality: Causality::Parameter,
                variability: Variability::Tunable,
                initial: Some(Initial::Exact),
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::String {
                    declared_type: None,
                    start: Some("a <b> & \"c\"".into()),
                },
            },
            ScalarVariable {
                name: "m".into(),
                value_reference: 1,
                description: None,
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Enumeration {
                    declared_type: "Mode".into(),
                    quantity: None,
                    min: None,
                    max: None,
                    start: Some(2),
                },
            },
            ScalarVariable {
                name: "time".into(),
                value_reference: 3,
                description: None,
                causality: Causality::Independent,
                variability: Variability::Continuous,
                initial: None,
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Real {
                    declared_type: None,
                    attributes: RealAttributes::default(),
                    start: None,
                    derivative: None,
                    reinit: false,
                },
            },
        ],
        model_structure: ModelStructure {
            outputs: vec![Unknown {
                index: 5,
                dependencies: Some(vec![]),
                dependencies_kind: Some(vec![]),
            }],
            derivatives: vec![Unknown {
                index: 2,
                dependencies: Some(vec![1, 3]),
                dependencies_kind: Some(vec![DependencyKind::Dependent, DependencyKind::Fixed]),
            }],
            initial_unknowns: vec![
                Unknown {
                    index: 2,
                    dependencies: None,
                    dependencies_kind: None,
                },
                Unknown {
                    index: 5,
                    dependencies: None,
                    dependencies_kind: None,
                },
            ],
        },
        access: Default::default(),
        clocks: Default::default(),
    }
}

/// Equality that treats two NaNs as equal is not needed: no NaN is written.
#[test]
fn a_complete_description_round_trips_losslessly() {
    let d = full();
    let xml = d.to_xml();
    let back = ModelDescription::from_xml(&xml).unwrap();
    assert_eq!(back, d);
    assert_eq!(back.to_xml(), xml, "writing is deterministic");
    // -0.0 keeps its sign bit.
    if let VariableKind::Real { start, .. } = &back.model_variables[2].kind {
        assert!(start.unwrap().is_sign_negative());
    }
}

#[test]
fn the_guid_hash_changes_with_any_content() {
    let d = full();
    let mut e = d.clone();
    e.model_variables[2].description = Some("Input".into());
    assert_ne!(guid_of(&d), guid_of(&e));
    let mut f = d.clone();
    f.guid = "other".into();
    assert_eq!(guid_of(&d), guid_of(&f), "the GUID itself is not hashed");
    let g = guid_of(&d);
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
}

const FOREIGN: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- written by another tool, in its own style -->
<fmiModelDescription
  fmiVersion="2.0" modelName="Other" guid="{abc}"
  numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="other"/>
  <CoSimulation modelIdentifier="other" canHandleVariableCommunicationStepSize="true">
    <SourceFiles><File name="other.c"/></SourceFiles>
  </CoSimulation>
  <VendorAnnotations><Tool name="x"><anything deep="1"/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="7" causality="parameter" variability="tunable">
      <Real start="2"/>
      <Annotations><Tool name="y"/></Annotations>
    </ScalarVariable>
    <ScalarVariable name="in" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="out" valueReference="2" causality="output"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies="1 2"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#;

#[test]
fn another_tools_description_reads_with_defaults_and_extras_skipped() {
    let d = ModelDescription::from_xml(FOREIGN).unwrap();
    assert_eq!(d.model_name, "Other");
    assert!(d.model_exchange.is_some());
    let cs = d.co_simulation.clone().unwrap();
    assert!(cs.can_handle_variable_communication_step_size);
    assert!(!cs.can_get_and_set_fmu_state);
    assert_eq!(d.model_variables.len(), 3);
    assert_eq!(
        d.model_variables[1].variability,
        Variability::Continuous,
        "the default"
    );
    assert_eq!(d.model_variables[0].value_reference, 7);
    assert_eq!(d.model_structure.outputs[0].dependencies, Some(vec![1, 2]));
    assert_eq!(d.index_of("out"), Some(3));
}

#[test]
fn errors_carry_line_and_column() {
    let bad = FOREIGN.replace("causality=\"input\"", "causality=\"sideways\"");
    let e = ModelDescription::from_xml(&bad).unwrap_err();
    assert_eq!(
        e.to_string(),
        "modelDescription.xml, line 16, column 5: unknown causality 'sideways'"
    );
    let bad = FOREIGN.replace("<Real start=\"2\"/>", "<Real start=\"two\"/>");
    let e = ModelDescription::from_xml(&bad).unwrap_err();
    assert_eq!((e.line, e.column), (13, 7));
    assert!(e.message.contains("start=\"two\""), "{}", e.message);
    let e = ModelDescription::from_xml(&FOREIGN.replace("index=\"3\"", "index=\"9\"")).unwrap_err();
    assert_eq!(
        e.message,
        "ModelStructure refers to variable index 9 but there are 3 variables"
    );
    let e = ModelDescription::from_xml(&FOREIGN.replace("</ModelVariables>", "")).unwrap_err();
    assert!(e.message.starts_with("XML error"), "{}", e.message);
    let e =
        ModelDescription::from_xml(&FOREIGN.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\""))
            .unwrap_err();
    assert_eq!(
        e.message,
        "fmiVersion is \"3.0\"; only FMI 2.0 is supported"
    );
}

/// What the schema allows once, and a variable's one type: a second one
/// is refused where it stands, never silently ignored.
#[test]
fn a_second_singleton_or_type_element_is_refused_where_it_stands() {
    let swap = |from: &str, to: &str| {
        assert!(FOREIGN.contains(from), "{from}");
        ModelDescription::from_xml(&FOREIGN.replacen(from, to, 1))
            .unwrap_err()
            .to_string()
    };
    assert_eq!(
        swap(
            "  <VendorAnnotations>",
            "  <CoSimulation modelIdentifier=\"again\"/>\n  <VendorAnnotations>"
        ),
        "modelDescription.xml, line 10, column 3: a second <CoSimulation> in <fmiModelDescription>; the schema allows one"
    );
    assert_eq!(
        swap("<Real start=\"0\"/>", "<Real start=\"0\"/><Real/>"),
        "modelDescription.xml, line 16, column 85: <ScalarVariable name=\"in\"> has a second type element <Real> (after <Real>); a variable has exactly one"
    );
    assert_eq!(
        swap("<Real start=\"0\"/>", "<Real start=\"0\"/><Integer/>"),
        "modelDescription.xml, line 16, column 85: <ScalarVariable name=\"in\"> has a second type element <Integer> (after <Real>); a variable has exactly one"
    );
    assert_eq!(
        swap(
            "<Outputs>",
            "<Outputs/><Outputs>"
        ),
        "modelDescription.xml, line 20, column 15: a second <Outputs> in <ModelStructure>; the schema allows one"
    );
    assert_eq!(
        swap(
            "  <VendorAnnotations>",
            "  <UnitDefinitions><Unit name=\"m\"><BaseUnit m=\"1\"/><BaseUnit s=\"1\"/></Unit></UnitDefinitions>\n  <VendorAnnotations>"
        ),
        "modelDescription.xml, line 10, column 52: a second <BaseUnit> in <Unit>; the schema allows one"
    );
}

#[test]
fn a_sampling_annotation_with_a_bad_period_is_refused_where_it_stands() {
    let mut d = full();
    d.sampling[1].period = -0.05;
    let xml = d.to_xml();
    let e = ModelDescription::from_xml(&xml).unwrap_err();
    let line = xml
        .lines()
        .position(|l| l.contains("period=\"-0.05\""))
        .unwrap()
        + 1;
    assert_eq!((e.line, e.column), (line, 9));
    assert_eq!(
        e.message,
        "Sampling needs period > 0 and offset >= 0 (period -0.05, offset 0.025)"
    );
    // Another tool's annotation with the same element name is not ours.
    let other = xml.replace("<Tool name=\"dfc\">", "<Tool name=\"other\">");
    assert!(ModelDescription::from_xml(&other)
        .unwrap()
        .sampling
        .is_empty());
}

fn text() -> impl Strategy<Value = String> {
    prop::string::string_regex("[a-zA-Z0-9 <>&\"'\\[\\],.=\n\t]{0,12}").unwrap()
}

fn variable() -> impl Strategy<Value = ScalarVariable> {
    let real = (
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        prop::option::of(text()),
    )
        .prop_map(|(start, unit)| VariableKind::Real {
            declared_type: None,
            attributes: RealAttributes {
                unit,
                ..Default::default()
            },
            start: Some(start),
            derivative: None,
            reinit: false,
        });
    let int = any::<i32>().prop_map(|v| VariableKind::Integer {
        declared_type: None,
        quantity: None,
        min: None,
        max: None,
        start: Some(v),
    });
    let boolean = any::<bool>().prop_map(|b| VariableKind::Boolean {
        declared_type: None,
        start: Some(b),
    });
    let string = text().prop_map(|s| VariableKind::String {
        declared_type: None,
        start: Some(s),
    });
    (
        text(),
        any::<u32>(),
        prop::option::of(text()),
        prop_oneof![real, int, boolean, string],
    )
        .prop_map(|(name, vr, description, kind)| ScalarVariable {
            name,
            value_reference: vr,
            description,
            causality: Causality::Parameter,
            variability: Variability::Tunable,
            initial: Some(Initial::Exact),
            can_handle_multiple_set_per_time_instant: None,
            kind,
        })
}

proptest! {
    #[test]
    fn random_descriptions_round_trip(vars in prop::collection::vec(variable(), 0..20), name in text()) {
        let mut d = full();
        d.model_name = name;
        d.model_variables = vars;
        d.model_structure = ModelStructure::default();
        let back = ModelDescription::from_xml(&d.to_xml()).unwrap();
        prop_assert_eq!(back, d);
    }
}
