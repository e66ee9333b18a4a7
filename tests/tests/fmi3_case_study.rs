//! The case study with FMI 3.0 clocks: every converter and law of the
//! study packaged as FMI 3.0 declares its sample instants as periodic
//! input clocks, our master runs them in Event Mode (tick by tick, with
//! fmi3SetClock and fmi3UpdateDiscreteStates), and every run of the study
//! (three laws, ideal and 8, 10 and 12-bit converters, step and doublet)
//! equals the FMI 2.0 tick-counting run bit for bit at every
//! communication point, and so does each run with the law through
//! Scheduled Execution (its rate groups' partitions activated at their
//! ticks in priority order); so the study's measures, which its own test
//! checks against the sampled-data theory, are the same numbers.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use dfc::case_study::{package_as, run, simulate, simulate_with, BITS, LAWS};
use integration_tests::{fmu_binaries, scratch};
use packaging::Standard;

fn description(path: &std::path::Path) -> fmi2::ModelDescription {
    master::import::Fmu::open(path).unwrap().description.clone()
}

#[test]
fn every_case_study_run_with_clocked_fmi3_fmus_equals_the_fmi2_run_bit_for_bit() {
    let dir = scratch("fmi3-case-study");
    let (v2, v3) = (dir.join("v2"), dir.join("v3"));
    package_as(Standard::Fmi2, &fmu_binaries(), &v2).unwrap();
    let files = package_as(Standard::Fmi3, &fmu_binaries(), &v3).unwrap();
    assert_eq!(files.len(), 1 + 3 * (1 + 2 * 4));

    // The clocks each FMU declares: the converters one per distinct
    // (period, offset) of their channels, the laws one per rate group's
    // period (fastest first, priority 0); the aircraft none.
    for f in &files {
        let d = description(f);
        let name = f.file_stem().unwrap().to_string_lossy().into_owned();
        let clocks: Vec<(String, Option<f64>, f64, Option<u32>)> = d
            .clocks
            .clocks
            .iter()
            .map(|c| {
                (
                    c.name.clone(),
                    c.timing.interval(),
                    c.timing.shift(),
                    c.priority,
                )
            })
            .collect();
        let has_event_mode = d.co_simulation.as_ref().unwrap().has_event_mode;
        let want: Vec<(&str, f64, Option<u32>)> = match name.as_str() {
            "Aircraft" => vec![],
            "Law_multirate" => vec![
                ("stability_augmentation.clock", 0.0125, Some(0)),
                ("decoupling.clock", 0.05, Some(1)),
            ],
            "Law_uni12" => vec![("stability_augmentation_decoupling.clock", 0.0125, Some(0))],
            "Law_uni50" => vec![("stability_augmentation_decoupling.clock", 0.05, Some(0))],
            n if n.starts_with("ADC_multirate") => {
                vec![
                    ("sample_50000us", 0.05, None),
                    ("sample_12500us", 0.0125, None),
                ]
            }
            n if n.starts_with("DAC_multirate") => {
                vec![
                    ("sample_12500us", 0.0125, None),
                    ("sample_50000us", 0.05, None),
                ]
            }
            n if n.contains("_uni12_") => vec![("sample_12500us", 0.0125, None)],
            n if n.contains("_uni50_") => vec![("sample_50000us", 0.05, None)],
            n => panic!("unexpected FMU {n}"),
        };
        let want: Vec<(String, Option<f64>, f64, Option<u32>)> = want
            .into_iter()
            .map(|(n, i, p)| (n.to_string(), Some(i), 0.0, p))
            .collect();
        assert_eq!(clocks, want, "{name}");
        assert_eq!(has_event_mode, !want.is_empty(), "{name}");
    }

    for law in &LAWS {
        for bits in BITS {
            for (doublet, stop) in [(false, 1.0), (true, 2.5)] {
                let a = simulate(&v2, law, bits, doublet, stop).unwrap();
                let clocked = simulate(&v3, law, bits, doublet, stop).unwrap();
                let scheduled = simulate_with(&v3, law, bits, doublet, stop, true).unwrap();
                for (how, b) in [("clocked", clocked), ("scheduled", scheduled)] {
                    let what = format!("{} {bits:?} doublet={doublet} {how}", law.name);
                    assert_eq!(a.columns, b.columns, "{what}");
                    assert!(a.rows.len() > 1000, "{what}: {} rows", a.rows.len());
                    assert_eq!(a.rows.len(), b.rows.len(), "{what}");
                    for (k, (x, y)) in a.rows.iter().zip(&b.rows).enumerate() {
                        let bits_x: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
                        let bits_y: Vec<u64> = y.iter().map(|v| v.to_bits()).collect();
                        assert!(bits_x == bits_y, "{what}: row {k}: {x:?} against {y:?}");
                    }
                }
            }
        }
    }

    // The whole study's measures (peak and ripple of q, the doublet's
    // residual) are the FMI 2.0 study's.
    let s2 = run(&v2, &dir.join("out2"), (0.2, 2.5)).unwrap();
    let s3 = run(&v3, &dir.join("out3"), (0.2, 2.5)).unwrap();
    assert_eq!(s2.results.len(), 24);
    let measures = |s: &dfc::case_study::Study| -> Vec<(String, Option<u32>, &str, u64, u64)> {
        s.results
            .iter()
            .map(|r| {
                (
                    r.law.clone(),
                    r.bits,
                    r.input,
                    r.peak_q.to_bits(),
                    r.ripple_q.to_bits(),
                )
            })
            .collect()
    };
    assert_eq!(measures(&s2), measures(&s3));
}

