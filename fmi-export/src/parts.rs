//! The descriptions of our FMUs: the parts that differ between them, and
//! what [`Parts::build`] adds that they share.
//!
//! The result is the neutral description data (`fmi2::ModelDescription`):
//! the packager writes it as FMI 2.0 (`to_xml`) and as FMI 3.0
//! (`fmi3::description::to_xml`), and the binary checks the master's GUID
//! or instantiation token against the same `guid`.

/// Log categories this framework uses (declare them in the description).
pub const LOG_ERROR: &str = "logStatusError";
/// Warnings.
pub const LOG_WARNING: &str = "logStatusWarning";
/// Panics and other fatal errors.
pub const LOG_FATAL: &str = "logStatusFatal";
/// Every call, with its arguments (debug logging).
pub const LOG_CALLS: &str = "logCalls";
/// Calls that returned Discard.
pub const LOG_DISCARD: &str = "logStatusDiscard";
/// The standard pseudo-category for all of them.
pub const LOG_ALL: &str = "logAll";

/// The log categories of [`LOG_ERROR`] and friends, for descriptions.
pub fn standard_log_categories() -> Vec<fmi2::description::LogCategory> {
    [
        (
            LOG_ERROR,
            "Calls that failed: the reason, naming the variable or state at fault",
        ),
        (LOG_WARNING, "Calls that succeeded with a warning"),
        (
            LOG_FATAL,
            "Internal failures (a panic) that make the instance unusable",
        ),
        (
            LOG_DISCARD,
            "Calls that returned Discard (a status that is not available)",
        ),
        (LOG_CALLS, "Every call with its arguments (debug logging)"),
        (LOG_ALL, "Every category above"),
    ]
    .into_iter()
    .map(|(n, d)| fmi2::description::LogCategory {
        name: n.to_string(),
        description: Some(d.to_string()),
    })
    .collect()
}

/// The parts of a description that differ between our FMUs; [`Parts::build`]
/// adds what they share (structured names, Co-Simulation with
/// variable steps, FMU state get/set/serialize, no memory callbacks, the
/// standard log categories, initial unknowns = the outputs) and the GUID.
#[derive(Debug, Clone)]
pub struct Parts {
    /// Model name and identifier.
    pub name: String,
    /// Description.
    pub description: Option<String>,
    /// Units used by the variables.
    pub units: Vec<fmi2::description::Unit>,
    /// The variables, in index order.
    pub variables: Vec<fmi2::description::ScalarVariable>,
    /// Every output with its direct dependencies.
    pub outputs: Vec<fmi2::description::Unknown>,
    /// Default stop time.
    pub stop_time: f64,
    /// Default communication step.
    pub step: Option<f64>,
    /// Sample schedules declared for masters (see
    /// [`fmi2::description::Sampling`]).
    pub sampling: Vec<fmi2::description::Sampling>,
    /// Model Exchange beside Co-Simulation, for continuous models.
    pub model_exchange: Option<MeParts>,
    /// FMI 3.0 clocks and the variables they clock (none for most
    /// models): with any, the description declares event mode in
    /// Co-Simulation, and every clocked variable is discrete, as FMI 3.0
    /// requires (so in the FMI 2.0 description too: a sampled input is
    /// read at instants only).
    pub clocks: fmi2::description::clocks::Clocks,
    /// FMI 3.0 Scheduled Execution beside Co-Simulation: each input clock
    /// is a model partition (see [`crate::Model::activate_partition`]).
    pub scheduled_execution: bool,
}

/// What a Model Exchange description adds.
#[derive(Debug, Clone)]
pub struct MeParts {
    /// Every state derivative with its dependencies (ModelStructure).
    pub derivatives: Vec<fmi2::description::Unknown>,
    /// 1-based indices of the states and other calculated variables that
    /// are initial unknowns beside the outputs and derivatives.
    pub initial_unknowns: Vec<u32>,
}

