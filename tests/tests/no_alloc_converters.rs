//! fmi2DoStep of the converter and controller models allocates nothing
//! (after the first step), under a counting global allocator; the models
//! are driven through the trait the export layer calls.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fmi2::Model;
use fmu_controller::config::ControllerConfig;
use fmu_controller::MultirateController;
use fmu_zoh_quantiser::config::ZohConfig;
use fmu_zoh_quantiser::ZohQuantiser;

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

fn count(mut step: impl FnMut(usize)) -> usize {
    step(0);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 1..2000 {
        step(k);
    }
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn converter_and_controller_steps_allocate_nothing() {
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
