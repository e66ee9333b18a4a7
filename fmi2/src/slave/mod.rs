//! The Co-Simulation slave framework: everything between the C ABI and a
//! safe [`Model`].
//!
//! Layering, outermost first:
//! 1. the export macro ([`crate::export_fmu!`]) emits the 34 `extern "C"`
//!    symbols, each a one-line call into this module;
//! 2. the functions here check pointers, catch panics (a panic becomes
//!    `fmi2Fatal` and a log line, never an unwind across the ABI), and run
//!    the per-instance state machine of FMI 2.0 Co-Simulation;
//! 3. the variable table from the model's [`ModelDescription`] decides which
//!    value references exist and when each may be set, and every value is
//!    checked (finite reals) before any is applied, so a rejected call leaves
//!    the instance exactly as it was;
//! 4. the [`Model`] implementation holds the equations and never sees a raw
//!    pointer.
//!
//! A rejected call (bad argument, wrong state) returns `fmi2Error` with a log
//! line and changes nothing; only a failure inside the model's step or
//! initialisation moves the instance to the error state.

use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::description::{BaseType, Causality, Initial, ModelDescription, Variability};
use crate::types::*;

mod cosim;
mod me;
mod state;
mod values;

pub use cosim::*;
pub use me::*;
pub use state::*;
pub use values::*;

/// What a model gets at instantiation.
#[derive(Debug, Clone)]
pub struct InstantiateContext<'a> {
    /// The instance name the master chose.
    pub instance_name: &'a str,
    /// The FMU's `resources/` folder as a path, when the master gave a
    /// `file:` URI.
    pub resource_dir: Option<PathBuf>,
}

/// A model behind the FMI 2.0 Co-Simulation interface. Implementations
/// contain no `unsafe` and never see a pointer: the framework has checked
/// every value reference (it exists, has this type, may be set now) and
/// every value (reals are finite) before calling a setter.
pub trait Model: Clone + Send + 'static {
    /// Builds a fresh instance from the FMU's resources, with the
    /// description it implements; the framework checks the master's GUID
    /// against `description.guid` and uses its variables for dispatch.
    fn instantiate(ctx: &InstantiateContext) -> Result<(Self, ModelDescription), String>;
    /// Value of a Real variable.
    fn get_real(&self, vr: u32) -> f64;
    /// Sets a Real variable (finite, settable now).
    fn set_real(&mut self, vr: u32, value: f64);
    /// Value of an Integer variable.
    fn get_integer(&self, _vr: u32) -> i32 {
        0
    }
    /// Sets an Integer variable.
    fn set_integer(&mut self, _vr: u32, _value: i32) {}
    /// Value of a Boolean variable.
    fn get_boolean(&self, _vr: u32) -> bool {
        false
    }
    /// Sets a Boolean variable.
    fn set_boolean(&mut self, _vr: u32, _value: bool) {}
    /// Value of a String variable.
    fn get_string(&self, _vr: u32) -> String {
        String::new()
    }
    /// Sets a String variable.
    fn set_string(&mut self, _vr: u32, _value: &str) {}
    /// Called by fmi2EnterInitializationMode with the experiment start time.
    fn enter_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        Ok(())
    }
    /// Called by fmi2ExitInitializationMode: validate the parameters and
    /// compute what the steps need. An error keeps the instance in
    /// initialisation mode so the master can correct the parameters.
    fn exit_initialization(&mut self) -> Result<(), String>;
    /// Advances from `t` to `t + h` (`h > 0`, `t` the current time).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// Appends the model's complete state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds a model from bytes written by [`Model::serialize`], using
    /// `self` for whatever the bytes do not carry (configuration).
    fn deserialize(&self, bytes: &[u8]) -> Result<Self, String>;

    // Model Exchange: a model whose description declares ModelExchange
    // implements these; the framework checks every length and value first.

    /// Whether this instance can run as Model Exchange (called by
    /// fmi2Instantiate with fmi2ModelExchange); the error says why not.
    fn model_exchange(&self) -> Result<(), String> {
        Err("this FMU implements Co-Simulation only".to_string())
    }
    /// The number of continuous states.
    fn continuous_states(&self) -> usize {
        0
    }
    /// Writes the continuous states (`x.len()` is their number).
    fn get_continuous_states(&self, _x: &mut [f64]) {}
    /// Sets the continuous states (finite, their number).
    fn set_continuous_states(&mut self, _x: &[f64]) {}
    /// Writes the state derivatives at the current time, states and inputs.
    fn get_derivatives(&self, _dx: &mut [f64]) {}
    /// Sets the independent variable (finite, not before the last
    /// accepted time).
    fn set_time(&mut self, _t: f64) {}
}

