//! FMI 3.0 FMUs behind the importer's calls.
//!
//! The importer's [`Instance`](super::Instance) makes FMI 2.0-shaped calls through an
//! [`Api`] of function pointers. For an FMI 3.0 binary those pointers are
//! the adapters of this module: each takes the FMI 2.0 arguments, calls
//! the FMI 3.0 function of the binary, and answers as FMI 2.0 would. So
//! the co-simulation loop, the SSP runner, `dfc` and the Python package
//! run an FMI 3.0 FMU through the code they run an FMI 2.0 one with, and
//! every difference between the standards on the importing side is here:
//! - instantiation (`instantiate.rs`): fmi3InstantiateCoSimulation (with
//!   event mode when the FMU has it, and early return when it may return
//!   early with variable steps: `events.rs` handles both inside the
//!   importer's step), fmi3InstantiateModelExchange and
//!   fmi3InstantiateScheduledExecution (its partitions activated at
//!   their ticks by `clocks.rs`), with a native resource path and FMI
//!   3.0's log callback;
//! - fmi2SetupExperiment keeps the times, which fmi3EnterInitializationMode
//!   takes;
//! - fmi3DoStep's out-arguments: a request to terminate is FMI 2.0's
//!   fmi2Discard with fmi2Terminated true, the last successful time is
//!   fmi2LastSuccessfulTime; an early return this master did not allow is
//!   an error;
//! - value access with `nValues`: Float64, Int32, `bool` and String
//!   scalars forwarded as they are, FMI 3.0's other types and arrays
//!   through `values.rs` (the description's access table); the value
//!   adapters themselves are in `adapters.rs`, and a clocked FMU's calls
//!   pass through `clocks.rs`;
//! - Model Exchange's renamed functions, and fmi3UpdateDiscreteStates for
//!   fmi2NewDiscreteStates.
//!
//! The status codes 0 to 4 are the same in both standards. The adapter
//! state of an instance (the FMI 3.0 instance, the kept times, the
//! terminate request) is the `fmi2Component` the importer holds.

use std::collections::HashMap;
use std::ffi::{c_char, CStr, CString};
use std::sync::Arc;

use fmi2::description::access::Access;
use fmi2::ModelDescription;

use fmi2::types::*;
use fmi3::types::*;

use super::log::LogSink;
use super::{Api, ImportError, LogRecord, MeApi};

mod adapters;
pub(crate) mod clocks;
mod events;
mod instantiate;
mod values;

pub(crate) use instantiate::{instantiate, Kind};

use adapters::*;
pub(super) use adapters::{
    get_integer_direct, get_real_direct, set_integer_direct, set_real_direct,
};

use values::Values;

/// What the adapters of one FMU keep of its description.
pub(crate) struct Setup {
    /// How the importer's scalars reach the FMU's variables.
    access: Access,
    /// Each array's start values.
    starts: HashMap<u32, Values>,
    /// Co-Simulation with Event Mode (`hasEventMode`): the adapters let
    /// the FMU hand its events to them.
    event_mode: bool,
    /// And with early return (`mightReturnEarlyFromDoStep`, variable
    /// steps): fmi3DoStep may stop at an event inside the step.
    early_return: bool,
    /// The clocks, for an FMU that has them (`clocks.rs`).
    clocks: Option<clocks::ClockSetup>,
}

impl Setup {
    /// The setup of an FMU of description `d`.
    pub(crate) fn of(d: &ModelDescription) -> Setup {
        let cs = d.co_simulation.as_ref();
        let event_mode = cs.is_some_and(|c| c.has_event_mode);
        Setup {
            access: d.access.clone(),
            starts: values::array_starts(d),
            event_mode,
            early_return: event_mode
                && cs.is_some_and(|c| {
                    c.might_return_early_from_do_step
                        && c.can_handle_variable_communication_step_size
                }),
            clocks: clocks::ClockSetup::of(d),
        }
    }
}

impl Setup {
    /// Each periodic input clock's name, interval and shift, s.
    pub(crate) fn clock_schedules(&self) -> Vec<(String, f64, f64)> {
        self.clocks
            .iter()
            .flat_map(|c| c.schedules())
            .map(|(name, interval, shift)| (name.to_string(), interval, shift))
            .collect()
    }
}

