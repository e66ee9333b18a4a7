//! # packaging: `.fmu` archives from FMU crates and configuration files
//!
//! ## Design note
//!
//! An FMU here is a generic binary (the crate's cdylib, whose behaviour is
//! set by a configuration) plus the description generated from that
//! configuration by the same code the binary runs at instantiation. This
//! crate writes the archive: `modelDescription.xml`, one binary per
//! platform it is given (`binaries/linux64/<modelIdentifier>.so`,
//! `binaries/win64/<modelIdentifier>.dll`, ...; FMI 3.0 names the folders
//! by platform tuple, `binaries/x86_64-linux/`: [`platform`] is the one
//! place that knows these names), `resources/config.toml` and
//! `documentation/index.html`. The same binary goes into the FMI 2.0 and
//! the FMI 3.0 archive of a configuration (it exports both standards);
//! the two differ in the description's text (`to_xml`,
//! `fmi3::description::to_xml`) and the binaries' folders. Everything is validated before a byte is
//! written, and the archive is written to a temporary file renamed into
//! place at the end, so a failure never leaves a partial `.fmu` behind.
//! [`merge`] assembles multi-platform FMUs and SSPs from per-platform
//! packagings made on other machines (a macOS runner's darwin64 build).

pub mod merge;
pub mod platform;

pub use platform::{Binaries, Export, Platform, Standard};

pub use fmu_zoh_quantiser::config::ZohConfig as QuantiserConfig;

use std::io::Write;
use std::path::{Path, PathBuf};

use fmi2::description::{ModelDescription, VariableKind};
use thiserror::Error;

