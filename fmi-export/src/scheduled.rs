//! FMI 3.0 Scheduled Execution as an instance runs it: after
//! initialisation the instance is in Clock Activation Mode, where the
//! importer sets inputs, activates a model partition (one input clock)
//! at its tick with `fmi3ActivateModelPartition`, and reads outputs. The
//! model runs the partition ([`Model::activate_partition`]), which checks
//! that the time is the clock's tick; the instance keeps the time of the
//! last activation for its messages.
//!
//! Preemption: every activation runs between the importer's
//! `lockPreemption` and `unlockPreemption` (FMI 3.0, 5.2.4), so no
//! partition of this instance interrupts another halfway: our partitions
//! share the law's outputs, and each is a few multiply-adds. An importer
//! that calls one instance from several threads must still not call it
//! from two at once outside an activation (the rule of every other FMI
//! function).

use crate::instance::{Instance, Phase, Status};
use crate::model::Model;
use crate::parts::LOG_CALLS;

/// The importer's preemption callbacks.
pub(crate) type Preemption = (unsafe extern "C" fn(), unsafe extern "C" fn());

impl<M: Model> Instance<M> {
    /// The name of the interface this instance was created for.
    pub(crate) fn interface_name(&self) -> &'static str {
        if self.model_exchange {
            "Model Exchange"
        } else if self.scheduled {
            "Scheduled Execution"
        } else {
            "Co-Simulation"
        }
    }

    /// `fmi3ActivateModelPartition`: the partition of the input clock
    /// `vr` at `time`, run by the model under the importer's preemption
    /// lock. A refusal (the model's, or a call out of place) changes
    /// nothing.
    pub(crate) fn activate_partition(&mut self, function: &str, vr: u32, time: f64) -> Status {
        if !self.scheduled {
            return self.error(&format!(
                "{function} is a Scheduled Execution function, but the instance was created for {}",
                self.interface_name()
            ));
        }
        if let Err(s) = self.require(function, &[Phase::ClockActivationMode]) {
            return s;
        }
        let Some(k) = self.clocks.index(vr) else {
            return self.error(&format!(
                "{function}: unknown value reference {vr} for a Clock variable"
            ));
        };
        let name = &self.clocks.clocks[k].name;
        if !self.clocks.clocks[k].input {
            return self.error(&format!(
                "{function}: the clock '{name}' is not an input clock: only an input clock's partition is activated"
            ));
        }
        if !time.is_finite() {
            return self.error(&format!(
                "{function}: the activation time {time} of the clock '{name}' is not finite"
            ));
        }
        if let Some((lock, _)) = self.preemption {
            // SAFETY: the importer's callback, given at instantiation for
            // exactly this use; it takes no argument.
            unsafe { lock() };
        }
        let done = self.model.activate_partition(k, time);
        if let Some((_, unlock)) = self.preemption {
            // SAFETY: as above.
            unsafe { unlock() };
        }
        match done {
            Ok(()) => {
                self.time = time;
                if self.debug_logging {
                    self.log(
                        Status::Ok,
                        LOG_CALLS,
                        &format!(
                            "{function}: the partition of '{name}' at t = {} s",
                            fmi2::time_text(time)
                        ),
                    );
                }
                Status::Ok
            }
            Err(e) => self.error(&format!("{function}: {e}")),
        }
    }
}