impl Parts {
    /// The complete description, GUID included.
    pub fn build(mut self) -> fmi2::ModelDescription {
        use fmi2::description::{
            CoSimulation, DefaultExperiment, ModelExchange, ModelStructure, Unknown,
        };
        // Initial unknowns: the outputs, and for Model Exchange the states
        // and derivatives, in index order (FMI 2.0, 2.2.8).
        let mut indices: Vec<u32> = self.outputs.iter().map(|u| u.index).collect();
        if let Some(me) = &self.model_exchange {
            indices.extend(me.derivatives.iter().map(|u| u.index));
            indices.extend(&me.initial_unknowns);
        }
        indices.sort_unstable();
        indices.dedup();
        let initial_unknowns = indices
            .into_iter()
            .map(|index| Unknown {
                index,
                dependencies: None,
                dependencies_kind: None,
            })
            .collect();
        let model_exchange = self.model_exchange.as_ref().map(|_| ModelExchange {
            model_identifier: self.name.clone(),
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            ..ModelExchange::default()
        });
        let derivatives = self
            .model_exchange
            .map(|me| me.derivatives)
            .unwrap_or_default();
        let len = self.variables.len();
        for c in &self.clocks.clocked {
            for v in &mut self.variables[c.range(len)] {
                v.variability = fmi2::description::Variability::Discrete;
            }
        }
        let has_event_mode = !self.clocks.is_empty();
        let scheduled_execution =
            self.scheduled_execution
                .then(|| fmi2::description::ScheduledExecution {
                    model_identifier: self.name.clone(),
                    can_get_and_set_fmu_state: true,
                    can_serialize_fmu_state: true,
                    ..Default::default()
                });
        let mut d = fmi2::ModelDescription {
            fmi_version: "2.0".to_string(),
            model_name: self.name.clone(),
            description: self.description,
            generation_tool: Some(format!("dfc packaging {}", env!("CARGO_PKG_VERSION"))),
            variable_naming_convention: Some("structured".to_string()),
            number_of_event_indicators: Some(0),
            model_exchange,
            co_simulation: Some(CoSimulation {
                model_identifier: self.name,
                can_handle_variable_communication_step_size: true,
                can_not_use_memory_management_functions: true,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
                has_event_mode,
                ..CoSimulation::default()
            }),
            scheduled_execution,
            unit_definitions: self.units,
            log_categories: standard_log_categories(),
            default_experiment: Some(DefaultExperiment {
                start_time: Some(0.0),
                stop_time: Some(self.stop_time),
                tolerance: None,
                step_size: self.step,
            }),
            sampling: self.sampling,
            model_variables: self.variables,
            model_structure: ModelStructure {
                outputs: self.outputs,
                derivatives,
                initial_unknowns,
            },
            clocks: self.clocks,
            ..fmi2::ModelDescription::default()
        };
        d.guid = fmi2::description::guid_of(&d);
        d
    }
}

/// Clock number `k` of an FMU (from 0): a periodic input clock that
/// ticks every `interval` s from `shift` s (`intervalVariability`
/// constant, the times as `intervalDecimal` and `shiftDecimal`), with
/// its FMI 3.0 reference.
pub fn periodic_clock(
    k: usize,
    name: String,
    description: String,
    interval: f64,
    shift: f64,
) -> fmi2::description::clocks::Clock {
    use fmi2::description::clocks::{Clock, IntervalVariability, Timing};
    Clock {
        name,
        value_reference: fmi3::refs::clock(k as u32),
        description: Some(description),
        causality: fmi2::description::Causality::Input,
        interval_variability: IntervalVariability::Constant,
        timing: Timing::Decimal {
            interval: Some(interval),
            shift,
        },
        can_be_deactivated: false,
        priority: None,
    }
}

/// The variable at 0-based `position` clocked by the clocks numbered
/// `clocks` (see [`periodic_clock`]).
pub fn clocked(position: usize, clocks: &[usize]) -> fmi2::description::clocks::Clocked {
    fmi2::description::clocks::Clocked {
        first: position as u32 + 1,
        count: 1,
        clocks: clocks
            .iter()
            .map(|&k| fmi3::refs::clock(k as u32))
            .collect(),
    }
}

/// A clock's name from a time: `12500us` for 0.0125 s (whole
/// microseconds), else the time's digits with `p` for the point.
pub fn time_name(seconds: f64) -> String {
    let us = seconds * 1e6;
    if (us - us.round()).abs() <= 1e-6 * us.abs().max(1.0) {
        format!("{}us", us.round() as u64)
    } else {
        format!("{seconds}s").replace('.', "p").replace('-', "m")
    }
}
