//! The F-4E loop composed in process from the three FMU models (Aircraft,
//! ADC, MultirateController, DAC), stepped in Gauss-Seidel order at every
//! communication point, against the numerical core's closed-loop multirate
//! model: equal at every frame instant to 1e-9 with quantisation off, with
//! and without a one-frame computational delay.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::ModelDescription;
use fmi_export::Model;
use fmu_controller::config::ControllerConfig;
use fmu_controller::MultirateController;
use fmu_plant::config::PlantConfig;
use fmu_plant::Aircraft;
use fmu_zoh_quantiser::config::{Bits, IdealTag, ZohConfig};
use fmu_zoh_quantiser::ZohQuantiser;
use sampled_data::multirate::{simulate_law, ClosedLoopProgram};
use sampled_data::DVector;

fn vr(d: &ModelDescription, name: &str) -> u32 {
    d.model_variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .value_reference
}

struct Loop {
    plant: (Aircraft, ModelDescription),
    adc: (ZohQuantiser, ModelDescription),
    ctrl: (MultirateController, ModelDescription),
    dac: (ZohQuantiser, ModelDescription),
}

fn ideal(mut c: ZohConfig) -> ZohConfig {
    for ch in &mut c.channels {
        ch.bits = Bits::Ideal(IdealTag::None);
    }
    c
}

impl Loop {
    fn new(delay: u32) -> Loop {
        let plant = Aircraft::new(&PlantConfig::default().validate("<test>").unwrap());
        let adc_cfg = ideal(ZohConfig::adc());
        let adc = ZohQuantiser::new(&adc_cfg, adc_cfg.validate("<test>").unwrap());
        let dac_cfg = ideal(ZohConfig::dac());
        let dac = ZohQuantiser::new(&dac_cfg, dac_cfg.validate("<test>").unwrap());
        let mut ccfg = ControllerConfig::default();
        for g in &mut ccfg.groups {
            g.delay = delay;
        }
        for o in &mut ccfg.outputs {
            o.min = None;
            o.max = None;
        }
        let ctrl = MultirateController::new(&ccfg, ccfg.validate("<test>").unwrap());
        let mut l = Loop {
            plant,
            adc,
            ctrl,
            dac,
        };
        l.plant.0.enter_initialization(0.0).unwrap();
        l.adc.0.enter_initialization(0.0).unwrap();
        l.ctrl.0.enter_initialization(0.0).unwrap();
        l.dac.0.enter_initialization(0.0).unwrap();
        l.plant.0.exit_initialization().unwrap();
        l.adc.0.exit_initialization().unwrap();
        l.ctrl.0.exit_initialization().unwrap();
        l.dac.0.exit_initialization().unwrap();
        l
    }

    /// One communication step in Gauss-Seidel order: each FMU's outputs
    /// are read after its inputs of this instant are set.
    fn step(&mut self, t: f64, h: f64, v: [f64; 2]) {
        let states = ["u", "w", "q", "theta"];
        for s in states {
            let y = self.plant.0.get_real(vr(&self.plant.1, s));
            self.adc.0.set_real(vr(&self.adc.1, s), y);
        }
        for s in states {
            let y = self.adc.0.get_real(vr(&self.adc.1, &format!("{s}_out")));
            self.ctrl.0.set_real(vr(&self.ctrl.1, s), y);
        }
        self.ctrl.0.set_real(vr(&self.ctrl.1, "eta_cmd"), v[0]);
        self.ctrl.0.set_real(vr(&self.ctrl.1, "thrust_cmd"), v[1]);
        for s in ["eta", "thrust"] {
            let u = self.ctrl.0.get_real(vr(&self.ctrl.1, s));
            self.dac.0.set_real(vr(&self.dac.1, s), u);
            let held = self.dac.0.get_real(vr(&self.dac.1, &format!("{s}_out")));
            self.plant.0.set_real(vr(&self.plant.1, s), held);
        }
        self.plant.0.do_step(t, h).unwrap();
        self.adc.0.do_step(t, h).unwrap();
        self.ctrl.0.do_step(t, h).unwrap();
        self.dac.0.do_step(t, h).unwrap();
    }

    fn state(&self) -> DVector<f64> {
        self.plant.0.state().clone()
    }
}

fn run(delay: usize) {
    let plant = PlantConfig::default().validate("<test>").unwrap().system;
    let law = integration_tests::f4e_core_law(delay);
    let frames = 200; // 2.5 s
    let v: Vec<DVector<f64>> = (0..frames)
        .map(|k| DVector::from_row_slice(&integration_tests::f4e_command(k)))
        .collect();
    let reference = simulate_law(&plant, &law, &DVector::zeros(4), &v).unwrap();
    let mut lp = Loop::new(delay as u32);
    let sub = 5; // plant and converters stepped at 2.5 ms
    let h = 0.0125 / sub as f64;
    let scale = reference.iter().map(|x| x.amax()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for k in 0..frames {
        for s in 0..sub {
            let t = (k * sub + s) as f64 * h;
            lp.step(t, h, integration_tests::f4e_command(k));
        }
        let err = (lp.state() - &reference[k + 1]).amax() / scale;
        worst = worst.max(err);
    }
    assert!(scale > 1.0, "the loop must respond");
    assert!(worst < 1e-9, "delay {delay}: relative difference {worst:e}");
}

#[test]
fn loop_without_quantisation_equals_the_core_closed_loop() {
    run(0);
    // And the core's stepping agrees with its own program-period model.
    let plant = PlantConfig::default().validate("<test>").unwrap().system;
    let law = integration_tests::f4e_core_law(0);
    let cl = ClosedLoopProgram::new(&plant, &law).unwrap();
    let v: Vec<DVector<f64>> = (0..8)
        .map(|k| DVector::from_row_slice(&integration_tests::f4e_command(k)))
        .collect();
    let states = simulate_law(&plant, &law, &DVector::zeros(4), &v).unwrap();
    let stacked = DVector::from_iterator(8, v[..4].iter().flat_map(|x| x.iter().copied()));
    let x4 = &cl.gamma_cl * stacked;
    assert!((x4 - &states[4]).amax() < 1e-12 * states[4].amax());
}

#[test]
fn loop_with_one_frame_delay_equals_the_delay_augmented_model() {
    run(1);
}
