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
            Phase::StepComplete => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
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
        (LOG_CALLS, "Every call with its arguments (debug logging)"),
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
}

impl Parts {
    /// The complete description, GUID included.
    pub fn build(self) -> ModelDescription {
        use crate::description::{CoSimulation, DefaultExperiment, ModelStructure, Unknown};
        let initial_unknowns = self
            .outputs
            .iter()
            .map(|u| Unknown {
                index: u.index,
                dependencies: None,
                dependencies_kind: None,
            })
            .collect();
        let mut d = ModelDescription {
            fmi_version: "2.0".to_string(),
            model_name: self.name.clone(),
            description: self.description,
            generation_tool: Some(format!("dfc packaging {}", env!("CARGO_PKG_VERSION"))),
            variable_naming_convention: Some("structured".to_string()),
            number_of_event_indicators: Some(0),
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
                derivatives: Vec::new(),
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
    name: CString,
    guid: String,
    callbacks: fmi2CallbackFunctions,
    debug_logging: bool,
    categories: Vec<(String, bool)>,
    vars: VarTable,
    strings: Vec<CString>,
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

/// A saved FMU state.
struct Snapshot<M: Model> {
    guid: String,
    model: M,
    phase: Phase,
    time: f64,
    start_time: f64,
}

/// A tag at the start of every serialized state.
const MAGIC: &[u8; 8] = b"DFCFMU2\0";

impl<M: Model> Instance<M> {
    /// Logs `message` under `category` with `status`. Calls that succeed are
    /// logged only with debug logging on and the category enabled; errors,
    /// warnings and fatals are always logged unless their category was
    /// explicitly switched off.
    fn log(&self, status: fmi2Status, category: &str, message: &str) {
        let enabled = self
            .categories
            .iter()
            .find(|(n, _)| n == category)
            .map(|(_, on)| *on)
            .unwrap_or(true);
        let wanted = match status {
            fmi2Status::fmi2OK | fmi2Status::fmi2Pending => self.debug_logging && enabled,
            _ => enabled,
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
        let names: Vec<&str> = allowed.iter().map(|p| p.name()).collect();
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
/// into a path, decoding `%XX` escapes.
pub fn path_from_uri(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        let slash = r.find('/')?;
        let host = &r[..slash];
        if !(host.is_empty() || host == "localhost") {
            return None;
        }
        &r[slash..]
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
    Some(PathBuf::from(String::from_utf8(out).ok()?))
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
        if fmu_type != fmi2Type::fmi2CoSimulation {
            let kind = if fmu_type == fmi2Type::fmi2ModelExchange {
                "fmi2ModelExchange".to_string()
            } else {
                format!("{}", fmu_type.0)
            };
            return fail(name, format!("fmi2Instantiate: fmuType {kind} is not supported: this FMU implements Co-Simulation only"));
        }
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
            name: CString::new(name.replace('\0', " ")).unwrap_or_default(),
            guid: description.guid.clone(),
            callbacks,
            debug_logging: logging_on != fmi2False,
            categories: description
                .log_categories
                .iter()
                .map(|c| (c.name.clone(), true))
                .collect(),
            vars,
            strings: Vec::new(),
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
/// See [`with_instance`].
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
/// `categories` points to `n` strings when `n > 0`; see [`with_instance`].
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
            let on = on != fmi2False;
            inst.debug_logging = on;
            for (cat, enabled) in inst.categories.iter_mut() {
                if names.is_empty() || names.contains(cat) {
                    *enabled = on;
                }
            }
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// See [`with_instance`].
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
            inst.stop_time = stop;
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
/// See [`with_instance`].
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
/// See [`with_instance`].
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
            inst.phase = Phase::StepComplete;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// See [`with_instance`].
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2Terminate", |inst| {
            if let Err(s) = inst.require("fmi2Terminate", &[Phase::StepComplete, Phase::Error]) {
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
/// See [`with_instance`].
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2Reset", |inst| {
            inst.model = inst.pristine.clone();
            inst.phase = Phase::Instantiated;
            inst.time = 0.0;
            inst.start_time = 0.0;
            inst.stop_time = None;
            fmi2Status::fmi2OK
        })
    }
}

const GET_PHASES: [Phase; 4] = [
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::Terminated,
    Phase::Error,
];

/// Shared body of the four getters.
///
/// # Safety
/// `vr` and `out` have `n` entries when `n > 0`; see [`with_instance`].
unsafe fn get<M: Model, T>(
    c: fmi2Component,
    function: &str,
    base: BaseType,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    mut read: impl FnMut(&mut Instance<M>, u32) -> T,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            if let Err(s) = inst.require(function, &GET_PHASES) {
                return s;
            }
            if n == 0 {
                return fmi2Status::fmi2OK;
            }
            if vr.is_null() || out.is_null() {
                return inst.error(&format!("{function}: vr or value is NULL with nvr = {n}"));
            }
            // SAFETY: both arrays have `n` entries by the contract.
            let vrs = std::slice::from_raw_parts(vr, n);
            for &r in vrs {
                if let Err(s) = inst.lookup(function, base, r) {
                    return s;
                }
            }
            for (i, &r) in vrs.iter().enumerate() {
                let v = read(inst, r);
                // SAFETY: `i < n` and `out` has `n` writable entries.
                out.add(i).write(v);
            }
            fmi2Status::fmi2OK
        })
    }
}

/// Shared body of the four setters: every reference and value is checked
/// before the first is applied.
///
/// # Safety
/// `vr` and `values` have `n` entries when `n > 0`; see [`with_instance`].
#[allow(clippy::too_many_arguments)]
unsafe fn set<M: Model, T: Copy>(
    c: fmi2Component,
    function: &str,
    base: BaseType,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const T,
    check: impl Fn(T) -> Result<(), String>,
    mut write: impl FnMut(&mut M, u32, T),
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            if matches!(inst.phase, Phase::Terminated | Phase::Error) {
                return inst.error(&format!(
                    "{function} is not allowed in state '{}'",
                    inst.phase.name()
                ));
            }
            if n == 0 {
                return fmi2Status::fmi2OK;
            }
            if vr.is_null() || values.is_null() {
                return inst.error(&format!("{function}: vr or value is NULL with nvr = {n}"));
            }
            // SAFETY: both arrays have `n` entries by the contract.
            let (vrs, vals) = (
                std::slice::from_raw_parts(vr, n),
                std::slice::from_raw_parts(values, n),
            );
            for (&r, &v) in vrs.iter().zip(vals) {
                let info = match inst.lookup(function, base, r) {
                    Ok(i) => i,
                    Err(s) => return s,
                };
                if !info.settable(inst.phase) {
                    let why = match (info.causality, info.variability) {
                        (Causality::Parameter, Variability::Fixed) => "it is a fixed parameter, settable only before fmi2ExitInitializationMode".to_string(),
                        (Causality::Output, _) | (Causality::Local, _) | (Causality::CalculatedParameter, _) => {
                            format!("its causality is {}, which the master cannot set", info.causality.as_str())
                        }
                        _ => format!("its causality {} and variability {} do not allow it", info.causality.as_str(), info.variability.as_str()),
                    };
                    return inst.error(&format!(
                        "{function}: cannot set '{}' in state '{}': {why}",
                        info.name,
                        inst.phase.name()
                    ));
                }
                if let Err(e) = check(v) {
                    return inst
                        .error(&format!("{function}: '{}' {e}; nothing was set", info.name));
                }
            }
            for (&r, &v) in vrs.iter().zip(vals) {
                write(&mut inst.model, r, v);
            }
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2GetReal`.
///
/// # Safety
/// See [`get`].
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, f64>(c, "fmi2GetReal", BaseType::Real, vr, n, out, |i, r| {
            i.model.get_real(r)
        })
    }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// See [`get`].
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, i32>(
            c,
            "fmi2GetInteger",
            BaseType::Integer,
            vr,
            n,
            out,
            |i, r| i.model.get_integer(r),
        )
    }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// See [`get`].
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, fmi2Boolean>(
            c,
            "fmi2GetBoolean",
            BaseType::Boolean,
            vr,
            n,
            out,
            |i, r| {
                if i.model.get_boolean(r) {
                    fmi2True
                } else {
                    fmi2False
                }
            },
        )
    }
}

/// `fmi2GetString`: the strings stay valid until the next call on this
/// instance.
///
/// # Safety
/// See [`get`].
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2GetString", |inst| {
            inst.strings.clear();
            fmi2Status::fmi2OK
        });
        get::<M, fmi2String>(c, "fmi2GetString", BaseType::String, vr, n, out, |i, r| {
            let s = CString::new(i.model.get_string(r).replace('\0', " ")).unwrap_or_default();
            i.strings.push(s);
            i.strings
                .last()
                .map(|s| s.as_ptr())
                .unwrap_or(std::ptr::null())
        })
    }
}

fn finite(v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("would be set to {v}, which is not finite"))
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// See [`set`].
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, f64>(
            c,
            "fmi2SetReal",
            BaseType::Real,
            vr,
            n,
            v,
            finite,
            |m, r, x| m.set_real(r, x),
        )
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// See [`set`].
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, i32>(
            c,
            "fmi2SetInteger",
            BaseType::Integer,
            vr,
            n,
            v,
            |_| Ok(()),
            |m, r, x| m.set_integer(r, x),
        )
    }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// See [`set`].
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, fmi2Boolean>(
            c,
            "fmi2SetBoolean",
            BaseType::Boolean,
            vr,
            n,
            v,
            |_| Ok(()),
            |m, r, x| m.set_boolean(r, x != fmi2False),
        )
    }
}

/// `fmi2SetString`.
///
/// # Safety
/// See [`set`]; every string is null or NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract; strings are checked non-null before use.
    unsafe {
        set::<M, fmi2String>(
            c,
            "fmi2SetString",
            BaseType::String,
            vr,
            n,
            v,
            |s| {
                if s.is_null() {
                    Err("would be set from a NULL string".to_string())
                } else {
                    Ok(())
                }
            },
            |m, r, s| m.set_string(r, c_str(s).unwrap_or("")),
        )
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// See [`with_instance`].
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2DoStep", |inst| {
            if let Err(s) = inst.require("fmi2DoStep", &[Phase::StepComplete]) {
                return s;
            }
            if !(h.is_finite() && h > 0.0) {
                return inst.error(&format!(
                    "fmi2DoStep: communicationStepSize {h} must be positive and finite"
                ));
            }
            // Communication points are compared with a tolerance relative to
            // the time scale: masters accumulate t in floating point.
            let tol = 1e-9 * inst.time.abs().max(h).max(1.0);
            if !t.is_finite() || (t - inst.time).abs() > tol {
                return inst.error(&format!(
                    "fmi2DoStep: currentCommunicationPoint {t} does not match the FMU's time {}",
                    inst.time
                ));
            }
            if inst.debug_logging {
                inst.log(
                    fmi2Status::fmi2OK,
                    LOG_CALLS,
                    &format!("fmi2DoStep: t = {t}, h = {h}"),
                );
            }
            match inst.model.do_step(t, h) {
                Ok(()) => {
                    inst.time = t + h;
                    fmi2Status::fmi2OK
                }
                Err(e) => {
                    inst.phase = Phase::Error;
                    inst.error(&format!("fmi2DoStep at t = {t}: {e}"))
                }
            }
        })
    }
}

/// The functions this framework does not provide: log and return fmi2Error.
///
/// # Safety
/// See [`with_instance`].
pub unsafe fn unsupported<M: Model>(c: fmi2Component, function: &str, why: &str) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            inst.error(&format!("{function} is not supported: {why}"))
        })
    }
}

/// `fmi2GetStatus` and friends: only the real status (last successful
/// time) and the boolean one (terminated: never) are available.
///
/// # Safety
/// `out` is valid for one write; see [`with_instance`].
pub unsafe fn get_status<M: Model, T>(
    c: fmi2Component,
    function: &str,
    kind: fmi2StatusKind,
    out: *mut T,
    value: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            if out.is_null() {
                return inst.error(&format!("{function}: value is NULL"));
            }
            match value(inst, kind) {
                Some(v) => {
                    // SAFETY: non-null and valid for one write by contract.
                    out.write(v);
                    fmi2Status::fmi2OK
                }
                None => {
                    inst.log(
                        fmi2Status::fmi2Discard,
                        LOG_WARNING,
                        &format!(
                            "{function}: status kind {} is not available (steps are synchronous)",
                            kind.0
                        ),
                    );
                    fmi2Status::fmi2Discard
                }
            }
        })
    }
}

/// The value of `fmi2GetRealStatus`.
pub fn real_status<M: Model>(inst: &Instance<M>, kind: fmi2StatusKind) -> Option<f64> {
    (kind == fmi2StatusKind::fmi2LastSuccessfulTime).then_some(inst.time)
}

/// The value of `fmi2GetBooleanStatus`.
pub fn boolean_status<M: Model>(_inst: &Instance<M>, kind: fmi2StatusKind) -> Option<fmi2Boolean> {
    (kind == fmi2StatusKind::fmi2Terminated).then_some(fmi2False)
}

const STATE_PHASES: [Phase; 4] = [
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::Terminated,
    Phase::Error,
];

/// `fmi2GetFMUstate`: a new snapshot, or an update of the one given.
///
/// # Safety
/// `state` is valid for reading and writing one pointer, which is null or a
/// snapshot from this FMU; see [`with_instance`].
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2GetFMUstate", |inst| {
            if let Err(s) = inst.require("fmi2GetFMUstate", &STATE_PHASES) {
                return s;
            }
            if state.is_null() {
                return inst.error("fmi2GetFMUstate: FMUstate is NULL");
            }
            let snap = Snapshot {
                guid: inst.guid.clone(),
                model: inst.model.clone(),
                phase: inst.phase,
                time: inst.time,
                start_time: inst.start_time,
            };
            let old = *state;
            if old.is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                // SAFETY: a non-null state is one we made for this FMU type.
                let existing = &mut *(old as *mut Snapshot<M>);
                *existing = snap;
            }
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `state` is null or a snapshot from this FMU type; see [`with_instance`].
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SetFMUstate", |inst| {
            if let Err(s) = inst.require("fmi2SetFMUstate", &STATE_PHASES) {
                return s;
            }
            if state.is_null() {
                return inst.error("fmi2SetFMUstate: FMUstate is NULL");
            }
            // SAFETY: non-null states passed to us are our snapshots.
            let snap = &*(state as *const Snapshot<M>);
            if snap.guid != inst.guid {
                return inst
                    .error("fmi2SetFMUstate: the state belongs to an FMU with another GUID");
            }
            inst.model = snap.model.clone();
            inst.phase = snap.phase;
            inst.time = snap.time;
            inst.start_time = snap.start_time;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` is null or valid for reading and writing one pointer, which is
/// null or our snapshot; see [`with_instance`].
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2FreeFMUstate", |_inst| {
            if !state.is_null() && !(*state).is_null() {
                // SAFETY: made by Box::into_raw in get_fmu_state or
                // de_serialize_fmu_state, and given up by the master here.
                drop(Box::from_raw(*state as *mut Snapshot<M>));
                *state = std::ptr::null_mut();
            }
            fmi2Status::fmi2OK
        })
    }
}

