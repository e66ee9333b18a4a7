//! The FMU binary of `fmu-zoh-quantiser`: FMI 2.0 and FMI 3.0: the Co-Simulation API for
//! `fmu_zoh_quantiser::model::ZohQuantiser`, and nothing else.

fmi_export::export_fmu!(fmu_zoh_quantiser::model::ZohQuantiser);