/// The FMI 3.0 functions the importer calls, resolved from one binary.
#[derive(Clone, Copy)]
pub(crate) struct Fns {
    instantiate_cs: fmi3::functions::fmi3InstantiateCoSimulationTYPE,
    instantiate_me: fmi3::functions::fmi3InstantiateModelExchangeTYPE,
    instantiate_se: fmi3::functions::fmi3InstantiateScheduledExecutionTYPE,
    activate_model_partition: fmi3::functions::fmi3ActivateModelPartitionTYPE,
    free_instance: fmi3::functions::fmi3FreeInstanceTYPE,
    set_debug_logging: fmi3::functions::fmi3SetDebugLoggingTYPE,
    enter_initialization_mode: fmi3::functions::fmi3EnterInitializationModeTYPE,
    exit_initialization_mode: fmi3::functions::fmi3ExitInitializationModeTYPE,
    terminate: fmi3::functions::fmi3TerminateTYPE,
    reset: fmi3::functions::fmi3ResetTYPE,
    get_float64: fmi3::functions::fmi3GetFloat64TYPE,
    set_float64: fmi3::functions::fmi3SetFloat64TYPE,
    get_int32: fmi3::functions::fmi3GetInt32TYPE,
    set_int32: fmi3::functions::fmi3SetInt32TYPE,
    get_boolean: fmi3::functions::fmi3GetBooleanTYPE,
    set_boolean: fmi3::functions::fmi3SetBooleanTYPE,
    get_string: fmi3::functions::fmi3GetStringTYPE,
    set_string: fmi3::functions::fmi3SetStringTYPE,
    get_float32: fmi3::functions::fmi3GetFloat32TYPE,
    set_float32: fmi3::functions::fmi3SetFloat32TYPE,
    get_int8: fmi3::functions::fmi3GetInt8TYPE,
    set_int8: fmi3::functions::fmi3SetInt8TYPE,
    get_uint8: fmi3::functions::fmi3GetUInt8TYPE,
    set_uint8: fmi3::functions::fmi3SetUInt8TYPE,
    get_int16: fmi3::functions::fmi3GetInt16TYPE,
    set_int16: fmi3::functions::fmi3SetInt16TYPE,
    get_uint16: fmi3::functions::fmi3GetUInt16TYPE,
    set_uint16: fmi3::functions::fmi3SetUInt16TYPE,
    get_uint32: fmi3::functions::fmi3GetUInt32TYPE,
    set_uint32: fmi3::functions::fmi3SetUInt32TYPE,
    get_int64: fmi3::functions::fmi3GetInt64TYPE,
    set_int64: fmi3::functions::fmi3SetInt64TYPE,
    get_uint64: fmi3::functions::fmi3GetUInt64TYPE,
    set_uint64: fmi3::functions::fmi3SetUInt64TYPE,
    get_binary: fmi3::functions::fmi3GetBinaryTYPE,
    set_binary: fmi3::functions::fmi3SetBinaryTYPE,
    get_fmu_state: fmi3::functions::fmi3GetFMUStateTYPE,
    set_fmu_state: fmi3::functions::fmi3SetFMUStateTYPE,
    free_fmu_state: fmi3::functions::fmi3FreeFMUStateTYPE,
    serialized_size: fmi3::functions::fmi3SerializedFMUStateSizeTYPE,
    serialize: fmi3::functions::fmi3SerializeFMUStateTYPE,
    deserialize: fmi3::functions::fmi3DeserializeFMUStateTYPE,
    do_step: fmi3::functions::fmi3DoStepTYPE,
    set_clock: fmi3::functions::fmi3SetClockTYPE,
    get_clock: fmi3::functions::fmi3GetClockTYPE,
    enter_event_mode: fmi3::functions::fmi3EnterEventModeTYPE,
    enter_step_mode: fmi3::functions::fmi3EnterStepModeTYPE,
    update_discrete_states: fmi3::functions::fmi3UpdateDiscreteStatesTYPE,
    enter_continuous_time_mode: fmi3::functions::fmi3EnterContinuousTimeModeTYPE,
    completed_integrator_step: fmi3::functions::fmi3CompletedIntegratorStepTYPE,
    set_time: fmi3::functions::fmi3SetTimeTYPE,
    set_continuous_states: fmi3::functions::fmi3SetContinuousStatesTYPE,
    get_derivatives: fmi3::functions::fmi3GetContinuousStateDerivativesTYPE,
    get_event_indicators: fmi3::functions::fmi3GetEventIndicatorsTYPE,
    get_continuous_states: fmi3::functions::fmi3GetContinuousStatesTYPE,
    get_nominals: fmi3::functions::fmi3GetNominalsOfContinuousStatesTYPE,
}