/// Each clocked variable's name with its clocks' intervals, s.
fn clocked_intervals(d: &fmi2::ModelDescription) -> Vec<(String, Vec<f64>)> {
    d.clocks
        .clocked
        .iter()
        .map(|c| {
            let name = d.model_variables[c.first as usize - 1].name.clone();
            let intervals = c
                .clocks
                .iter()
                .map(|&vr| {
                    d.clocks
                        .by_reference(vr)
                        .unwrap()
                        .timing
                        .interval()
                        .unwrap()
                })
                .collect();
            (name, intervals)
        })
        .collect()
}

#[test]
fn the_packaged_clocks_are_the_sampling_policy_dfc_design_policy_proposes() {
    let (ok, out, err) = integration_tests::dfc(&[
        "design",
        "policy",
        "--out",
        scratch("fmi3-policy").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    // "- every 0.0125 s: w, q, eta" and so on.
    let mut policy = std::collections::BTreeMap::new();
    for line in out.lines().filter_map(|l| l.strip_prefix("- every ")) {
        let (period, names) = line.split_once(" s: ").unwrap();
        for n in names.split(", ") {
            policy.insert(n.to_string(), period.parse::<f64>().unwrap());
        }
    }
    assert_eq!(policy.len(), 6, "{out}");
    assert!(
        out.contains("Proposed policy, base period 0.0125 s:"),
        "{out}"
    );
    let dir = integration_tests::fmu_dir().join("fmi3");
    // The converters: each channel's input, held output and code are
    // clocked by one clock, ticking at the channel's policy period.
    for (fmu, channels) in [
        ("ADC", &["u", "w", "q", "theta"][..]),
        ("DAC", &["eta", "thrust"][..]),
    ] {
        let d = description(&dir.join(format!("{fmu}.fmu")));
        let clocked = clocked_intervals(&d);
        for ch in channels {
            let period = policy[*ch];
            for name in [ch.to_string(), format!("{ch}_out"), format!("{ch}_code")] {
                let found = clocked.iter().find(|(n, _)| *n == name);
                assert_eq!(
                    found.map(|(_, i)| i.clone()),
                    Some(vec![period]),
                    "{fmu}.{name}"
                );
            }
        }
    }
    // The law: its clocks tick at the base period and at the slow
    // multiple, the policy's two periods.
    let d = description(&dir.join("MultirateController.fmu"));
    let mut periods: Vec<f64> = policy.values().copied().collect();
    periods.sort_by(f64::total_cmp);
    periods.dedup();
    let clocks: Vec<f64> = d
        .clocks
        .clocks
        .iter()
        .map(|c| c.timing.interval().unwrap())
        .collect();
    assert_eq!(clocks, periods);
}