fn serialize_snapshot<M: Model>(s: &Snapshot<M>) -> Vec<u8> {
    let mut out = Vec::with_capacity(64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(s.guid.len() as u32).to_le_bytes());
    out.extend_from_slice(s.guid.as_bytes());
    out.push(s.phase.code());
    out.extend_from_slice(&s.time.to_le_bytes());
    out.extend_from_slice(&s.start_time.to_le_bytes());
    s.model.serialize(&mut out);
    out
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `state` is our snapshot; `size` is valid for one write.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SerializedFMUstateSize", |inst| {
            if state.is_null() || size.is_null() {
                return inst.error("fmi2SerializedFMUstateSize: FMUstate or size is NULL");
            }
            // SAFETY: our snapshot by contract.
            *size = serialize_snapshot(&*(state as *const Snapshot<M>)).len();
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `state` is our snapshot; `bytes` has room for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SerializeFMUstate", |inst| {
            if state.is_null() || bytes.is_null() {
                return inst.error("fmi2SerializeFMUstate: FMUstate or serializedState is NULL");
            }
            // SAFETY: our snapshot by contract.
            let data = serialize_snapshot(&*(state as *const Snapshot<M>));
            if data.len() > size {
                return inst.error(&format!(
                    "fmi2SerializeFMUstate: the buffer holds {size} bytes but the state needs {}",
                    data.len()
                ));
            }
            // SAFETY: `bytes` has at least `size >= data.len()` bytes.
            std::ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, data.len());
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// `bytes` has `size` readable bytes; `state` is valid for one write.
pub unsafe fn de_serialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
            if bytes.is_null() || state.is_null() {
                return inst.error("fmi2DeSerializeFMUstate: serializedState or FMUstate is NULL");
            }
            // SAFETY: `size` readable bytes by contract.
            let data = std::slice::from_raw_parts(bytes as *const u8, size);
            match parse_snapshot::<M>(&inst.model, data) {
                Ok(snap) if snap.guid == inst.guid => {
                    *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
                    fmi2Status::fmi2OK
                }
                Ok(_) => inst.error(
                    "fmi2DeSerializeFMUstate: the state belongs to an FMU with another GUID",
                ),
                Err(e) => inst.error(&format!("fmi2DeSerializeFMUstate: {e}")),
            }
        })
    }
}

