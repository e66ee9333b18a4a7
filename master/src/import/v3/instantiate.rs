//! Instantiating an FMI 3.0 FMU for the importer: the interface asked
//! for (Co-Simulation, with event mode and early return when the FMU has
//! them; Model Exchange; Scheduled Execution, with this master's
//! callbacks), and the adapter that then stands for the instance.

use std::collections::HashMap;
use std::ffi::{c_void, CStr};
use std::sync::Arc;

use fmi2::types::*;
use fmi3::types::*;

use super::{log_message, Adapter, Fns, Setup};
use crate::import::log::LogSink;

/// The FMI 3.0 interface an instance is made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// fmi3InstantiateCoSimulation.
    CoSimulation,
    /// fmi3InstantiateModelExchange.
    ModelExchange,
    /// fmi3InstantiateScheduledExecution.
    ScheduledExecution,
}

impl Kind {
    /// The instantiation function's name.
    pub(crate) fn function(self) -> &'static str {
        match self {
            Kind::CoSimulation => "fmi3InstantiateCoSimulation",
            Kind::ModelExchange => "fmi3InstantiateModelExchange",
            Kind::ScheduledExecution => "fmi3InstantiateScheduledExecution",
        }
    }
}

/// The preemption callbacks this master gives a Scheduled Execution
/// instance: it activates partitions one at a time from one thread, so
/// there is nothing to lock.
unsafe extern "C" fn no_preemption() {}

/// The clock update callback: this master runs no output clocks in
/// Scheduled Execution, so an update has nothing to wake.
unsafe extern "C" fn no_clock_update(_: fmi3InstanceEnvironment) {}

/// Instantiates an FMI 3.0 FMU: the component the importer holds is the
/// adapter; null (with the FMU's log lines in `sink`) when the FMU
/// refused.
///
/// # Safety
/// `sink` outlives the instance.
// The arguments are fmi3Instantiate's, with what the adapter keeps.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn instantiate(
    f: &Fns,
    name: &CStr,
    token: &CStr,
    resources: &CStr,
    kind: Kind,
    logging: bool,
    sink: *const LogSink,
    setup: &Arc<Setup>,
) -> fmi2Component {
    let env = sink as *mut c_void;
    let log = Some(log_message as unsafe extern "C" fn(_, _, _, _));
    let model_exchange = kind == Kind::ModelExchange;
    let scheduled = kind == Kind::ScheduledExecution;
    // SAFETY: every string is NUL-terminated and lives across the call;
    // the sink, our environment, outlives the instance.
    let c = unsafe {
        if model_exchange {
            (f.instantiate_me)(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                fmi3False,
                logging as fmi3Boolean,
                env,
                log,
            )
        } else if scheduled {
            (f.instantiate_se)(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                fmi3False,
                logging as fmi3Boolean,
                env,
                log,
                Some(no_clock_update),
                Some(no_preemption),
                Some(no_preemption),
            )
        } else {
            (f.instantiate_cs)(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                fmi3False,
                logging as fmi3Boolean,
                setup.event_mode as fmi3Boolean,
                setup.early_return as fmi3Boolean,
                std::ptr::null(),
                0,
                env,
                log,
                None,
            )
        }
    };
    if c.is_null() {
        return std::ptr::null_mut();
    }
    Box::into_raw(Box::new(Adapter {
        f: *f,
        c,
        sink,
        tolerance: None,
        start: 0.0,
        stop: None,
        terminated: false,
        last_time: 0.0,
        setup: setup.clone(),
        event_mode: scheduled || (!model_exchange && setup.event_mode),
        shadow: HashMap::new(),
        initialized: false,
        failed: None,
        texts: Vec::new(),
        clocked: setup.clocks.is_some() && (scheduled || (!model_exchange && setup.event_mode)),
        scheduled,
        clocks: Box::default(),
    })) as fmi2Component
}