/// One FMI 3.0 instance as the importer holds it.
struct Adapter {
    f: Fns,
    c: fmi3Instance,
    /// The importer's log sink, for what the adapter itself reports.
    sink: *const LogSink,
    tolerance: Option<f64>,
    start: f64,
    stop: Option<f64>,
    /// fmi3DoStep asked to terminate.
    terminated: bool,
    /// fmi3DoStep's last successful time.
    last_time: f64,
    /// What the adapters keep of the FMU's description.
    setup: Arc<Setup>,
    /// Co-Simulation instantiated with event mode (and early return when
    /// `setup.early_return`).
    event_mode: bool,
    /// The arrays set since instantiation or reset, whole (FMI 3.0 sets an
    /// array whole, and allows no get before Initialization Mode); an
    /// array not set holds `setup.starts`.
    shadow: HashMap<u32, Values>,
    /// fmi3EnterInitializationMode was called since instantiation or
    /// reset: the FMU's arrays can be read back.
    initialized: bool,
    /// The FMI 3.0 function that failed in `values`, when it was not the
    /// one the importer's call stands for.
    failed: Option<&'static str>,
    /// The texts the last String get returned, alive until the next.
    texts: Vec<CString>,
    /// The FMU has clocks, run through Co-Simulation with event mode or
    /// Scheduled Execution: the value calls and steps pass through
    /// `clocks.rs`.
    clocked: bool,
    /// Instantiated for Scheduled Execution: the clocks' partitions are
    /// activated at their ticks, and the importer's steps only count
    /// them (`clocks.rs`).
    scheduled: bool,
    /// The clocks' state (empty for an FMU without clocks).
    clocks: Box<clocks::ClockState>,
}

/// The adapter behind a component.
///
/// # Safety
/// `c` is a component made by [`instantiate`](fn@instantiate) and not yet freed, used by
/// one thread at a time (the importer's `&mut self`).
unsafe fn adapter<'a>(c: fmi2Component) -> &'a mut Adapter {
    // SAFETY: by the contract, `c` is a live boxed Adapter.
    unsafe { &mut *(c as *mut Adapter) }
}

fn status(s: fmi3Status) -> fmi2Status {
    fmi2Status(s.0)
}

/// FMI 3.0's log callback: the environment is the importer's sink.
unsafe extern "C" fn log_message(
    env: fmi3InstanceEnvironment,
    s: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    if env.is_null() {
        return;
    }
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: FMI 3.0 passes NUL-terminated strings.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is the LogSink given at instantiation, alive as long as
    // the instance.
    let sink = unsafe { &*(env as *const LogSink) };
    sink.record(LogRecord {
        status: status(s),
        category: text(category),
        message: text(message),
    });
}

