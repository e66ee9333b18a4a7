//! The ZohQuantiser and MultirateController FMUs through their C ABI:
//! fmpy validation, quantiser statistics, overflow, offset sampling, the
//! multirate schedule, delay, and state round trips.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use integration_tests::{fmu_binaries, fmu_dir, run_python, scratch, vr};
use master::import::{Fmu, Instance};

fn started(fmu: &Fmu) -> Instance {
    let mut i = fmu.instantiate("x", false).unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

fn quantiser(name: &str, text: &str) -> PathBuf {
    let dir = scratch(&format!("q-{name}"));
    let cfg = dir.join("q.toml");
    std::fs::write(&cfg, text).unwrap();
    let dflt = packaging::QuantiserConfig::adc();
    packaging::package_quantiser(Some(&cfg), dflt, None, &fmu_binaries(), &dir).unwrap()
}

fn controller(name: &str, text: &str) -> PathBuf {
    let dir = scratch(&format!("c-{name}"));
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, text).unwrap();
    packaging::package_controller(Some(&cfg), None, &fmu_binaries(), &dir).unwrap()
}

const RAMP: &str = r#"
name = "Ramp"
[[channels]]
name = "x"
period = 0.0
bits = 10
min = -1.0
max = 1.0
[[channels]]
name = "s"
period = 0.0
bits = 3
min = -1.0
max = 1.0
overflow = "saturate"
[[channels]]
name = "w"
period = 0.0
bits = 3
min = -1.0
max = 1.0
overflow = "wrap"
rounding = "floor"
"#;

const OFFSET: &str = r#"
name = "Offset"
tick = 0.0001
[[channels]]
name = "x"
period = 0.01
offset = 0.003
bits = "none"
min = -10.0
max = 10.0
"#;

const SCHEDULE: &str = r#"
name = "Schedule"
base_period = 0.01
measurements = [{ name = "y1" }, { name = "y2" }, { name = "y3" }]
commands = [{ name = "v" }]
outputs = [{ name = "o1" }, { name = "o2" }, { name = "o3" }]
[[groups]]
name = "g1"
multiple = 1
inputs = ["y1"]
H = [[-1.0], [0.0], [0.0]]
G = [[0.0], [0.0], [0.0]]
[[groups]]
name = "g2"
multiple = 2
inputs = ["y2"]
H = [[0.0], [-1.0], [0.0]]
G = [[0.0], [0.0], [0.0]]
[[groups]]
name = "g3"
multiple = 3
inputs = ["y3"]
H = [[0.0], [0.0], [-2.0]]
G = [[0.0], [0.0], [1.0]]
"#;

#[test]
fn fmpy_validate_accepts_the_default_and_non_default_converters_and_controllers() {
    let files: Vec<PathBuf> = vec![
        fmu_dir().join("ADC.fmu"),
        fmu_dir().join("DAC.fmu"),
        fmu_dir().join("MultirateController.fmu"),
        quantiser("validate", OFFSET),
        controller("validate", SCHEDULE),
    ];
    let args: Vec<&str> = std::iter::once("validate")
        .chain(files.iter().map(|p| p.to_str().unwrap()))
        .collect();
    assert_eq!(
        run_python("fmpy_plant.py", &args),
        "",
        "fmpy found problems"
    );
}

#[test]
fn quantisation_error_is_uniform_codes_monotone_overflow_counted() {
    let fmu = Fmu::open(&quantiser("ramp", RAMP)).unwrap();
    let mut i = started(&fmu);
    let (x, out, code) = (vr(&fmu, "x"), vr(&fmu, "x_out"), vr(&fmu, "x_code"));
    let q = 2.0 / 1024.0;
    let n = 100_000;
    let (mut sum2, mut last, mut count) = (0.0, 0, 0);
    let h = 0.001;
    for k in 0..n {
        let t = k as f64 * h;
        let value = -1.0 + 2.0 * (k as f64 + 0.3137) / n as f64;
        i.set_real(&[x], &[value]).unwrap();
        let mut y = [0.0];
        i.get_real(&[out], &mut y).unwrap();
        let mut c = [0];
        i.get_integer(&[code], &mut c).unwrap();
        assert!(c[0] >= last, "codes must be monotone");
        last = c[0];
        if value < 1.0 - q / 2.0 {
            let e = y[0] - value;
            assert!(e.abs() <= q / 2.0 * (1.0 + 1e-9), "error {e} at {value}");
            sum2 += e * e;
            count += 1;
        }
        i.do_step(t, h).unwrap();
    }
    let rel = (sum2 / count as f64 / (q * q / 12.0) - 1.0).abs();
    assert!(rel < 0.02, "variance off by {rel}");
    // Overflow: 3 bits over [-1, 1) have q = 0.25 and codes 0..7.
    let mut j = started(&fmu);
    let (s, s_out, s_code, w, w_code, sat) = (
        vr(&fmu, "s"),
        vr(&fmu, "s_out"),
        vr(&fmu, "s_code"),
        vr(&fmu, "w"),
        vr(&fmu, "w_code"),
        vr(&fmu, "saturations"),
    );
    let values = [5.0, -5.0, 0.3, 1.0, 0.8];
    let mut t = 0.0;
    for v in values {
        j.set_real(&[s, w], &[v, v]).unwrap();
        j.do_step(t, 0.001).unwrap();
        t += 0.001;
    }
    let (mut y, mut c) = ([0.0], [0, 0, 0]);
    j.set_real(&[s, w], &[1.0, 1.0]).unwrap();
    j.get_real(&[s_out], &mut y).unwrap();
    j.get_integer(&[s_code, w_code, sat], &mut c).unwrap();
    assert_eq!(y[0], 0.75, "saturates at the top level");
    assert_eq!(
        (c[0], c[1]),
        (7, 0),
        "1.0 saturates to 7 on one channel and wraps to 0 on the other"
    );
    // Committed overflowed samples so far: 5, -5 and 1.0 on both channels
    // (0.8 rounds to 7 on the nearest channel and floors to 7 on the other).
    assert_eq!(c[2], 6);
}

