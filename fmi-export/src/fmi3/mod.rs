//! The FMI 3.0 export layer: the C functions of FMI 3.0 as thin calls into
//! the version-neutral instance, for the same [`Model`] the FMI 2.0 layer
//! serves.
//!
//! What FMI 3.0 does differently, and where it is answered:
//! - instantiation: one function per interface type, a native resource
//!   path instead of a `file:` URI, a log callback with an environment
//!   (and no instance name, no varargs), and for Co-Simulation the event
//!   mode, early return and intermediate update arguments: here;
//! - the experiment's times come with fmi3EnterInitializationMode (FMI
//!   2.0's fmi2SetupExperiment is gone): here;
//! - one value reference space, with the independent variable `time`,
//!   and getters and setters with `nValues` for thirteen types: `values`;
//! - fmi3DoStep's out-arguments (event handling, terminate, early return,
//!   last successful time) in place of the status functions: `cosim`;
//! - Model Exchange's counts of states and event indicators: `me`.
//!
//! - clocks (Co-Simulation in Event Mode, for an FMU whose description
//!   has them): `clocks` here, over `crate::clocks`.
//!
//! Our FMUs declare no structural parameters, no directional
//! derivatives, no output derivatives and no intermediate updates, and
//! event mode in Co-Simulation only where they have clocks; each function
//! of a capability an FMU lacks refuses with the capability, as the
//! standard requires of an FMU that does not declare it.

use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use ::fmi3::types::*;

use crate::instance::{self, with_instance, Instance, Logger, Standard, Status};
use crate::model::{InstantiateContext, Model};
use crate::parts::{LOG_CALLS, LOG_ERROR};

/// FMI 3.0's function types, which the export macro checks its exports
/// against.
pub use ::fmi3::functions;
/// FMI 3.0's C types, for the export macro.
pub use ::fmi3::types;

mod clocks;
mod cosim;
mod export;
mod me;
mod state;
mod values;

pub use clocks::*;
pub use cosim::*;
pub use me::*;
pub use state::*;
pub use values::*;

/// `fmi3GetVersion`'s answer.
pub const VERSION: &std::ffi::CStr = c"3.0";

/// The FMI 3.0 code of a status.
#[inline]
pub(crate) fn code(s: Status) -> fmi3Status {
    fmi3Status(s.code())
}

/// Runs `f` on the FMI 3.0 instance behind `c` (see
/// `instance::with_instance`) and returns its FMI 3.0 code.
///
/// # Safety
/// `c` is null or an instance made by this module's instantiation for this
/// `M`.
#[inline]
pub(crate) unsafe fn with<M: Model>(
    c: fmi3Instance,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    code(unsafe { with_instance::<M>(c, function, f) })
}

/// Sends one message through the importer's log callback, if it gave one.
pub(crate) fn emit(
    env: fmi3InstanceEnvironment,
    callback: fmi3LogMessageCallback,
    status: Status,
    category: &str,
    message: &str,
) {
    let Some(log) = callback else {
        return;
    };
    let clean = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
    let (category, message) = (clean(category), clean(message));
    // SAFETY: the callback was supplied by the importer for exactly this
    // use, with `env` as its first argument; both strings are valid and
    // NUL-terminated for the duration of the call.
    unsafe { log(env, code(status), category.as_ptr(), message.as_ptr()) };
}

/// The interface an instantiation function creates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// fmi3InstantiateModelExchange.
    ModelExchange,
    /// fmi3InstantiateCoSimulation.
    CoSimulation,
    /// fmi3InstantiateScheduledExecution.
    ScheduledExecution,
}

/// The arguments of Scheduled Execution instantiation beyond the common
/// ones: the importer's preemption callbacks (`clockUpdate` serves output
/// clocks, which our FMUs do not have).
#[derive(Debug, Clone, Copy)]
pub struct ScheduledArgs {
    /// `lockPreemption`.
    pub lock: fmi3LockPreemptionCallback,
    /// `unlockPreemption`.
    pub unlock: fmi3UnlockPreemptionCallback,
}

