//! The FMI 3.0 reader's clocks: each `<Clock>` is read with its timing,
//! each clocked variable with its clocks, and a clock or clocked variable
//! that breaks a rule of the standard is refused at its element with the
//! reason.

#![allow(clippy::unwrap_used)]

use fmi2::description::clocks::{IntervalVariability, Timing};
use fmi2::description::Causality;
use fmi3::description::from_xml;

fn doc(variables: &str, structure: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"3.0\" modelName=\"M\" instantiationToken=\"tok\">\n<CoSimulation modelIdentifier=\"M\" hasEventMode=\"true\"/>\n<ModelVariables>\n<Float64 name=\"time\" valueReference=\"0\" causality=\"independent\" variability=\"continuous\"/>\n{variables}\n</ModelVariables>\n<ModelStructure>{structure}</ModelStructure>\n</fmiModelDescription>\n"
    )
}

/// The reader's error for one more variable element (on line 6), as
/// `line:column: message`.
fn refused(variables: &str) -> String {
    let e = from_xml(&doc(variables, "")).unwrap_err();
    format!("{}:{}: {}", e.line, e.column, e.message)
}

#[test]
fn clocks_are_read_with_their_timing_and_the_variables_they_clock() {
    // The study's two rate groups (12.5 ms and 50 ms, the second shifted
    // by one frame), an output clock, and the counter form of a clock.
    let d = from_xml(&doc(
        r#"<Clock name="fast" valueReference="1" causality="input" intervalVariability="constant" intervalDecimal="0.0125" priority="0"/>
<Clock name="slow" valueReference="2" causality="input" intervalVariability="constant" intervalDecimal="0.05" shiftDecimal="0.0125" priority="1" description="decoupling"/>
<Clock name="done" valueReference="3" causality="output" intervalVariability="triggered"/>
<Clock name="exact" valueReference="4" causality="input" intervalVariability="fixed" supportsFraction="true" resolution="800" intervalCounter="10" shiftCounter="3" canBeDeactivated="true"/>
<Float64 name="q" valueReference="5" causality="input" variability="discrete" clocks="1" start="0"/>
<Float64 name="eta" valueReference="6" causality="output" variability="discrete" clocks="1 2"><Dimension start="2"/><Alias name="eta2"/></Float64>
<Int32 name="n" valueReference="7" causality="output" clocks="2"/>"#,
        r#"<Output valueReference="3"/><Output valueReference="6" dependencies="5 1"/><Output valueReference="7"/>"#,
    ))
    .unwrap();
    let c = &d.clocks.clocks;
    let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["fast", "slow", "done", "exact"]);
    assert_eq!(c[0].causality, Causality::Input);
    assert_eq!(c[0].interval_variability, IntervalVariability::Constant);
    assert_eq!(
        c[0].timing,
        Timing::Decimal {
            interval: Some(0.0125),
            shift: 0.0
        }
    );
    assert_eq!(c[0].priority, Some(0));
    assert!(!c[0].can_be_deactivated);
    assert_eq!(c[1].timing.interval(), Some(0.05));
    assert_eq!(c[1].timing.shift(), 0.0125);
    assert_eq!(c[1].description.as_deref(), Some("decoupling"));
    assert_eq!(c[2].causality, Causality::Output);
    assert!(!c[2].interval_variability.is_periodic());
    assert_eq!(c[2].timing.interval(), None);
    assert_eq!(
        c[3].timing,
        Timing::Fraction {
            interval: Some(10),
            shift: 3,
            resolution: 800
        }
    );
    assert_eq!(c[3].timing.interval(), Some(0.0125));
    assert_eq!(c[3].timing.shift(), 0.00375);
    assert!(c[3].can_be_deactivated);
    // A clock is no scalar: the variables are time, q, eta[1], eta[2],
    // eta2[1], eta2[2], n.
    let names: Vec<&str> = d.model_variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        ["time", "q", "eta[1]", "eta[2]", "eta2[1]", "eta2[2]", "n"]
    );
    let clocked: Vec<(u32, u32, Vec<u32>)> = d
        .clocks
        .clocked
        .iter()
        .map(|c| (c.first, c.count, c.clocks.clone()))
        .collect();
    assert_eq!(
        clocked,
        [(2, 1, vec![1]), (3, 4, vec![1, 2]), (7, 1, vec![2])]
    );
    // The output clock is an <Output> with no scalars, and a dependency
    // on a clock is none on a scalar.
    let outputs: Vec<(u32, Option<Vec<u32>>)> = d
        .model_structure
        .outputs
        .iter()
        .map(|u| (u.index, u.dependencies.clone()))
        .collect();
    assert_eq!(outputs, [(3, Some(vec![2])), (4, Some(vec![2])), (7, None)]);
}

