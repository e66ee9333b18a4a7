//! fmi2DoStep and output reads allocate nothing after the first step of a
//! given size, for all three FMU models, under a counting global
//! allocator (the models are driven through the trait the export layer
//! calls); nor does the master's communication step on the case study.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::alloc::{GlobalAlloc, Layout, System};

use fmi_export::Model;
use fmu_controller::config::ControllerConfig;
use fmu_controller::MultirateController;
use fmu_plant::config::PlantConfig;
use fmu_plant::Aircraft;
use fmu_zoh_quantiser::config::ZohConfig;
use fmu_zoh_quantiser::ZohQuantiser;

struct Counting;

thread_local! {
    // Per thread, so that tests running in parallel do not count each
    // other's allocations; const-initialised, so reading it never allocates.
    static ALLOCATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count(mut step: impl FnMut(usize)) -> usize {
    step(0);
    let before = allocations();
    for k in 1..2000 {
        step(k);
    }
    allocations() - before
}

#[test]
fn converter_and_controller_steps_allocate_nothing() {
    // The counter sees allocations on this thread.
    let before = allocations();
    let probe = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > before);
    drop(probe);
    let cfg = ZohConfig::adc();
    let (mut adc, _) = ZohQuantiser::new(&cfg, cfg.validate("<test>").unwrap());
    adc.exit_initialization().unwrap();
    let h = 0.0025;
    assert_eq!(
        count(|k| {
            adc.set_real(2, 0.001 * k as f64);
            adc.do_step(k as f64 * h, h).unwrap();
        }),
        0
    );
    let mut ccfg = ControllerConfig::default();
    for g in &mut ccfg.groups {
        g.delay = 2;
    }
    let (mut ctrl, _) = MultirateController::new(&ccfg, ccfg.validate("<test>").unwrap());
    ctrl.exit_initialization().unwrap();
    assert_eq!(
        count(|k| {
            ctrl.set_real(2, 0.001 * k as f64);
            ctrl.do_step(k as f64 * h, h).unwrap();
        }),
        0
    );
}

fn steps_allocate(config: &PlantConfig) -> usize {
    let plant = config.validate("<test>").unwrap();
    let (mut m, _) = Aircraft::new(&plant);
    m.exit_initialization().unwrap();
    m.set_real(0, 0.01);
    m.do_step(0.0, 0.0005).unwrap();
    m.do_step(0.0005, 0.0125).unwrap();
    let before = allocations();
    let mut t = 0.0125;
    for k in 0..1000 {
        m.do_step(t, if k % 2 == 0 { 0.0005 } else { 0.0125 })
            .unwrap();
        t += 0.01;
    }
    allocations() - before
}