/// The arguments of Co-Simulation instantiation that Model Exchange does
/// not have, in the standard's order.
#[derive(Debug, Clone, Copy)]
pub struct CoSimulationArgs {
    /// `eventModeUsed`.
    pub event_mode_used: fmi3Boolean,
    /// `earlyReturnAllowed`.
    pub early_return_allowed: fmi3Boolean,
}

/// The resource folder from FMI 3.0's `resourcePath`: a native absolute
/// path (with a trailing separator). A `file:` URI, which some importers
/// pass out of FMI 2.0 habit, is read as one.
fn resource_dir(path: &str) -> Option<PathBuf> {
    if path.starts_with("file:") {
        crate::fmi2::path_from_uri(path)
    } else if path.is_empty() {
        None
    } else {
        Some(PathBuf::from(path))
    }
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateCoSimulation`.
///
/// # Safety
/// Pointer arguments are null or valid for the call, as FMI 3.0 requires.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    interface: Interface,
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    cs: Option<CoSimulationArgs>,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    se: Option<ScheduledArgs>,
) -> fmi3Instance {
    let function = match interface {
        Interface::ModelExchange => "fmi3InstantiateModelExchange",
        Interface::CoSimulation => "fmi3InstantiateCoSimulation",
        Interface::ScheduledExecution => "fmi3InstantiateScheduledExecution",
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        let fail = |msg: String| emit(env, log, Status::Error, LOG_ERROR, &msg);
        // SAFETY: each is null or a NUL-terminated string (FMI 3.0).
        let (name, token, path) = unsafe {
            (
                crate::instance::c_str(instance_name),
                crate::instance::c_str(token),
                crate::instance::c_str(resource_path),
            )
        };
        let Some(name) = name else {
            fail(format!("{function}: instanceName is NULL"));
            return std::ptr::null_mut();
        };
        let Some(token) = token else {
            fail(format!("{function}: instantiationToken is NULL"));
            return std::ptr::null_mut();
        };
        // Early return is allowed or not: our steps never return early, so
        // either answer is met.
        let event_mode = cs.is_some_and(|cs| cs.event_mode_used != fmi3False);
        let ctx = InstantiateContext {
            instance_name: name,
            resource_dir: path.and_then(resource_dir),
        };
        let me = interface == Interface::ModelExchange;
        let Some((mut model, description)) =
            instance::create::<M>(Standard::Fmi3, function, &ctx, token, me, &fail)
        else {
            return std::ptr::null_mut();
        };
        // FMI 3.0 (4.2.1): eventModeUsed may only be true when the FMU
        // declares hasEventMode, which ours do where they have clocks.
        if event_mode {
            if description.clocks.is_empty() {
                fail(format!(
                    "{function}: eventModeUsed is true, but this FMU declares no event mode (hasEventMode is false): it has no clocks and no events to handle in Co-Simulation"
                ));
                return std::ptr::null_mut();
            }
            model.use_clocks();
        }
        let scheduled = interface == Interface::ScheduledExecution;
        if scheduled {
            let declared = description.scheduled_execution.is_some();
            if let Err(e) = model.use_partitions().and_then(|()| {
                if declared {
                    Ok(())
                } else {
                    Err("the description declares no ScheduledExecution".to_string())
                }
            }) {
                fail(format!(
                    "{function}: Scheduled Execution is not supported: {e}"
                ));
                return std::ptr::null_mut();
            }
        }
        let logger = Logger::Fmi3 { env, callback: log };
        let mut inst = Instance::new(
            model,
            &description,
            logger,
            logging_on != fmi3False,
            me,
            Standard::Fmi3,
        );
        inst.clocks.used = event_mode;
        inst.scheduled = scheduled;
        inst.preemption = se.and_then(|a| a.lock.zip(a.unlock));
        inst.log(
            Status::Ok,
            LOG_CALLS,
            &format!("{function}: instantiation token {token}"),
        );
        Box::into_raw(Box::new(inst)) as fmi3Instance
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3ActivateModelPartition` (`crate::scheduled`).
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn activate_model_partition<M: Model>(
    c: fmi3Instance,
    clock: fmi3ValueReference,
    time: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3ActivateModelPartition";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.activate_partition(F, clock, time)) }
}

/// `fmi3FreeInstance`: a null instance is ignored.
///
/// # Safety
/// `c` is null or an instance made by [`instantiate`], given up here.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    // SAFETY: forwarded contract.
    unsafe { instance::free::<M>(c, "fmi3FreeInstance") }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// `categories` points to `n` strings when `n > 0`; `c` is null or a live instance of this layer's.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    categories: *const *const c_char,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            match crate::instance::category_names(inst, F, n, categories) {
                Ok(names) => inst.set_debug_logging(F, on != fmi3False, &names),
                Err(s) => s,
            }
        })
    }
}

