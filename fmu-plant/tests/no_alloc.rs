//! fmi2DoStep allocates nothing after the first step of a given size: the
//! model is driven through the same trait the export layer calls, under a
//! counting global allocator.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fmi2::Model;
use fmu_plant::config::PlantConfig;
use fmu_plant::Aircraft;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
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

fn steps_allocate(config: &PlantConfig) -> usize {
    let plant = config.validate("<test>").unwrap();
    let (mut m, _) = Aircraft::new(&plant);
    m.exit_initialization().unwrap();
    m.set_real(0, 0.01);
    m.do_step(0.0, 0.0005).unwrap();
    m.do_step(0.0005, 0.0125).unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut t = 0.0125;
    for k in 0..1000 {
        m.do_step(t, if k % 2 == 0 { 0.0005 } else { 0.0125 })
            .unwrap();
        t += 0.01;
    }
    ALLOCATIONS.load(Ordering::Relaxed) - before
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
