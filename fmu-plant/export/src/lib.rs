//! The FMU binary of `fmu-plant`: the FMI 2.0 Co-Simulation and Model
//! Exchange API for `fmu_plant::model::Aircraft`, and nothing else.

fmi2::export_fmu!(fmu_plant::model::Aircraft, model_exchange);