/// Why packaging failed.
#[derive(Debug, Error)]
pub enum PackageError {
    /// The configuration is invalid (file, key, reason).
    #[error("{0}")]
    Config(String),
    /// Reading the binary or writing the archive failed.
    #[error("{what}: {source}")]
    Io {
        /// The file concerned.
        what: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The zip writer failed.
    #[error("writing {what}: {source}")]
    Zip {
        /// The archive.
        what: String,
        /// The zip error.
        source: zip::result::ZipError,
    },
}

fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> PackageError {
    let what = what.into();
    move |source| PackageError::Io { what, source }
}

/// Writes a zip archive at `out` atomically (a temporary file beside it,
/// renamed at the end; removed on failure): `fill` adds the entries, each
/// deflated.
pub(crate) fn write_archive(
    out: &Path,
    fill: impl FnOnce(
        &mut dyn FnMut(&str, &[u8]) -> Result<(), PackageError>,
    ) -> Result<(), PackageError>,
) -> Result<(), PackageError> {
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(io(format!("creating {}", dir.display())))?;
    }
    let tmp = out.with_extension(format!("tmp{}", std::process::id()));
    let result = (|| {
        let file =
            std::fs::File::create(&tmp).map_err(io(format!("creating {}", tmp.display())))?;
        let mut zip = zip::ZipWriter::new(file);
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        let zerr = |source| PackageError::Zip {
            what: out.display().to_string(),
            source,
        };
        fill(
            &mut |name: &str, bytes: &[u8]| -> Result<(), PackageError> {
                zip.start_file(name, opts).map_err(zerr)?;
                zip.write_all(bytes)
                    .map_err(io(format!("writing {name} into {}", out.display())))
            },
        )?;
        zip.finish().map_err(zerr)?;
        std::fs::rename(&tmp, out).map_err(io(format!("moving the archive to {}", out.display())))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes an FMI 2.0 `.fmu` archive at `out` (atomically: temporary file,
/// then rename) with one binary per entry of `binaries` (a platform and
/// the cdylib built for it).
pub fn write_fmu(
    out: &Path,
    description: &ModelDescription,
    binaries: &[(Platform, PathBuf)],
    resources: &[(&str, Vec<u8>)],
    documentation: &str,
) -> Result<(), PackageError> {
    write_fmu_as(
        Standard::Fmi2,
        out,
        description,
        binaries,
        resources,
        documentation,
    )
}

/// [`write_fmu`] for the standard `std`: the description written as its
/// text, the binaries in its folders.
pub fn write_fmu_as(
    std: Standard,
    out: &Path,
    description: &ModelDescription,
    binaries: &[(Platform, PathBuf)],
    resources: &[(&str, Vec<u8>)],
    documentation: &str,
) -> Result<(), PackageError> {
    let id = description
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.clone())
        .unwrap_or_else(|| description.model_name.clone());
    if binaries.is_empty() {
        return Err(PackageError::Config(format!(
            "{}: no binary given for {id} (at least one platform is needed)",
            out.display()
        )));
    }
    let mut built = Vec::new();
    for (platform, path) in binaries {
        let bytes = std::fs::read(path).map_err(io(format!(
            "reading the {platform} binary of {id}, {}",
            path.display()
        )))?;
        built.push((platform.entry_in(std, &id), bytes));
    }
    let xml = match std {
        Standard::Fmi2 => description.to_xml(),
        Standard::Fmi3 => fmi3::description::to_xml(description).map_err(|e| {
            PackageError::Config(format!(
                "{}: the FMI 3.0 description of {id}: {e}",
                out.display()
            ))
        })?,
    };
    write_archive(out, |add| {
        add("modelDescription.xml", xml.as_bytes())?;
        for (entry, bytes) in &built {
            add(entry, bytes)?;
        }
        for (name, bytes) in resources {
            add(&format!("resources/{name}"), bytes)?;
        }
        add("documentation/index.html", documentation.as_bytes())
    })
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The documentation page of an FMU: what it is, its equations and
/// semantics (given as HTML), and a table of every variable.
pub fn documentation(description: &ModelDescription, semantics_html: &str) -> String {
    documentation_as(Standard::Fmi2, description, semantics_html)
}

/// [`documentation`] of the archive of `std`: the page names the standard,
/// the interfaces and the token the binary checks, and the value
/// references the standard's description gives.
pub fn documentation_as(
    std: Standard,
    description: &ModelDescription,
    semantics_html: &str,
) -> String {
    let interfaces = if description.model_exchange.is_some() {
        "Co-Simulation and Model Exchange"
    } else {
        "Co-Simulation"
    };
    let token = match std {
        Standard::Fmi2 => "GUID",
        Standard::Fmi3 => "instantiation token",
    };
    let mut rows = String::new();
    for (i, v) in description.model_variables.iter().enumerate() {
        let (unit, start) = match &v.kind {
            VariableKind::Real {
                attributes, start, ..
            } => (
                match (&attributes.unit, &attributes.display_unit) {
                    (Some(u), Some(d)) => format!("{u} (shown in {d})"),
                    (Some(u), None) => u.clone(),
                    _ => String::new(),
                },
                start.map(|s| format!("{s:?}")).unwrap_or_default(),
            ),
            VariableKind::Integer { start, .. } => (
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            _ => (String::new(), String::new()),
        };
        rows.push_str(&format!(
            "<tr><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            i + 1,
            html_escape(&v.name),
            match std {
                Standard::Fmi2 => Some(v.value_reference),
                Standard::Fmi3 => fmi3::refs::to_fmi3(v.kind.base_type(), v.value_reference),
            }
            .map(|r| r.to_string())
            .unwrap_or_default(),
            v.causality.as_str(),
            v.variability.as_str(),
            html_escape(&unit),
            html_escape(&start)
        ));
        if let Some(d) = &v.description {
            rows.pop();
            rows.push_str(&format!(
                "<tr class=\"d\"><td></td><td colspan=\"6\">{}</td></tr>\n",
                html_escape(d)
            ));
        }
    }
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title>\n<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}td,th{{padding:2px 8px;text-align:left}}tr.d td{{color:#555;font-size:90%}}</style></head><body>\n<h1>{name}</h1>\n<p>{desc}</p>\n<p>FMI {version} {interfaces}, {token} <code>{guid}</code>.</p>\n{semantics}\n<h2>Variables</h2>\n<table>\n<tr><th>#</th><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>unit</th><th>start</th></tr>\n{rows}</table>\n</body></html>\n",
        name = html_escape(&description.model_name),
        desc = html_escape(description.description.as_deref().unwrap_or("")),
        guid = html_escape(&description.guid),
        version = std.version(),
        semantics = semantics_html,
    )
}

/// The semantics section of the Aircraft documentation.
const PLANT_SEMANTICS: &str = "<h2>Equations</h2>\n<p><code>x' = A x + B u (+ B_N w)</code>, <code>y = C x + D u</code>, with physical states. Each communication step from <code>t</code> by <code>h</code> (<code>fmi2DoStep</code>, <code>fmi3DoStep</code>) advances the state exactly for the input held at its value at <code>t</code>: <code>x(t+h) = Phi(h) x(t) + Psi(h) u(t)</code>, <code>Phi = exp(A h)</code>, <code>Psi = (integral_0^h exp(A s) ds) B</code>, both from one exponential of <code>[[A h, B h], [0, 0]]</code> and cached per step size. Outputs are <code>y = C x + D u</code> at the current time and input; they depend directly on an input only where <code>D</code> is non-zero (declared in ModelStructure).</p>\n<p>With process noise configured, each step adds a sample of <code>N(0, Qd(h))</code>, <code>Qd(h) = integral_0^h exp(A s) B_N Qc B_N^T exp(A^T s) ds</code> (Van Loan), from a generator seeded by the parameter <code>seed</code>: a run is reproducible bit for bit, and the FMU state (get/set/serialize) includes the generator.</p>\n<p>Every matrix entry and initial state is a fixed parameter with a structured name (<code>A[2,3]</code>, <code>x0[1]</code>), settable until initialisation mode ends.</p>\n<p>Model Exchange: the continuous states are <code>x[i]</code> and their derivatives <code>der(x[i]) = A x + B u</code>; there are no event indicators. A plant with process noise is Co-Simulation only.</p>\n";

/// The semantics section of the ZohQuantiser documentation.
const QUANTISER_SEMANTICS: &str = "<h2>Semantics</h2>\n<p>Each channel samples its input at <code>offset + k period</code> (integer ticks from the experiment start; a period of 0 samples at every communication point), quantises it with <code>W</code> bits over <code>[min, max)</code> (levels <code>min + k q</code>, <code>q = (max - min) / 2^W</code>; rounding nearest, floor or toward zero; overflow saturates or wraps; <code>bits = \"none\"</code> is the ideal sampler) and holds it. Outputs per channel: <code>&lt;name&gt;_out</code> (the held value) and <code>&lt;name&gt;_code</code>; <code>saturations</code> counts samples outside the range.</p>\n<p>At a sample instant that falls on a communication point, the outputs already show the quantised input of that instant (direct feedthrough, declared in ModelStructure): set the input, then read the output. A sample instant strictly inside a communication step uses the input held over that step, i.e. the value set at the start of the step, since the FMU knows nothing of the signal between communication points. Time counts integer ticks: a communication step counts the whole ticks nearest its size when it is within 1/1000 of a tick of them (a closing sliver is zero ticks, a no-op), else it must end on a tick; anything else is refused. Drifting float time, integer nanoseconds and slivers therefore give the same outputs.</p>\n";

/// The semantics section of the MultirateController documentation.
const CONTROLLER_SEMANTICS: &str = "<h2>Semantics</h2>\n<p>Base frames at multiples of <code>base_period</code> from the start. At frame <code>n</code> each group with <code>n mod N_g = 0</code> recomputes <code>c_g = G_g v - H_g y_g</code> (commands <code>v</code>, the group's measurements <code>y_g</code>) and holds it; the contribution applied at frame <code>n</code> is the one computed at frame <code>n - d_g</code> (its computational delay; zero before the first), and each output is the sum of the applied contributions of all groups, clamped to its limits. Convention: <code>u = v - H y</code>.</p>\n<p>At a frame instant on a communication point the outputs already show that frame's law on the current inputs (direct feedthrough for undelayed groups, declared in ModelStructure); a frame strictly inside a communication step uses the inputs held over the step. Time counts integer ticks: a communication step counts the whole ticks nearest its size when it is within 1/1000 of a tick of them (a closing sliver is zero ticks, a no-op), else it must end on a tick; anything else is refused. Drifting float time, integer nanoseconds and slivers therefore give the same outputs. Every gain entry is a fixed parameter <code>&lt;group&gt;.H[i,j]</code>, <code>&lt;group&gt;.G[i,j]</code>.</p>\n";

const STIMULUS_SEMANTICS: &str = "<h2>Semantics</h2>\n<p>No inputs; each output is one signal of the configuration at the FMU's time: <code>constant</code> (<code>value</code>), <code>step</code> (<code>offset</code>, then <code>offset + amplitude</code> from <code>start</code>), <code>pulse</code> (<code>offset + amplitude</code> on <code>[start, start + width)</code>), <code>doublet</code> (<code>+amplitude</code> on <code>[start, start + width)</code>, <code>-amplitude</code> on <code>[start + width, start + 2 width)</code>), <code>ramp</code> (<code>offset + slope (t - start)</code> until <code>end</code>, held after), <code>sine</code> (<code>offset + amplitude sin(2 pi frequency (t - start) + phase)</code> from <code>start</code>) and <code>table</code> (points linear or held; a repeated time is a jump). Switches are right-continuous: a switch at a communication point shows at that point.</p>\n<p>Time counts integer ticks from the experiment start, so drifting float time, nanosecond grids and closing sliver steps give the same outputs; every switching time is a whole number of ticks. Each numeric setting is a fixed parameter <code>&lt;signal&gt;.&lt;setting&gt;</code>.</p>\n";

/// A configuration that packaging can turn into an FMU: it has a name, and
/// validating it yields the description the binary will rebuild.
pub trait Packable: Sized {
    /// The documentation's semantics section.
    const SEMANTICS: &'static str;
    /// Reads the configuration file.
    fn read(path: &Path) -> Result<Self, String>;
    /// Parses configuration text; `file` names it in errors.
    fn parse(file: &str, text: &str) -> Result<Self, String>;
    /// The model name (and identifier), to rename.
    fn name_mut(&mut self) -> &mut String;
    /// Validates and describes; `file` names the source in errors.
    fn describe(&self, file: &str) -> Result<ModelDescription, String>;
    /// The configuration as shipped in resources/config.toml.
    fn to_toml(&self) -> String;
}

impl Packable for fmu_plant::config::PlantConfig {
    const SEMANTICS: &'static str = PLANT_SEMANTICS;
    fn read(path: &Path) -> Result<Self, String> {
        Self::from_file(path).map_err(|e| e.to_string())
    }
    fn parse(file: &str, text: &str) -> Result<Self, String> {
        Self::from_toml(file, text).map_err(|e| e.to_string())
    }
    fn name_mut(&mut self) -> &mut String {
        &mut self.name
    }
    fn describe(&self, file: &str) -> Result<ModelDescription, String> {
        let plant = self.validate(file).map_err(|e| e.to_string())?;
        Ok(fmu_plant::Aircraft::new(&plant).1)
    }
    fn to_toml(&self) -> String {
        fmu_plant::config::PlantConfig::to_toml(self)
    }
}

impl Packable for fmu_zoh_quantiser::config::ZohConfig {
    const SEMANTICS: &'static str = QUANTISER_SEMANTICS;
    fn read(path: &Path) -> Result<Self, String> {
        Self::from_file(path).map_err(|e| e.to_string())
    }
    fn parse(file: &str, text: &str) -> Result<Self, String> {
        Self::from_toml(file, text).map_err(|e| e.to_string())
    }
    fn name_mut(&mut self) -> &mut String {
        &mut self.name
    }
    fn describe(&self, file: &str) -> Result<ModelDescription, String> {
        let channels = self.validate(file).map_err(|e| e.to_string())?;
        Ok(fmu_zoh_quantiser::ZohQuantiser::new(self, channels).1)
    }
    fn to_toml(&self) -> String {
        fmu_zoh_quantiser::config::ZohConfig::to_toml(self)
    }
}

impl Packable for fmu_controller::config::ControllerConfig {
    const SEMANTICS: &'static str = CONTROLLER_SEMANTICS;
    fn read(path: &Path) -> Result<Self, String> {
        Self::from_file(path).map_err(|e| e.to_string())
    }
    fn parse(file: &str, text: &str) -> Result<Self, String> {
        Self::from_toml(file, text).map_err(|e| e.to_string())
    }
    fn name_mut(&mut self) -> &mut String {
        &mut self.name
    }
    fn describe(&self, file: &str) -> Result<ModelDescription, String> {
        let law = self.validate(file).map_err(|e| e.to_string())?;
        Ok(fmu_controller::MultirateController::new(self, law).1)
    }
    fn to_toml(&self) -> String {
        fmu_controller::config::ControllerConfig::to_toml(self)
    }
}

impl Packable for fmu_stimulus::config::StimulusConfig {
    const SEMANTICS: &'static str = STIMULUS_SEMANTICS;
    fn read(path: &Path) -> Result<Self, String> {
        Self::from_file(path).map_err(|e| e.to_string())
    }
    fn parse(file: &str, text: &str) -> Result<Self, String> {
        Self::from_toml(file, text).map_err(|e| e.to_string())
    }
    fn name_mut(&mut self) -> &mut String {
        &mut self.name
    }
    fn describe(&self, file: &str) -> Result<ModelDescription, String> {
        let ready = self.validate(file).map_err(|e| e.to_string())?;
        Ok(fmu_stimulus::Stimulus::new(self, ready, file).1)
    }
    fn to_toml(&self) -> String {
        fmu_stimulus::config::StimulusConfig::to_toml(self)
    }
}

/// One of our FMUs rebuilt from `text`, an edited copy of the
/// config.toml it ships: if `text` is a configuration of kind `C`, the
/// archive `out` gets the same binary as `fmu`, `text` (as the model
/// writes it) and the description generated from it. `Ok(false)`: `text`
/// is not a `C` configuration (the caller tries the next kind).
pub fn rebuild_as<C: Packable>(
    fmu: &Path,
    file: &str,
    text: &str,
    binaries: &[(Platform, PathBuf)],
    out: &Path,
) -> Result<bool, PackageError> {
    let Ok(cfg) = C::parse(file, text) else {
        return Ok(false);
    };
    let description = cfg.describe(file).map_err(PackageError::Config)?;
    let docs = documentation(&description, C::SEMANTICS);
    write_fmu(
        out,
        &description,
        binaries,
        &[("config.toml", cfg.to_toml().into_bytes())],
        &docs,
    )
    .map_err(|e| match e {
        PackageError::Io { what, source } => PackageError::Io {
            what: format!("rebuilding {}: {what}", fmu.display()),
            source,
        },
        other => other,
    })?;
    Ok(true)
}

/// [`rebuild_as`] for whichever of our four kinds of FMU `text`
/// configures (plant, converter, controller, stimulus); an error when it
/// configures none, with each kind's reason.
pub fn rebuild(
    fmu: &Path,
    file: &str,
    text: &str,
    binaries: &[(Platform, PathBuf)],
    out: &Path,
) -> Result<(), PackageError> {
    if rebuild_as::<QuantiserConfig>(fmu, file, text, binaries, out)?
        || rebuild_as::<fmu_controller::config::ControllerConfig>(fmu, file, text, binaries, out)?
        || rebuild_as::<fmu_plant::config::PlantConfig>(fmu, file, text, binaries, out)?
        || rebuild_as::<fmu_stimulus::config::StimulusConfig>(fmu, file, text, binaries, out)?
    {
        return Ok(());
    }
    // Say why for the kind the FMU is: the one whose parse fails last in
    // the text (the right kind gets furthest).
    let reasons: Vec<String> = [
        QuantiserConfig::parse(file, text).err(),
        fmu_controller::config::ControllerConfig::parse(file, text).err(),
        fmu_plant::config::PlantConfig::parse(file, text).err(),
        fmu_stimulus::config::StimulusConfig::parse(file, text).err(),
    ]
    .into_iter()
    .flatten()
    .collect();
    Err(PackageError::Config(format!(
        "{}: the edited configuration is no FMU's of ours: {}",
        fmu.display(),
        reasons.join("; ")
    )))
}

/// Packages one FMU: the configuration from `config` (a TOML file) or
/// `default`, renamed to `name` if given, with the cdylib of each platform
/// in `binaries`, into `out_dir/<name>.fmu`. Everything is validated before
/// anything is written. Returns the archive's path.
pub fn package<C: Packable>(
    config: Option<&Path>,
    default: C,
    name: Option<&str>,
    binaries: &[(Platform, PathBuf)],
    out_dir: &Path,
) -> Result<PathBuf, PackageError> {
    package_as(Standard::Fmi2, config, default, name, binaries, out_dir)
}

/// [`package`] as an archive of `std`.
pub fn package_as<C: Packable>(
    std: Standard,
    config: Option<&Path>,
    default: C,
    name: Option<&str>,
    binaries: &[(Platform, PathBuf)],
    out_dir: &Path,
) -> Result<PathBuf, PackageError> {
    let (mut cfg, file) = match config {
        Some(p) => (
            C::read(p).map_err(PackageError::Config)?,
            p.display().to_string(),
        ),
        None => (default, "<defaults>".to_string()),
    };
    if let Some(n) = name {
        *cfg.name_mut() = n.to_string();
    }
    let description = cfg.describe(&file).map_err(PackageError::Config)?;
    let out = out_dir.join(format!("{}.fmu", cfg.name_mut()));
    let docs = documentation_as(std, &description, C::SEMANTICS);
    write_fmu_as(
        std,
        &out,
        &description,
        binaries,
        &[("config.toml", cfg.to_toml().into_bytes())],
        &docs,
    )?;
    Ok(out)
}

/// [`package`] for a plant (default: the F-4E).
pub fn package_plant(
    config: Option<&Path>,
    name: Option<&str>,
    binaries: &Binaries,
    out_dir: &Path,
) -> Result<PathBuf, PackageError> {
    package(
        config,
        fmu_plant::config::PlantConfig::default(),
        name,
        &binaries.of(Export::Plant),
        out_dir,
    )
}

/// [`package`] for a ZohQuantiser (ADC or DAC), with `default` when no
/// file is given.
pub fn package_quantiser(
    config: Option<&Path>,
    default: fmu_zoh_quantiser::config::ZohConfig,
    name: Option<&str>,
    binaries: &Binaries,
    out_dir: &Path,
) -> Result<PathBuf, PackageError> {
    package(
        config,
        default,
        name,
        &binaries.of(Export::Quantiser),
        out_dir,
    )
}

/// [`package`] for a MultirateController (default: the F-4E law).
pub fn package_controller(
    config: Option<&Path>,
    name: Option<&str>,
    binaries: &Binaries,
    out_dir: &Path,
) -> Result<PathBuf, PackageError> {
    package(
        config,
        fmu_controller::config::ControllerConfig::default(),
        name,
        &binaries.of(Export::Controller),
        out_dir,
    )
}

/// [`package`] for a Stimulus, with `default` when no file is given.
pub fn package_stimulus(
    config: Option<&Path>,
    default: fmu_stimulus::config::StimulusConfig,
    name: Option<&str>,
    binaries: &Binaries,
    out_dir: &Path,
) -> Result<PathBuf, PackageError> {
    package(
        config,
        default,
        name,
        &binaries.of(Export::Stimulus),
        out_dir,
    )
}

/// Packages every default FMU of the case study (Aircraft, ADC, DAC,
/// MultirateController, and the pilots PilotStep and PilotDoublet) from the
/// cdylibs of every platform in `binaries`, with the systems: `CaseStudy.ssp` (the pilot's
/// commands as system inputs) and the closed `CaseStudyStep.ssp` and
/// `CaseStudyDoublet.ssp` (a `pilot` component drives them, and the system
/// has no connectors of its own, for masters without system connectors).
pub fn package_defaults(binaries: &Binaries, out_dir: &Path) -> Result<Vec<PathBuf>, PackageError> {
    use fmu_zoh_quantiser::config::ZohConfig;
    let fmus = vec![
        package_plant(None, None, binaries, out_dir)?,
        package_quantiser(None, ZohConfig::adc(), None, binaries, out_dir)?,
        package_quantiser(None, ZohConfig::dac(), None, binaries, out_dir)?,
        package_controller(None, None, binaries, out_dir)?,
    ];
    use fmu_stimulus::config::StimulusConfig;
    let pilots = [
        package_stimulus(None, StimulusConfig::pilot_step(), None, binaries, out_dir)?,
        package_stimulus(None, StimulusConfig::default(), None, binaries, out_dir)?,
    ];
    let systems = package_systems(&fmus, &pilots, out_dir)?;
    let mut all = fmus;
    all.extend(pilots);
    all.extend(systems);
    Ok(all)
}

/// The case study's three systems over packaged FMUs (`fmus`: Aircraft,
/// ADC, DAC, MultirateController; `pilots`: PilotStep, PilotDoublet), into
/// `out_dir`: `CaseStudy.ssp` (the pilot's commands as system inputs),
/// and the closed `CaseStudyStep.ssp` and `CaseStudyDoublet.ssp`.
/// The FMUs may follow either standard, and may mix them.
pub fn package_systems(
    fmus: &[PathBuf],
    pilots: &[PathBuf],
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PackageError> {
    let (Some(plant), Some(adc), Some(dac), Some(controller)) =
        (fmus.first(), fmus.get(1), fmus.get(2), fmus.get(3))
    else {
        return Err(PackageError::Config(format!(
            "the case study's systems need four FMUs (Aircraft, ADC, DAC, MultirateController), {} given",
            fmus.len()
        )));
    };
    let mut out = Vec::new();
    // The whole loop as an SSP, for other masters: the pilot's elevator
    // and thrust commands are the system's inputs.
    let ssp = out_dir.join("CaseStudy.ssp");
    let system = master::ssp::SspSystem {
        name: "CaseStudy",
        components: vec![
            ("plant", plant),
            ("adc", adc),
            ("controller", controller),
            ("dac", dac),
        ],
        connections: case_study_connections(),
        inputs: vec![
            ("eta_cmd", "controller.eta_cmd".to_string()),
            ("thrust_cmd", "controller.thrust_cmd".to_string()),
        ],
        parameters: Vec::new(),
        stop_time: 10.0,
    };
    master::ssp::write_ssp(&ssp, &system).map_err(PackageError::Config)?;
    out.push(ssp);
    for (name, pilot, stop) in [
        ("CaseStudyStep", pilots.first(), 1.0),
        ("CaseStudyDoublet", pilots.get(1), 10.0),
    ] {
        let Some(pilot) = pilot else {
            return Err(PackageError::Config(format!(
                "{name} needs its pilot FMU, which was not given"
            )));
        };
        let ssp = out_dir.join(format!("{name}.ssp"));
        let mut connections = case_study_connections();
        for c in ["eta_cmd", "thrust_cmd"] {
            connections.push((format!("pilot.{c}"), format!("controller.{c}")));
        }
        let system = master::ssp::SspSystem {
            name,
            components: vec![
                ("pilot", pilot),
                ("plant", plant),
                ("adc", adc),
                ("controller", controller),
                ("dac", dac),
            ],
            connections,
            inputs: Vec::new(),
            parameters: Vec::new(),
            stop_time: stop,
        };
        master::ssp::write_ssp(&ssp, &system).map_err(PackageError::Config)?;
        out.push(ssp);
    }
    Ok(out)
}

/// The six default FMUs of [`package_defaults`] as FMI 3.0 archives, with
/// the three systems over them, into `out_dir`.
pub fn package_defaults_fmi3(
    binaries: &Binaries,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PackageError> {
    use fmu_stimulus::config::StimulusConfig;
    use fmu_zoh_quantiser::config::ZohConfig;
    let v3 = Standard::Fmi3;
    let q = binaries.of(Export::Quantiser);
    let s = binaries.of(Export::Stimulus);
    let mut fmus = vec![
        package_as(
            v3,
            None,
            fmu_plant::config::PlantConfig::default(),
            None,
            &binaries.of(Export::Plant),
            out_dir,
        )?,
        package_as(v3, None, ZohConfig::adc(), None, &q, out_dir)?,
        package_as(v3, None, ZohConfig::dac(), None, &q, out_dir)?,
        package_as(
            v3,
            None,
            fmu_controller::config::ControllerConfig::default(),
            None,
            &binaries.of(Export::Controller),
            out_dir,
        )?,
    ];
    let pilots = [
        package_as(v3, None, StimulusConfig::pilot_step(), None, &s, out_dir)?,
        package_as(v3, None, StimulusConfig::default(), None, &s, out_dir)?,
    ];
    let systems = package_systems(&fmus, &pilots, out_dir)?;
    fmus.extend(pilots);
    fmus.extend(systems);
    Ok(fmus)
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
