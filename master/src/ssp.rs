//! SSP 1.0 system files: an `.ssp` zip holding `SystemStructure.ssd` and
//! the FMUs under `resources/`. This module writes them (components with
//! their Real connectors taken from each FMU's description, connections,
//! system-level inputs, default experiment), in the form the SSP 1.0
//! schema accepts.

use std::io::Write as _;
use std::path::Path;

use fmi2::description::{Causality, VariableKind};

use crate::import::Fmu;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A system to write: components `(name, fmu file)`, connections
/// `("a.out", "b.in")`, system inputs `(connector, "b.in")`.
pub struct SspSystem<'a> {
    /// System name.
    pub name: &'a str,
    /// Components.
    pub components: Vec<(&'a str, &'a Path)>,
    /// Connections between components.
    pub connections: Vec<(String, String)>,
    /// System-level inputs, each feeding one component input.
    pub inputs: Vec<(&'a str, String)>,
    /// Default stop time.
    pub stop_time: f64,
}

/// Writes `out` (an `.ssp`), atomically.
pub fn write_ssp(out: &Path, sys: &SspSystem) -> Result<(), String> {
    let mut ssd = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    ssd.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" version=\"1.0\" name=\"{}\">\n",
        esc(sys.name)
    ));
    ssd.push_str(&format!("  <ssd:System name=\"{}\">\n", esc(sys.name)));
    if !sys.inputs.is_empty() {
        ssd.push_str("    <ssd:Connectors>\n");
        for (name, _) in &sys.inputs {
            ssd.push_str(&format!(
                "      <ssd:Connector name=\"{}\" kind=\"input\"><ssc:Real/></ssd:Connector>\n",
                esc(name)
            ));
        }
        ssd.push_str("    </ssd:Connectors>\n");
    }
    ssd.push_str("    <ssd:Elements>\n");
    let mut files = Vec::new();
    for (name, path) in &sys.components {
        let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
        let file = path
            .file_name()
            .and_then(|f| f.to_str())
            .ok_or_else(|| format!("{}: not a file name", path.display()))?;
        ssd.push_str(&format!("      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}\">\n        <ssd:Connectors>\n", esc(name), esc(file)));
        for v in &fmu.description.model_variables {
            let kind = match v.causality {
                Causality::Input => "input",
                Causality::Output => "output",
                _ => continue,
            };
            if matches!(v.kind, VariableKind::Real { .. }) {
                ssd.push_str(&format!("          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>\n", esc(&v.name)));
            }
        }
        ssd.push_str("        </ssd:Connectors>\n      </ssd:Component>\n");
        if !files.iter().any(|(f, _): &(String, &Path)| f == file) {
            files.push((file.to_string(), *path));
        }
    }
    ssd.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    let split = |s: &str| {
        s.split_once('.')
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .ok_or_else(|| format!("'{s}' is not component.variable"))
    };
    for (name, to) in &sys.inputs {
        let (e, c) = split(to)?;
        ssd.push_str(&format!(
            "      <ssd:Connection startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n",
            esc(name),
            esc(&e),
            esc(&c)
        ));
    }
    for (from, to) in &sys.connections {
        let ((a, b), (c, d)) = (split(from)?, split(to)?);
        ssd.push_str(&format!("      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n", esc(&a), esc(&b), esc(&c), esc(&d)));
    }
    ssd.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    ssd.push_str(&format!("  <ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"{:?}\"/>\n</ssd:SystemStructureDescription>\n", sys.stop_time));
    let tmp = out.with_extension(format!("ssp.tmp{}", std::process::id()));
    let result = (|| -> Result<(), String> {
        let f =
            std::fs::File::create(&tmp).map_err(|e| format!("creating {}: {e}", tmp.display()))?;
        let mut zip = zip::ZipWriter::new(f);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        zip.start_file("SystemStructure.ssd", opts)
            .map_err(|e| e.to_string())?;
        zip.write_all(ssd.as_bytes()).map_err(|e| e.to_string())?;
        for (file, path) in &files {
            let bytes =
                std::fs::read(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
            zip.start_file(format!("resources/{file}"), opts)
                .map_err(|e| e.to_string())?;
            zip.write_all(&bytes).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
        std::fs::rename(&tmp, out).map_err(|e| format!("moving to {}: {e}", out.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The F-4E loop's connections: plant -> adc -> controller -> dac -> plant.
pub fn case_study_connections() -> Vec<(String, String)> {
    let mut c = Vec::new();
    for x in ["u", "w", "q", "theta"] {
        c.push((format!("plant.{x}"), format!("adc.{x}")));
        c.push((format!("adc.{x}_out"), format!("controller.{x}")));
    }
    for u in ["eta", "thrust"] {
        c.push((format!("controller.{u}"), format!("dac.{u}")));
        c.push((format!("dac.{u}_out"), format!("plant.{u}")));
    }
    c
}
