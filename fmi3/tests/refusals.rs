//! What FMI 3.0 cannot say from the description data is refused with a
//! message naming it, never written wrongly or dropped.

#![allow(clippy::unwrap_used)]

use fmi2::ModelDescription;
use fmi3::description::to_xml;

fn description(variables: &str, structure: &str) -> ModelDescription {
    ModelDescription::from_xml(&format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{{0}}">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>{variables}</ModelVariables>
  <ModelStructure>{structure}</ModelStructure>
</fmiModelDescription>"#
    ))
    .unwrap()
}

const Y: &str = r#"<ScalarVariable name="y" valueReference="1" causality="output" variability="continuous"><Real/></ScalarVariable>"#;
const OUT: &str = r#"<Outputs><Unknown index="1"/></Outputs>"#;

#[test]
fn aliases_a_taken_time_and_references_past_the_mapping_are_refused_by_name() {
    let alias = description(
        &format!(
            r#"{Y}<ScalarVariable name="y2" valueReference="1" causality="local" variability="continuous"><Real/></ScalarVariable>"#
        ),
        OUT,
    );
    assert_eq!(
        to_xml(&alias).unwrap_err().to_string(),
        "variables 'y' and 'y2' share value reference 1 (an FMI 2.0 alias): FMI 3.0 writes aliases as <Alias> elements, which this writer does not"
    );
    let time = description(
        &format!(
            r#"{Y}<ScalarVariable name="time" valueReference="2" causality="local" variability="continuous"><Real/></ScalarVariable>"#
        ),
        OUT,
    );
    assert_eq!(
        to_xml(&time).unwrap_err().to_string(),
        "the description has no independent variable and its variable 'time' is not one: FMI 3.0 needs exactly one, and its name is taken"
    );
    let mut big = description(Y, OUT);
    big.model_variables[0].value_reference = 1 << 28;
    assert_eq!(
        to_xml(&big).unwrap_err().to_string(),
        "variable 'y': value reference 268435456 is above 268435455, the largest with an FMI 3.0 twin"
    );
    let mut bad = description(Y, OUT);
    bad.model_structure.outputs[0].dependencies = Some(vec![7]);
    assert_eq!(
        to_xml(&bad).unwrap_err().to_string(),
        "the dependencies of <Output> 1: index 7 names no variable (there are 1)"
    );
    let mut events = description(Y, OUT);
    events.number_of_event_indicators = Some(2);
    assert_eq!(
        to_xml(&events).unwrap_err().to_string(),
        "the description declares 2 event indicators, which FMI 3.0 lists as <EventIndicator> variables and FMI 2.0 does not name"
    );
}

#[test]
fn a_description_with_its_own_independent_variable_keeps_it_and_gets_no_second() {
    let own = description(
        &format!(
            r#"{Y}<ScalarVariable name="t" valueReference="2" causality="independent" variability="continuous"><Real/></ScalarVariable>"#
        ),
        OUT,
    );
    let xml = to_xml(&own).unwrap();
    assert_eq!(xml.matches("causality=\"independent\"").count(), 1);
    assert!(xml.contains(
        r#"<Float64 name="t" valueReference="2" causality="independent" variability="continuous"/>"#
    ));
}

#[test]
fn a_string_start_is_a_start_element_and_schedules_go_into_annotations_last() {
    let mut d = description(
        &format!(
            r#"{Y}<ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed"><String start="a &lt; b"/></ScalarVariable>"#
        ),
        OUT,
    );
    d.sampling.push(fmi2::description::Sampling {
        period: 0.0125,
        offset: 0.0,
    });
    let xml = to_xml(&d).unwrap();
    assert!(xml.contains(
        "    <String name=\"label\" valueReference=\"805306368\" causality=\"parameter\" variability=\"fixed\">\n      <Start value=\"a &lt; b\"/>\n    </String>\n"
    ));
    assert!(xml.ends_with(
        "  <Annotations>\n    <Annotation type=\"dfc\">\n      <dfc:Schedules xmlns:dfc=\"urn:dfc:annotations:1\">\n        <dfc:Sampling period=\"0.0125\" offset=\"0.0\"/>\n      </dfc:Schedules>\n    </Annotation>\n  </Annotations>\n</fmiModelDescription>\n"
    ));
}