#[test]
fn offset_sampling_happens_at_offset_plus_k_period_exactly() {
    let fmu = Fmu::open(&quantiser("offset", OFFSET)).unwrap();
    let mut i = started(&fmu);
    let (x, out) = (vr(&fmu, "x"), vr(&fmu, "x_out"));
    let h = 0.001;
    let mut held = 0.0;
    for k in 0..100 {
        let t = k as f64 * h;
        // The input is the step number: the output shows which step's
        // input was sampled.
        i.set_real(&[x], &[k as f64]).unwrap();
        let mut y = [0.0];
        i.get_real(&[out], &mut y).unwrap();
        // Sample instants at 3, 13, 23, ... ms: steps k with k % 10 == 3.
        if k % 10 == 3 {
            held = k as f64;
        }
        assert_eq!(y[0], held, "step {k}");
        i.do_step(t, h).unwrap();
    }
    // A step that is not a whole number of ticks is refused.
    let e = i.do_step(0.1, 0.00015).unwrap_err();
    assert_eq!(e.log.last().unwrap().message, "fmi2DoStep at t = 0.1: communicationStepSize: 0.00015 s is not a whole number of ticks of 0.0001 s, and the step would end at 0.10015 s after the start, which is not a tick either (tolerance 0.001 of a tick)");
}

#[test]
fn three_groups_update_on_the_lcm_schedule_and_a_delay_lags_one_frame() {
    for delay in [0, 1] {
        let text = SCHEDULE
            .replace(
                "G = [[0.0], [0.0], [0.0]]\n",
                &format!("G = [[0.0], [0.0], [0.0]]\ndelay = {delay}\n"),
            )
            .replace(
                "G = [[0.0], [0.0], [1.0]]\n",
                &format!("G = [[0.0], [0.0], [1.0]]\ndelay = {delay}\n"),
            );
        let fmu = Fmu::open(&controller(&format!("sched{delay}"), &text)).unwrap();
        let mut i = started(&fmu);
        let ins = ["y1", "y2", "y3", "v"].map(|n| vr(&fmu, n));
        let outs = ["o1", "o2", "o3"].map(|n| vr(&fmu, n));
        let h = 0.005; // two communication steps per frame
        for k in 0..48 {
            let t = k as f64 * h;
            let frame = k / 2;
            // Inputs change every communication step; the law reads them
            // only at its own frames.
            let y = [k as f64, 10.0 * k as f64, 100.0 * k as f64, 0.5 * k as f64];
            i.set_real(&ins, &y).unwrap();
            let mut o = [0.0; 3];
            i.get_real(&outs, &mut o).unwrap();
            // Hand computation: group g with multiple N last fired at frame
            // floor(f / N) N, f = frame - delay, reading that frame's
            // inputs (step 2 f'); its contribution is -H y (+ G v).
            let want = |n: usize, f: isize| -> Option<usize> {
                (f >= 0).then(|| (f as usize / n) * n * 2)
            };
            let f = frame as isize - delay as isize;
            let w1 = want(1, f).map_or(0.0, |s| s as f64);
            let w2 = want(2, f).map_or(0.0, |s| 10.0 * s as f64);
            let w3 = want(3, f).map_or(0.0, |s| 2.0 * 100.0 * s as f64 + 0.5 * s as f64);
            assert_eq!(o, [w1, w2, w3], "delay {delay}, step {k} (frame {frame})");
            i.do_step(t, h).unwrap();
        }
    }
}

