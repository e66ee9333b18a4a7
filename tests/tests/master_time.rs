//! Time as real masters hand it to our FMUs, through the C ABI: doubles
//! accumulated over many steps, `t_k = k h`, integer nanoseconds turned
//! into seconds, and the closing sliver step. The sampled FMUs (ADC, DAC,
//! controller) count integer ticks, so every one of these sequences must
//! give outputs bit-identical to the exact-tick sequence; what is really
//! wrong (a step of half a tick, a communication point that is not the
//! FMU's time, NaN, h <= 0) is refused with fmi2Error and a log line.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::types::fmi2Status;
use integration_tests::fmu_dir;
use master::import::{Fmu, Instance};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// One FMU with its Real inputs and every output (Real and Integer).
struct Subject {
    fmu: Fmu,
    inputs: Vec<u32>,
    real_out: Vec<u32>,
    int_out: Vec<u32>,
}

impl Subject {
    fn open(name: &str) -> Subject {
        use fmi2::description::{BaseType, Causality};
        let fmu = Fmu::open(&fmu_dir().join(format!("{name}.fmu"))).unwrap();
        let pick = |c: Causality, b: BaseType| -> Vec<u32> {
            fmu.description
                .model_variables
                .iter()
                .filter(|v| v.causality == c && v.kind.base_type() == b)
                .map(|v| v.value_reference)
                .collect()
        };
        Subject {
            inputs: pick(Causality::Input, BaseType::Real),
            real_out: pick(Causality::Output, BaseType::Real),
            int_out: pick(Causality::Output, BaseType::Integer),
            fmu,
        }
    }

    fn start(&self, start: f64) -> Instance {
        let mut i = self.fmu.instantiate("x", false).unwrap();
        i.setup_experiment(start, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i
    }

    /// Runs the communication points `points` (the first is the start):
    /// before each step the inputs get a value that depends only on the
    /// time (in whole 1/8 ms, so drift and slivers do not change it), then
    /// every output is read (bit patterns).
    fn run(&self, points: &[f64]) -> Vec<Vec<u64>> {
        let mut inst = self.start(points[0]);
        let mut rows = Vec::with_capacity(points.len());
        let mut r = vec![0.0; self.real_out.len()];
        let mut n = vec![0; self.int_out.len()];
        for k in 0..points.len() {
            let at = ((points[k] - points[0]) * 8000.0).round();
            let u: Vec<f64> = (0..self.inputs.len())
                .map(|j| 0.3 * (at * 0.37 + j as f64).sin())
                .collect();
            inst.set_real(&self.inputs, &u).unwrap();
            inst.get_real(&self.real_out, &mut r).unwrap();
            inst.get_integer(&self.int_out, &mut n).unwrap();
            rows.push(
                r.iter()
                    .map(|x| x.to_bits())
                    .chain(n.iter().map(|&c| c as u64))
                    .collect(),
            );
            if k + 1 < points.len() {
                let (t, h) = (points[k], points[k + 1] - points[k]);
                inst.do_step(t, h)
                    .unwrap_or_else(|e| panic!("step {k} at t = {t}, h = {h}: {e}"));
            }
        }
        rows
    }
}

fn first_difference(a: &[Vec<u64>], b: &[Vec<u64>]) -> Option<usize> {
    (0..a.len().max(b.len())).find(|&k| a.get(k) != b.get(k))
}

/// Two runs equal bit for bit prove something only if the outputs move:
/// a run whose outputs never change would equal any other.
fn assert_moves(rows: &[Vec<u64>], what: &str) {
    assert!(
        rows.windows(2).any(|w| w[0] != w[1]),
        "{what}: the outputs never change, so equal runs would prove nothing"
    );
}

const SAMPLED: [&str; 4] = ["ADC", "DAC", "MultirateController", "PilotDoublet"];

/// Exact points: start + k h computed once per point.
fn exact(start: f64, h: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| start + k as f64 * h).collect()
}

/// A master's accumulated time: t += h, with `jitter` ulps of extra error
/// per step in a pattern given by `seed`.
fn accumulated(start: f64, h: f64, n: usize, jitter: u32, seed: u64) -> Vec<f64> {
    let mut t = start;
    let mut out = vec![t];
    let mut s = seed;
    for _ in 0..n {
        t += h;
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let ulps = (s >> 33) as i64 % (2 * jitter as i64 + 1) - jitter as i64;
        t = f64::from_bits((t.to_bits() as i64 + ulps) as u64);
        out.push(t);
    }
    out
}

