//! The FMI 3.0 C types and function types of `fmi3` against the standard's
//! own header (from the fmpy wheel): the function names are exactly the
//! header's, and a C library compiled against the header under -Werror,
//! defining one function of each signature shape, is called through
//! `fmi3::functions`' types with distinctive arguments: every argument,
//! result, out-parameter and callback crosses intact. C's `bool` arrives
//! as the byte it is.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeSet;
use std::ffi::{c_char, CStr, CString};
use std::process::Command;

use fmi3::functions::*;
use fmi3::types::*;
use integration_tests::{official_headers, scratch};

#[test]
fn the_function_names_are_exactly_the_headers_by_interface() {
    let header = std::fs::read_to_string(official_headers().join("fmi3FunctionTypes.h")).unwrap();
    let in_header: BTreeSet<String> = header
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|t| t.starts_with("fmi3") && t.ends_with("TYPE"))
        .map(|t| t.trim_end_matches("TYPE").to_string())
        .collect();
    let ours: Vec<&str> = COMMON_SYMBOLS
        .iter()
        .chain(&ME_SYMBOLS)
        .chain(&CS_SYMBOLS)
        .chain(&SE_SYMBOLS)
        .copied()
        .collect();
    let set: BTreeSet<String> = ours.iter().map(|s| s.to_string()).collect();
    assert_eq!(set.len(), ours.len(), "a name is listed twice");
    assert_eq!(set, in_header);
    assert_eq!(ours.len(), 75);
}

/// The stub library, compiled here against the official headers.
fn stub() -> libloading::Library {
    let dir = scratch("fmi3-abi");
    let so = dir.join("stub.so");
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/fmi3_abi/stub.c");
    let out = Command::new("gcc")
        .args([
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-fPIC",
            "-shared",
        ])
        .arg("-I")
        .arg(official_headers())
        .arg(&src)
        .arg("-o")
        .arg(&so)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gcc rejected the stub:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // SAFETY: the stub is our test fixture; loading it runs no initialiser.
    unsafe { libloading::Library::new(&so) }.unwrap()
}

/// The stub's record of its last call.
fn last(lib: &libloading::Library) -> String {
    // SAFETY: `stub_last` takes nothing and returns the stub's buffer.
    unsafe {
        let f: libloading::Symbol<unsafe extern "C" fn() -> *const c_char> =
            lib.get(b"stub_last\0").unwrap();
        CStr::from_ptr(f()).to_string_lossy().into_owned()
    }
}

/// A function of the stub at its `fmi3` type.
fn sym<T: Copy>(lib: &libloading::Library, name: &str) -> T {
    let name = CString::new(name).unwrap();
    // SAFETY: each name is taken at the type fmi3::functions gives it,
    // which is what this test is checking.
    unsafe { *lib.get::<T>(name.as_bytes_with_nul()).unwrap() }
}

/// What the callbacks were given, through the instance environment.
#[derive(Default)]
struct Seen {
    log: Vec<(i32, String, String)>,
    intermediate: Vec<(f64, [u8; 4])>,
    clock_updates: usize,
}

unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the environment is the test's `Seen`; the strings are the
    // stub's literals.
    unsafe {
        let seen = &mut *(env as *mut Seen);
        seen.log.push((
            status.0,
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        ));
    }
}

#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn intermediate_update(
    env: fmi3InstanceEnvironment,
    time: fmi3Float64,
    set_requested: fmi3Boolean,
    get_allowed: fmi3Boolean,
    step_finished: fmi3Boolean,
    can_return_early: fmi3Boolean,
    early_return_requested: *mut fmi3Boolean,
    early_return_time: *mut fmi3Float64,
) {
    // SAFETY: as above; the out-pointers are the stub's locals.
    unsafe {
        let seen = &mut *(env as *mut Seen);
        seen.intermediate.push((
            time,
            [set_requested, get_allowed, step_finished, can_return_early],
        ));
        *early_return_requested = fmi3True;
        *early_return_time = 2.5;
    }
}

unsafe extern "C" fn clock_update(env: fmi3InstanceEnvironment) {
    // SAFETY: the environment is the test's `Seen`.
    unsafe { (*(env as *mut Seen)).clock_updates += 1 };
}

unsafe extern "C" fn no_op() {}

