//! The Stimulus FMU through the C ABI: every kind of signal at the
//! communication points against its definition, switches exact in ticks,
//! parameters, state round trips, fmpy validate, and the configuration
//! errors with their full text.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use fmu_stimulus::config::StimulusConfig;
use integration_tests::{fmu_binaries, run_python, scratch};
use master::import::{Fmu, Instance};

const ALL_KINDS: &str = r#"
name = "Signals"
step = 0.001
[[signals]]
name = "c"
kind = "constant"
value = 2.5
unit = "N"
[[signals]]
name = "s"
kind = "step"
start = 0.25
amplitude = -1.5
offset = 0.5
unit = "rad"
display_unit = "deg"
[[signals]]
name = "p"
kind = "pulse"
start = 0.1
width = 0.05
amplitude = 3.0
[[signals]]
name = "d"
kind = "doublet"
start = 0.2
width = 0.1
amplitude = 0.1
[[signals]]
name = "r"
kind = "ramp"
start = 0.1
end = 0.3
slope = 2.0
unit = "m/s"
[[signals]]
name = "sn"
kind = "sine"
amplitude = 0.5
frequency = 2.0
phase = 0.25
start = 0.05
[[signals]]
name = "lin"
kind = "table"
points = [[0.0, 1.0], [0.2, 3.0], [0.2, -1.0], [0.4, 0.0]]
[[signals]]
name = "held"
kind = "table"
interpolation = "hold"
points = [[0.1, 1.0], [0.3, 2.0]]
"#;

fn package(name: &str, text: &str) -> Result<PathBuf, String> {
    let dir = scratch(&format!("stim-{name}"));
    let cfg = dir.join("s.toml");
    std::fs::write(&cfg, text).unwrap();
    packaging::package_stimulus(
        Some(&cfg),
        StimulusConfig::default(),
        None,
        &fmu_binaries(),
        &dir,
    )
    .map_err(|e| e.to_string())
}

fn reject(name: &str, text: &str) -> String {
    let e = package(name, text).unwrap_err();
    // Drop the scratch path: "<dir>/s.toml: key: reason".
    e.split_once("s.toml: ")
        .map(|(_, r)| r.to_string())
        .unwrap_or(e)
}

