//! A system's values between and after steps: the system inputs, a
//! component's variables read or set by name, warnings collected from the
//! FMUs, termination, and what a caller may ask of the system (its
//! components, connections, outputs, logs).

use std::path::PathBuf;

use fmi2::description::{Causality, ModelDescription};

use super::{time_text, StopRequest, System, SystemError, Value, VarType};
use crate::import::LogRecord;

impl System {
    /// Whether a NaN or infinite output goes on into connections and
    /// results (`true`) or stops the run with [`SystemError::NonFinite`]
    /// (`false`, the default: a clearance result must not rest on NaN).
    pub fn set_allow_non_finite(&mut self, allow: bool) {
        self.allow_non_finite = allow;
    }

    /// Whether [`System::set_allow_non_finite`] allows them.
    pub fn allows_non_finite(&self) -> bool {
        self.allow_non_finite
    }

    /// Runs of this system (and of its duplicates made afterwards) watch
    /// `stop`: once it is requested, a run stops at its next communication
    /// point with [`SystemError::Stopped`], the rows so far written and
    /// every instance terminated.
    pub fn set_stop_request(&mut self, stop: Option<StopRequest>) {
        self.stop = stop;
    }

    /// The error for a non-finite Real output `vr` of component `c`.
    pub(super) fn non_finite(&self, c: usize, vr: u32, value: f64, time: f64) -> SystemError {
        let comp = &self.comps[c];
        let variable = comp
            .fmu
            .description
            .model_variables
            .iter()
            .find(|v| {
                v.value_reference == vr
                    && v.causality == Causality::Output
                    && VarType::of(v) == VarType::Real
            })
            .map_or_else(|| format!("#{vr}"), |v| v.name.clone());
        SystemError::NonFinite {
            component: comp.name.clone(),
            variable,
            value,
            time,
        }
    }

    /// Sets the value of system input `index` for the coming steps.
    pub fn set_input(&mut self, index: usize, value: f64) {
        if let Some(p) = &mut self.plan {
            let k = p.input_slot + index;
            if let Some(s) = p.slots.get_mut(k) {
                *s = value;
            }
        }
    }

    /// Sets a Real input directly (`"controller.eta_cmd"`), by name.
    pub fn set(&mut self, what: &str, value: f64, time: f64) -> Result<(), SystemError> {
        let (end, ty) = self
            .resolve(what, "variable", Causality::Input)
            .map_err(|reason| SystemError::Variable {
                what: what.to_string(),
                reason,
            })?;
        if ty != VarType::Real {
            return Err(SystemError::Variable {
                what: what.to_string(),
                reason: format!("is {}, not Real", ty.name()),
            });
        }
        let r = self.comps[end.comp].inst.set_real(&[end.vr], &[value]);
        self.call(end.comp, time, r)
    }

    /// Reads a variable of any causality and type.
    pub fn get_value(&mut self, what: &str, time: f64) -> Result<Value, SystemError> {
        let (c, v) = self.lookup(what).map_err(|reason| SystemError::Variable {
            what: what.to_string(),
            reason,
        })?;
        let (vr, ty) = (v.value_reference, VarType::of(v));
        match ty {
            VarType::Real => self.read(c, vr, ty, time).map(Value::Real),
            VarType::Integer => self.read(c, vr, ty, time).map(|x| Value::Integer(x as i32)),
            VarType::Boolean => self.read(c, vr, ty, time).map(|x| Value::Boolean(x != 0.0)),
            VarType::String => self.read_text(c, vr, time).map(Value::String),
        }
    }

    /// Reads a String variable.
    pub(super) fn read_text(
        &mut self,
        c: usize,
        vr: u32,
        time: f64,
    ) -> Result<String, SystemError> {
        let mut out = [String::new()];
        let r = self.comps[c].inst.get_string(&[vr], &mut out);
        self.call(c, time, r)?;
        let [text] = out;
        Ok(text)
    }

    /// Reads a numeric variable of any causality (Integer and Boolean as
    /// numbers; a String is refused: [`System::get_value`] reads it).
    pub fn get(&mut self, what: &str, time: f64) -> Result<f64, SystemError> {
        let (c, v) = self.lookup(what).map_err(|reason| SystemError::Variable {
            what: what.to_string(),
            reason,
        })?;
        let (vr, ty) = (v.value_reference, VarType::of(v));
        self.read(c, vr, ty, time).map_err(|e| match e {
            SystemError::Usage(reason) => SystemError::Variable {
                what: what.to_string(),
                reason,
            },
            e => e,
        })
    }

    pub(super) fn read(
        &mut self,
        c: usize,
        vr: u32,
        ty: VarType,
        time: f64,
    ) -> Result<f64, SystemError> {
        let inst = &mut self.comps[c].inst;
        let r = match ty {
            VarType::Real => {
                let mut out = [0.0];
                inst.get_real(&[vr], &mut out).map(|()| out[0])
            }
            VarType::Integer => {
                let mut out = [0];
                inst.get_integer(&[vr], &mut out)
                    .map(|()| f64::from(out[0]))
            }
            VarType::Boolean => {
                let mut out = [false];
                inst.get_boolean(&[vr], &mut out)
                    .map(|()| f64::from(u8::from(out[0])))
            }
            VarType::String => {
                return Err(SystemError::Usage("is a String, not a number".to_string()))
            }
        };
        self.call(c, time, r)
    }

    pub(super) fn collect_warnings(&mut self, t: f64) {
        for c in &self.comps {
            let (n, log) = c.inst.take_warnings();
            if n == 0 {
                continue;
            }
            let text = log
                .iter()
                .map(|r| r.message.as_str())
                .collect::<Vec<_>>()
                .join("; ");
            self.warnings.push(format!(
                "component '{}' at t = {}: warning{}",
                c.name,
                time_text(t),
                if text.is_empty() {
                    String::new()
                } else {
                    format!(": {text}")
                }
            ));
        }
    }

    /// Warnings collected since the last call (`component 'x' at t = ..:
    /// warning: <the FMU's log lines>`).
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// Terminates every component (after a run).
    pub fn terminate(&mut self, t: f64) -> Result<(), SystemError> {
        for c in 0..self.comps.len() {
            let r = self.comps[c].inst.terminate();
            self.call(c, t, r)?;
        }
        Ok(())
    }

    /// The extracted `resources/` folder of a component's FMU.
    pub fn resources_of(&self, component: &str) -> Option<PathBuf> {
        self.comps
            .iter()
            .find(|c| c.name == component)
            .map(|c| c.fmu.resources())
    }

    /// The last log lines of a component (for reports after a failure).
    pub fn log_of(&self, component: &str) -> Vec<LogRecord> {
        self.comps
            .iter()
            .find(|c| c.name == component)
            .map(|c| c.inst.take_log())
            .unwrap_or_default()
    }

    /// Component names in the order added.
    pub fn components(&self) -> Vec<&str> {
        self.comps.iter().map(|c| c.name.as_str()).collect()
    }

    /// The description of a component.
    pub fn description(&self, component: &str) -> Option<&ModelDescription> {
        self.comps
            .iter()
            .find(|c| c.name == component)
            .map(|c| &c.fmu.description)
    }

    /// Names of the variables connected, `(from, to)`.
    pub fn connections(&self) -> &[(String, String)] {
        &self.names
    }

    /// Every output of every component, `comp.var`, in order: the default
    /// columns of a run.
    pub fn output_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        for c in &self.comps {
            for var in &c.fmu.description.model_variables {
                if var.causality == Causality::Output {
                    v.push(format!("{}.{}", c.name, var.name));
                }
            }
        }
        v
    }
}