#[test]
fn converter_and_controller_states_round_trip_bit_for_bit() {
    for (file, inputs, outputs) in [
        (
            fmu_dir().join("ADC.fmu"),
            vec!["u", "w", "q", "theta"],
            vec!["u_out", "w_out", "q_out", "theta_out"],
        ),
        (
            fmu_dir().join("MultirateController.fmu"),
            vec!["u", "w", "q", "theta", "eta_cmd"],
            vec!["eta", "thrust"],
        ),
    ] {
        let fmu = Fmu::open(&file).unwrap();
        let mut i = started(&fmu);
        let ins: Vec<u32> = inputs.iter().map(|n| vr(&fmu, n)).collect();
        let outs: Vec<u32> = outputs.iter().map(|n| vr(&fmu, n)).collect();
        let h = 0.0025;
        let drive = |i: &mut Instance, k0: usize| -> Vec<u64> {
            let mut rec = Vec::new();
            for k in k0..k0 + 60 {
                let vals: Vec<f64> = (0..ins.len())
                    .map(|j| ((k * 7 + j * 3) % 11) as f64 * 0.01 - 0.05)
                    .collect();
                i.set_real(&ins, &vals).unwrap();
                let mut o = vec![0.0; outs.len()];
                i.get_real(&outs, &mut o).unwrap();
                rec.extend(o.iter().map(|v| v.to_bits()));
                i.do_step(k as f64 * h, h).unwrap();
            }
            rec
        };
        drive(&mut i, 0);
        let saved = i.save_state().unwrap();
        let first = drive(&mut i, 60);
        i.restore_state(&saved).unwrap();
        assert_eq!(drive(&mut i, 60), first, "{}", file.display());
    }
}