fn started(fmu: &Fmu) -> Instance {
    let mut i = fmu.instantiate("s", false).unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

/// Each signal's definition, written out independently of the FMU.
fn expected(name: &str, t: f64) -> f64 {
    use std::f64::consts::PI;
    match name {
        "c" => 2.5,
        "s" => 0.5 + if t >= 0.25 { -1.5 } else { 0.0 },
        "p" => {
            if (0.1..0.15).contains(&t) {
                3.0
            } else {
                0.0
            }
        }
        "d" => {
            if (0.2..0.3).contains(&t) {
                0.1
            } else if (0.3..0.4).contains(&t) {
                -0.1
            } else {
                0.0
            }
        }
        "r" => 2.0 * (t.clamp(0.1, 0.3) - 0.1),
        "sn" => {
            if t < 0.05 {
                0.0
            } else {
                0.5 * (2.0 * PI * 2.0 * (t - 0.05) + 0.25).sin()
            }
        }
        "lin" => {
            if t < 0.2 {
                1.0 + 10.0 * t
            } else if t < 0.4 {
                -1.0 + 5.0 * (t - 0.2)
            } else {
                0.0
            }
        }
        "held" => {
            if t < 0.3 {
                1.0
            } else {
                2.0
            }
        }
        _ => unreachable!(),
    }
}

#[test]
fn every_kind_of_signal_is_exact_at_every_communication_point() {
    let path = package("all", ALL_KINDS).unwrap();
    let fmus = integration_tests::fmu_dir();
    let (step, doublet) = (fmus.join("PilotStep.fmu"), fmus.join("PilotDoublet.fmu"));
    let out = run_python(
        "fmpy_plant.py",
        &[
            "validate",
            path.to_str().unwrap(),
            step.to_str().unwrap(),
            doublet.to_str().unwrap(),
        ],
    );
    assert_eq!(out, "", "fmpy found problems");
    let fmu = Fmu::open(&path).unwrap();
    let names = ["c", "s", "p", "d", "r", "sn", "lin", "held"];
    let vrs: Vec<u32> = names
        .iter()
        .map(|n| integration_tests::vr(&fmu, n))
        .collect();
    let mut i = started(&fmu);
    let h = 0.001;
    let mut y = vec![0.0; names.len()];
    // Accumulated time, as a master keeps it: the switches still fall on
    // their ticks (right-continuous).
    let mut t = 0.0;
    for k in 0..=500 {
        i.get_real(&vrs, &mut y).unwrap();
        let exact_t = k as f64 / 1000.0;
        for (n, v) in names.iter().zip(&y) {
            let want = expected(n, exact_t);
            assert!((v - want).abs() < 1e-12, "{n} at {exact_t}: {v} vs {want}");
        }
        i.do_step(t, h).unwrap();
        t += h;
    }
    // The switch instants themselves: the step at 0.25 shows at 0.25.
    let mut j = started(&fmu);
    j.do_step(0.0, 0.25).unwrap();
    let mut s = [0.0];
    j.get_real(&vrs[1..2], &mut s).unwrap();
    assert_eq!(s[0], -1.0);
    // State round trip: the saved time comes back.
    let saved = j.save_state().unwrap();
    j.do_step(0.25, 0.1).unwrap();
    j.restore_state(&saved).unwrap();
    j.get_real(&vrs[1..2], &mut s).unwrap();
    assert_eq!(s[0], -1.0);
    j.do_step(0.25, 0.05).unwrap();
    let mut p = [0.0];
    j.get_real(&vrs[4..5], &mut p).unwrap();
    assert!((p[0] - 0.4).abs() < 1e-12, "ramp at 0.3: {}", p[0]);
}

#[test]
fn settings_are_parameters_checked_at_initialisation() {
    let path = package("params", ALL_KINDS).unwrap();
    let fmu = Fmu::open(&path).unwrap();
    let vr = |n: &str| integration_tests::vr(&fmu, n);
    let mut i = fmu.instantiate("s", false).unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.set_real(&[vr("d.amplitude"), vr("d.start")], &[0.3, 0.0])
        .unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    let mut y = [0.0];
    i.get_real(&[vr("d")], &mut y).unwrap();
    assert_eq!(y[0], 0.3);
    // A width that is not a whole number of ticks is refused at exit, with
    // the parameter named; the master may correct it and exit again.
    let mut i = fmu.instantiate("s", false).unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.set_real(&[vr("p.width")], &[1.5e-7]).unwrap();
    let e = i.exit_initialization_mode().unwrap_err();
    let msg = &e.log.last().unwrap().message;
    assert!(
        msg.starts_with("fmi2ExitInitializationMode: parameter p.width: 0.00000015 s is not a whole number of ticks of 0.000001 s"),
        "{msg}"
    );
    i.set_real(&[vr("p.width")], &[0.02]).unwrap();
    i.exit_initialization_mode().unwrap();
}

#[test]
fn bad_configurations_name_the_key_and_what_is_accepted() {
    let one = |body: &str| format!("name = \"S\"\n[[signals]]\nname = \"x\"\n{body}\n");
    assert_eq!(
        reject("nokind", &one("value = 1.0")),
        "line 2: missing field `kind`"
    );
    assert_eq!(
        reject("badkind", &one("kind = \"square\"")),
        "line 4: unknown variant `square`, expected one of `constant`, `step`, `pulse`, `doublet`, `ramp`, `sine`, `table`"
    );
    assert_eq!(
        reject(
            "extra",
            &one("kind = \"step\"\namplitude = 1.0\nslope = 2.0")
        ),
        "signals[0].slope: a step signal does not take it (it takes: amplitude, start, offset)"
    );
    assert_eq!(
        reject("missing", &one("kind = \"doublet\"\namplitude = 1.0")),
        "signals[0].width: a doublet signal needs it"
    );
    assert_eq!(
        reject(
            "ticks",
            &one("kind = \"step\"\namplitude = 1.0\nstart = 0.0000005")
        ),
        "signals[0].start: 0.0000005 s is not a whole number of ticks of 0.000001 s"
    );
    assert_eq!(
        reject(
            "negative",
            &one("kind = \"pulse\"\namplitude = 1.0\nwidth = 0.1\nstart = -1.0")
        ),
        "signals[0].start: must not be negative, got -1"
    );
    assert_eq!(
        reject(
            "freq",
            &one("kind = \"sine\"\namplitude = 1.0\nfrequency = 0.0")
        ),
        "signals[0].frequency: must be positive, got 0"
    );
    assert_eq!(
        reject(
            "back",
            &one("kind = \"table\"\npoints = [[0.0, 1.0], [0.5, 2.0], [0.4, 3.0]]")
        ),
        "signals[0].points[2]: time 0.4 s goes back (times must not decrease)"
    );
    assert_eq!(
        reject(
            "thrice",
            &one("kind = \"table\"\npoints = [[0.5, 1.0], [0.5, 2.0], [0.5, 3.0]]")
        ),
        "signals[0].points[2]: time 0.5 s appears three times (a jump takes two points)"
    );
    assert_eq!(
        reject("empty", &one("kind = \"table\"\npoints = []")),
        "signals[0].points: a table needs at least one point"
    );
    assert_eq!(
        reject("interp", &one("kind = \"step\"\namplitude = 1.0\ninterpolation = \"hold\"")),
        "signals[0].interpolation: a step signal does not take it (it takes: amplitude, start, offset)"
    );
    assert_eq!(
        reject(
            "end",
            &one("kind = \"ramp\"\nslope = 1.0\nstart = 1.0\nend = 0.5")
        ),
        "signals[0].end: 0.5 s is before start 1 s"
    );
    assert!(reject(
        "unit",
        &one("kind = \"constant\"\nvalue = 1.0\nunit = \"parsec\"")
    )
    .starts_with("signals[0].unit: 'parsec' is not a known unit"));
    assert_eq!(
        reject("dup", "name = \"S\"\n[[signals]]\nname = \"x\"\nkind = \"constant\"\nvalue = 1.0\n[[signals]]\nname = \"x\"\nkind = \"constant\"\nvalue = 2.0\n"),
        "signals[1].name: duplicate signal name 'x'"
    );
    assert_eq!(
        reject("none", "name = \"S\"\nsignals = []\n"),
        "signals: at least one signal is needed"
    );
}
