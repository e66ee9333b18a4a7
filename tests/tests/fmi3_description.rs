//! Every FMU we ship, described as FMI 3.0 from the same description data
//! as its FMI 2.0 twin: fmpy's FMI 3.0 reader, with every check it has
//! (the FMI 3.0 schema, names, model structure, one independent variable,
//! unique value references), finds no problem and reads back exactly the
//! variables, references, start values, units and dependencies of the FMI
//! 2.0 description, under `fmi3::refs`' mapping of references.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Read;

use fmi2::description::{BaseType, ModelDescription, VariableKind};
use integration_tests::{dfc, fmu_dir, run_python, scratch, shipped_fmus, write_zip};

/// What fmpy read from one file: its problems, token, interfaces,
/// variables and model structure, as the helper prints them.
#[derive(Default, Debug)]
struct Read3 {
    problems: Vec<String>,
    token: String,
    interfaces: String,
    variables: Vec<Vec<String>>,
    structure: Vec<(String, String, String)>,
}

fn fmpy_reads(paths: &[std::path::PathBuf]) -> Vec<Read3> {
    let args: Vec<&str> = paths.iter().map(|p| p.to_str().unwrap()).collect();
    let out = run_python("fmi3_descriptions.py", &args);
    let mut files: Vec<Read3> = Vec::new();
    for line in out.lines() {
        let f: Vec<&str> = line.split('\t').collect();
        if f[0] == "file" {
            files.push(Read3::default());
            continue;
        }
        let r = files.last_mut().expect("a file line first");
        match f[0] {
            "problem" => r.problems.push(f[1].to_string()),
            "token" => r.token = f[1].to_string(),
            "interfaces" => r.interfaces = f[1..].join(" "),
            "variable" => r
                .variables
                .push(f[1..].iter().map(|s| s.to_string()).collect()),
            tag => r
                .structure
                .push((tag.to_string(), f[1].to_string(), f[2].to_string())),
        }
    }
    files
}

fn description_of(fmu: &[u8]) -> ModelDescription {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(fmu)).unwrap();
    let mut text = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    ModelDescription::from_xml(&text).unwrap()
}

fn type_name(kind: &VariableKind) -> &'static str {
    match kind {
        VariableKind::Real { .. } => "Float64",
        VariableKind::Integer { .. } => "Int32",
        VariableKind::Boolean { .. } => "Boolean",
        VariableKind::String { .. } => "String",
        VariableKind::Enumeration { .. } => "Enumeration",
    }
}