/// The FMI 2.0 Co-Simulation states of one instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// After fmi2Terminate.
    Terminated,
    /// A model failure happened; only reset, free and reads are allowed.
    Error,
    /// A panic happened; only fmi2FreeInstance is allowed.
    Fatal,
    /// Model Exchange: event mode (after initialisation or
    /// fmi2EnterEventMode).
    EventMode,
    /// Model Exchange: continuous-time mode (integration).
    ContinuousTimeMode,
}

impl Phase {
    fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initialization mode",
            Phase::StepComplete => "step complete",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
            Phase::EventMode => "event mode",
            Phase::ContinuousTimeMode => "continuous-time mode",
        }
    }
    fn code(self) -> u8 {
        self as u8
    }
    fn from_code(c: u8) -> Option<Phase> {
        [
            Phase::Instantiated,
            Phase::InitializationMode,
            Phase::StepComplete,
            Phase::Terminated,
            Phase::Error,
            Phase::Fatal,
            Phase::EventMode,
            Phase::ContinuousTimeMode,
        ]
        .get(c as usize)
        .copied()
    }
}

/// What the framework knows of one variable.
#[derive(Debug, Clone)]
struct VarInfo {
    name: String,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
}

impl VarInfo {
    /// Whether the variable may be set in `phase` (FMI 2.0, section 4.2.4).
    #[inline]
    fn settable(&self, phase: Phase) -> bool {
        let exact_or_approx = matches!(self.initial, Some(Initial::Exact) | Some(Initial::Approx));
        let not_constant = self.variability != Variability::Constant;
        match phase {
            Phase::Instantiated => {
                not_constant && (exact_or_approx || self.causality == Causality::Input)
            }
            Phase::InitializationMode => {
                not_constant
                    && (self.initial == Some(Initial::Exact) || self.causality == Causality::Input)
            }
            Phase::StepComplete | Phase::EventMode => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
            }
            // Between events only continuous inputs change.
            Phase::ContinuousTimeMode => {
                self.causality == Causality::Input && self.variability == Variability::Continuous
            }
            _ => false,
        }
    }
}

/// Log categories this framework uses (declare them in the description).
pub const LOG_ERROR: &str = "logStatusError";
/// Warnings.
pub const LOG_WARNING: &str = "logStatusWarning";
/// Panics and other fatal errors.
pub const LOG_FATAL: &str = "logStatusFatal";
/// Every call, with its arguments (debug logging).
pub const LOG_CALLS: &str = "logCalls";
/// Calls that returned fmi2Discard.
pub const LOG_DISCARD: &str = "logStatusDiscard";
/// The standard pseudo-category for all of them.
pub const LOG_ALL: &str = "logAll";

/// The log categories of [`LOG_ERROR`] and friends, for descriptions.
pub fn standard_log_categories() -> Vec<crate::description::LogCategory> {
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
            "Calls that returned fmi2Discard (a status that is not available)",
        ),
        (LOG_CALLS, "Every call with its arguments (debug logging)"),
        (LOG_ALL, "Every category above"),
    ]
    .into_iter()
    .map(|(n, d)| crate::description::LogCategory {
        name: n.to_string(),
        description: Some(d.to_string()),
    })
    .collect()
}

/// The parts of a description that differ between our FMUs; [`Parts::build`]
/// adds what they share (FMI 2.0, structured names, Co-Simulation with
/// variable steps, FMU state get/set/serialize, no memory callbacks, the
/// standard log categories, initial unknowns = the outputs) and the GUID.
#[derive(Debug, Clone)]
pub struct Parts {
    /// Model name and identifier.
    pub name: String,
    /// Description.
    pub description: Option<String>,
    /// Units used by the variables.
    pub units: Vec<crate::description::Unit>,
    /// The variables, in index order.
    pub variables: Vec<crate::description::ScalarVariable>,
    /// Every output with its direct dependencies.
    pub outputs: Vec<crate::description::Unknown>,
    /// Default stop time.
    pub stop_time: f64,
    /// Default communication step.
    pub step: Option<f64>,
    /// Sample schedules declared for masters (see
    /// [`crate::description::Sampling`]).
    pub sampling: Vec<crate::description::Sampling>,
    /// Model Exchange beside Co-Simulation, for continuous models.
    pub model_exchange: Option<MeParts>,
}

