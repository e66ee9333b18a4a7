//! The FMI functions no other test calls, through the C ABI of our FMUs in
//! every state (instantiated, initialization mode, step complete,
//! terminated, error): each status query, fmi2CancelStep, the directional
//! and input/output derivatives, fmi2GetString/fmi2SetString, with the
//! status and the log line each returns.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::types::*;
use integration_tests::fmu_dir;
use master::import::{Fmu, Instance};

/// An instance of the Aircraft in `state`; "error" comes from a step that
/// fails in the model (an infinite A entry makes the discretisation fail).
fn in_state(fmu: &Fmu, state: &str) -> Instance {
    let mut i = fmu.instantiate("x", false).unwrap();
    if state == "instantiated" {
        return i;
    }
    i.setup_experiment(0.0, None).unwrap();
    if state == "error" {
        let a11 = integration_tests::vr(fmu, "A[1,1]");
        i.set_real(&[a11], &[f64::INFINITY]).unwrap();
    }
    i.enter_initialization_mode().unwrap();
    if state == "initialization mode" {
        return i;
    }
    i.exit_initialization_mode().unwrap();
    if state == "error" {
        assert!(i.do_step(0.0, 0.01).is_err());
        return i;
    }
    i.do_step(0.0, 0.01).unwrap();
    if state == "terminated" {
        i.terminate().unwrap();
    }
    i
}

/// Calls one function on the raw instance: its status and last log line.
fn call(fmu: &Fmu, i: &mut Instance, function: &str) -> (fmi2Status, String) {
    let api = fmu.api();
    let c = i.raw();
    let vr = [0u32];
    let order = [1i32];
    let mut real = [0.0f64];
    let mut int = [0i32];
    let mut boolean = [0i32];
    let mut status = fmi2Status::fmi2OK;
    let mut string: fmi2String = std::ptr::null();
    let text = c"text";
    let strings = [text.as_ptr()];
    // SAFETY: every pointer is valid for the call and sized for one value.
    let s = unsafe {
        match function {
            "fmi2GetStatus" => {
                (api.get_status.unwrap())(c, fmi2StatusKind::fmi2DoStepStatus, &mut status)
            }
            "fmi2GetRealStatus" => (api.get_real_status.unwrap())(
                c,
                fmi2StatusKind::fmi2LastSuccessfulTime,
                real.as_mut_ptr(),
            ),
            "fmi2GetIntegerStatus" => (api.get_integer_status.unwrap())(
                c,
                fmi2StatusKind::fmi2DoStepStatus,
                int.as_mut_ptr(),
            ),
            "fmi2GetBooleanStatus" => (api.get_boolean_status.unwrap())(
                c,
                fmi2StatusKind::fmi2Terminated,
                boolean.as_mut_ptr(),
            ),
            "fmi2GetStringStatus" => {
                (api.get_string_status.unwrap())(c, fmi2StatusKind::fmi2PendingStatus, &mut string)
            }
            "fmi2CancelStep" => (api.cancel_step.unwrap())(c),
            "fmi2GetDirectionalDerivative" => (api.get_directional_derivative.unwrap())(
                c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                real.as_ptr(),
                real.as_mut_ptr(),
            ),
            "fmi2SetRealInputDerivatives" => (api.set_real_input_derivatives.unwrap())(
                c,
                vr.as_ptr(),
                1,
                order.as_ptr(),
                real.as_ptr(),
            ),
            "fmi2GetRealOutputDerivatives" => (api.get_real_output_derivatives.unwrap())(
                c,
                vr.as_ptr(),
                1,
                order.as_ptr(),
                real.as_mut_ptr(),
            ),
            "fmi2GetString" => (api.get_string)(c, vr.as_ptr(), 1, &mut string),
            "fmi2SetString" => (api.set_string)(c, vr.as_ptr(), 1, strings.as_ptr()),
            other => panic!("{other}"),
        }
    };
    let last = i
        .take_log()
        .last()
        .map(|l| l.message.clone())
        .unwrap_or_default();
    (s, last)
}

