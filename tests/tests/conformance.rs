//! FMI 2.0 to the letter, through the C ABI of our FMUs and through our
//! master: logging categories, the stop time, FMU states before
//! initialisation, infinities, and connected inputs in Initialization Mode.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::types::fmi2Status;
use integration_tests::fmu_dir;
use master::cosim::Initial;
use master::import::{Fmu, Instance};

fn open(name: &str) -> Fmu {
    Fmu::open(&fmu_dir().join(format!("{name}.fmu"))).unwrap()
}

fn started(fmu: &Fmu, logging: bool, stop: Option<f64>) -> Instance {
    let mut i = fmu.instantiate("x", logging).unwrap();
    i.setup_experiment(0.0, stop).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

fn messages(i: &Instance) -> Vec<(String, String)> {
    i.take_log()
        .into_iter()
        .map(|l| (l.category, l.message))
        .collect()
}

#[test]
fn errors_are_always_explained_and_debug_lines_follow_the_categories() {
    let fmu = open("Aircraft");
    // Debug logging switched off entirely: the reason for an error still
    // reaches the master's logger.
    let mut i = started(&fmu, true, None);
    i.set_debug_logging(false, &[]).unwrap();
    i.take_log();
    let e = i.do_step(0.0, -1.0).unwrap_err();
    assert_eq!(e.status, fmi2Status::fmi2Error);
    assert_eq!(
        e.log
            .iter()
            .map(|l| (l.category.as_str(), l.message.as_str()))
            .collect::<Vec<_>>(),
        [(
            "logStatusError",
            "fmi2DoStep: communicationStepSize -1 must be positive and finite"
        )]
    );
    // Logging on for logStatusWarning only: logCalls stays silent.
    i.set_debug_logging(true, &["logStatusWarning"]).unwrap();
    i.do_step(0.0, 0.01).unwrap();
    assert!(messages(&i).is_empty(), "logCalls was not asked for");
    // logAll: every category, logCalls included.
    i.set_debug_logging(true, &["logAll"]).unwrap();
    i.do_step(0.01, 0.01).unwrap();
    assert_eq!(
        messages(&i),
        [(
            "logCalls".to_string(),
            "fmi2DoStep: t = 0.01, h = 0.01".to_string()
        )]
    );
    // Switching one category off leaves the others.
    i.set_debug_logging(false, &["logCalls"]).unwrap();
    i.do_step(0.02, 0.01).unwrap();
    assert!(messages(&i).is_empty());
    // The standard names are accepted; an unknown one is refused with the
    // list (and changes nothing).
    i.set_debug_logging(true, &["logStatusDiscard", "logStatusError"])
        .unwrap();
    let e = i.set_debug_logging(true, &["logEverything"]).unwrap_err();
    assert_eq!(
        e.log.last().unwrap().message,
        "fmi2SetDebugLogging: unknown log category 'logEverything' (known: logStatusError, logStatusWarning, logStatusFatal, logStatusDiscard, logCalls, logAll)"
    );
    // Instantiated with loggingOn = false: no debug line until asked.
    let mut j = started(&fmu, false, None);
    j.do_step(0.0, 0.01).unwrap();
    assert!(messages(&j).is_empty());
    // A discard (a status that is not available) is explained under its
    // own category, even with debug logging off.
    assert_eq!(
        fmu.description
            .log_categories
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>(),
        [
            "logStatusError",
            "logStatusWarning",
            "logStatusFatal",
            "logStatusDiscard",
            "logCalls",
            "logAll"
        ]
    );
}

#[test]
fn a_step_past_the_stop_time_is_refused() {
    for name in ["Aircraft", "ADC", "MultirateController", "PilotDoublet"] {
        let fmu = open(name);
        let mut i = started(&fmu, false, Some(0.025));
        i.do_step(0.0, 0.0125).unwrap();
        // Exactly to the stop time is fine.
        i.do_step(0.0125, 0.0125).unwrap();
        let e = i.do_step(0.025, 0.0125).unwrap_err();
        assert_eq!(e.status, fmi2Status::fmi2Error, "{name}");
        assert_eq!(
            e.log.last().unwrap().message,
            "fmi2DoStep: the step from 0.025 by 0.0125 ends at 0.037500000000000006, past the stop time 0.025 given to fmi2SetupExperiment",
            "{name}"
        );
        // Without a stop time there is no limit.
        let mut j = started(&fmu, false, None);
        j.do_step(0.0, 100.0).unwrap();
    }
}

#[test]
fn fmu_states_can_be_taken_and_restored_before_initialisation() {
    for name in ["Aircraft", "ADC", "MultirateController", "PilotDoublet"] {
        let fmu = open(name);
        let mut i = fmu.instantiate("x", false).unwrap();
        let saved = i.save_state().unwrap();
        i.setup_experiment(0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i.do_step(0.0, 0.0125).unwrap();
        // Back to the freshly instantiated state: initialisation again.
        i.restore_state(&saved).unwrap();
        let e = i.do_step(0.0125, 0.0125).unwrap_err();
        assert!(
            e.log
                .last()
                .unwrap()
                .message
                .starts_with("fmi2DoStep is not allowed in state 'instantiated'"),
            "{name}: {:?}",
            e.log
        );
        i.setup_experiment(0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i.do_step(0.0, 0.0125).unwrap();
    }
}

#[test]
fn infinities_pass_through_the_converters_nan_is_refused() {
    let fmu = open("ADC");
    let vr = |n: &str| integration_tests::vr(&fmu, n);
    let mut i = started(&fmu, false, None);
    // +inf saturates at the top of the range; the code is the top code.
    i.set_real(&[vr("q")], &[f64::INFINITY]).unwrap();
    let mut y = [0.0];
    i.get_real(&[vr("q_out")], &mut y).unwrap();
    assert_eq!(y[0], 2.0 - 4.0 / 4096.0);
    let mut code = [0];
    i.get_integer(&[vr("q_code")], &mut code).unwrap();
    assert_eq!(code[0], 4095);
    let e = i.set_real(&[vr("q")], &[f64::NAN]).unwrap_err();
    assert_eq!(
        e.log.last().unwrap().message,
        "fmi2SetReal: 'q' would be set to NaN, which is not a number; nothing was set"
    );
}

#[test]
fn connected_inputs_take_their_sources_values_in_initialization_mode() {
    // The closed doublet: the pilot commands 0.1 rad at the start.
    let path = fmu_dir().join("CaseStudyDoublet.ssp");
    let mut opened = master::ssp::open(&path).unwrap();
    opened
        .system
        .initialize_with(0.0, Initial::Propagated, None)
        .unwrap();
    assert_eq!(opened.system.get("controller.eta_cmd", 0.0).unwrap(), 0.1);
    // The law's elevator demand at the start reached the DAC's input.
    let demand = opened.system.get("controller.eta", 0.0).unwrap();
    assert_eq!(opened.system.get("dac.eta", 0.0).unwrap(), demand);
    assert!(demand > 0.09);
    // With start values, the inputs keep them.
    let mut opened = master::ssp::open(&path).unwrap();
    opened
        .system
        .initialize_with(0.0, Initial::StartValues, None)
        .unwrap();
    assert_eq!(opened.system.get("controller.eta_cmd", 0.0).unwrap(), 0.0);
    assert_eq!(opened.system.get("dac.eta", 0.0).unwrap(), 0.0);
}

#[test]
fn resource_locations_are_uris_and_outlive_the_fmu_handle() {
    use master::import::file_uri;
    assert_eq!(
        file_uri(std::path::Path::new("/tmp/a b/#1/%/ü")),
        "file:///tmp/a%20b/%231/%25/%C3%BC"
    );
    // Through a folder whose name needs every escape, our FMU still finds
    // its resources/config.toml from the URI: unpacked privately there,
    // and from an unpack cache there.
    let odd = std::env::temp_dir().join(format!("dfc it #1 % ü {}", std::process::id()));
    std::fs::create_dir_all(&odd).unwrap();
    let out = odd.join("run.csv");
    for cache in ["off".into(), odd.join("cache")] {
        let run = std::process::Command::new(integration_tests::binary_dir().join("dfc"))
            .env("TMPDIR", &odd)
            .env("DFC_FMU_CACHE", &cache)
            .args([
                "simulate",
                fmu_dir().join("ADC.fmu").to_str().unwrap(),
                "--stop",
                "0.1",
                "--output",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    assert!(odd.join("cache").read_dir().unwrap().count() >= 2);
    let _ = std::fs::remove_dir_all(&odd);
    // The extracted files stay until the last instance is freed, even when
    // the FMU handle goes first: a private unpack is then removed; an
    // unpack-cache entry stays, its lease (a shared lock that keeps it
    // from being removed) released. The archive is one of this test's own
    // (an extra entry makes its key differ): the other tests of this
    // process, running at the same time, hold leases on the shipped
    // Aircraft's entry, and its lock would then be held for them.
    let src = fmu_dir().join("Aircraft.fmu");
    let own = integration_tests::scratch("lease").join("Aircraft.fmu");
    let mut entries: Vec<(String, Vec<u8>)> = integration_tests::zip_names(&src)
        .into_iter()
        .filter(|n| !n.ends_with('/'))
        .map(|n| {
            let bytes = integration_tests::zip_entry(&src, &n);
            (n, bytes)
        })
        .collect();
    entries.push((
        "documentation/lease-test.txt".to_string(),
        b"an archive of one test's own".to_vec(),
    ));
    let listed: Vec<(&str, Vec<u8>)> = entries
        .iter()
        .map(|(n, b)| (n.as_str(), b.clone()))
        .collect();
    integration_tests::write_zip(&own, &listed);
    let fmu = Fmu::open(&own).unwrap();
    let uri = fmu.resource_uri();
    let dir = fmi_export::fmi2::path_from_uri(&uri).unwrap();
    let entry = dir.parent().unwrap().to_path_buf();
    let cached = master::import::cache::folder().is_some_and(|root| entry.starts_with(root));
    let lockable = || {
        std::fs::File::options()
            .write(true)
            .open(entry.with_extension("lock"))
            .unwrap()
            .try_lock()
            .is_ok()
    };
    let inst = fmu.instantiate("x", false).unwrap();
    drop(fmu);
    assert!(dir.join("config.toml").exists(), "freed too early");
    if cached {
        assert!(
            !lockable(),
            "the entry must be held while an instance lives"
        );
    }
    drop(inst);
    if cached {
        assert!(dir.join("config.toml").exists());
        assert!(lockable(), "the lease is released with the last instance");
    } else {
        assert!(
            !dir.exists(),
            "the extraction is removed with the last instance"
        );
    }
}

#[test]
fn a_deserialised_state_must_name_a_phase_and_time_the_instance_can_take() {
    // The fuzzer flipped the phase byte of a genuine serialised state to
    // "fatal" and restored it: the instance was left dead with no Fatal
    // ever returned. Bytes are not trusted: the phase and time are checked.
    for name in ["Aircraft", "ADC", "MultirateController", "PilotDoublet"] {
        let fmu = open(name);
        let mut i = started(&fmu, false, None);
        i.do_step(0.0, 0.0125).unwrap();
        let saved = i.save_state().unwrap();
        // Magic (8 bytes), GUID length (4), GUID, then the phase code.
        let guid_len = u32::from_le_bytes(saved[8..12].try_into().unwrap()) as usize;
        let at = 12 + guid_len;
        assert_eq!(saved[at], 2, "{name}: a stepped state is 'step complete'");
        for (code, phase) in [
            (5u8, "fatal"),
            (6, "event mode"),
            (7, "continuous-time mode"),
        ] {
            let mut bad = saved.clone();
            bad[at] = code;
            let e = i.restore_state(&bad).unwrap_err();
            assert_eq!(
                e.log.last().unwrap().message,
                format!("fmi2DeSerializeFMUstate: the state is in the {phase} phase, which a Co-Simulation instance cannot be restored to"),
                "{name}"
            );
        }
        let mut bad = saved.clone();
        bad[at + 1..at + 9].copy_from_slice(&f64::NAN.to_le_bytes());
        let e = i.restore_state(&bad).unwrap_err();
        assert_eq!(
            e.log.last().unwrap().message,
            "fmi2DeSerializeFMUstate: the state's time is not a finite number",
            "{name}"
        );
        // Nothing changed: the instance steps on from where it was.
        i.do_step(0.0125, 0.0125).unwrap();
        i.restore_state(&saved).unwrap();
        i.do_step(0.0125, 0.0125).unwrap();
    }
}