#[test]
fn fixed_step_runs_allocate_nothing_after_the_first_step() {
    assert_eq!(steps_allocate(&PlantConfig::default()), 0);
    // Also on the general (more than 8 states) path, and with noise.
    let mut big = PlantConfig::default();
    big.states = (0..10)
        .map(|i| fmu_plant::config::Channel {
            name: format!("s{i}"),
            unit: None,
            display_unit: None,
            base_unit: None,
            description: None,
        })
        .collect();
    big.outputs = big.states.clone();
    big.a = (0..10)
        .map(|i| (0..10).map(|j| if i == j { -1.0 } else { 0.01 }).collect())
        .collect();
    big.b = vec![vec![1.0, 0.0]; 10];
    big.c = (0..10)
        .map(|i| (0..10).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    big.d = vec![vec![0.0, 0.0]; 10];
    big.noise = Some(fmu_plant::config::NoiseConfig {
        b_n: vec![vec![1.0]; 10],
        qc: vec![vec![0.1]],
        seed: 3,
    });
    assert_eq!(steps_allocate(&big), 0);
}

#[test]
fn output_reads_allocate_nothing() {
    // The plant with state outputs (the fast path) and with a general C
    // and D; every Real of each model read at every step.
    let mut general = PlantConfig::default();
    general.c[0][1] = 0.5;
    general.d[0][0] = 0.25;
    for cfg in [PlantConfig::default(), general] {
        let plant = cfg.validate("<test>").unwrap();
        let (mut m, d) = Aircraft::new(&plant);
        m.exit_initialization().unwrap();
        let reals = d.model_variables.len() as u32;
        let mut sink = 0.0;
        assert_eq!(
            count(|k| {
                m.do_step(k as f64 * 0.0005, 0.0005).unwrap();
                for vr in 0..reals {
                    sink += m.get_real(vr);
                }
            }),
            0
        );
        std::hint::black_box(sink);
    }
    let cfg = ZohConfig::adc();
    let (mut adc, _) = ZohQuantiser::new(&cfg, cfg.validate("<test>").unwrap());
    adc.exit_initialization().unwrap();
    let ccfg = ControllerConfig::default();
    let (mut ctrl, _) = MultirateController::new(&ccfg, ccfg.validate("<test>").unwrap());
    ctrl.exit_initialization().unwrap();
    let mut sink = 0.0;
    // 0.0125 s steps: every read falls on a sample instant or a frame,
    // where the outputs are computed live.
    assert_eq!(
        count(|k| {
            for vr in 0..8 {
                sink += adc.get_real(vr) + ctrl.get_real(vr);
            }
            adc.do_step(k as f64 * 0.0125, 0.0125).unwrap();
            ctrl.do_step(k as f64 * 0.0125, 0.0125).unwrap();
        }),
        0
    );
    std::hint::black_box(sink);
}

#[test]
fn writing_result_rows_allocates_nothing_after_the_first() {
    use master::cosim::{CsvSink, Sink};
    let dir = integration_tests::scratch("no-alloc-csv");
    let columns: Vec<String> = (0..23).map(|k| format!("c.v{k}")).collect();
    let mut sink = CsvSink::create(&dir.join("rows.csv")).unwrap();
    sink.header(&columns, &[]).unwrap();
    let mut row: Vec<f64> = (0..24).map(|k| (k as f64 * 0.37).sin() * 1e3).collect();
    let n = count(|k| {
        row[0] = k as f64 * 0.0005;
        row[5] = -1e-9 * k as f64;
        sink.row(&row, &[]).unwrap();
    });
    sink.finish().unwrap();
    assert_eq!(n, 0);
    let text = std::fs::read_to_string(dir.join("rows.csv")).unwrap();
    assert_eq!(text.lines().count(), 2001);
}

#[test]
fn the_masters_communication_step_allocates_nothing() {
    // The FMUs are cdylibs with their own allocator; this counts the
    // master's side of every call: the plan, the batches, status checks.
    let mut opened =
        master::ssp::open(&integration_tests::fmu_dir().join("CaseStudy.ssp")).unwrap();
    let s = &mut opened.system;
    s.initialize(0.0).unwrap();
    let eta = s.input_index("eta_cmd").unwrap();
    let h = 0.0005;
    let n = count(|k| {
        s.set_input(eta, 0.1);
        s.step(k as f64 * h, h, master::cosim::Mode::GaussSeidel)
            .unwrap();
    });
    assert_eq!(n, 0);
}

#[test]
fn a_live_controller_output_equals_the_committed_one_bit_for_bit() {
    // Read at a frame instant, the output is computed from this instant's
    // inputs; after the step it is the held, committed value. Both sums
    // must agree exactly, whatever the inputs.
    let ccfg = ControllerConfig::default();
    let (mut ctrl, d) = MultirateController::new(&ccfg, ccfg.validate("<test>").unwrap());
    ctrl.exit_initialization().unwrap();
    let vr = |name: &str| {
        d.model_variables
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .value_reference
    };
    let inputs: Vec<u32> = ["u", "w", "q", "theta", "eta_cmd", "thrust_cmd"]
        .iter()
        .map(|n| vr(n))
        .collect();
    let outputs = [vr("eta"), vr("thrust")];
    let h = 0.0025; // five steps per 12.5 ms frame
    let mut seed = 12345u64;
    let mut checked = 0;
    for k in 0..400 {
        for &i in &inputs {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ctrl.set_real(i, ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 3.0);
        }
        let live: Vec<f64> = outputs.iter().map(|&o| ctrl.get_real(o)).collect();
        ctrl.do_step(k as f64 * h, h).unwrap();
        if k % 5 == 0 {
            let held: Vec<f64> = outputs.iter().map(|&o| ctrl.get_real(o)).collect();
            assert_eq!(
                live.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                held.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "frame {}",
                k / 5
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 80);
}
