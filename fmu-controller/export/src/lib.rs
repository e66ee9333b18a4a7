//! The FMU binary of `fmu-controller`: FMI 2.0 and FMI 3.0: the Co-Simulation API for
//! `fmu_controller::model::MultirateController`, and nothing else.

fmi_export::export_fmu!(fmu_controller::model::MultirateController);