#[test]
fn every_shipped_fmu_described_as_fmi3_passes_fmpy_and_reads_back_the_same() {
    let dir = scratch("fmi3-descriptions");
    let mut descriptions = Vec::new();
    let mut paths = Vec::new();
    for (i, (what, bytes)) in shipped_fmus().into_iter().enumerate() {
        let d = description_of(&bytes);
        let xml = fmi3::description::to_xml(&d).unwrap_or_else(|e| panic!("{what}: {e}"));
        // Deterministic, as the FMI 2.0 writer is.
        assert_eq!(fmi3::description::to_xml(&d).unwrap(), xml, "{what}");
        let path = dir.join(format!("{i}.xml"));
        std::fs::write(&path, xml).unwrap();
        descriptions.push((what, d));
        paths.push(path);
    }
    let read = fmpy_reads(&paths);
    assert_eq!(read.len(), descriptions.len());
    for ((what, d), r) in descriptions.iter().zip(&read) {
        assert_eq!(r.problems, Vec::<String>::new(), "{what}: fmpy's problems");
        assert_eq!(r.token, d.guid, "{what}");
        let interfaces = format!(
            "{} {}",
            u8::from(d.co_simulation.is_some()),
            u8::from(d.model_exchange.is_some())
        );
        assert_eq!(r.interfaces, interfaces, "{what}");
        // The independent variable FMI 3.0 needs comes first; then ours.
        assert_eq!(
            r.variables[0],
            [
                "time",
                "Float64",
                &fmi3::refs::TIME.to_string(),
                "independent",
                "continuous",
                "-",
                "-",
                "-"
            ],
            "{what}"
        );
        // A matrix is one array variable (fmi3::arrays): its first entry
        // stands for it, with every entry's start; the others are gone.
        let arrays = fmi3::arrays::arrays(d);
        let skipped: usize = arrays.iter().map(|a| a.len - 1).sum();
        assert_eq!(
            r.variables.len(),
            d.model_variables.len() + 1 - skipped,
            "{what}"
        );
        let vr3 = |index: u32| {
            let v = &d.model_variables[index as usize - 1];
            fmi3::refs::to_fmi3(v.kind.base_type(), v.value_reference).unwrap()
        };
        let mut rows = r.variables[1..].iter();
        for (i, v) in d.model_variables.iter().enumerate() {
            let array = arrays
                .iter()
                .find(|a| (a.first..a.first + a.len).contains(&i));
            if array.is_some_and(|a| a.first != i) {
                continue;
            }
            let got = rows.next().unwrap();
            let base = v.kind.base_type();
            let vr = fmi3::refs::to_fmi3(base, v.value_reference).unwrap();
            assert_eq!(fmi3::refs::from_fmi3(vr), Some((base, v.value_reference)));
            assert_eq!(
                got[0],
                array.map_or(v.name.as_str(), |a| a.name.as_str()),
                "{what}"
            );
            assert_eq!(got[1], type_name(&v.kind), "{what}: {}", v.name);
            assert_eq!(got[2], vr.to_string(), "{what}: {}", v.name);
            assert_eq!(got[3], v.causality.as_str(), "{what}: {}", v.name);
            assert_eq!(got[4], v.variability.as_str(), "{what}: {}", v.name);
            if let Some(a) = array {
                // fmpy keeps an array's start as its text, one value per
                // entry in row-major order: read back bit for bit.
                let back: Vec<u64> = got[5]
                    .split_whitespace()
                    .map(|t| t.parse::<f64>().unwrap().to_bits())
                    .collect();
                let want: Vec<u64> = d.model_variables[a.first..a.first + a.len]
                    .iter()
                    .map(|e| match e.kind {
                        VariableKind::Real { start, .. } => start.unwrap().to_bits(),
                        _ => unreachable!("our matrices are Real"),
                    })
                    .collect();
                assert_eq!(back, want, "{what}: {}", a.name);
                continue;
            }
            match &v.kind {
                VariableKind::Real {
                    start,
                    attributes,
                    derivative,
                    ..
                } => {
                    // fmpy keeps the start as its text: read back bit for bit.
                    let back = (got[5] != "-").then(|| got[5].parse::<f64>().unwrap());
                    assert_eq!(
                        back.map(f64::to_bits),
                        start.map(f64::to_bits),
                        "{what}: {}",
                        v.name
                    );
                    assert_eq!(
                        got[6],
                        attributes.unit.clone().unwrap_or("-".into()),
                        "{what}"
                    );
                    let d3 = derivative.map_or("-".to_string(), |i| vr3(i).to_string());
                    assert_eq!(got[7], d3, "{what}: {}", v.name);
                }
                VariableKind::Integer { start, .. } => {
                    assert_eq!(
                        got[5],
                        start.map_or("-".into(), |s| s.to_string()),
                        "{what}"
                    );
                }
                VariableKind::Boolean { start, .. } => {
                    let want =
                        start.map_or("-".to_string(), |s| if s { "True" } else { "False" }.into());
                    assert_eq!(got[5], want, "{what}: {}", v.name);
                }
                _ => {}
            }
            assert_eq!(base == BaseType::Real, got[1] == "Float64");
        }
        // The model structure, by value reference.
        let mut want = Vec::new();
        let s = &d.model_structure;
        for (tag, list) in [
            ("output", &s.outputs),
            ("derivative", &s.derivatives),
            ("initial", &s.initial_unknowns),
        ] {
            for u in list {
                let deps = u.dependencies.as_ref().map_or("-".to_string(), |ds| {
                    ds.iter()
                        .map(|&i| vr3(i).to_string())
                        .collect::<Vec<_>>()
                        .join(" ")
                });
                want.push((tag.to_string(), vr3(u.index).to_string(), deps));
            }
        }
        assert_eq!(r.structure, want, "{what}");
    }
    // The plant is the one with Model Exchange and state derivatives.
    assert!(read
        .iter()
        .any(|r| r.interfaces == "1 1" && r.structure.iter().any(|(t, _, _)| t == "derivative")));
}

