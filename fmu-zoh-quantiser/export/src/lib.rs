//! The FMU binary of `fmu-zoh-quantiser`: the FMI 2.0 Co-Simulation API for
//! `fmu_zoh_quantiser::model::ZohQuantiser`, and nothing else.

fmi2::export_fmu!(fmu_zoh_quantiser::model::ZohQuantiser);
