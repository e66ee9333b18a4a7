//! One unit name, one definition, in every FMU we ship: masters such as
//! OMSimulator compare unit definitions on each connection, and refused
//! `plant.u -> adc.u` when the ADC declared `m/s` without a BaseUnit.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;

use fmi2::description::{BaseUnit, VariableKind};
use integration_tests::fmu_dir;
use master::import::Fmu;

#[test]
fn every_packaged_fmu_defines_each_unit_as_the_catalogue_does() {
    let mut seen: BTreeMap<String, (BaseUnit, String)> = BTreeMap::new();
    let mut fmus = 0;
    for entry in std::fs::read_dir(fmu_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("fmu") {
            continue;
        }
        fmus += 1;
        let fmu = Fmu::open(&path).unwrap();
        let d = &fmu.description;
        let name = &d.model_name;
        for v in &d.model_variables {
            let VariableKind::Real { attributes, .. } = &v.kind else {
                continue;
            };
            let Some(unit) = &attributes.unit else {
                continue;
            };
            let def = d
                .unit_definitions
                .iter()
                .find(|u| &u.name == unit)
                .unwrap_or_else(|| {
                    panic!("{name}: {} uses '{unit}', which is not defined", v.name)
                });
            let base = def
                .base_unit
                .clone()
                .unwrap_or_else(|| panic!("{name}: '{unit}' has no BaseUnit"));
            assert_eq!(
                Some(&base),
                fmi2::units::lookup(unit).as_ref(),
                "{name}: '{unit}'"
            );
            if let Some(display) = &attributes.display_unit {
                assert!(
                    def.display_units.iter().any(|x| &x.name == display),
                    "{name}: {} shows '{display}', which '{unit}' does not define",
                    v.name
                );
            }
            if let Some((other, from)) = seen.get(unit) {
                assert_eq!(&base, other, "'{unit}' in {name} and in {from}");
            } else {
                seen.insert(unit.clone(), (base, name.clone()));
            }
        }
    }
    assert!(
        fmus >= 4,
        "the packaged FMUs are in {}",
        fmu_dir().display()
    );
    // The loop's signals all carry units: speeds, rates, angles, force.
    for u in ["m/s", "rad/s", "rad", "N"] {
        assert!(seen.contains_key(u), "{u}");
    }
}