/// `fmi3EnterInitializationMode`: the experiment's times, then
/// initialisation mode. A refused time leaves the instance instantiated.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3EnterInitializationMode";
    let stop = (stop_time_defined != fmi3False).then_some(stop_time);
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| match inst.setup(F, start_time, stop) {
            Status::Ok => inst.enter_initialization(F),
            refused => refused,
        })
    }
}

/// `fmi3ExitInitializationMode`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3ExitInitializationMode";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.exit_initialization(F)) }
}

/// `fmi3EnterEventMode`: Model Exchange, or Co-Simulation with clocks
/// run in Event Mode (`eventModeUsed`).
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn enter_event_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterEventMode";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if inst.clocked_cs() {
                return inst.enter_cs_event_mode(F);
            }
            if !inst.model_exchange {
                return inst.error(&format!("{F}: this Co-Simulation instance has no event mode (the FMU declares hasEventMode false, or it was instantiated without eventModeUsed)"));
            }
            inst.enter_event_mode(F)
        })
    }
}

/// `fmi3Terminate`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Terminate";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.terminate(F)) }
}

/// `fmi3Reset`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, "fmi3Reset", |inst| inst.reset()) }
}

/// `fmi3UpdateDiscreteStates`: in Co-Simulation's Event Mode, the
/// instant of the active clocks runs (`crate::clocks`); our models have
/// no other discrete states and no time events, so the event iteration
/// ends at once.
///
/// # Safety
/// The six out-pointers are valid for one write each; `c` is null or a live instance
/// of this layer's.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: Model>(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3UpdateDiscreteStates";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if !inst.clocked_cs() {
                if let Err(s) = inst.require_me(F, &crate::me::EVENT) {
                    return s;
                }
            }
            let flags = [
                discrete_states_need_update,
                terminate_simulation,
                nominals_changed,
                values_changed,
                next_event_time_defined,
            ];
            if flags.iter().any(|p| p.is_null()) || next_event_time.is_null() {
                return inst.error(&format!("{F}: an out-argument is NULL"));
            }
            if inst.clocked_cs() {
                let s = inst.update_clocks(F);
                if s != Status::Ok {
                    return s;
                }
            }
            for p in flags {
                // SAFETY: non-null and valid for one write by contract.
                p.write(fmi3False);
            }
            // SAFETY: as above.
            next_event_time.write(0.0);
            // No other discrete states: the iteration is complete.
            inst.iteration_pending = false;
            Status::Ok
        })
    }
}

/// `fmi3EvaluateDiscreteStates`: nothing to evaluate, in the phases where
/// values may be read.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn evaluate_discrete_states<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EvaluateDiscreteStates";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            match inst.require(F, &crate::values::GET_PHASES) {
                Ok(()) => Status::Ok,
                Err(s) => s,
            }
        })
    }
}

/// A function of a capability the FMU does not declare: it logs which and
/// returns fmi3Error.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn unsupported<M: Model>(c: fmi3Instance, function: &str, why: &str) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |inst| {
            inst.error(&format!("{function} is not supported: {why}"))
        })
    }
}
