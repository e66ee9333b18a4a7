//! The FMU binary of `fmu-controller`: the FMI 2.0 Co-Simulation API for
//! `fmu_controller::model::MultirateController`, and nothing else.

fmi2::export_fmu!(fmu_controller::model::MultirateController);
