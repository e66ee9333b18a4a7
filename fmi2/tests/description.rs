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

/// [`full`] with what only FMI 3.0 and the clocks fill in, and values whose
/// bits a text form could lose: a NaN with a payload, a negative zero.
fn full_binary() -> ModelDescription {
    use fmi2::description::access::{Element, ValueType};
    use fmi2::description::clocks::{Clock, Clocked, IntervalVariability, Timing};
    let mut d = full();
    d.fmi_version = "3.0".into();
    d.scheduled_execution = Some(ScheduledExecution {
        model_identifier: "se".into(),
        can_get_and_set_fmu_state: true,
        ..Default::default()
    });
    d.model_exchange = Some(ModelExchange {
        model_identifier: "me".into(),
        provides_directional_derivative: true,
        ..Default::default()
    });
    d.sampling = vec![Sampling {
        period: 0.0125,
        offset: -0.0,
    }];
    d.model_variables.push(ScalarVariable {
        name: "Zürich ü".into(),
        value_reference: u32::MAX,
        description: None,
        causality: Causality::Local,
        variability: Variability::Continuous,
        initial: None,
        can_handle_multiple_set_per_time_instant: Some(false),
        kind: VariableKind::Real {
            declared_type: Some("T".into()),
            attributes: RealAttributes::default(),
            start: Some(f64::from_bits(0x7ff8_0000_dead_beef)),
            derivative: Some(3),
            reinit: true,
        },
    });
    for (r, ty) in [
        (7, ValueType::Float32),
        (9, ValueType::Int8),
        (8, ValueType::Binary),
    ] {
        d.access.insert(
            r,
            Element {
                ty,
                vr: 2,
                index: r as usize,
                len: 12,
                variable: "a".into(),
            },
        );
    }
    d.clocks.clocks = vec![
        Clock {
            name: "fast".into(),
            value_reference: 1,
            description: Some("SAS".into()),
            causality: Causality::Input,
            interval_variability: IntervalVariability::Constant,
            timing: Timing::Decimal {
                interval: Some(0.0125),
                shift: 0.0,
            },
            can_be_deactivated: false,
            priority: Some(0),
        },
        Clock {
            name: "exact".into(),
            value_reference: 4,
            description: None,
            causality: Causality::Input,
            interval_variability: IntervalVariability::Fixed,
            timing: Timing::Fraction {
                interval: Some(10),
                shift: 3,
                resolution: 800,
            },
            can_be_deactivated: true,
            priority: None,
        },
    ];
    d.clocks.clocked = vec![Clocked {
        first: 10,
        count: 2,
        clocks: vec![1, 4],
    }];
    d
}

#[test]
fn the_binary_form_gives_back_every_field_bit_for_bit() {
    use fmi2::description::codec::{decode, encode};
    let d = full_binary();
    let bytes = encode(&d);
    let back = decode(&bytes).unwrap();
    // NaN is not equal to itself: the bytes again, then the fields.
    assert_eq!(encode(&back), bytes, "the same bytes");
    let bits = |m: &ModelDescription| match &m.model_variables.last().unwrap().kind {
        VariableKind::Real { start, .. } => start.unwrap().to_bits(),
        _ => unreachable!(),
    };
    assert_eq!(bits(&back), 0x7ff8_0000_dead_beef);
    let (mut a, mut b) = (d.clone(), back);
    a.model_variables.pop();
    b.model_variables.pop();
    assert_eq!(b, a);
    assert!(
        b.sampling[0].offset.is_sign_negative(),
        "-0.0 keeps its sign"
    );
    assert_eq!(b.access.len(), 3);
    assert_eq!(
        b.access.get(9).unwrap().ty,
        fmi2::description::access::ValueType::Int8
    );
    assert!(!b
        .access
        .direct(fmi2::description::access::Class::Real, &[7]));
    assert!(b
        .access
        .direct(fmi2::description::access::Class::Real, &[6]));
    // Deterministic, whatever the order of the reference map.
    assert_eq!(encode(&d.clone()), bytes);
}

#[test]
fn the_binary_form_refuses_every_truncation_and_every_damaged_byte() {
    use fmi2::description::codec::{decode, encode};
    let bytes = encode(&full_binary());
    for n in 0..bytes.len() {
        assert!(decode(&bytes[..n]).is_none(), "cut at {n}");
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(decode(&longer).is_none(), "a byte too many");
    for i in 0..bytes.len() {
        for bit in [0x01, 0x80] {
            let mut b = bytes.clone();
            b[i] ^= bit;
            assert!(decode(&b).is_none(), "byte {i} ^ {bit:#x}");
        }
    }
}

proptest! {
    #[test]
    fn random_descriptions_come_back_from_the_binary_form(
        vars in prop::collection::vec(variable(), 0..20),
        name in text(),
    ) {
        use fmi2::description::codec::{decode, encode};
        let mut d = full();
        d.model_name = name;
        d.model_variables = vars;
        let back = decode(&encode(&d)).unwrap();
        prop_assert_eq!(back, d);
    }
}

#[test]
fn the_guid_hashes_the_binary_form_with_the_guid_left_out() {
    use fmi2::description::codec::{body_without_guid, encode};
    for mut d in [full(), full_binary()] {
        d.guid = "{a guid of some length}".into();
        let mut copy = d.clone();
        copy.guid.clear();
        // The body encode writes for the copy, after its 32-byte header.
        assert_eq!(body_without_guid(&d), encode(&copy)[32..].to_vec());
        assert_eq!(guid_of(&d), guid_of(&copy));
    }
    // A clock's interval is not in the FMI 2.0 text, but it is in the GUID.
    let d = full_binary();
    let mut e = d.clone();
    if let fmi2::description::clocks::Timing::Decimal { interval, .. } =
        &mut e.clocks.clocks[0].timing
    {
        *interval = Some(0.025);
    }
    assert_ne!(guid_of(&d), guid_of(&e));
}