/// Packages a bad config and returns the message after the file name;
/// nothing may be left behind.
fn rejected(kind: &str, text: &str) -> String {
    let dir = scratch(&format!("bad-{kind}-{}", text.len()));
    let cfg = dir.join("bad.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.join("out");
    let err = if kind == "q" {
        packaging::package_quantiser(
            Some(&cfg),
            packaging::QuantiserConfig::adc(),
            None,
            &fmu_binaries(),
            &out,
        )
    } else {
        packaging::package_controller(Some(&cfg), None, &fmu_binaries(), &out)
    }
    .unwrap_err()
    .to_string();
    assert!(
        std::fs::read_dir(&out).map(|d| d.count()).unwrap_or(0) == 0,
        "files left behind"
    );
    err.strip_prefix(&format!("{}: ", cfg.display()))
        .unwrap_or(&err)
        .to_string()
}

#[test]
fn a_config_with_more_schedules_than_an_fmu_has_clocks_is_refused() {
    let mut text = String::from("name = \"Many\"\n");
    for i in 1..=65 {
        text.push_str(&format!(
            "[[channels]]\nname = \"c{i}\"\nperiod = {}\noffset = 0.0\nbits = \"none\"\nmin = -1.0\nmax = 1.0\n",
            i as f64 / 1000.0
        ));
    }
    assert_eq!(
        rejected("q", &text),
        "channels: 65 distinct sample schedules (period, offset): each is an FMI 3.0 clock, and an FMU has at most 64"
    );
    let mut law = fmu_controller::config::ControllerConfig::default();
    let group = law.groups[0].clone();
    law.groups = (1..=65)
        .map(|m| {
            let mut g = group.clone();
            g.name = format!("g{m}");
            g.multiple = Some(m);
            g
        })
        .collect();
    assert_eq!(
        rejected("c", &law.to_toml()),
        "groups: 65 distinct update periods: each is an FMI 3.0 clock, and an FMU has at most 64"
    );
}

#[test]
fn bad_converter_and_controller_configs_name_the_key_and_reason() {
    assert_eq!(
        rejected("q", &OFFSET.replace("bits = \"none\"", "bits = 40")),
        "channels[0].bits: must be between 1 and 32, or \"none\", got 40"
    );
    assert_eq!(
        rejected("q", &OFFSET.replace("bits = \"none\"", "bits = 0")),
        "channels[0].bits: must be between 1 and 32, or \"none\", got 0"
    );
    assert_eq!(
        rejected("q", &OFFSET.replace("min = -10.0", "min = 10.0")),
        "channels[0].min: the range needs finite min < max, got [10, 10]"
    );
    // Finite ends whose width is not: refused for ideal and quantised
    // channels alike (it used to pass and output NaN).
    let wide = OFFSET
        .replace("min = -10.0", "min = -1e308")
        .replace("max = 10.0", "max = 1e308");
    assert_eq!(
        rejected("q", &wide),
        "channels[0].min: the range's width max - min overflows, got [-1e308, 1e308]"
    );
    assert_eq!(
        rejected("q", &wide.replace("bits = \"none\"", "bits = 12")),
        "channels[0].min: the range's width max - min overflows, got [-1e308, 1e308]"
    );
    assert_eq!(
        rejected(
            "q",
            &OFFSET
                .replace("min = -10.0", "min = 0.0")
                .replace("max = 10.0", "max = 1e-300")
                .replace("bits = \"none\"", "bits = 32")
        ),
        "channels[0].min: quantiser range: its step (max - min) / 2^32 = 2.3283064365387e-310 is too small to represent, got [0.0, 1e-300]"
    );
    assert_eq!(
        rejected("q", &OFFSET.replace("offset = 0.003", "offset = 0.00035")),
        "channels[0].offset: 0.00035 s is not a whole number of ticks of 0.0001 s"
    );
    assert_eq!(
        rejected("c", &SCHEDULE.replace("multiple = 2\n", "period = 0.025\n")),
        "groups[1].period: 0.025 s is not a positive integer multiple of the base period 0.01 s (ratio 2.5)"
    );
    assert_eq!(
        rejected("c", &SCHEDULE.replace("multiple = 2\n", "multiple = 0\n")),
        "groups[1].multiple: must be a positive whole number of base periods, got 0"
    );
    assert_eq!(
        rejected(
            "c",
            &SCHEDULE.replace(
                "H = [[0.0], [-1.0], [0.0]]",
                "H = [[0.0, 1.0], [-1.0, 1.0], [0.0, 1.0]]"
            )
        ),
        "groups[1].H: must be 3x1 (outputs x group inputs), but is 3x2"
    );
    assert_eq!(
        rejected(
            "c",
            &SCHEDULE.replace("inputs = [\"y3\"]", "inputs = [\"y4\"]")
        ),
        "groups[2].inputs[0]: unknown measurement 'y4' (known: y1, y2, y3)"
    );
    // A period given in seconds that is a whole multiple works.
    let fmu = Fmu::open(&controller(
        "period",
        &SCHEDULE.replace("multiple = 2\n", "period = 0.02\n"),
    ))
    .unwrap();
    assert!(fmu
        .description
        .model_variables
        .iter()
        .any(|v| v.name == "g2.H[2,1]"));
}

#[test]
fn finite_wordlength_arithmetic_rounds_coefficients_and_accumulator() {
    let base = r#"
name = "Fwl"
base_period = 0.01
measurements = [{ name = "q" }]
commands = []
outputs = [{ name = "eta", min = -0.5, max = 0.5 }]
[[groups]]
name = "sas"
multiple = 1
inputs = ["q"]
H = [[-0.12]]
G = [[]]
"#;
    let read = |text: &str, q: f64| {
        let fmu = Fmu::open(&controller(&format!("fwl{}", text.len()), text)).unwrap();
        let mut i = started(&fmu);
        i.set_real(&[vr(&fmu, "q")], &[q]).unwrap();
        let mut o = [0.0];
        i.get_real(&[vr(&fmu, "eta")], &mut o).unwrap();
        o[0]
    };
    // Double precision: eta = 0.12 q.
    assert_eq!(read(base, 1.0), 0.12);
    // 4-bit coefficients over [-0.125, 0.125) (the smallest power-of-two
    // range holding 0.12): q_c = 1/64, so -0.12 is stored as -0.125; the
    // 12-bit accumulator over [-0.5, 0.5) holds 0.125 exactly.
    let fwl = format!("{base}\n[arithmetic]\ncoefficient_bits = 4\naccumulator_bits = 12\n");
    assert_eq!(read(&fwl, 1.0), 0.125);
    // 0.125 * 0.3 = 0.0375 is rounded to the accumulator's 1/4096 grid.
    assert_eq!(read(&fwl, 0.3), (0.0375f64 * 4096.0).round() / 4096.0);
    assert_eq!(
        rejected("c", &format!("{}\n[arithmetic]\ncoefficient_bits = 8\naccumulator_bits = 12\n", base.replace(", min = -0.5, max = 0.5", ""))),
        "arithmetic.accumulator_bits: a fixed-point accumulator needs finite min and max limits on every output"
    );
}

#[test]
fn non_finite_inputs_are_refused_by_name_and_change_nothing() {
    for (file, input) in [
        (fmu_dir().join("ADC.fmu"), "q"),
        (fmu_dir().join("MultirateController.fmu"), "eta_cmd"),
    ] {
        let fmu = Fmu::open(&file).unwrap();
        let mut i = started(&fmu);
        let v = vr(&fmu, input);
        i.set_real(&[v], &[0.25]).unwrap();
        let e = i.set_real(&[v], &[f64::NAN]).unwrap_err();
        assert_eq!(
            e.log.last().unwrap().message,
            format!(
                "fmi2SetReal: '{input}' would be set to NaN, which is not a number; nothing was set"
            )
        );
        let mut x = [0.0];
        i.get_real(&[v], &mut x).unwrap();
        assert_eq!(x[0], 0.25);
    }
}
