//! Reading a modelDescription.xml of n variables: our reader (the text
//! parsed into the description, then the FMI rule checks, what an import
//! does) against fmpy's `read_model_description` on the identical file
//! (`fmi2/benches/fmpy_peer.py` writes the files, times fmpy and prints
//! the ratio table after running this benchmark).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

/// The description the peer script writes too: n Real parameters, one
/// input, one output, units on every other variable.
pub fn text(n: usize) -> String {
    let mut t = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"Big\" guid=\"{00000000-0000-0000-0000-000000000001}\" variableNamingConvention=\"structured\">\n  <CoSimulation modelIdentifier=\"Big\"/>\n  <UnitDefinitions>\n    <Unit name=\"m\"><BaseUnit m=\"1\"/></Unit>\n  </UnitDefinitions>\n  <ModelVariables>\n",
    );
    for i in 0..n {
        let unit = if i % 2 == 0 { " unit=\"m\"" } else { "" };
        t.push_str(&format!(
            "    <ScalarVariable name=\"p[{i}]\" valueReference=\"{i}\" causality=\"parameter\" variability=\"fixed\" description=\"parameter {i}\">\n      <Real start=\"{i}.5\"{unit}/>\n    </ScalarVariable>\n"
        ));
    }
    t.push_str(&format!(
        "    <ScalarVariable name=\"u\" valueReference=\"{n}\" causality=\"input\">\n      <Real start=\"0\"/>\n    </ScalarVariable>\n    <ScalarVariable name=\"y\" valueReference=\"{}\" causality=\"output\">\n      <Real/>\n    </ScalarVariable>\n  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n      <Unknown index=\"{}\" dependencies=\"{}\"/>\n    </Outputs>\n  </ModelStructure>\n</fmiModelDescription>\n",
        n + 1,
        n + 2,
        n + 1
    ));
    t
}

fn read(c: &mut Criterion) {
    let mut g = c.benchmark_group("read_model_description");
    g.sample_size(10);
    for n in [1_000usize, 10_000, 100_000] {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-md");
        let _ = std::fs::create_dir_all(&dir);
        let path = dir.join(format!("md-{n}.xml"));
        let _ = std::fs::write(&path, text(n));
        g.bench_with_input(BenchmarkId::from_parameter(n), &path, |b, path| {
            b.iter(|| {
                let text = std::fs::read_to_string(path).unwrap_or_default();
                let d = fmi2::description::ModelDescription::from_xml(&text);
                let problems = d.as_ref().map(fmi2::check::check);
                assert!(problems.is_ok_and(|p| p.is_empty()));
            })
        });
    }
    g.finish();
}

criterion_group!(benches, read);
criterion_main!(benches);
