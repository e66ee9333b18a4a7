//! Our clocked FMI 3.0 FMUs in a third party's hands: fmpy's FMU3Slave,
//! driven in Event Mode by `tests/python/our_clocks.py` (clocks
//! activated at their ticks, found by counting steps), gives every output
//! of the ADC, the DAC and the multirate law bit for bit as the FMI 2.0
//! twin counting ticks does, on random inputs that change at every
//! communication point; fmpy's validation finds nothing; and each call
//! the clocks forbid is refused with a message that names the clock and
//! the times, leaving the instance to take the right call next.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{fmu_dir, run_python};

/// The script's output for `name`, on 0.3 s of 0.5 ms steps.
fn drive(name: &str) -> Vec<String> {
    let v2 = fmu_dir().join(format!("{name}.fmu"));
    let v3 = fmu_dir().join(format!("fmi3/{name}.fmu"));
    let out = run_python(
        "our_clocks.py",
        &[
            v2.to_str().unwrap(),
            v3.to_str().unwrap(),
            "0.0005",
            "0.3",
            "7",
        ],
    );
    out.lines().map(str::to_string).collect()
}

/// The refusals every clocked FMU of ours gives, for its fastest clock
/// `fast`, its slowest `slow` and a clocked input `input` with its clocks.
fn refusals(fast: &str, slow: &str, input: &str, clocked_by: &str) -> Vec<String> {
    vec![
        format!("refused\tclock_off_its_tick\tfmi3SetClock: the clock '{fast}' does not tick at t = 0.0005 s, or its instant there has run: it ticks every 0.0125 s from 0 s"),
        format!("refused\tstep_past_a_tick\tfmi3DoStep at t = 0 s: the step from t = 0 s to 0.013 s passes the tick of the clock '{fast}' at t = 0.0125 s: with eventModeUsed each tick is a communication point, handled in Event Mode"),
        format!("refused\tset_between_ticks\tfmi3SetFloat64: cannot set '{input}' at t = 0.0005 s: it is clocked by {clocked_by}, and the FMU is not in Event Mode (with eventModeUsed a clocked input is set at its clock's tick, after fmi3SetClock)"),
        format!("refused\tunrun_tick\tfmi3DoStep at t = 0 s: the clock '{slow}' ticks at t = 0 s and its instant has not run: with eventModeUsed the importer activates it in Event Mode (fmi3SetClock, then fmi3UpdateDiscreteStates) before the step"),
        "refused\tunknown_clock\tfmi3SetClock: unknown value reference 12345 for a Clock variable".to_string(),
        "refused\tno_event_mode\tfmi3SetClock: this instance runs no clocks (it was instantiated without eventModeUsed, so its steps run every tick themselves)".to_string(),
    ]
}

#[test]
fn fmpy_in_event_mode_gets_the_adc_of_its_fmi2_twin_and_every_refusal() {
    let mut want = vec!["rows 601 columns 9 ticks 25".to_string()];
    want.extend(refusals(
        "sample_12500us",
        "sample_50000us",
        "u",
        "'sample_50000us'",
    ));
    // The converter's channels are independent: one of two clocks that
    // tick together may run alone.
    want.push("accepted\tpartial_frame".to_string());
    assert_eq!(drive("ADC"), want);
}

#[test]
fn fmpy_in_event_mode_gets_the_dac_of_its_fmi2_twin_and_every_refusal() {
    let mut want = vec!["rows 601 columns 5 ticks 25".to_string()];
    want.extend(refusals(
        "sample_12500us",
        "sample_12500us",
        "eta",
        "'sample_12500us'",
    ));
    want.push("accepted\tpartial_frame".to_string());
    assert_eq!(drive("DAC"), want);
}

#[test]
fn fmpy_in_event_mode_gets_the_multirate_law_of_its_fmi2_twin_and_every_refusal() {
    let mut want = vec!["rows 601 columns 2 ticks 25".to_string()];
    let (fast, slow) = ("stability_augmentation.clock", "decoupling.clock");
    let mut r = refusals(fast, fast, "u", &format!("'{fast}' and '{slow}'"));
    // The law's frame runs its rate groups together: the clocks that tick
    // at it run together or not at all.
    r.push(format!("refused\tpartial_frame\tfmi3UpdateDiscreteStates at t = 0 s: the clock '{slow}' ticks at this frame with '{fast}' and was not activated: a frame runs all of its rate groups at once, so every clock that ticks there is activated"));
    want.extend(r);
    assert_eq!(drive("MultirateController"), want);
}