/// What a Model Exchange description adds.
#[derive(Debug, Clone)]
pub struct MeParts {
    /// Every state derivative with its dependencies (ModelStructure).
    pub derivatives: Vec<crate::description::Unknown>,
    /// 1-based indices of the states and other calculated variables that
    /// are initial unknowns beside the outputs and derivatives.
    pub initial_unknowns: Vec<u32>,
}

impl Parts {
    /// The complete description, GUID included.
    pub fn build(self) -> ModelDescription {
        use crate::description::{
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
        let mut d = ModelDescription {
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
                ..CoSimulation::default()
            }),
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
            ..ModelDescription::default()
        };
        d.guid = crate::description::guid_of(&d);
        d
    }
}

/// The path of `resources/config.toml` of an instance being created.
pub fn config_path(ctx: &InstantiateContext) -> Result<PathBuf, String> {
    let dir = ctx.resource_dir.as_ref().ok_or("fmuResourceLocation is missing or not a file: URI, so resources/config.toml cannot be read")?;
    Ok(dir.join("config.toml"))
}

/// One instance: the model, its pristine copy for fmi2Reset, and the
/// framework's bookkeeping.
pub struct Instance<M: Model> {
    model: M,
    pristine: M,
    phase: Phase,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// The latest step end accepted: the stop time and a relative 1e-9,
    /// infinite without a stop time.
    step_limit: f64,
    name: CString,
    guid: String,
    callbacks: fmi2CallbackFunctions,
    debug_logging: bool,
    categories: Vec<(String, bool)>,
    vars: VarTable,
    strings: Vec<CString>,
    /// Instantiated as Model Exchange (else Co-Simulation).
    model_exchange: bool,
    /// Model Exchange: the time of the last event or completed integrator
    /// step; fmi2SetTime may not go before it.
    accepted_time: f64,
}

/// The variables by base type and value reference. Every get and set
/// looks each value reference up, so the common case (references numbered
/// densely from 0, as the generated descriptions do) is a vector index;
/// references beyond [`VarTable::DENSE`] go to a map.
#[derive(Default)]
struct VarTable {
    dense: [Vec<Option<VarInfo>>; 4],
    sparse: HashMap<(BaseType, u32), VarInfo>,
}

impl VarTable {
    const DENSE: u32 = 1 << 16;

    #[inline]
    fn slot(base: BaseType) -> usize {
        match base {
            BaseType::Real => 0,
            BaseType::Integer => 1,
            BaseType::Boolean => 2,
            BaseType::String => 3,
        }
    }

    fn insert(&mut self, base: BaseType, vr: u32, info: VarInfo) {
        if vr < Self::DENSE {
            let v = &mut self.dense[Self::slot(base)];
            if v.len() <= vr as usize {
                v.resize(vr as usize + 1, None);
            }
            v[vr as usize] = Some(info);
        } else {
            self.sparse.insert((base, vr), info);
        }
    }

    #[inline]
    fn get(&self, base: BaseType, vr: u32) -> Option<&VarInfo> {
        if vr < Self::DENSE {
            self.dense[Self::slot(base)]
                .get(vr as usize)
                .and_then(Option::as_ref)
        } else {
            self.sparse.get(&(base, vr))
        }
    }
}

impl<M: Model> Instance<M> {
    /// Logs `message` under `category` with `status`. Debug messages (calls
    /// that succeed) are logged only with debug logging on and their
    /// category enabled; the explanation of a warning, discard, error or
    /// fatal always reaches the master's logger, whatever was switched off,
    /// since the master cannot otherwise know why a call failed.
    fn log(&self, status: fmi2Status, category: &str, message: &str) {
        let wanted = match status {
            fmi2Status::fmi2OK | fmi2Status::fmi2Pending => {
                self.debug_logging && self.categories.iter().any(|(n, on)| *on && n == category)
            }
            _ => true,
        };
        if wanted {
            emit(&self.callbacks, &self.name, status, category, message);
        }
    }

