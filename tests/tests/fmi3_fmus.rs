//! Our FMUs as FMI 3.0: the six default archives of `target/fmu/fmi3`.
//!
//! - fmpy validates each and, driving it through its FMI 3.0 classes
//!   (FMU3Slave; FMU3Model under CVode for the Aircraft), gets the same
//!   numbers bit for bit at every communication point as from the FMI 2.0
//!   twin (FMU2Slave, FMU2Model) on the case-study pilot's doublet;
//! - each archive carries its twin's binary, byte for byte, under the FMI
//!   3.0 platform tuples, and a description that reads back to the twin's
//!   data;
//! - the FMI 3.0 functions of the Aircraft's binary, called through
//!   `fmi3::functions`' types: the time variable, `nValues`, the
//!   out-arguments of fmi3DoStep, the exact refusals (a wrong token, event
//!   mode, an output set, a type we have no variable of, a count that is
//!   not the number of states), and FMU states taken through FMI 2.0 and
//!   restored through FMI 3.0.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::ffi::{c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use fmi3::functions::*;
use fmi3::types::*;
use integration_tests::{fmu_dir, run_python, scratch, zip_entry, zip_names};

/// The six default FMUs, by name.
const FMUS: [&str; 6] = [
    "Aircraft",
    "ADC",
    "DAC",
    "MultirateController",
    "PilotStep",
    "PilotDoublet",
];

fn fmi3_dir() -> PathBuf {
    let d = fmu_dir().join("fmi3");
    assert!(
        d.join("Aircraft.fmu").exists(),
        "{} has no Aircraft.fmu: run the README's test command (or cargo xtask fmu)",
        d.display()
    );
    d
}

/// Runs the twin comparison and checks that it found nothing: no
/// validation problem, no differing bit, and enough rows to mean it.
fn assert_twins(name: &str, me: bool) {
    let v2 = fmu_dir().join(format!("{name}.fmu"));
    let v3 = fmi3_dir().join(format!("{name}.fmu"));
    let mut args = vec![v2.to_str().unwrap(), v3.to_str().unwrap()];
    if me {
        args.push("ME");
    }
    let out = run_python("fmi3_twins.py", &args);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 1, "{name}: fmpy found differences:\n{out}");
    let fields: Vec<&str> = lines[0].split(' ').collect();
    assert_eq!(fields[0], "rows", "{name}: {out}");
    let rows: usize = fields[1].parse().unwrap();
    let columns: usize = fields[3].parse().unwrap();
    let nonzero: usize = fields[5].parse().unwrap();
    assert!(rows >= 100, "{name}: only {rows} rows");
    // The comparison means something only if the values are not all zero.
    assert!(columns >= 1 && nonzero >= 1, "{name}: {out}");
}

#[test]
fn every_fmi3_fmu_equals_its_fmi2_twin_bit_for_bit_in_fmpy() {
    for name in FMUS {
        assert_twins(name, false);
    }
}

#[test]
fn the_fmi3_aircraft_as_model_exchange_equals_its_twin_under_cvode() {
    assert_twins("Aircraft", true);
}