#[test]
fn a_clock_or_clocked_variable_that_breaks_a_rule_is_refused_at_its_element() {
    let cases = [
        (
            r#"<Clock name="c" valueReference="1" causality="input"/>"#,
            "6:1: <Clock name=\"c\">: the required attribute 'intervalVariability' is missing",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="sometimes"/>"#,
            "6:1: unknown intervalVariability 'sometimes' (constant, fixed, tunable, changing, countdown or triggered)",
        ),
        (
            r#"<Clock name="c" valueReference="1" causality="parameter" intervalVariability="fixed"/>"#,
            "6:1: <Clock name=\"c\">: causality parameter is not a clock's (input, output or local)",
        ),
        (
            r#"<Clock name="c" valueReference="1" variability="continuous" intervalVariability="fixed"/>"#,
            "6:1: <Clock name=\"c\">: variability continuous is not a clock's (discrete)",
        ),
        (
            r#"<Clock name="c" valueReference="1" causality="input" intervalVariability="constant"/>"#,
            "6:1: <Clock name=\"c\">: a constant clock gives its interval (intervalDecimal)",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="constant" supportsFraction="true" resolution="100"/>"#,
            "6:1: <Clock name=\"c\">: a constant clock gives its interval (intervalCounter, as it supports fractions)",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="constant" intervalDecimal="0"/>"#,
            "6:1: <Clock name=\"c\">: intervalDecimal 0 is not a positive time",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="constant" intervalDecimal="0.1" shiftDecimal="-0.1"/>"#,
            "6:1: <Clock name=\"c\">: shiftDecimal -0.1 is not a time from 0",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="constant" intervalDecimal="0.1" shiftDecimal="0.1"/>"#,
            "6:1: <Clock name=\"c\">: the shift (0.1 s) is not smaller than the interval (0.1 s)",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="triggered" intervalDecimal="0.1"/>"#,
            "6:1: <Clock name=\"c\">: intervalDecimal is for periodic clocks (constant, fixed, tunable); a triggered clock's ticks are not in the description",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="fixed" supportsFraction="true"/>"#,
            "6:1: <Clock name=\"c\">: a clock that supports fractions gives its resolution (counts per second)",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="fixed" supportsFraction="true" resolution="0"/>"#,
            "6:1: <Clock name=\"c\">: resolution 0 is not a number of counts per second",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="fixed" intervalCounter="4"/>"#,
            "6:1: <Clock name=\"c\">: intervalCounter is for a clock that supports fractions (supportsFraction=\"true\")",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="fixed" declaredType="T"/>"#,
            "6:1: <Clock name=\"c\">: a clock of a declared type (<ClockType>) is not supported yet",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="fixed"><Dimension start="2"/></Clock>"#,
            "6:1: <Clock name=\"c\">: an array of clocks is not supported yet",
        ),
        (
            r#"<Clock name="c" valueReference="1" intervalVariability="fixed" clocks="2"/>"#,
            "6:1: <Clock name=\"c\">: a clock clocked by another clock is not supported yet",
        ),
        (
            r#"<Clock name="c" valueReference="0" intervalVariability="fixed"/>"#,
            "6:1: value reference 0 is used by both 'time' and 'c' (FMI 3.0 gives every variable its own; an alias is an <Alias> element)",
        ),
        (
            r#"<Float64 name="u" valueReference="1" causality="input" clocks="2"/>"#,
            "6:1: <Float64 name=\"u\">: a clocked variable's variability is discrete, not continuous",
        ),
        (
            r#"<Int32 name="n" valueReference="1" causality="input" clocks="two"/>"#,
            "6:1: <Int32 name=\"n\">: clocks lists 'two', which is not a value reference",
        ),
        (
            r#"<Int32 name="n" valueReference="1" causality="input" clocks=" "/>"#,
            "6:1: <Int32 name=\"n\">: clocks lists no clock",
        ),
        (
            "<Clock name=\"c\" valueReference=\"2\" intervalVariability=\"fixed\"/>\n<Int32 name=\"n\" valueReference=\"1\" causality=\"input\" clocks=\"2 0\"/>",
            "7:1: <Int32 name=\"n\">: clocks lists value reference 0, which is not a <Clock> of this description",
        ),
    ];
    for (variable, message) in cases {
        assert_eq!(refused(variable), message, "{variable}");
    }
}

#[test]
fn clocks_are_written_as_they_were_read() {
    let d = from_xml(&doc(
        r#"<Clock name="fast" valueReference="1" causality="input" intervalVariability="constant" intervalDecimal="0.0125" priority="0"/>
<Clock name="slow" valueReference="2" causality="input" intervalVariability="constant" intervalDecimal="0.05" shiftDecimal="0.0125" priority="1" description="decoupling"/>
<Clock name="done" valueReference="3" causality="output" intervalVariability="triggered" canBeDeactivated="true"/>
<Clock name="exact" valueReference="4" causality="input" intervalVariability="fixed" supportsFraction="true" resolution="800" intervalCounter="10" shiftCounter="3"/>
<Float64 name="q" valueReference="5" causality="input" variability="discrete" clocks="1" start="0"/>
<Float64 name="eta" valueReference="6" causality="output" variability="discrete" clocks="1 2"/>
<Int32 name="n" valueReference="7" causality="output" clocks="2"/>"#,
        r#"<Output valueReference="3"/><Output valueReference="6" dependencies="5"/><Output valueReference="7"/>"#,
    ))
    .unwrap();
    let text = fmi3::description::to_xml(&d).unwrap();
    let again = from_xml(&text).unwrap();
    assert_eq!(again.clocks, d.clocks, "{text}");
    assert_eq!(again.model_variables, d.model_variables, "{text}");
    assert_eq!(again.model_structure, d.model_structure, "{text}");
    // The output clock is an <Output> after the scalars' outputs.
    let outputs: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with("<Output"))
        .map(str::trim)
        .collect();
    assert_eq!(
        outputs,
        [
            r#"<Output valueReference="6" dependencies="5"/>"#,
            r#"<Output valueReference="7"/>"#,
            r#"<Output valueReference="3"/>"#
        ]
    );
}