    fn error(&self, message: &str) -> fmi2Status {
        self.log(fmi2Status::fmi2Error, LOG_ERROR, message);
        fmi2Status::fmi2Error
    }

    #[inline]
    fn require(&self, function: &str, allowed: &[Phase]) -> Result<(), fmi2Status> {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            Err(self.refuse(function, allowed))
        }
    }

    /// The error of [`Instance::require`], out of the hot path.
    #[cold]
    fn refuse(&self, function: &str, allowed: &[Phase]) -> fmi2Status {
        // Only the phases of this instance's interface are named.
        let names: Vec<&str> = allowed
            .iter()
            .filter(|p| match p {
                Phase::StepComplete => !self.model_exchange,
                Phase::EventMode | Phase::ContinuousTimeMode => self.model_exchange,
                _ => true,
            })
            .map(|p| p.name())
            .collect();
        self.error(&format!(
            "{function} is not allowed in state '{}' (allowed in: {})",
            self.phase.name(),
            names.join(", ")
        ))
    }

    #[inline]
    fn lookup(&self, function: &str, base: BaseType, vr: u32) -> Result<&VarInfo, fmi2Status> {
        self.vars.get(base, vr).ok_or_else(|| {
            self.error(&format!(
                "{function}: unknown value reference {vr} for a {base:?} variable"
            ))
        })
    }
}

/// Sends one message through the master's logger, as `"%s"` with the
/// message as its argument so that `%` in a message is never interpreted.
fn emit(
    callbacks: &fmi2CallbackFunctions,
    name: &CStr,
    status: fmi2Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = callbacks.logger else {
        return;
    };
    let clean = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
    let (category, message) = (clean(category), clean(message));
    // SAFETY: the logger was supplied by the master for exactly this use;
    // every pointer passed is a valid NUL-terminated string that outlives
    // the call, and the format "%s" consumes exactly the one vararg given.
    unsafe {
        logger(
            callbacks.componentEnvironment,
            name.as_ptr(),
            status,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}

/// Reads a C string argument, `None` if the pointer is null.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string valid for the call.
unsafe fn c_str<'a>(p: fmi2String) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract.
        Some(
            unsafe { CStr::from_ptr(p) }
                .to_str()
                .unwrap_or("<invalid UTF-8>"),
        )
    }
}

/// Turns a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`)
/// into a path, decoding `%XX` escapes; on Windows `file:///C:/a/b` is
/// `C:/a/b` (see [`path_text_from_uri`]).
pub fn path_from_uri(uri: &str) -> Option<PathBuf> {
    path_text_from_uri(uri, cfg!(windows)).map(PathBuf::from)
}

/// The path text of a `file:` URI, with Windows rules or not (one function
/// for both, so that the Windows forms are tested on any host). Under
/// Windows rules the slash before a drive letter goes (`/C:/a` is `C:/a`),
/// and a drive in the host's place (`file://C:/a`, which some tools write)
/// is taken as the drive.
pub fn path_text_from_uri(uri: &str, windows: bool) -> Option<String> {
    let rest = uri.strip_prefix("file:")?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        let slash = r.find('/')?;
        let host = &r[..slash];
        let drive = windows && host.len() == 2 && host.ends_with(':');
        if drive {
            r
        } else if host.is_empty() || host == "localhost" {
            &r[slash..]
        } else {
            return None;
        }
    } else {
        rest
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out).ok()?;
    let b = text.as_bytes();
    if windows && b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        return Some(text[1..].to_string());
    }
    Some(text)
}

/// Runs `f` on the instance behind `c`, catching panics: a panic marks the
/// instance fatal, logs, and returns fmi2Fatal.
///
/// # Safety
/// `c` is null or a pointer returned by [`instantiate`] for this `M` and
/// not yet freed, used by one thread at a time (FMI 2.0 rule).
unsafe fn with_instance<M: Model>(
    c: fmi2Component,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::fmi2Error;
    }
    // SAFETY: by the contract above `c` came from Box::into_raw of an
    // Instance<M> and is exclusively ours for the duration of the call.
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    if inst.phase == Phase::Fatal && function != "fmi2FreeInstance" {
        return inst.error(&format!(
            "{function}: the instance is in the fatal state; only fmi2FreeInstance is allowed"
        ));
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(status) => status,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            inst.phase = Phase::Fatal;
            inst.log(
                fmi2Status::fmi2Fatal,
                LOG_FATAL,
                &format!("{function}: internal error: {what}"),
            );
            fmi2Status::fmi2Fatal
        }
    }
}

