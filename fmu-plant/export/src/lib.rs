//! The FMU binary of `fmu-plant`: FMI 2.0 and FMI 3.0: the Co-Simulation and Model
//! Exchange API for `fmu_plant::model::Aircraft`, and nothing else.

fmi_export::export_fmu!(fmu_plant::model::Aircraft, model_exchange);