#[test]
fn an_fmi3_archive_carries_its_twins_binary_under_platform_tuples_and_the_same_data() {
    for name in FMUS {
        let v2 = fmu_dir().join(format!("{name}.fmu"));
        let v3 = fmi3_dir().join(format!("{name}.fmu"));
        let d2 = fmi2::ModelDescription::from_xml(
            std::str::from_utf8(&zip_entry(&v2, "modelDescription.xml")).unwrap(),
        )
        .unwrap();
        let text3 = String::from_utf8(zip_entry(&v3, "modelDescription.xml")).unwrap();
        assert!(text3.contains("fmiVersion=\"3.0\""), "{name}");
        let d3 = fmi3::description::from_xml(&text3).unwrap();
        let id = &d2.co_simulation.as_ref().unwrap().model_identifier;
        let names = zip_names(&v3);
        let mut binaries: Vec<&str> = names
            .iter()
            .map(String::as_str)
            .filter(|n| n.starts_with("binaries/"))
            .collect();
        binaries.sort();
        assert_eq!(
            binaries,
            [
                format!("binaries/x86_64-linux/{id}.so"),
                format!("binaries/x86_64-windows/{id}.dll"),
            ],
            "{name}"
        );
        for (a, b) in [("linux64", "x86_64-linux"), ("win64", "x86_64-windows")] {
            let ext = if a == "linux64" { "so" } else { "dll" };
            assert!(
                zip_entry(&v2, &format!("binaries/{a}/{id}.{ext}"))
                    == zip_entry(&v3, &format!("binaries/{b}/{id}.{ext}")),
                "{name}: the {b} binary is not the {a} one"
            );
        }
        assert_eq!(
            zip_entry(&v2, "resources/config.toml"),
            zip_entry(&v3, "resources/config.toml"),
            "{name}"
        );
        // The FMI 3.0 description is the twin's data: the same token,
        // variables (with FMI 3.0 references), units and structure.
        assert_eq!(d3.guid, d2.guid, "{name}");
        assert_eq!(
            d3.model_variables.len(),
            d2.model_variables.len() + 1,
            "{name}: time is added"
        );
        assert_eq!(d3.unit_definitions, d2.unit_definitions, "{name}");
        for v in &d2.model_variables {
            let r3 = fmi3::refs::to_fmi3(v.kind.base_type(), v.value_reference).unwrap();
            let w = d3
                .model_variables
                .iter()
                .find(|w| w.name == v.name)
                .unwrap_or_else(|| panic!("{name}: {} is missing", v.name));
            // A matrix entry is an element of its FMI 3.0 array, whose
            // reference is its first entry's: the entries' references
            // follow it.
            let r = match d3.access.get(w.value_reference) {
                Some(e) if e.len > 1 || e.variable != w.name => e.vr + e.index as u32,
                _ => w.value_reference,
            };
            assert_eq!(r, r3, "{name}: {}", v.name);
            assert_eq!(
                (w.causality, w.variability, w.initial),
                (v.causality, v.variability, v.initial),
                "{name}: {}",
                v.name
            );
        }
        let docs = String::from_utf8(zip_entry(&v3, "documentation/index.html")).unwrap();
        assert!(docs.contains("FMI 3.0 Co-Simulation"), "{name}");
        // The semantics name no one standard's functions alone.
        assert!(!docs.contains("fmi2ExitInitializationMode"), "{name}");
        assert!(
            docs.contains(&format!("instantiation token <code>{}</code>", d2.guid)),
            "{name}"
        );
    }
}

/// The messages the FMU logged, by instance environment.
static LOG: Mutex<Vec<(usize, i32, String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the FMU passes valid NUL-terminated strings.
    let (c, m) = unsafe { (CStr::from_ptr(category), CStr::from_ptr(message)) };
    LOG.lock().unwrap().push((
        env as usize,
        status.0,
        c.to_string_lossy().into_owned(),
        m.to_string_lossy().into_owned(),
    ));
}

/// The last message logged for `env`.
fn last(env: usize) -> String {
    LOG.lock()
        .unwrap()
        .iter()
        .rev()
        .find(|(e, ..)| *e == env)
        .map(|(.., m)| m.clone())
        .unwrap_or_default()
}

/// The Aircraft's FMI 3.0 binary and resources, unpacked.
struct Unpacked {
    lib: libloading::Library,
    resources: CString,
    token: CString,
    description: fmi2::ModelDescription,
}

fn unpack(dir: &Path) -> Unpacked {
    let fmu = fmi3_dir().join("Aircraft.fmu");
    let so = dir.join("Aircraft.so");
    std::fs::write(&so, zip_entry(&fmu, "binaries/x86_64-linux/Aircraft.so")).unwrap();
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    std::fs::write(
        dir.join("resources/config.toml"),
        zip_entry(&fmu, "resources/config.toml"),
    )
    .unwrap();
    let description = fmi3::description::from_xml(
        std::str::from_utf8(&zip_entry(&fmu, "modelDescription.xml")).unwrap(),
    )
    .unwrap();
    // SAFETY: our own FMU binary; its initialisers have no preconditions.
    let lib = unsafe { libloading::Library::new(&so) }.unwrap();
    let resources = CString::new(format!("{}/", dir.join("resources").display())).unwrap();
    Unpacked {
        lib,
        resources,
        token: CString::new(description.guid.clone()).unwrap(),
        description,
    }
}

impl Unpacked {
    fn sym<T: Copy>(&self, name: &str) -> T {
        // SAFETY: `T` is the standard's type of the function `name`.
        unsafe { *self.lib.get::<T>(name.as_bytes()).unwrap() }
    }
    fn vr(&self, name: &str) -> u32 {
        self.description
            .model_variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    }
    fn instantiate_cs(&self, env: usize, token: &CStr, event_mode: bool) -> fmi3Instance {
        let f: fmi3InstantiateCoSimulationTYPE = self.sym("fmi3InstantiateCoSimulation");
        let name = c"aircraft";
        // SAFETY: valid strings and a valid callback, as FMI 3.0 requires.
        unsafe {
            f(
                name.as_ptr(),
                token.as_ptr(),
                self.resources.as_ptr(),
                fmi3False,
                fmi3False,
                event_mode as fmi3Boolean,
                fmi3True,
                std::ptr::null(),
                0,
                env as *mut c_void,
                Some(log_message),
                None,
            )
        }
    }
}

