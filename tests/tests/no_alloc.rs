//! fmi2DoStep allocates nothing after the first step of a given size, for
//! all three FMU models, under a counting global allocator; the models are
//! driven through the trait the export layer calls.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::alloc::{GlobalAlloc, Layout, System};

use fmi2::Model;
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