fn parse_snapshot<M: Model>(template: &M, data: &[u8]) -> Result<Snapshot<M>, String> {
    let short = || "the serialized state is truncated".to_string();
    if data.len() < MAGIC.len() + 4 || &data[..MAGIC.len()] != MAGIC {
        return Err("the bytes are not a serialized state of this FMU".to_string());
    }
    let mut pos = MAGIC.len();
    let len = u32::from_le_bytes(data[pos..pos + 4].try_into().map_err(|_| short())?) as usize;
    pos += 4;
    let guid = std::str::from_utf8(data.get(pos..pos + len).ok_or_else(short)?)
        .map_err(|_| "bad GUID in the serialized state".to_string())?
        .to_string();
    pos += len;
    let phase = Phase::from_code(*data.get(pos).ok_or_else(short)?)
        .ok_or("bad state code in the serialized state")?;
    pos += 1;
    let f = |p: usize| -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            data.get(p..p + 8)
                .ok_or_else(short)?
                .try_into()
                .map_err(|_| short())?,
        ))
    };
    let time = f(pos)?;
    let start_time = f(pos + 8)?;
    pos += 16;
    let model = template.deserialize(&data[pos..])?;
    Ok(Snapshot {
        guid,
        model,
        phase,
        time,
        start_time,
    })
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
