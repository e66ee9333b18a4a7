//! # fuzz-harness: what each fuzz target does with its bytes
//!
//! ## Design note
//!
//! The fuzz targets (`fuzz/`, built by cargo-fuzz on the nightly
//! toolchain) are one line each: they call a function of this crate. The
//! functions live here, in the stable workspace, so that the normal test
//! suite replays every committed seed and every crash the fuzzer ever
//! found through exactly the code the fuzzer ran
//! (`tests/fuzz_regressions.rs`), without nightly.
//!
//! A function returns normally for every input: a reader that refuses
//! bytes with an error is correct. It panics (the fuzzer's crash) only
//! when the code under test panics, hangs past the fuzzer's timeout, or
//! breaks an invariant checked here:
//! - the readers: nothing beyond "no panic, bounded time" (their messages
//!   are the normal tests' business);
//! - the configs: a config that validates also instantiates its FMU;
//! - the C ABI ([`abi`]): every call returns a status of the enum, never
//!   fmi2Fatal (our FMUs say Fatal only for a caught panic); a refused
//!   setter leaves every value as it was; and whatever happened, the
//!   instance can be reset, initialised and stepped again.
//!
//! Targets: [`TARGETS`].

pub mod abi;

use std::path::PathBuf;

/// What a target does with one input.
pub type Target = fn(&[u8]);

/// Every target, by the name `cargo xtask fuzz` and the corpus folders
/// use, with its function.
pub const TARGETS: &[(&str, Target)] = &[
    ("model_description", model_description),
    ("fmi3_model_description", fmi3_model_description),
    ("ssd", ssd),
    ("ssp_archive", ssp_archive),
    ("plant_config", plant_config),
    ("converter_config", converter_config),
    ("controller_config", controller_config),
    ("stimulus_config", stimulus_config),
    ("input_table", input_table),
    ("fmu_state", abi::fmu_state),
    ("fmu_abi", abi::fmu_abi),
];

/// A private scratch folder for this process (the archive and config
/// targets write their bytes to a file).
pub(crate) fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dfc-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(dir.join("resources"));
    dir
}

/// modelDescription.xml: the reader, then the FMI rule checks.
pub fn model_description(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(d) = fmi2::description::ModelDescription::from_xml(text) {
            let _ = fmi2::check::check(&d);
        }
    }
}

/// FMI 3.0 modelDescription.xml text: read, and what reads written again
/// and read back to the same data (the writer may refuse what FMI 3.0
/// cannot say from the data, an alias say; it must never write what reads
/// differently).
pub fn fmi3_model_description(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(d) = fmi3::description::from_xml(text) else {
        return;
    };
    let _ = fmi2::check::check(&d);
    if let Ok(again) = fmi3::description::to_xml(&d) {
        match fmi3::description::from_xml(&again) {
            Ok(back) => assert!(
                back == d,
                "written again, the description reads differently"
            ),
            Err(e) => panic!("written again, the description does not read: {e}"),
        }
    }
}

/// SystemStructure.ssd text (parameter files refused).
pub fn ssd(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = master::ssp::read_ssd("fuzz.ssd", text, &|_| Err("no parameter files".into()));
    }
}

/// A whole `.ssp` archive: the zip layer, the SSD and its `.ssv` files.
pub fn ssp_archive(data: &[u8]) {
    let path = scratch().join("fuzz.ssp");
    if std::fs::write(&path, data).is_ok() {
        let _ = master::ssp::read_file(&path);
    }
}

/// Writes `text` as the FMU's `resources/config.toml` and instantiates
/// model `M` from it, as fmi2Instantiate does.
fn instantiate_from<M: fmi_export::Model>(text: &str) -> Result<(), String> {
    let dir = scratch();
    std::fs::write(dir.join("resources/config.toml"), text).map_err(|e| e.to_string())?;
    let ctx = fmi_export::InstantiateContext {
        instance_name: "fuzz",
        resource_dir: Some(dir.join("resources")),
    };
    M::instantiate(&ctx).map(|_| ())
}

/// A config target: the text parsed by the FMU crate's reader, and if it
/// validates, model `M` instantiated from it, which must then succeed.
fn config<M: fmi_export::Model, C>(
    data: &[u8],
    what: &str,
    parse: fn(&str, &str) -> Result<C, fmi2::config::ConfigError>,
    valid: fn(&C) -> bool,
) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(c) = parse("fuzz.toml", text) else {
        return;
    };
    if valid(&c) {
        if let Err(e) = instantiate_from::<M>(text) {
            panic!("the config validates, but the {what} does not instantiate: {e}");
        }
    }
}

/// The plant's config: parse, validate, instantiate.
pub fn plant_config(data: &[u8]) {
    config::<fmu_plant::model::Aircraft, _>(
        data,
        "plant",
        fmu_plant::config::PlantConfig::from_toml,
        |c| c.validate("fuzz.toml").is_ok(),
    );
}

/// A converter's config: parse, validate, instantiate.
pub fn converter_config(data: &[u8]) {
    config::<fmu_zoh_quantiser::model::ZohQuantiser, _>(
        data,
        "converter",
        fmu_zoh_quantiser::config::ZohConfig::from_toml,
        |c| c.validate("fuzz.toml").is_ok(),
    );
}

/// The controller's config: parse, validate, instantiate.
pub fn controller_config(data: &[u8]) {
    config::<fmu_controller::model::MultirateController, _>(
        data,
        "controller",
        fmu_controller::config::ControllerConfig::from_toml,
        |c| c.validate("fuzz.toml").is_ok(),
    );
}

/// A stimulus config: parse, validate, instantiate.
pub fn stimulus_config(data: &[u8]) {
    config::<fmu_stimulus::Stimulus, _>(
        data,
        "stimulus",
        fmu_stimulus::config::StimulusConfig::from_toml,
        |c| c.validate("fuzz.toml").is_ok(),
    );
}

/// An input table of `dfc simulate --input`: RFC 4180 records, then the
/// table's checks, then interpolation at a few times.
pub fn input_table(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(mut t) = master::table::InputTable::parse("fuzz.csv", text) {
        let mut out = vec![0.0; t.names.len()];
        for time in [f64::NEG_INFINITY, -1.0, 0.0, 0.5, 1e9, 0.25] {
            t.at(time, &mut out);
        }
    }
}
