//! Model Exchange through the importer: the ten ME functions, resolved
//! when a binary exports them all, and safe calls on an [`Instance`]
//! created with [`Fmu::instantiate_model_exchange`]. The master's own
//! runner ([`crate::me`]) drives them; users and tests may drive an
//! integrator of their own.

use super::*;

// Raw access to the C interface, for the ABI tests that call the
// functions directly; hidden from the documentation and outside the
// supported API (no semver promise).
#[doc(hidden)]
/// The ten Model Exchange functions of one binary.
#[allow(missing_docs)]
pub struct MeApi {
    pub enter_event_mode: fmi2ComponentOnlyTYPE,
    pub new_discrete_states: fmi2NewDiscreteStatesTYPE,
    pub enter_continuous_time_mode: fmi2ComponentOnlyTYPE,
    pub completed_integrator_step: fmi2CompletedIntegratorStepTYPE,
    pub set_time: fmi2SetTimeTYPE,
    pub set_continuous_states: fmi2SetContinuousStatesTYPE,
    pub get_derivatives: fmi2GetRealsTYPE,
    pub get_event_indicators: fmi2GetRealsTYPE,
    pub get_continuous_states: fmi2GetRealsTYPE,
    pub get_nominals_of_continuous_states: fmi2GetRealsTYPE,
}

impl MeApi {
    /// Resolves the ten functions, or `None` when any is missing.
    pub(crate) fn load(lib: &libloading::Library) -> Option<MeApi> {
        macro_rules! sym {
            ($name:literal) => {{
                // SAFETY: looked up by its official name and taken at its
                // official type (fmi2FunctionTypes.h).
                let s = unsafe { lib.get(concat!($name, "\0").as_bytes()) }.ok()?;
                *s
            }};
        }
        Some(MeApi {
            enter_event_mode: sym!("fmi2EnterEventMode"),
            new_discrete_states: sym!("fmi2NewDiscreteStates"),
            enter_continuous_time_mode: sym!("fmi2EnterContinuousTimeMode"),
            completed_integrator_step: sym!("fmi2CompletedIntegratorStep"),
            set_time: sym!("fmi2SetTime"),
            set_continuous_states: sym!("fmi2SetContinuousStates"),
            get_derivatives: sym!("fmi2GetDerivatives"),
            get_event_indicators: sym!("fmi2GetEventIndicators"),
            get_continuous_states: sym!("fmi2GetContinuousStates"),
            get_nominals_of_continuous_states: sym!("fmi2GetNominalsOfContinuousStates"),
        })
    }
}

/// What `fmi2NewDiscreteStates` reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventInfo {
    /// Another event iteration is needed.
    pub new_discrete_states_needed: bool,
    /// The FMU asks to stop.
    pub terminate_simulation: bool,
    /// The state nominals changed.
    pub nominals_changed: bool,
    /// The state values changed.
    pub values_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

impl Fmu {
    /// Instantiates as Model Exchange. The description must declare
    /// ModelExchange; when it declares Co-Simulation too, with the same
    /// model identifier (the binary loaded is the Co-Simulation one); and
    /// the binary must export the ten ME functions.
    pub fn instantiate_model_exchange(
        &self,
        name: &str,
        logging: bool,
    ) -> Result<Instance, ImportError> {
        let reason = match (
            &self.description.model_exchange,
            &self.description.co_simulation,
        ) {
            (None, _) => Some("the description declares no ModelExchange".to_string()),
            (Some(me), Some(cs)) if me.model_identifier != cs.model_identifier => Some(format!(
                "its ModelExchange identifier '{}' differs from the Co-Simulation one '{}'",
                me.model_identifier, cs.model_identifier
            )),
            _ if self.api.me.is_none() => {
                Some("the binary does not export the ten Model Exchange functions".to_string())
            }
            _ => None,
        };
        if let Some(reason) = reason {
            return Err(ImportError::NoModelExchange {
                file: self.file.clone(),
                reason,
            });
        }
        self.instantiate_as(
            name,
            &self.description.guid,
            super::v3::Kind::ModelExchange,
            logging,
        )
    }
}