#[test]
fn every_remaining_function_answers_in_every_state() {
    use fmi2Status as S;
    let fmu = Fmu::open(&fmu_dir().join("Aircraft.fmu")).unwrap();
    let states = [
        "instantiated",
        "initialization mode",
        "step complete",
        "terminated",
        "error",
    ];
    let stepped = |st: &str| matches!(st, "step complete" | "terminated" | "error");
    for state in states {
        let not_now = |f: &str| {
            format!("{f} is not allowed in state '{state}' (allowed in: step complete, terminated, error)")
        };
        for f in [
            "fmi2GetStatus",
            "fmi2GetIntegerStatus",
            "fmi2GetStringStatus",
        ] {
            let mut i = in_state(&fmu, state);
            let got = call(&fmu, &mut i, f);
            if stepped(state) {
                // Synchronous steps: no such status to give.
                let kind = if f == "fmi2GetStringStatus" { 1 } else { 0 };
                assert_eq!(
                    got,
                    (
                        S::fmi2Discard,
                        format!("{f}: status kind {kind} is not available (steps are synchronous)")
                    ),
                    "{f} in {state}"
                );
            } else {
                assert_eq!(got, (S::fmi2Error, not_now(f)), "{f} in {state}");
            }
        }
        for f in ["fmi2GetRealStatus", "fmi2GetBooleanStatus"] {
            let mut i = in_state(&fmu, state);
            let got = call(&fmu, &mut i, f);
            if stepped(state) {
                assert_eq!(got.0, S::fmi2OK, "{f} in {state}: {}", got.1);
            } else {
                assert_eq!(got, (S::fmi2Error, not_now(f)), "{f} in {state}");
            }
        }
        for (f, why) in [
            (
                "fmi2CancelStep",
                "steps are synchronous (canRunAsynchronuously is false)",
            ),
            (
                "fmi2GetDirectionalDerivative",
                "providesDirectionalDerivative is false",
            ),
            (
                "fmi2SetRealInputDerivatives",
                "canInterpolateInputs is false",
            ),
            (
                "fmi2GetRealOutputDerivatives",
                "maxOutputDerivativeOrder is 0",
            ),
        ] {
            let mut i = in_state(&fmu, state);
            assert_eq!(
                call(&fmu, &mut i, f),
                (S::fmi2Error, format!("{f} is not supported: {why}")),
                "{f} in {state}"
            );
        }
        // No String variables: the reference is unknown wherever the call
        // itself is allowed.
        let mut i = in_state(&fmu, state);
        let got = call(&fmu, &mut i, "fmi2GetString");
        if state == "instantiated" {
            assert_eq!(got, (S::fmi2Error, "fmi2GetString is not allowed in state 'instantiated' (allowed in: initialization mode, step complete, terminated, error)".to_string()));
        } else {
            assert_eq!(
                got,
                (
                    S::fmi2Error,
                    "fmi2GetString: unknown value reference 0 for a String variable".to_string()
                ),
                "in {state}"
            );
        }
        let mut i = in_state(&fmu, state);
        let got = call(&fmu, &mut i, "fmi2SetString");
        if matches!(state, "terminated" | "error") {
            assert_eq!(
                got,
                (
                    S::fmi2Error,
                    format!("fmi2SetString is not allowed in state '{state}'")
                )
            );
        } else {
            assert_eq!(
                got,
                (
                    S::fmi2Error,
                    "fmi2SetString: unknown value reference 0 for a String variable".to_string()
                ),
                "in {state}"
            );
        }
    }
    // The real status after a step is the time reached; the boolean one
    // says the FMU does not ask to terminate.
    let mut i = in_state(&fmu, "step complete");
    let mut t = 0.0;
    let mut b = fmi2True;
    // SAFETY: valid out-pointers.
    unsafe {
        assert_eq!(
            (fmu.api().get_real_status.unwrap())(
                i.raw(),
                fmi2StatusKind::fmi2LastSuccessfulTime,
                &mut t
            ),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            (fmu.api().get_boolean_status.unwrap())(
                i.raw(),
                fmi2StatusKind::fmi2Terminated,
                &mut b
            ),
            fmi2Status::fmi2OK
        );
    }
    assert_eq!((t, b), (0.01, fmi2False));
    assert!(i.terminated().is_ok_and(|v| !v));
}
