//! The FMU binary of `fmu-stimulus`: FMI 2.0 and FMI 3.0: the Co-Simulation API for
//! `fmu_stimulus::Stimulus`, and nothing else.

fmi_export::export_fmu!(fmu_stimulus::Stimulus);