impl Fns {
    /// Resolves every function the importer calls (FMI 3.0 requires an FMU
    /// to export them all).
    fn load(lib: &libloading::Library, file: &str) -> Result<Fns, ImportError> {
        macro_rules! sym {
            ($name:literal) => {
                required_symbol!(lib, file, $name)
            };
        }
        Ok(Fns {
            instantiate_cs: sym!("fmi3InstantiateCoSimulation"),
            instantiate_me: sym!("fmi3InstantiateModelExchange"),
            instantiate_se: sym!("fmi3InstantiateScheduledExecution"),
            activate_model_partition: sym!("fmi3ActivateModelPartition"),
            free_instance: sym!("fmi3FreeInstance"),
            set_debug_logging: sym!("fmi3SetDebugLogging"),
            enter_initialization_mode: sym!("fmi3EnterInitializationMode"),
            exit_initialization_mode: sym!("fmi3ExitInitializationMode"),
            terminate: sym!("fmi3Terminate"),
            reset: sym!("fmi3Reset"),
            get_float64: sym!("fmi3GetFloat64"),
            set_float64: sym!("fmi3SetFloat64"),
            get_int32: sym!("fmi3GetInt32"),
            set_int32: sym!("fmi3SetInt32"),
            get_boolean: sym!("fmi3GetBoolean"),
            set_boolean: sym!("fmi3SetBoolean"),
            get_string: sym!("fmi3GetString"),
            set_string: sym!("fmi3SetString"),
            get_float32: sym!("fmi3GetFloat32"),
            set_float32: sym!("fmi3SetFloat32"),
            get_int8: sym!("fmi3GetInt8"),
            set_int8: sym!("fmi3SetInt8"),
            get_uint8: sym!("fmi3GetUInt8"),
            set_uint8: sym!("fmi3SetUInt8"),
            get_int16: sym!("fmi3GetInt16"),
            set_int16: sym!("fmi3SetInt16"),
            get_uint16: sym!("fmi3GetUInt16"),
            set_uint16: sym!("fmi3SetUInt16"),
            get_uint32: sym!("fmi3GetUInt32"),
            set_uint32: sym!("fmi3SetUInt32"),
            get_int64: sym!("fmi3GetInt64"),
            set_int64: sym!("fmi3SetInt64"),
            get_uint64: sym!("fmi3GetUInt64"),
            set_uint64: sym!("fmi3SetUInt64"),
            get_binary: sym!("fmi3GetBinary"),
            set_binary: sym!("fmi3SetBinary"),
            get_fmu_state: sym!("fmi3GetFMUState"),
            set_fmu_state: sym!("fmi3SetFMUState"),
            free_fmu_state: sym!("fmi3FreeFMUState"),
            serialized_size: sym!("fmi3SerializedFMUStateSize"),
            serialize: sym!("fmi3SerializeFMUState"),
            deserialize: sym!("fmi3DeserializeFMUState"),
            do_step: sym!("fmi3DoStep"),
            set_clock: sym!("fmi3SetClock"),
            get_clock: sym!("fmi3GetClock"),
            enter_event_mode: sym!("fmi3EnterEventMode"),
            enter_step_mode: sym!("fmi3EnterStepMode"),
            update_discrete_states: sym!("fmi3UpdateDiscreteStates"),
            enter_continuous_time_mode: sym!("fmi3EnterContinuousTimeMode"),
            completed_integrator_step: sym!("fmi3CompletedIntegratorStep"),
            set_time: sym!("fmi3SetTime"),
            set_continuous_states: sym!("fmi3SetContinuousStates"),
            get_derivatives: sym!("fmi3GetContinuousStateDerivatives"),
            get_event_indicators: sym!("fmi3GetEventIndicators"),
            get_continuous_states: sym!("fmi3GetContinuousStates"),
            get_nominals: sym!("fmi3GetNominalsOfContinuousStates"),
        })
    }
}

/// The importer's [`Api`] over an FMI 3.0 binary: the adapters of this
/// module, with the binary's functions in [`Api::v3`]. `model_exchange`:
/// the description declares Model Exchange (the ME adapters are offered).
pub(crate) fn load(
    lib: libloading::Library,
    file: &str,
    model_exchange: bool,
    fatal: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<Api, ImportError> {
    let fns = Fns::load(&lib, file)?;
    Ok(Api {
        lib: Some(lib),
        get_types_platform,
        get_version,
        set_debug_logging,
        instantiate: instantiate_refused,
        free_instance,
        setup_experiment,
        enter_initialization_mode,
        exit_initialization_mode,
        terminate,
        reset,
        get_real,
        get_integer,
        get_boolean,
        get_string,
        set_real,
        set_integer,
        set_boolean,
        set_string,
        get_fmu_state: Some(get_fmu_state),
        set_fmu_state: Some(set_fmu_state),
        free_fmu_state: Some(free_fmu_state),
        serialized_fmu_state_size: Some(serialized_fmu_state_size),
        serialize_fmu_state: Some(serialize_fmu_state),
        de_serialize_fmu_state: Some(de_serialize_fmu_state),
        get_directional_derivative: None,
        set_real_input_derivatives: None,
        get_real_output_derivatives: None,
        do_step,
        cancel_step: None,
        get_status: None,
        get_real_status: Some(get_real_status),
        get_integer_status: None,
        get_boolean_status: Some(get_boolean_status),
        get_string_status: None,
        me: model_exchange.then_some(MeApi {
            enter_event_mode,
            new_discrete_states,
            enter_continuous_time_mode,
            completed_integrator_step,
            set_time,
            set_continuous_states,
            get_derivatives,
            get_event_indicators,
            get_continuous_states,
            get_nominals_of_continuous_states,
        }),
        v3: Some(fns),
        fatal,
    })
}

// The adapters. Each one's safety contract is the FMI 2.0 function's,
// with `c` a component made by `instantiate`.

unsafe extern "C" fn get_types_platform() -> fmi2String {
    fmi2TypesPlatform.as_ptr() as fmi2String
}

unsafe extern "C" fn get_version() -> fmi2String {
    c"3.0".as_ptr()
}

/// Never called: [`super::Fmu`] instantiates FMI 3.0 FMUs through
/// [`instantiate`](fn@instantiate), which knows the binary's functions.
unsafe extern "C" fn instantiate_refused(
    _: fmi2String,
    _: fmi2Type,
    _: fmi2String,
    _: fmi2String,
    _: *const fmi2CallbackFunctions,
    _: fmi2Boolean,
    _: fmi2Boolean,
) -> fmi2Component {
    std::ptr::null_mut()
}

unsafe extern "C" fn set_debug_logging(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    // SAFETY: `categories` has `n` strings, as FMI 2.0 and 3.0 both ask.
    status(unsafe { (a.f.set_debug_logging)(a.c, (on != 0) as fmi3Boolean, n, categories) })
}

unsafe extern "C" fn free_instance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: made by Box::into_raw in `instantiate`; the importer gives
    // it up with this call.
    let a = unsafe { Box::from_raw(c as *mut Adapter) };
    // SAFETY: the FMI 3.0 instance is live and freed once.
    unsafe { (a.f.free_instance)(a.c) };
}

