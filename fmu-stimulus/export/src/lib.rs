//! The FMU binary of `fmu-stimulus`: the FMI 2.0 Co-Simulation API for
//! `fmu_stimulus::Stimulus`, and nothing else.

fmi2::export_fmu!(fmu_stimulus::Stimulus);