#[test]
fn drifting_sequences_give_bit_identical_outputs() {
    let subjects: Vec<Subject> = SAMPLED.iter().map(|n| Subject::open(n)).collect();
    // A fixed seed: the same 64 cases on every run and machine, so a
    // failure is reproduced by running the test again.
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 64,
            ..Config::default()
        },
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    );
    // Step sizes that hold every sample instant of the F-4E converters and
    // law (whole divisors of 12.5 ms), starts from 0 to a day in, and a few
    // ulps of extra error per step on top of the accumulation's own.
    let steps = prop::sample::select(vec![0.0005, 0.00125, 0.0025, 0.003125, 0.0125]);
    runner
        .run(
            &(
                steps,
                prop::sample::select(vec![0.0, 1.0, 3600.0, 86400.0]),
                0u32..8,
                any::<u64>(),
            ),
            |(h, start, jitter, seed)| {
                // 1.2 s: past the pilot doublet's switch at 1 s (before it
                // the pilot's output is constant and would prove nothing).
                let n = (1.2 / h) as usize;
                for s in &subjects {
                    let want = s.run(&exact(start, h, n));
                    assert_moves(&want, &s.fmu.description.model_name);
                    let got = s.run(&accumulated(start, h, n, jitter, seed));
                    prop_assert!(
                        want == got,
                        "{}: h {} start {}: first difference at point {:?}",
                        s.fmu.description.model_name,
                        h,
                        start,
                        first_difference(&want, &got)
                    );
                }
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn a_million_accumulated_steps_then_the_closing_sliver() {
    // OMSimulator's sequence: t += h from 0 with h = 12.5 ms, then a sliver
    // step to the stop time: after 800 steps the accumulated time is
    // 9.999999999999966 and the sliver 3.4e-14 s.
    let h = 0.0125;
    let n = 800;
    let mut pts = accumulated(0.0, h, n, 0, 0);
    assert_eq!(pts[n], 9.999999999999966);
    pts.push(10.0);
    for name in SAMPLED {
        let s = Subject::open(name);
        let got = s.run(&pts);
        let mut want = s.run(&exact(0.0, h, n));
        assert_moves(&want, name);
        // The sliver covers no tick: the outputs after it are those before.
        want.push(want[n].clone());
        assert!(
            got == want,
            "{name}: first difference at {:?}",
            first_difference(&want, &got)
        );
    }
    // A longer run: 10^6 steps of 12.5 ms from 0 (12 500 s, where the
    // accumulated time has drifted by 0.17 tick) for the ADC.
    let s = Subject::open("ADC");
    let n = 1_000_000;
    let h = 0.0125;
    let acc = accumulated(0.0, h, n, 0, 0);
    assert!((acc[n] - 12_500.0).abs() > 1e-7, "the accumulation drifts");
    let (got, want) = (s.run(&acc), s.run(&exact(0.0, h, n)));
    assert_moves(&want, "ADC");
    assert!(got == want, "ADC over 10^6 accumulated steps");
    // The plant takes the sliver too, and ends where the exact grid does:
    // its steps are the master's differences, a few ulps from 12.5 ms,
    // and the 3.4e-14 s sliver moves its state by about 1e-14 of its size.
    let plant = Subject::open("Aircraft");
    let mut p = accumulated(0.0, 0.0125, 800, 0, 0);
    p.push(10.0);
    let got = plant.run(&p);
    let want = plant.run(&exact(0.0, 0.0125, 800));
    assert_moves(&want, "Aircraft");
    let (last, end) = (&got[got.len() - 1], &want[want.len() - 1]);
    for (a, b) in last.iter().zip(end) {
        let (a, b) = (f64::from_bits(*a), f64::from_bits(*b));
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1e-6),
            "the plant after the sliver: {a} against {b} on the exact grid"
        );
    }
}

#[test]
fn nanosecond_grids_give_bit_identical_outputs() {
    // libcosim keeps time in integer nanoseconds and converts each point
    // and step to seconds: t = ns * 1e-9, h = dns * 1e-9.
    let dns: i64 = 2_500_000;
    for name in SAMPLED {
        let s = Subject::open(name);
        let pts: Vec<f64> = (0..=400).map(|k| (k * dns) as f64 * 1e-9).collect();
        let (got, want) = (s.run(&pts), s.run(&exact(0.0, 0.0025, 400)));
        assert_moves(&want, name);
        assert!(
            got == want,
            "{name}: first difference at {:?}",
            first_difference(&want, &got)
        );
    }
}

#[test]
fn what_is_really_wrong_is_refused_with_a_log_line() {
    for name in SAMPLED {
        let s = Subject::open(name);
        let mut i = s.start(0.0);
        i.do_step(0.0, 0.0125).unwrap();
        let refuse = |i: &mut Instance, t: f64, h: f64| {
            let e = i.do_step(t, h).unwrap_err();
            assert_eq!(e.status, fmi2Status::fmi2Error, "{name}");
            e.log.last().map(|l| l.message.clone()).unwrap_or_default()
        };
        // Half a tick: neither the size nor the end is a tick.
        let msg = refuse(&mut i, 0.0125, 1.5e-6);
        assert!(
            msg.starts_with("fmi2DoStep at t = 0.0125: communicationStepSize: 0.0000015 s is not a whole number of ticks of 0.000001 s"),
            "{name}: {msg}"
        );
        // A refused step changes nothing (the model failure moved the
        // instance to the error state, as FMI 2.0 asks; a fresh one goes on).
        let mut i = s.start(0.0);
        i.do_step(0.0, 0.0125).unwrap();
        // A communication point that is not the FMU's time.
        assert_eq!(
            refuse(&mut i, 0.0135, 0.0125),
            "fmi2DoStep: currentCommunicationPoint 0.0135 does not match the FMU's time 0.0125"
        );
        assert_eq!(
            refuse(&mut i, f64::NAN, 0.0125),
            "fmi2DoStep: currentCommunicationPoint NaN does not match the FMU's time 0.0125"
        );
        for h in [0.0, -0.0125, f64::NAN] {
            assert_eq!(
                refuse(&mut i, 0.0125, h),
                format!("fmi2DoStep: communicationStepSize {h} must be positive and finite")
            );
        }
        // The instance was left as it was: it steps on.
        i.do_step(0.0125, 0.0125).unwrap();
    }
}