unsafe extern "C" fn setup_experiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    a.tolerance = (tolerance_defined != 0).then_some(tolerance);
    a.start = start;
    a.stop = (stop_defined != 0).then_some(stop);
    a.last_time = start;
    fmi2Status::fmi2OK
}

unsafe extern "C" fn enter_initialization_mode(c: fmi2Component) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    a.initialized = true;
    // SAFETY: a live instance.
    status(unsafe {
        (a.f.enter_initialization_mode)(
            a.c,
            a.tolerance.is_some() as fmi3Boolean,
            a.tolerance.unwrap_or(0.0),
            a.start,
            a.stop.is_some() as fmi3Boolean,
            a.stop.unwrap_or(0.0),
        )
    })
}

macro_rules! forward {
    ($name:ident, $field:ident) => {
        unsafe extern "C" fn $name(c: fmi2Component) -> fmi2Status {
            // SAFETY: see the adapters' contract.
            let a = unsafe { adapter(c) };
            // SAFETY: a live instance.
            status(unsafe { (a.f.$field)(a.c) })
        }
    };
}

unsafe extern "C" fn exit_initialization_mode(c: fmi2Component) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    // SAFETY: a live instance.
    let s = unsafe { (a.f.exit_initialization_mode)(a.c) };
    if s.0 > fmi3Status::fmi3Warning.0 || !a.event_mode {
        return status(s);
    }
    // A clocked FMU stays in Event Mode for the start's ticks, with the
    // inputs the importer sets there.
    if a.clocked {
        a.clocks_after_initialisation();
        return status(s);
    }
    // With event mode, initialisation ends in Event Mode.
    let e = a.handle_events(a.start, false);
    status(fmi3Status(s.0.max(e.0)))
}
forward!(terminate, terminate);
forward!(enter_event_mode, enter_event_mode);
forward!(enter_continuous_time_mode, enter_continuous_time_mode);

unsafe extern "C" fn reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    a.terminated = false;
    // SAFETY: a live instance.
    let s = unsafe { (a.f.reset)(a.c) };
    if s.0 <= fmi3Status::fmi3Warning.0 {
        a.initialized = false;
        a.shadow.clear();
        *a.clocks = clocks::ClockState::default();
    }
    status(s)
}

/// The FMI 3.0 function an importer's error names for `function` on the
/// instance `c`: the typed one that failed in [`values`], else the one
/// `function` stands for.
///
/// # Safety
/// `c` is a component made by [`instantiate`](fn@instantiate) and not yet freed.
pub(crate) unsafe fn failed_function(c: fmi2Component, function: &'static str) -> &'static str {
    // SAFETY: by the contract.
    let a = unsafe { adapter(c) };
    a.failed.take().unwrap_or_else(|| name(function))
}

unsafe extern "C" fn get_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: see the adapters' contract; the state pointers are opaque
    // and have the same type in both standards.
    let a = unsafe { adapter(c) };
    status(unsafe { (a.f.get_fmu_state)(a.c, s) })
}