impl Instance {
    /// The ME functions, or the error of calling one on a binary that
    /// lacks them.
    fn me(&self, function: &'static str) -> Result<&MeApi, CallError> {
        super::instance::optional(self.api.me.as_ref(), function)
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.me("fmi2EnterEventMode")?.enter_event_mode)(self.c) };
        self.check("fmi2EnterEventMode", s)
    }

    /// `fmi2NewDiscreteStates`.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, CallError> {
        let mut info = fmi2EventInfo::default();
        // SAFETY: `info` is valid for the write.
        let s =
            unsafe { (self.me("fmi2NewDiscreteStates")?.new_discrete_states)(self.c, &mut info) };
        self.check("fmi2NewDiscreteStates", s)?;
        Ok(EventInfo {
            new_discrete_states_needed: info.newDiscreteStatesNeeded != fmi2False,
            terminate_simulation: info.terminateSimulation != fmi2False,
            nominals_changed: info.nominalsOfContinuousStatesChanged != fmi2False,
            values_changed: info.valuesOfContinuousStatesChanged != fmi2False,
            next_event_time: (info.nextEventTimeDefined != fmi2False).then_some(info.nextEventTime),
        })
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe {
            (self
                .me("fmi2EnterContinuousTimeMode")?
                .enter_continuous_time_mode)(self.c)
        };
        self.check("fmi2EnterContinuousTimeMode", s)
    }

    /// `fmi2CompletedIntegratorStep`: `(enter event mode, terminate)`.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), CallError> {
        let (mut event, mut stop) = (fmi2False, fmi2False);
        // SAFETY: both out-pointers are valid for the write.
        let s = unsafe {
            (self
                .me("fmi2CompletedIntegratorStep")?
                .completed_integrator_step)(self.c, fmi2True, &mut event, &mut stop)
        };
        self.check("fmi2CompletedIntegratorStep", s)?;
        Ok((event != fmi2False, stop != fmi2False))
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.me("fmi2SetTime")?.set_time)(self.c, t) };
        self.check("fmi2SetTime", s)
    }

    /// `fmi2SetContinuousStates` with `nx = x.len()`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), CallError> {
        // SAFETY: `x` has `x.len()` readable entries.
        let s = unsafe {
            (self.me("fmi2SetContinuousStates")?.set_continuous_states)(self.c, x.as_ptr(), x.len())
        };
        self.check("fmi2SetContinuousStates", s)
    }

    /// `fmi2GetDerivatives` with `nx = dx.len()`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), CallError> {
        // SAFETY: `dx` has `dx.len()` writable entries.
        let s = unsafe {
            (self.me("fmi2GetDerivatives")?.get_derivatives)(self.c, dx.as_mut_ptr(), dx.len())
        };
        self.check("fmi2GetDerivatives", s)
    }

    /// `fmi2GetEventIndicators` with `ni = z.len()`.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), CallError> {
        // SAFETY: `z` has `z.len()` writable entries.
        let s = unsafe {
            (self.me("fmi2GetEventIndicators")?.get_event_indicators)(
                self.c,
                z.as_mut_ptr(),
                z.len(),
            )
        };
        self.check("fmi2GetEventIndicators", s)
    }

    /// `fmi2GetContinuousStates` with `nx = x.len()`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), CallError> {
        // SAFETY: `x` has `x.len()` writable entries.
        let s = unsafe {
            (self.me("fmi2GetContinuousStates")?.get_continuous_states)(
                self.c,
                x.as_mut_ptr(),
                x.len(),
            )
        };
        self.check("fmi2GetContinuousStates", s)
    }

    /// `fmi2GetNominalsOfContinuousStates` with `nx = x.len()`.
    pub fn get_nominals_of_continuous_states(&mut self, x: &mut [f64]) -> Result<(), CallError> {
        // SAFETY: `x` has `x.len()` writable entries.
        let s = unsafe {
            (self
                .me("fmi2GetNominalsOfContinuousStates")?
                .get_nominals_of_continuous_states)(self.c, x.as_mut_ptr(), x.len())
        };
        self.check("fmi2GetNominalsOfContinuousStates", s)
    }
}