#[test]
fn every_signature_shape_crosses_the_abi_intact() {
    let lib = stub();
    let mut seen = Seen::default();
    let env = &mut seen as *mut Seen as fmi3InstanceEnvironment;
    let (name, token, path) = (c"inst", c"{token}", c"/res/");
    // SAFETY (the whole block): every call passes what its official
    // signature asks: valid strings, arrays of the lengths given, live
    // out-pointers; the stub only reads and writes within them.
    unsafe {
        let version: fmi3GetVersionTYPE = sym(&lib, "fmi3GetVersion");
        assert_eq!(CStr::from_ptr(version()).to_str().unwrap(), "3.0");

        let cs: fmi3InstantiateCoSimulationTYPE = sym(&lib, "fmi3InstantiateCoSimulation");
        let required = [7u32, 4_000_000_000];
        let inst = cs(
            name.as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            fmi3False,
            fmi3True,
            fmi3True,
            fmi3False,
            required.as_ptr(),
            required.len(),
            env,
            Some(log_message),
            Some(intermediate_update),
        );
        assert_eq!(inst, env, "the instance the stub returns");
        assert_eq!(
            last(&lib),
            "cs inst {token} /res/ 0 1 1 0 2 7 4000000000 early 1 2.5"
        );
        assert_eq!(
            seen.log,
            [(1, "logStatusWarning".to_string(), "a message".to_string())]
        );
        assert_eq!(seen.intermediate, [(1.25, [1, 0, 1, 0])]);

        let se: fmi3InstantiateScheduledExecutionTYPE =
            sym(&lib, "fmi3InstantiateScheduledExecution");
        se(
            name.as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            fmi3True,
            fmi3False,
            env,
            Some(log_message),
            Some(clock_update),
            Some(no_op),
            Some(no_op),
        );
        assert_eq!(last(&lib), "se inst {token} 1 0");
        assert_eq!(seen.clock_updates, 1);

        let init: fmi3EnterInitializationModeTYPE = sym(&lib, "fmi3EnterInitializationMode");
        assert_eq!(
            init(inst, fmi3True, 1e-6, -0.5, fmi3False, 10.0),
            fmi3Status::fmi3OK
        );
        assert!(
            last(&lib).ends_with(" 1 9.9999999999999995e-07 -0.5 0 10"),
            "{}",
            last(&lib)
        );

        let get_f64: fmi3GetFloat64TYPE = sym(&lib, "fmi3GetFloat64");
        let vrs = [3u32, 8];
        let mut values = [0.0; 4];
        assert_eq!(
            get_f64(
                inst,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len()
            ),
            fmi3Status::fmi3OK
        );
        assert!(last(&lib).ends_with(" 2 4"));
        assert_eq!(values, [1.5, 4.0, 1.5, 4.0]);

        let set_i64: fmi3SetInt64TYPE = sym(&lib, "fmi3SetInt64");
        let ints = [i64::MIN, i64::MAX];
        set_i64(inst, vrs.as_ptr(), 2, ints.as_ptr(), 2);
        assert_eq!(
            last(&lib),
            format!("seti64 2 2 3={} 8={}", i64::MIN, i64::MAX)
        );

        let set_bin: fmi3SetBinaryTYPE = sym(&lib, "fmi3SetBinary");
        let (a, b) = ([0u8, 1, 255], [0x42u8]);
        let sizes = [a.len(), b.len()];
        let blobs = [a.as_ptr(), b.as_ptr()];
        set_bin(inst, vrs.as_ptr(), 2, sizes.as_ptr(), blobs.as_ptr(), 2);
        assert_eq!(last(&lib), "setbin 2 3:0001ff 8:42");

        let get_bin: fmi3GetBinaryTYPE = sym(&lib, "fmi3GetBinary");
        let mut sizes = [0usize; 2];
        let mut blobs = [std::ptr::null::<u8>(); 2];
        get_bin(
            inst,
            vrs.as_ptr(),
            2,
            sizes.as_mut_ptr(),
            blobs.as_mut_ptr(),
            2,
        );
        assert_eq!(sizes, [5, 4]);
        assert_eq!(
            std::slice::from_raw_parts(blobs[0], sizes[0]),
            [0xde, 0xad, 0, 0xbe, 0xef]
        );

        let set_clock: fmi3SetClockTYPE = sym(&lib, "fmi3SetClock");
        let ticks = [fmi3ClockActive, fmi3ClockInactive];
        set_clock(inst, vrs.as_ptr(), 2, ticks.as_ptr());
        assert_eq!(last(&lib), "setclock 3=1 8=0");

        let deps: fmi3GetVariableDependenciesTYPE = sym(&lib, "fmi3GetVariableDependencies");
        let (mut e1, mut ind, mut e2) = ([9usize; 3], [0u32; 3], [9usize; 3]);
        let mut kinds = [fmi3DependencyKind(-1); 3];
        deps(
            inst,
            42,
            e1.as_mut_ptr(),
            ind.as_mut_ptr(),
            e2.as_mut_ptr(),
            kinds.as_mut_ptr(),
            3,
        );
        assert_eq!(last(&lib), "deps 42 3");
        assert_eq!((e1, ind, e2), ([0, 1, 2], [100, 101, 102], [0, 2, 4]));
        assert_eq!(
            kinds,
            [
                fmi3DependencyKind::fmi3Fixed,
                fmi3DependencyKind::fmi3Dependent,
                fmi3DependencyKind::fmi3Fixed
            ]
        );

        let intervals: fmi3GetIntervalFractionTYPE = sym(&lib, "fmi3GetIntervalFraction");
        let (mut counters, mut resolutions) = ([0u64; 2], [0u64; 2]);
        let mut qualifiers = [fmi3IntervalQualifier(-1); 2];
        intervals(
            inst,
            vrs.as_ptr(),
            2,
            counters.as_mut_ptr(),
            resolutions.as_mut_ptr(),
            qualifiers.as_mut_ptr(),
        );
        assert_eq!((counters, resolutions), ([3, 8], [1_000_000_000_000; 2]));
        assert_eq!(qualifiers, [fmi3IntervalQualifier::fmi3IntervalChanged; 2]);

        let get_state: fmi3GetFMUStateTYPE = sym(&lib, "fmi3GetFMUState");
        let mut state: fmi3FMUState = std::ptr::null_mut();
        get_state(inst, &mut state);
        assert_eq!(state, inst);
        let serialize: fmi3SerializeFMUStateTYPE = sym(&lib, "fmi3SerializeFMUState");
        let mut bytes = [0u8; 3];
        serialize(inst, state, bytes.as_mut_ptr(), bytes.len());
        assert_eq!(
            (last(&lib).as_str(), bytes),
            ("serialize 1 3", [255, 254, 253])
        );

        let update: fmi3UpdateDiscreteStatesTYPE = sym(&lib, "fmi3UpdateDiscreteStates");
        let mut flags = [7u8; 5];
        let mut next = 0.0;
        let [a, b, c, d, e] = &mut flags;
        assert_eq!(
            update(inst, a, b, c, d, e, &mut next),
            fmi3Status::fmi3Warning
        );
        assert_eq!((flags, next), ([1, 0, 1, 0, 1], 0.1 + 0.2));

        let completed: fmi3CompletedIntegratorStepTYPE = sym(&lib, "fmi3CompletedIntegratorStep");
        let (mut enter, mut terminate) = (0u8, 0u8);
        completed(inst, fmi3True, &mut enter, &mut terminate);
        assert_eq!(
            (last(&lib).as_str(), enter, terminate),
            ("completed 1", 1, 1)
        );

        let step: fmi3DoStepTYPE = sym(&lib, "fmi3DoStep");
        let (mut event, mut term, mut early, mut reached) = (0u8, 9u8, 0u8, 0.0);
        let status = step(
            inst,
            0.1,
            1e-3,
            fmi3False,
            &mut event,
            &mut term,
            &mut early,
            &mut reached,
        );
        assert_eq!(status, fmi3Status::fmi3Discard);
        assert!(
            last(&lib).ends_with(" 0.10000000000000001 0.001 0"),
            "{}",
            last(&lib)
        );
        assert_eq!((event, term, early, reached), (1, 0, 1, 0.1 + 1e-3 / 2.0));

        let activate: fmi3ActivateModelPartitionTYPE = sym(&lib, "fmi3ActivateModelPartition");
        activate(inst, 5, 0.0125);
        assert!(
            last(&lib).ends_with(" 5 0.012500000000000001"),
            "{}",
            last(&lib)
        );
    }
}

#[test]
fn a_status_outside_the_enum_is_named_as_such() {
    assert_eq!(format!("{:?}", fmi3Status::fmi3Error), "fmi3Error");
    assert_eq!(format!("{:?}", fmi3Status(9)), "out-of-range status 9");
    assert_eq!(fmi3Status(-1).name(), None);
}