unsafe extern "C" fn set_fmu_state(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
    // SAFETY: as for `get_fmu_state`.
    let a = unsafe { adapter(c) };
    a.terminated = false;
    status(unsafe { (a.f.set_fmu_state)(a.c, s) })
}

unsafe extern "C" fn free_fmu_state(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: as for `get_fmu_state`.
    let a = unsafe { adapter(c) };
    status(unsafe { (a.f.free_fmu_state)(a.c, s) })
}

unsafe extern "C" fn serialized_fmu_state_size(
    c: fmi2Component,
    s: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: as for `get_fmu_state`.
    let a = unsafe { adapter(c) };
    status(unsafe { (a.f.serialized_size)(a.c, s, size) })
}

unsafe extern "C" fn serialize_fmu_state(
    c: fmi2Component,
    s: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: as for `get_fmu_state`; a byte is a byte in both standards.
    let a = unsafe { adapter(c) };
    status(unsafe { (a.f.serialize)(a.c, s, bytes as *mut fmi3Byte, size) })
}

unsafe extern "C" fn de_serialize_fmu_state(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    s: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: as for `serialize_fmu_state`.
    let a = unsafe { adapter(c) };
    status(unsafe { (a.f.deserialize)(a.c, bytes as *const fmi3Byte, size, s) })
}

/// fmi3DoStep answered as fmi2DoStep: a request to terminate is
/// fmi2Discard (the importer then asks fmi2GetBooleanStatus), an early
/// return an error, since this master did not allow one.
unsafe extern "C" fn do_step(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    no_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { step(c, t, h, no_prior != 0) }
}

/// The step behind [`do_step`], which the importer's `Instance::do_step`
/// calls directly (one indirect call fewer than through the table).
///
/// # Safety
/// As for the adapters: `c` is a live component made by [`instantiate`](fn@instantiate).
#[inline(always)]
pub(super) unsafe fn step(c: fmi2Component, t: f64, h: f64, no_prior: bool) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    if a.event_mode {
        return a.step_with_events(t, h, no_prior);
    }
    // Without event mode, one fmi3DoStep is the step: nothing to loop
    // over or handle, and the common case stays as short as FMI 2.0's.
    match a.do_step_once(t, h, no_prior) {
        Ok(stepped) => status(stepped.status),
        Err(answer) => answer,
    }
}

unsafe extern "C" fn get_real_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    v: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    if kind != fmi2StatusKind::fmi2LastSuccessfulTime || v.is_null() {
        return fmi2Status::fmi2Discard;
    }
    // SAFETY: non-null and valid for one write.
    unsafe { v.write(a.last_time) };
    fmi2Status::fmi2OK
}

unsafe extern "C" fn get_boolean_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    if kind != fmi2StatusKind::fmi2Terminated || v.is_null() {
        return fmi2Status::fmi2Discard;
    }
    // SAFETY: non-null and valid for one write.
    unsafe { v.write(fmi2Boolean::from(a.terminated)) };
    fmi2Status::fmi2OK
}

unsafe extern "C" fn new_discrete_states(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    let mut flags = [fmi3False; 5];
    let mut next = 0.0;
    let [need, term, nominals, values, defined] = &mut flags;
    // SAFETY: a live instance; every out-argument is valid.
    let s = unsafe {
        (a.f.update_discrete_states)(a.c, need, term, nominals, values, defined, &mut next)
    };
    if !info.is_null() {
        let b = |x: u8| fmi2Boolean::from(x != fmi3False);
        // SAFETY: non-null and valid for one write.
        unsafe {
            info.write(fmi2EventInfo {
                newDiscreteStatesNeeded: b(flags[0]),
                terminateSimulation: b(flags[1]),
                nominalsOfContinuousStatesChanged: b(flags[2]),
                valuesOfContinuousStatesChanged: b(flags[3]),
                nextEventTimeDefined: b(flags[4]),
                nextEventTime: next,
            })
        };
    }
    status(s)
}

unsafe extern "C" fn completed_integrator_step(
    c: fmi2Component,
    no_prior: fmi2Boolean,
    enter_event: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    let (mut e, mut t) = (fmi3False, fmi3False);
    // SAFETY: a live instance; the out-arguments are valid.
    let s = unsafe {
        (a.f.completed_integrator_step)(a.c, (no_prior != 0) as fmi3Boolean, &mut e, &mut t)
    };
    // SAFETY: the importer passes valid out-pointers.
    unsafe {
        if !enter_event.is_null() {
            enter_event.write(fmi2Boolean::from(e != fmi3False));
        }
        if !terminate.is_null() {
            terminate.write(fmi2Boolean::from(t != fmi3False));
        }
    }
    status(s)
}