/// What the FMI 3.0 reader gives back for a description written as FMI
/// 3.0: the same data, with FMI 3.0's references, the independent
/// variable first (every index one later), and the interface flags FMI
/// 3.0 has no word for at their defaults.
fn as_read_back(d: &ModelDescription) -> ModelDescription {
    use fmi2::description::{Causality, RealAttributes, ScalarVariable, Variability};
    let mut e = d.clone();
    e.fmi_version = "3.0".into();
    e.number_of_event_indicators = None;
    if let Some(me) = &mut e.model_exchange {
        me.can_not_use_memory_management_functions = false;
    }
    if let Some(cs) = &mut e.co_simulation {
        cs.can_not_use_memory_management_functions = false;
        cs.can_interpolate_inputs = false;
        cs.can_run_asynchronuously = false;
    }
    for v in &mut e.model_variables {
        v.value_reference = fmi3::refs::to_fmi3(v.kind.base_type(), v.value_reference).unwrap();
        if let VariableKind::Real {
            derivative: Some(i),
            ..
        } = &mut v.kind
        {
            *i += 1;
        }
    }
    e.model_variables.insert(
        0,
        ScalarVariable {
            name: "time".into(),
            value_reference: fmi3::refs::TIME,
            description: Some("Simulation time".into()),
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
    );
    let s = &mut e.model_structure;
    for u in s
        .outputs
        .iter_mut()
        .chain(&mut s.derivatives)
        .chain(&mut s.initial_unknowns)
    {
        u.index += 1;
        if let Some(deps) = &mut u.dependencies {
            deps.iter_mut().for_each(|i| *i += 1);
        }
    }
    e
}

#[test]
fn every_shipped_fmu_written_as_fmi3_reads_back_to_the_same_data() {
    for (what, bytes) in shipped_fmus() {
        let d = description_of(&bytes);
        let xml = fmi3::description::to_xml(&d).unwrap();
        let mut back = fmi3::description::from_xml(&xml).unwrap_or_else(|e| panic!("{what}: {e}"));
        // The reader gives a matrix's entries back as the array's
        // elements: each the element of its row-major place, with a
        // reference of its own (above every FMI 3.0 reference) and the
        // array's description. Put back as the data had them, the rest
        // must be equal.
        let want = as_read_back(&d);
        let arrays = fmi3::arrays::arrays(&d);
        for a in &arrays {
            for k in 0..a.len {
                // One later: `time` comes first.
                let w = &want.model_variables[a.first + k + 1];
                let b = &mut back.model_variables[a.first + k + 1];
                let e = back.access.get(b.value_reference).unwrap().clone();
                assert_eq!(
                    (e.variable.as_str(), e.index, e.len),
                    (a.name.as_str(), k, a.len),
                    "{what}"
                );
                assert_eq!(e.vr + k as u32, w.value_reference, "{what}: {}", w.name);
                assert!(b.value_reference > fmi3::refs::TIME, "{what}");
                assert_eq!(b.description, a.description, "{what}");
                b.value_reference = w.value_reference;
                b.description = w.description.clone();
            }
        }
        let access = std::mem::take(&mut back.access);
        assert_eq!(
            access.len(),
            arrays.iter().map(|a| a.len).sum::<usize>(),
            "{what}"
        );
        assert_eq!(back, want, "{what}");
        // And once more: the reader's data writes the same text, unless it
        // holds arrays, whose shape this writer cannot give back.
        let reread = fmi3::description::from_xml(&xml).unwrap();
        match arrays.first() {
            None => assert_eq!(fmi3::description::to_xml(&reread).unwrap(), xml, "{what}"),
            Some(a) => assert_eq!(
                fmi3::description::to_xml(&reread),
                Err(fmi3::description::WriteError::ReadTypes(
                    reread.model_variables[a.first + 1].name.clone()
                )),
                "{what}"
            ),
        }
    }
}

#[test]
fn dfc_reads_checks_and_describes_an_fmi3_fmu_without_binaries_and_says_why_it_cannot_run() {
    let dir = scratch("fmi3-dfc");
    let d = description_of(&std::fs::read(fmu_dir().join("Aircraft.fmu")).unwrap());
    let fmu = dir.join("Aircraft3.fmu");
    write_zip(
        &fmu,
        &[(
            "modelDescription.xml",
            fmi3::description::to_xml(&d).unwrap().into_bytes(),
        )],
    );
    let path = fmu.to_str().unwrap();
    let (ok, out, err) = dfc(&["info", "--check", path]);
    assert!(ok, "{err}");
    assert_eq!(out, format!("{path}: 0 errors, 0 warnings\n"));
    // Described by dfc info, binaries or not.
    let (ok, out, err) = dfc(&["info", path]);
    assert!(ok, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines[2],
        format!(
            "FMI 3.0, generated by dfc packaging {}",
            env!("CARGO_PKG_VERSION")
        )
    );
    assert_eq!(
        lines[3],
        "Co-Simulation: Aircraft (variable step true, FMU state true)"
    );
    // The test's archive carries the description alone; FMI 3.0 names the
    // platform by its tuple.
    assert!(
        lines.contains(&"platforms: none (this dfc loads x86_64-linux)"),
        "{out}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.trim_start().starts_with("1073741824  time ")),
        "{out}"
    );
    let (ok, _, err) = dfc(&["simulate", path, "--stop", "0.1"]);
    assert!(!ok);
    assert_eq!(
        err,
        format!("error: component 'Aircraft3': {path}: no binary for this platform (x86_64-linux): binaries/x86_64-linux/Aircraft.so is missing from the archive (it carries no binaries at all)\n")
    );
    // A clock is read, checked and described; a clock without event mode
    // is refused before anything is loaded, with the clock named. (A
    // clocked FMU run as if it had no clocks would sample at the wrong
    // instants.)
    let xml = fmi3::description::to_xml(&d).unwrap().replace(
        "<ModelVariables>\n",
        "<ModelVariables>\n    <Clock name=\"frame\" valueReference=\"99\" causality=\"input\" intervalVariability=\"constant\" intervalDecimal=\"0.0125\" priority=\"0\"/>\n",
    );
    let clocked = dir.join("Clock.fmu");
    write_zip(&clocked, &[("modelDescription.xml", xml.into_bytes())]);
    let clocked = clocked.to_str().unwrap();
    let (ok, out, err) = dfc(&["info", "--check", clocked]);
    assert!(ok, "{err}");
    assert_eq!(out, format!("{clocked}: 0 errors, 0 warnings\n"));
    let (ok, out, err) = dfc(&["info", clocked]);
    assert!(ok, "{err}");
    assert!(
        out.lines().any(|l| l
            == "clock 'frame' (input constant, value reference 99): ticks every 0.0125 s from 0 s, priority 0"),
        "{out}"
    );
    let (ok, _, err) = dfc(&["simulate", clocked, "--stop", "0.1"]);
    assert!(!ok);
    assert_eq!(
        err,
        format!("error: component 'Clock': {clocked}: the clock 'frame' needs Co-Simulation with Event Mode (hasEventMode), which the FMU does not declare: a clock is activated in Event Mode\n")
    );
    // What breaks a rule is refused at its element, with its place.
    let xml = fmi3::description::to_xml(&d).unwrap().replace(
        "<ModelVariables>\n",
        "<ModelVariables>\n    <Clock name=\"c\" valueReference=\"99\"/>\n",
    );
    let line = xml.lines().position(|l| l.contains("<Clock")).unwrap() + 1;
    let bad = dir.join("BadClock.fmu");
    write_zip(&bad, &[("modelDescription.xml", xml.into_bytes())]);
    let (ok, _, err) = dfc(&["info", "--check", bad.to_str().unwrap()]);
    assert!(!ok);
    assert_eq!(
        err,
        format!("error: {}: modelDescription.xml, line {line}, column 5: <Clock name=\"c\">: the required attribute 'intervalVariability' is missing\n", bad.display())
    );
}

#[test]
fn a_description_with_clocks_written_here_passes_fmpy_with_its_clocks() {
    // The study's two rate groups as input clocks, an output clock, and
    // the variables they clock, read by our reader and written by our
    // writer; fmpy reads the written file with every check it has.
    let source = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Clocked" instantiationToken="{tok}">
<CoSimulation modelIdentifier="Clocked" hasEventMode="true"/>
<ModelVariables>
<Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
<Clock name="fast" valueReference="1" causality="input" intervalVariability="constant" intervalDecimal="0.0125" priority="0"/>
<Clock name="slow" valueReference="2" causality="input" intervalVariability="constant" intervalDecimal="0.05" shiftDecimal="0.0125" priority="1"/>
<Clock name="done" valueReference="3" causality="output" intervalVariability="triggered"/>
<Float64 name="q" valueReference="5" causality="input" variability="discrete" clocks="1" start="0"/>
<Float64 name="eta" valueReference="6" causality="output" variability="discrete" clocks="1 2"/>
</ModelVariables>
<ModelStructure><Output valueReference="3"/><Output valueReference="6" dependencies="5"/></ModelStructure>
</fmiModelDescription>
"#;
    let d = fmi3::description::from_xml(source).unwrap();
    let dir = scratch("fmi3-clocks");
    let path = dir.join("modelDescription.xml");
    std::fs::write(&path, fmi3::description::to_xml(&d).unwrap()).unwrap();
    let read = fmpy_reads(std::slice::from_ref(&path));
    let r = &read[0];
    assert_eq!(r.problems, Vec::<String>::new());
    let clocks: Vec<(&str, &str, &str, &str)> = r
        .variables
        .iter()
        .filter(|v| v[1] == "Clock")
        .map(|v| (v[0].as_str(), v[2].as_str(), v[3].as_str(), v[4].as_str()))
        .collect();
    assert_eq!(
        clocks,
        [
            ("fast", "1", "input", "discrete"),
            ("slow", "2", "input", "discrete"),
            ("done", "3", "output", "discrete")
        ]
    );
    let outputs: Vec<&str> = r
        .structure
        .iter()
        .filter(|(tag, _, _)| tag == "output")
        .map(|(_, vr, _)| vr.as_str())
        .collect();
    assert_eq!(outputs, ["6", "3"]);
}