#[test]
fn the_fmi3_functions_of_the_aircraft_answer_as_the_standard_says() {
    let dir = scratch("fmi3-aircraft");
    let u = unpack(&dir);
    let version: fmi3GetVersionTYPE = u.sym("fmi3GetVersion");
    // SAFETY: no arguments; the result is a static string.
    assert_eq!(unsafe { CStr::from_ptr(version()) }, c"3.0");

    // A wrong token and event mode are refused at instantiation, by name.
    let bad = CString::new("{not-the-token}").unwrap();
    assert!(u.instantiate_cs(11, &bad, false).is_null());
    assert_eq!(
        last(11),
        format!(
            "fmi3InstantiateCoSimulation: instantiation token mismatch: the FMU's description has {} but the importer passed {{not-the-token}}",
            u.description.guid
        )
    );
    assert!(u.instantiate_cs(12, &u.token, true).is_null());
    assert_eq!(last(12), "fmi3InstantiateCoSimulation: eventModeUsed is true, but this FMU declares no event mode (hasEventMode is false): it has no clocks and no events to handle in Co-Simulation");

    let env = 13;
    let c = u.instantiate_cs(env, &u.token, false);
    assert!(!c.is_null(), "{}", last(env));
    let enter: fmi3EnterInitializationModeTYPE = u.sym("fmi3EnterInitializationMode");
    let exit: fmi3ExitInitializationModeTYPE = u.sym("fmi3ExitInitializationMode");
    let get: fmi3GetFloat64TYPE = u.sym("fmi3GetFloat64");
    let set: fmi3SetFloat64TYPE = u.sym("fmi3SetFloat64");
    let get32: fmi3GetFloat32TYPE = u.sym("fmi3GetFloat32");
    let step: fmi3DoStepTYPE = u.sym("fmi3DoStep");
    let step_mode: fmi3EnterStepModeTYPE = u.sym("fmi3EnterStepMode");
    let free: fmi3FreeInstanceTYPE = u.sym("fmi3FreeInstance");
    let (time, eta, q) = (fmi3::refs::TIME, u.vr("eta"), u.vr("q"));
    // SAFETY (every call below): a live instance of this binary and
    // arrays of the lengths passed.
    unsafe {
        // A stop time before the start is refused and leaves the
        // instance instantiated: a corrected call then succeeds.
        assert_eq!(
            enter(c, fmi3False, 0.0, 1.0, fmi3True, 0.5),
            fmi3Status::fmi3Error
        );
        assert_eq!(last(env), "fmi3EnterInitializationMode: stopTime 0.5 is not a finite time at or after startTime 1");
        assert_eq!(
            enter(c, fmi3False, 0.0, 0.0, fmi3True, 10.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(exit(c), fmi3Status::fmi3OK);
        // Our Co-Simulation is in step mode after initialisation.
        assert_eq!(step_mode(c), fmi3Status::fmi3Error);
        assert!(
            last(env).starts_with("fmi3EnterStepMode: this instance has no event mode to leave")
        );

        let mut v = [f64::NAN; 2];
        assert_eq!(
            get(c, [time, q].as_ptr(), 2, v.as_mut_ptr(), 2),
            fmi3Status::fmi3OK
        );
        assert_eq!(v, [0.0, 0.0]);
        // nValues counts values: one per scalar reference.
        assert_eq!(
            get(c, [time, q].as_ptr(), 2, v.as_mut_ptr(), 3),
            fmi3Status::fmi3Error
        );
        assert_eq!(last(env), "fmi3GetFloat64: nValues is 3, but the 2 value references name scalars, which take 2 values");
        assert_eq!(
            set(c, [q].as_ptr(), 1, [1.0].as_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(last(env), "fmi3SetFloat64: cannot set 'q' in state 'step mode': its causality is output, which the master cannot set");
        assert_eq!(
            set(c, [time].as_ptr(), 1, [1.0].as_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(last(env), "fmi3SetFloat64: cannot set 'time': it is the independent variable, which only the master's steps advance");
        let mut f = [0f32; 1];
        assert_eq!(
            get32(c, [eta].as_ptr(), 1, f.as_mut_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(env),
            format!("fmi3GetFloat32: unknown value reference {eta} for a Float32 variable")
        );

        assert_eq!(
            set(c, [eta].as_ptr(), 1, [0.1].as_ptr(), 1),
            fmi3Status::fmi3OK
        );
        let (mut event, mut term, mut early, mut last_t) = (9u8, 9u8, 9u8, -1.0);
        let s = step(
            c,
            0.0,
            0.5,
            fmi3True,
            &mut event,
            &mut term,
            &mut early,
            &mut last_t,
        );
        assert_eq!(s, fmi3Status::fmi3OK);
        assert_eq!(
            (event, term, early, last_t),
            (fmi3False, fmi3False, fmi3False, 0.5)
        );
        assert_eq!(
            get(c, [time, q].as_ptr(), 2, v.as_mut_ptr(), 2),
            fmi3Status::fmi3OK
        );
        assert_eq!(v[0], 0.5);
        assert!(v[1] != 0.0, "the elevator moved q");
        // A step from the wrong time writes nothing.
        let (mut event, mut last_t) = (9u8, -1.0);
        let s = step(
            c,
            0.25,
            0.5,
            fmi3True,
            &mut event,
            &mut term,
            &mut early,
            &mut last_t,
        );
        assert_eq!(s, fmi3Status::fmi3Error);
        assert_eq!((event, last_t), (9, -1.0));
        assert_eq!(
            last(env),
            "fmi3DoStep: currentCommunicationPoint 0.25 does not match the FMU's time 0.5"
        );
        // Past the stop time, the message names where it was given.
        let s = step(
            c,
            0.5,
            20.0,
            fmi3True,
            &mut event,
            &mut term,
            &mut early,
            &mut last_t,
        );
        assert_eq!(s, fmi3Status::fmi3Error);
        assert_eq!(last(env), "fmi3DoStep: the step from 0.5 by 20 ends at 20.5, past the stop time 10 given to fmi3EnterInitializationMode");
        free(c);
    }
}

#[test]
fn the_fmi3_aircraft_as_model_exchange_counts_and_checks_its_states() {
    let dir = scratch("fmi3-aircraft-me");
    let u = unpack(&dir);
    let inst: fmi3InstantiateModelExchangeTYPE = u.sym("fmi3InstantiateModelExchange");
    let n_states: fmi3GetNumberOfContinuousStatesTYPE = u.sym("fmi3GetNumberOfContinuousStates");
    let n_events: fmi3GetNumberOfEventIndicatorsTYPE = u.sym("fmi3GetNumberOfEventIndicators");
    let enter: fmi3EnterInitializationModeTYPE = u.sym("fmi3EnterInitializationMode");
    let exit: fmi3ExitInitializationModeTYPE = u.sym("fmi3ExitInitializationMode");
    let update: fmi3UpdateDiscreteStatesTYPE = u.sym("fmi3UpdateDiscreteStates");
    let ct: fmi3EnterContinuousTimeModeTYPE = u.sym("fmi3EnterContinuousTimeMode");
    let der: fmi3GetContinuousStateDerivativesTYPE = u.sym("fmi3GetContinuousStateDerivatives");
    let set_x: fmi3SetContinuousStatesTYPE = u.sym("fmi3SetContinuousStates");
    let step: fmi3DoStepTYPE = u.sym("fmi3DoStep");
    let free: fmi3FreeInstanceTYPE = u.sym("fmi3FreeInstance");
    let env = 21usize;
    // SAFETY (every call below): valid strings and callback, a live
    // instance and arrays of the lengths passed.
    unsafe {
        let c = inst(
            c"me".as_ptr(),
            u.token.as_ptr(),
            u.resources.as_ptr(),
            fmi3False,
            fmi3False,
            env as *mut c_void,
            Some(log_message),
        );
        assert!(!c.is_null(), "{}", last(env));
        let (mut nx, mut ni) = (99usize, 99usize);
        assert_eq!(n_states(c, &mut nx), fmi3Status::fmi3OK);
        assert_eq!(n_events(c, &mut ni), fmi3Status::fmi3OK);
        assert_eq!((nx, ni), (4, 0));
        assert_eq!(
            enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(exit(c), fmi3Status::fmi3OK);
        let mut flags = [9u8; 5];
        let mut next = -1.0;
        let [a, b, cc, d, e] = &mut flags;
        assert_eq!(update(c, a, b, cc, d, e, &mut next), fmi3Status::fmi3OK);
        assert_eq!(flags, [fmi3False; 5]);
        assert_eq!(ct(c), fmi3Status::fmi3OK);
        let mut dx = [f64::NAN; 4];
        assert_eq!(der(c, dx.as_mut_ptr(), 3), fmi3Status::fmi3Error);
        assert_eq!(
            last(env),
            "fmi3GetContinuousStateDerivatives: nx is 3, but the model has 4 continuous states"
        );
        assert_eq!(der(c, dx.as_mut_ptr(), 4), fmi3Status::fmi3OK);
        assert!(dx.iter().all(|v| v.is_finite()));
        let x = [0.0, f64::INFINITY, 0.0, 0.0];
        assert_eq!(set_x(c, x.as_ptr(), 4), fmi3Status::fmi3Error);
        assert_eq!(last(env), "fmi3SetContinuousStates: the continuous state at index 1 would be set to inf, which is not finite; nothing was set");
        let (mut e1, mut t1, mut r1, mut l1) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(
            step(c, 0.0, 0.1, fmi3True, &mut e1, &mut t1, &mut r1, &mut l1),
            fmi3Status::fmi3Error
        );
        assert_eq!(last(env), "fmi3DoStep is a Co-Simulation function, but the instance was created for Model Exchange");
        free(c);
    }
}

#[test]
fn a_state_serialized_through_fmi2_restores_through_fmi3() {
    let dir = scratch("fmi3-state");
    let u = unpack(&dir);
    // The FMI 2.0 twin, through our FMI 2.0 importer.
    let twin = master::import::Fmu::open(&fmu_dir().join("Aircraft.fmu")).unwrap();
    let mut c2 = integration_tests::started(&twin, "twin");
    let enter3: fmi3EnterInitializationModeTYPE = u.sym("fmi3EnterInitializationMode");
    let exit3: fmi3ExitInitializationModeTYPE = u.sym("fmi3ExitInitializationMode");
    let deser3: fmi3DeserializeFMUStateTYPE = u.sym("fmi3DeserializeFMUState");
    let set_state3: fmi3SetFMUStateTYPE = u.sym("fmi3SetFMUState");
    let free_state3: fmi3FreeFMUStateTYPE = u.sym("fmi3FreeFMUState");
    let get3: fmi3GetFloat64TYPE = u.sym("fmi3GetFloat64");
    let step3: fmi3DoStepTYPE = u.sym("fmi3DoStep");
    let free3: fmi3FreeInstanceTYPE = u.sym("fmi3FreeInstance");
    let (eta, q, theta) = (u.vr("eta"), u.vr("q"), u.vr("theta"));
    let v2 = |n: &str| integration_tests::vr(&twin, n);
    c2.set_real(&[v2("eta")], &[0.05]).unwrap();
    for k in 0..10 {
        c2.do_step(k as f64 * 0.1, 0.1).unwrap();
    }
    let bytes = c2.save_state().unwrap();
    // Where FMI 2.0 goes next.
    c2.do_step(1.0, 0.1).unwrap();
    let mut want = [0.0; 2];
    c2.get_real(&[v2("q"), v2("theta")], &mut want).unwrap();
    assert_eq!(eta, v2("eta"), "a Real keeps its reference");

    let env = 31;
    let c3 = u.instantiate_cs(env, &u.token, false);
    assert!(!c3.is_null(), "{}", last(env));
    // SAFETY (every call below): a live instance of this binary and arrays
    // of the lengths passed.
    unsafe {
        assert_eq!(
            enter3(c3, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(exit3(c3), fmi3Status::fmi3OK);
        let mut s3: fmi3FMUState = std::ptr::null_mut();
        assert_eq!(
            deser3(c3, bytes.as_ptr(), bytes.len(), &mut s3),
            fmi3Status::fmi3OK,
            "{}",
            last(env)
        );
        assert_eq!(set_state3(c3, s3), fmi3Status::fmi3OK);
        let (mut a, mut b, mut e, mut l) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(
            step3(c3, 1.0, 0.1, fmi3True, &mut a, &mut b, &mut e, &mut l),
            fmi3Status::fmi3OK,
            "{}",
            last(env)
        );
        let mut got = [0.0; 2];
        assert_eq!(
            get3(c3, [q, theta].as_ptr(), 2, got.as_mut_ptr(), 2),
            fmi3Status::fmi3OK
        );
        assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
        // A truncated state is refused by name.
        let mut s4: fmi3FMUState = std::ptr::null_mut();
        assert_eq!(
            deser3(c3, bytes.as_ptr(), 30, &mut s4),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(env),
            "fmi3DeserializeFMUState: the serialized state is truncated"
        );
        assert!(s4.is_null());
        assert_eq!(free_state3(c3, &mut s3), fmi3Status::fmi3OK);
        assert!(s3.is_null());
        free3(c3);
    }
}

/// `dfc simulate` of a system file, its CSV's bytes.
fn simulated(ssp: &Path, out: &Path) -> Vec<u8> {
    let (ok, _, err) = integration_tests::dfc(&[
        "simulate",
        ssp.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{}: {err}", ssp.display());
    std::fs::read(out).unwrap()
}

#[test]
fn the_fmi3_systems_and_a_mixed_one_equal_the_fmi2_systems_bit_for_bit_in_our_master() {
    let dir = scratch("fmi3-systems");
    for system in ["CaseStudyStep", "CaseStudyDoublet"] {
        let v2 = simulated(
            &fmu_dir().join(format!("{system}.ssp")),
            &dir.join("v2.csv"),
        );
        let v3 = simulated(
            &fmi3_dir().join(format!("{system}.ssp")),
            &dir.join("v3.csv"),
        );
        assert!(v2.len() > 10_000, "{system}: {} bytes", v2.len());
        assert!(v2 == v3, "{system}: the FMI 3.0 system's results differ");
    }
    // SSP 1.0 lets a system mix the standards: FMI 2.0 plant and DAC,
    // FMI 3.0 converter and controller, one pilot of each.
    let two = |n: &str| fmu_dir().join(format!("{n}.fmu"));
    let three = |n: &str| fmi3_dir().join(format!("{n}.fmu"));
    let mixed = packaging::package_systems(
        &[
            two("Aircraft"),
            three("ADC"),
            two("DAC"),
            three("MultirateController"),
        ],
        &[three("PilotStep"), two("PilotDoublet")],
        &dir,
    )
    .unwrap();
    let names: Vec<String> = mixed
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        ["CaseStudy.ssp", "CaseStudyStep.ssp", "CaseStudyDoublet.ssp"]
    );
    for system in ["CaseStudyStep", "CaseStudyDoublet"] {
        let v2 = simulated(
            &fmu_dir().join(format!("{system}.ssp")),
            &dir.join("v2.csv"),
        );
        let mix = simulated(&dir.join(format!("{system}.ssp")), &dir.join("mix.csv"));
        assert!(v2 == mix, "{system}: the mixed system's results differ");
    }
}

#[test]
fn our_importer_runs_the_fmi3_aircraft_as_model_exchange_with_its_twins_derivatives() {
    let v2 = master::import::Fmu::open(&fmu_dir().join("Aircraft.fmu")).unwrap();
    let v3 = master::import::Fmu::open(&fmi3_dir().join("Aircraft.fmu")).unwrap();
    assert!(v3.api().is_fmi3() && !v2.api().is_fmi3());
    let x = [3.0, -1.5, 0.02, 0.01];
    let mut derivatives = Vec::new();
    for fmu in [&v2, &v3] {
        let mut me = fmu.instantiate_model_exchange("me", false).unwrap();
        me.setup_experiment(0.0, None).unwrap();
        me.enter_initialization_mode().unwrap();
        me.exit_initialization_mode().unwrap();
        let info = me.new_discrete_states().unwrap();
        assert!(!info.new_discrete_states_needed && info.next_event_time.is_none());
        me.enter_continuous_time_mode().unwrap();
        me.set_time(0.25).unwrap();
        me.set_continuous_states(&x).unwrap();
        me.set_real(&[fmu.value_reference("eta").unwrap()], &[0.1])
            .unwrap();
        let mut dx = [0.0; 4];
        me.get_derivatives(&mut dx).unwrap();
        assert_eq!(me.completed_integrator_step().unwrap(), (false, false));
        // An integrator may go back inside the steps it completed, not
        // before the last event, in either.
        me.set_time(0.1).unwrap();
        me.set_time(0.25).unwrap();
        me.enter_event_mode().unwrap();
        let e = me.set_time(0.1).unwrap_err();
        assert!(
            e.to_string()
                .contains("goes back before 0.25, the last event"),
            "{e}"
        );
        derivatives.push(dx.map(f64::to_bits));
    }
    assert_eq!(derivatives[0], derivatives[1]);
    assert!(derivatives[0].iter().any(|&b| b != 0));
}

#[test]
fn our_importer_names_the_fmi3_function_that_refused() {
    let v3 = master::import::Fmu::open(&fmi3_dir().join("Aircraft.fmu")).unwrap();
    let e = v3
        .instantiate_with("bad", "{not-the-token}", false)
        .err()
        .unwrap();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: fmi3InstantiateCoSimulation failed: fmi3InstantiateCoSimulation: instantiation token mismatch: the FMU's description has {} but the importer passed {{not-the-token}}",
            fmi3_dir().join("Aircraft.fmu").display(),
            v3.description.guid
        )
    );
    let mut inst = integration_tests::started(&v3, "ok");
    let q = v3.value_reference("q").unwrap();
    let e = inst.set_real(&[q], &[1.0]).unwrap_err();
    assert_eq!(e.function, "fmi3SetFloat64");
    assert!(
        e.to_string().contains(
            "fmi3SetFloat64: cannot set 'q' in state 'step mode': its causality is output"
        ),
        "{e}"
    );
    // A step past the stop time: fmi2SetupExperiment's stop reached the FMU
    // through fmi3EnterInitializationMode.
    let mut stopped = v3.instantiate("stopped", false).unwrap();
    stopped.setup_experiment(0.0, Some(1.0)).unwrap();
    stopped.enter_initialization_mode().unwrap();
    stopped.exit_initialization_mode().unwrap();
    let e = stopped.do_step(0.0, 2.0).unwrap_err();
    assert_eq!(e.function, "fmi3DoStep");
    assert!(
        e.to_string()
            .contains("past the stop time 1 given to fmi3EnterInitializationMode"),
        "{e}"
    );
}

/// The start value of the Real `name` of a description.
fn start_of(d: &fmi2::ModelDescription, name: &str) -> f64 {
    match d
        .model_variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .kind
    {
        fmi2::description::VariableKind::Real { start, .. } => start.unwrap(),
        ref k => panic!("{name} is not a Real: {k:?}"),
    }
}

/// The FMI 2.0 twin's description of an FMU.
fn twin_description(name: &str) -> fmi2::ModelDescription {
    let v2 = fmu_dir().join(format!("{name}.fmu"));
    fmi2::ModelDescription::from_xml(
        std::str::from_utf8(&zip_entry(&v2, "modelDescription.xml")).unwrap(),
    )
    .unwrap()
}

#[test]
fn the_matrices_are_fmi3_arrays_read_and_set_whole_by_one_reference() {
    // Declared as arrays: A, B, C, D of the Aircraft, the gains of each
    // rate group of the controller.
    for (fmu, arrays) in [
        (
            "Aircraft",
            &[("A", 4, 4), ("B", 4, 2), ("C", 4, 4), ("D", 4, 2)][..],
        ),
        (
            "MultirateController",
            &[
                ("stability_augmentation.H", 2, 4),
                ("stability_augmentation.G", 2, 2),
                ("decoupling.H", 2, 4),
                ("decoupling.G", 2, 2),
            ][..],
        ),
    ] {
        let xml = String::from_utf8(zip_entry(
            &fmi3_dir().join(format!("{fmu}.fmu")),
            "modelDescription.xml",
        ))
        .unwrap();
        let d2 = twin_description(fmu);
        for (name, rows, cols) in arrays {
            let first = d2
                .model_variables
                .iter()
                .find(|v| v.name == format!("{name}[1,1]"))
                .unwrap();
            let at = xml
                .find(&format!(
                    "<Float64 name=\"{name}\" valueReference=\"{}\"",
                    first.value_reference
                ))
                .unwrap_or_else(|| panic!("{fmu}: no array {name}"));
            let element = &xml[at..at + xml[at..].find("</Float64>").unwrap()];
            assert!(
                element.contains(&format!(
                    "<Dimension start=\"{rows}\"/>\n      <Dimension start=\"{cols}\"/>"
                )),
                "{fmu}: {element}"
            );
            // No entry is a variable of its own any more.
            assert!(!xml.contains(&format!("name=\"{name}[")), "{fmu}: {name}");
        }
    }

    // Through the C functions: A is one reference taking 16 values.
    let dir = scratch("fmi3-arrays");
    let u = unpack(&dir);
    let d2 = twin_description("Aircraft");
    let starts: Vec<f64> = (1..=4)
        .flat_map(|i| (1..=4).map(move |j| (i, j)))
        .map(|(i, j)| start_of(&d2, &format!("A[{i},{j}]")))
        .collect();
    let a = d2
        .model_variables
        .iter()
        .find(|v| v.name == "A[1,1]")
        .unwrap()
        .value_reference;
    let env = 21;
    let c = u.instantiate_cs(env, &u.token, false);
    assert!(!c.is_null(), "{}", last(env));
    let enter: fmi3EnterInitializationModeTYPE = u.sym("fmi3EnterInitializationMode");
    let get: fmi3GetFloat64TYPE = u.sym("fmi3GetFloat64");
    let set: fmi3SetFloat64TYPE = u.sym("fmi3SetFloat64");
    let free: fmi3FreeInstanceTYPE = u.sym("fmi3FreeInstance");
    let q = u.vr("q");
    // SAFETY (every call below): a live instance of this binary and
    // arrays of the lengths passed.
    unsafe {
        // A set with a NaN among the values is refused whole.
        let mut doubled: Vec<f64> = starts.iter().map(|x| 2.0 * x).collect();
        doubled[5] = f64::NAN;
        assert_eq!(
            set(c, [a].as_ptr(), 1, doubled.as_ptr(), 16),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(env),
            "fmi3SetFloat64: 'A' would be set to NaN, which is not a number; nothing was set"
        );
        assert_eq!(
            enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            fmi3Status::fmi3OK
        );
        let mut got = [f64::NAN; 17];
        assert_eq!(
            get(c, [a, q].as_ptr(), 2, got.as_mut_ptr(), 17),
            fmi3Status::fmi3OK
        );
        assert_eq!(&got[..16], &starts[..], "row-major, the starts");
        // nValues counts each element; an entry's own reference names
        // nothing in FMI 3.0.
        assert_eq!(
            get(c, [a].as_ptr(), 1, got.as_mut_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(env),
            "fmi3GetFloat64: nValues is 1, but the 1 value references take 16 values (an array one per element)"
        );
        assert_eq!(
            get(c, [a + 1].as_ptr(), 1, got.as_mut_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(env),
            format!(
                "fmi3GetFloat64: unknown value reference {} for a Float64 variable",
                a + 1
            )
        );
        free(c);
        // Set whole before initialisation, read back whole.
        let c = u.instantiate_cs(env, &u.token, false);
        doubled[5] = 2.0 * starts[5];
        assert_eq!(
            set(c, [a].as_ptr(), 1, doubled.as_ptr(), 16),
            fmi3Status::fmi3OK
        );
        assert_eq!(
            enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(
            get(c, [a].as_ptr(), 1, got.as_mut_ptr(), 16),
            fmi3Status::fmi3OK
        );
        assert_eq!(&got[..16], &doubled[..]);
        free(c);
    }
}

#[test]
fn an_array_set_as_a_nested_list_runs_the_fmi3_aircraft_as_its_twin() {
    // The plant with a faster short-period mode: A[3,3] and A[4,4]
    // doubled, the rest as packaged.
    let d2 = twin_description("Aircraft");
    let entry = |i: usize, j: usize| start_of(&d2, &format!("A[{i},{j}]"));
    let rows: Vec<String> = (1..=4)
        .map(|i| {
            let row: Vec<String> = (1..=4)
                .map(|j| {
                    let x = entry(i, j) * if i == j && i >= 3 { 2.0 } else { 1.0 };
                    format!("{x:?}")
                })
                .collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    let set = format!("A=[{}]", rows.join(", "));
    let dir = scratch("fmi3-array-set");
    let mut results = Vec::new();
    for (label, fmu, set) in [
        ("fmi2", fmu_dir().join("Aircraft.fmu"), Some(set.as_str())),
        ("fmi3", fmi3_dir().join("Aircraft.fmu"), Some(set.as_str())),
        ("default", fmi3_dir().join("Aircraft.fmu"), None),
    ] {
        let out = dir.join(format!("{label}.csv"));
        let mut args = vec![
            "simulate".to_string(),
            fmu.display().to_string(),
            "--stop".into(),
            "2".into(),
            "--set".into(),
            "eta=0.01".into(),
            "--output".into(),
            out.display().to_string(),
        ];
        if let Some(s) = set {
            args.push("--set".into());
            args.push(s.to_string());
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, _, err) = integration_tests::dfc(&refs);
        assert!(ok, "{label}: {err}");
        results.push(std::fs::read_to_string(&out).unwrap());
    }
    assert_eq!(
        results[0], results[1],
        "the FMI 3.0 array set is the FMI 2.0 entries' set"
    );
    assert_ne!(results[1], results[2], "the set changed the run");
}