unsafe extern "C" fn set_time(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    status(unsafe { (a.f.set_time)(a.c, t) })
}

unsafe extern "C" fn set_continuous_states(
    c: fmi2Component,
    x: *const fmi2Real,
    n: usize,
) -> fmi2Status {
    // SAFETY: see the adapters' contract; `x` has `n` entries.
    let a = unsafe { adapter(c) };
    status(unsafe { (a.f.set_continuous_states)(a.c, x, n) })
}

macro_rules! reals {
    ($name:ident, $field:ident) => {
        unsafe extern "C" fn $name(c: fmi2Component, x: *mut fmi2Real, n: usize) -> fmi2Status {
            // SAFETY: see the adapters' contract; `x` has `n` entries.
            let a = unsafe { adapter(c) };
            status(unsafe { (a.f.$field)(a.c, x, n) })
        }
    };
}

reals!(get_derivatives, get_derivatives);
reals!(get_event_indicators, get_event_indicators);
reals!(get_continuous_states, get_continuous_states);
reals!(get_nominals_of_continuous_states, get_nominals);

/// The importer's names of the FMI 2.0 functions, as the FMI 3.0 FMU
/// knows them, for errors.
pub(crate) fn name(fmi2_name: &'static str) -> &'static str {
    match fmi2_name {
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => "fmi3EnterInitializationMode",
        "fmi2ExitInitializationMode" => "fmi3ExitInitializationMode",
        "fmi2Terminate" => "fmi3Terminate",
        "fmi2Reset" => "fmi3Reset",
        "fmi2SetDebugLogging" => "fmi3SetDebugLogging",
        "fmi2GetReal" => "fmi3GetFloat64",
        "fmi2SetReal" => "fmi3SetFloat64",
        "fmi2GetInteger" => "fmi3GetInt32",
        "fmi2SetInteger" => "fmi3SetInt32",
        "fmi2GetBoolean" => "fmi3GetBoolean",
        "fmi2SetBoolean" => "fmi3SetBoolean",
        "fmi2GetString" => "fmi3GetString",
        "fmi2SetString" => "fmi3SetString",
        "fmi2GetFMUstate" => "fmi3GetFMUState",
        "fmi2SetFMUstate" => "fmi3SetFMUState",
        "fmi2FreeFMUstate" => "fmi3FreeFMUState",
        "fmi2SerializedFMUstateSize" => "fmi3SerializedFMUStateSize",
        "fmi2SerializeFMUstate" => "fmi3SerializeFMUState",
        "fmi2DeSerializeFMUstate" => "fmi3DeserializeFMUState",
        "fmi2DoStep" => "fmi3DoStep",
        "fmi2GetBooleanStatus" | "fmi2GetRealStatus" => "fmi3DoStep",
        "fmi2EnterEventMode" => "fmi3EnterEventMode",
        "fmi2NewDiscreteStates" => "fmi3UpdateDiscreteStates",
        "fmi2EnterContinuousTimeMode" => "fmi3EnterContinuousTimeMode",
        "fmi2CompletedIntegratorStep" => "fmi3CompletedIntegratorStep",
        "fmi2SetTime" => "fmi3SetTime",
        "fmi2SetContinuousStates" => "fmi3SetContinuousStates",
        "fmi2GetDerivatives" => "fmi3GetContinuousStateDerivatives",
        "fmi2GetEventIndicators" => "fmi3GetEventIndicators",
        "fmi2GetContinuousStates" => "fmi3GetContinuousStates",
        "fmi2GetNominalsOfContinuousStates" => "fmi3GetNominalsOfContinuousStates",
        other => other,
    }
}

/// The resource path FMI 3.0 gives an FMU: the folder with a trailing
/// separator.
pub(crate) fn resource_path(dir: &std::path::Path) -> CString {
    let mut text = dir.display().to_string();
    if !text.ends_with(std::path::MAIN_SEPARATOR) {
        text.push(std::path::MAIN_SEPARATOR);
    }
    CString::new(text).unwrap_or_default()
}