/// `fmi2Instantiate`.
///
/// # Safety
/// Pointer arguments are null or valid for the call, as FMI 2.0 requires.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null, and the master guarantees it points to a callback
    // structure; we copy it, as the standard allows the master to free it.
    let callbacks = unsafe { *functions };
    if callbacks.logger.is_none() {
        return std::ptr::null_mut();
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: each is null or a NUL-terminated string (FMI 2.0).
        let (name, guid, location) = unsafe {
            (
                c_str(instance_name),
                c_str(fmu_guid),
                c_str(resource_location),
            )
        };
        let fail = |n: &str, msg: String| {
            let name = CString::new(n.replace('\0', " ")).unwrap_or_default();
            emit(&callbacks, &name, fmi2Status::fmi2Error, LOG_ERROR, &msg);
            std::ptr::null_mut()
        };
        let Some(name) = name else {
            return fail("?", "fmi2Instantiate: instanceName is NULL".to_string());
        };
        let model_exchange = match fmu_type {
            fmi2Type::fmi2CoSimulation => false,
            fmi2Type::fmi2ModelExchange => true,
            other => {
                return fail(
                    name,
                    format!("fmi2Instantiate: fmuType {} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)", other.0),
                )
            }
        };
        let Some(guid) = guid else {
            return fail(name, "fmi2Instantiate: fmuGUID is NULL".to_string());
        };
        let ctx = InstantiateContext {
            instance_name: name,
            resource_dir: location.and_then(path_from_uri),
        };
        let (model, description) = match M::instantiate(&ctx) {
            Ok(x) => x,
            Err(e) => return fail(name, format!("fmi2Instantiate: {e}")),
        };
        if model_exchange {
            let declared = description.model_exchange.is_some();
            if let Err(e) = model.model_exchange().and_then(|()| {
                if declared {
                    Ok(())
                } else {
                    Err("the description declares no ModelExchange".to_string())
                }
            }) {
                return fail(
                    name,
                    format!("fmi2Instantiate: fmuType fmi2ModelExchange is not supported: {e}"),
                );
            }
        }
        if description.guid != guid {
            return fail(
                name,
                format!("fmi2Instantiate: GUID mismatch: the FMU's description has {} but the master passed {guid}", description.guid),
            );
        }
        let mut vars = VarTable::default();
        for v in &description.model_variables {
            vars.insert(
                v.kind.base_type(),
                v.value_reference,
                VarInfo {
                    name: v.name.clone(),
                    causality: v.causality,
                    variability: v.variability,
                    initial: v.initial,
                },
            );
        }
        let inst = Instance {
            pristine: model.clone(),
            model,
            phase: Phase::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            step_limit: f64::INFINITY,
            name: CString::new(name.replace('\0', " ")).unwrap_or_default(),
            guid: description.guid.clone(),
            callbacks,
            debug_logging: logging_on != fmi2False,
            // loggingOn at instantiation enables every category.
            categories: description
                .log_categories
                .iter()
                .map(|c| (c.name.clone(), logging_on != fmi2False))
                .collect(),
            vars,
            strings: Vec::new(),
            model_exchange,
            accepted_time: 0.0,
        };
        inst.log(
            fmi2Status::fmi2OK,
            LOG_CALLS,
            &format!("fmi2Instantiate: GUID {guid}"),
        );
        Box::into_raw(Box::new(inst)) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: a null component is ignored.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in `instantiate` and the master
    // gives up the pointer with this call.
    let inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        inst.log(fmi2Status::fmi2OK, LOG_CALLS, "fmi2FreeInstance");
        drop(inst);
    }));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `categories` points to `n` strings when `n > 0`; see `with_instance` (the private guard every export goes through).
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SetDebugLogging", |inst| {
            if n > 0 && categories.is_null() {
                return inst.error("fmi2SetDebugLogging: categories is NULL but nCategories > 0");
            }
            let mut names = Vec::with_capacity(n);
            for i in 0..n {
                // SAFETY: `categories` has `n` entries by the contract.
                match c_str(*categories.add(i)) {
                    Some(s) => names.push(s.to_string()),
                    None => {
                        return inst.error(&format!("fmi2SetDebugLogging: category {i} is NULL"))
                    }
                }
            }
            if let Some(bad) = names
                .iter()
                .find(|s| !inst.categories.iter().any(|(c, _)| c == *s))
            {
                let known: Vec<&str> = inst.categories.iter().map(|(c, _)| c.as_str()).collect();
                return inst.error(&format!(
                    "fmi2SetDebugLogging: unknown log category '{bad}' (known: {})",
                    known.join(", ")
                ));
            }
            // No categories (or logAll): every category follows loggingOn.
            // With categories and logging on: exactly those log. With
            // categories and logging off: those stop, the others stay.
            let on = on != fmi2False;
            let all = names.is_empty() || names.iter().any(|n| n == LOG_ALL);
            for (cat, enabled) in inst.categories.iter_mut() {
                let listed = names.contains(cat);
                *enabled = match (all, on) {
                    (true, _) => on,
                    (false, true) => listed,
                    (false, false) => *enabled && !listed,
                };
            }
            inst.debug_logging = inst.categories.iter().any(|(_, e)| *e);
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SetupExperiment", |inst| {
            if let Err(s) = inst.require("fmi2SetupExperiment", &[Phase::Instantiated]) {
                return s;
            }
            if !start_time.is_finite() {
                return inst.error(&format!(
                    "fmi2SetupExperiment: startTime {start_time} is not finite"
                ));
            }
            let stop = (stop_time_defined != fmi2False).then_some(stop_time);
            if let Some(stop) = stop {
                if !(stop.is_finite() && stop >= start_time) {
                    return inst.error(&format!("fmi2SetupExperiment: stopTime {stop} is not a finite time at or after startTime {start_time}"));
                }
            }
            inst.start_time = start_time;
            inst.time = start_time;
            inst.accepted_time = start_time;
            inst.stop_time = stop;
            inst.step_limit = stop.map_or(f64::INFINITY, |s| s + 1e-9 * s.abs().max(1.0));
            inst.log(
                fmi2Status::fmi2OK,
                LOG_CALLS,
                &format!("fmi2SetupExperiment: start {start_time}, stop {stop:?}"),
            );
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2EnterInitializationMode", |inst| {
            if let Err(s) = inst.require("fmi2EnterInitializationMode", &[Phase::Instantiated]) {
                return s;
            }
            if let Err(e) = inst.model.enter_initialization(inst.start_time) {
                return inst.error(&format!("fmi2EnterInitializationMode: {e}"));
            }
            inst.phase = Phase::InitializationMode;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2ExitInitializationMode", |inst| {
            if let Err(s) = inst.require("fmi2ExitInitializationMode", &[Phase::InitializationMode])
            {
                return s;
            }
            if let Err(e) = inst.model.exit_initialization() {
                return inst.error(&format!("fmi2ExitInitializationMode: {e}"));
            }
            // Model Exchange starts with the initial event iteration.
            inst.phase = if inst.model_exchange {
                Phase::EventMode
            } else {
                Phase::StepComplete
            };
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2Terminate", |inst| {
            if let Err(s) = inst.require(
                "fmi2Terminate",
                &[
                    Phase::StepComplete,
                    Phase::EventMode,
                    Phase::ContinuousTimeMode,
                    Phase::Error,
                ],
            ) {
                return s;
            }
            inst.phase = Phase::Terminated;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2Reset`: back to the freshly instantiated state.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2Reset", |inst| {
            inst.model = inst.pristine.clone();
            inst.phase = Phase::Instantiated;
            inst.time = 0.0;
            inst.start_time = 0.0;
            inst.accepted_time = 0.0;
            inst.stop_time = None;
            inst.step_limit = f64::INFINITY;
            fmi2Status::fmi2OK
        })
    }
}

/// The typed view of a model's variable table that FMU crates build once:
/// the framework needs nothing else than the description.
pub fn description_is_consistent(d: &ModelDescription) -> Result<(), String> {
    let mut seen = HashMap::new();
    for v in &d.model_variables {
        if let Some(other) = seen.insert((v.kind.base_type(), v.value_reference), &v.name) {
            return Err(format!(
                "value reference {} is used by both '{other}' and '{}'",
                v.value_reference, v.name
            ));
        }
    }
    Ok(())
}
