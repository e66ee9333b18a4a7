//! Building a system: its components, their connections, the system
//! inputs driven from outside and the start values set before a run, each
//! checked as it is added (types, causalities, a second feeder, unknown
//! names) so that a bad system is refused before anything runs.

use std::path::Path;

use fmi2::description::{Causality, ScalarVariable, VariableKind};

use super::interface::instantiate;
use super::{
    declared_start, nearest, Component, Endpoint, Feeder, Interface, System, SystemError,
    SystemInput, Value, VarType,
};
use crate::import::Fmu;

impl System {
    /// Adds a component from an `.fmu` file, as Co-Simulation when the FMU
    /// provides it and as Model Exchange otherwise.
    pub fn add(&mut self, name: &str, path: &Path) -> Result<(), SystemError> {
        self.add_with(name, path, Interface::Auto)
    }

    /// Adds a component from an `.fmu` file through the interface given.
    pub fn add_with(
        &mut self,
        name: &str,
        path: &Path,
        interface: Interface,
    ) -> Result<(), SystemError> {
        if self.comps.iter().any(|c| c.name == name) {
            return Err(SystemError::Usage(format!(
                "component '{name}' is already in the system"
            )));
        }
        let err = |source| SystemError::Import {
            component: name.to_string(),
            source,
        };
        let fmu = Fmu::open(path).map_err(err)?;
        let interface = interface.resolve(&fmu.description);
        let (inst, me) = instantiate(&fmu, name, interface, self.solver)?;
        // Said once, when the run's first warnings are passed on.
        for w in &fmu.warnings {
            self.warnings.push(format!(
                "component '{name}': {}: modelDescription.xml: {w}",
                path.display()
            ));
        }
        self.comps.push(Component {
            name: name.to_string(),
            fmu,
            inst,
            me,
            interface,
        });
        self.plan = None;
        Ok(())
    }

    /// The start value `comp.var` will be given: the last one set, else
    /// the one its description declares (`None` when it declares none).
    pub fn start_value(&self, what: &str) -> Result<Option<Value>, String> {
        let (c, v) = self.lookup(what)?;
        let end = Endpoint {
            comp: c,
            vr: v.value_reference,
            ty: VarType::of(v),
        };
        if let Some((_, value)) = self.starts.iter().rev().find(|(e, _)| *e == end) {
            return Ok(Some(value.clone()));
        }
        Ok(declared_start(v))
    }

    /// The variable `comp.var` names, or why there is none (unknown
    /// component or variable, with the nearest names).
    pub fn variable(&self, what: &str) -> Result<&ScalarVariable, String> {
        self.lookup(what).map(|(_, v)| v)
    }

    /// The shape and the element names (`comp.var[i,j]`, row-major) of
    /// the array `comp.var` of an FMI 3.0 component, whose elements are
    /// its variables; `None` when `var` names no array there, or names a
    /// variable (which is taken first: that costs one lookup, where the
    /// elements take a scan of the component's variables).
    pub fn array_elements(&self, what: &str) -> Option<(Vec<u64>, Vec<String>)> {
        let (comp, var) = what.split_once('.')?;
        let c = self.comps.iter().find(|c| c.name == comp)?;
        if c.fmu.variable_index(var).is_some() {
            return None;
        }
        let prefix = format!("{var}[");
        let mut shape: Vec<u64> = Vec::new();
        let mut names = Vec::new();
        for v in &c.fmu.description.model_variables {
            let Some(index) = v
                .name
                .strip_prefix(&prefix)
                .and_then(|rest| rest.strip_suffix(']'))
            else {
                continue;
            };
            let Ok(index) = index
                .split(',')
                .map(str::parse::<u64>)
                .collect::<Result<Vec<u64>, _>>()
            else {
                continue;
            };
            if shape.is_empty() {
                shape = vec![0; index.len()];
            }
            if index.len() != shape.len() {
                return None;
            }
            for (s, i) in shape.iter_mut().zip(&index) {
                *s = (*s).max(*i);
            }
            names.push(format!("{comp}.{}", v.name));
        }
        let count: u64 = shape.iter().product();
        (!names.is_empty() && count == names.len() as u64).then_some((shape, names))
    }

    /// The component and variable `comp.var` names.
    pub(super) fn lookup(&self, what: &str) -> Result<(usize, &ScalarVariable), String> {
        let (comp, var) = what
            .split_once('.')
            .ok_or_else(|| format!("'{what}' is not of the form component.variable"))?;
        let c = self
            .comps
            .iter()
            .position(|c| c.name == comp)
            .ok_or_else(|| {
                format!(
                    "unknown component '{comp}' (nearest: {})",
                    nearest(comp, self.comps.iter().map(|c| c.name.as_str()))
                )
            })?;
        let d = &self.comps[c].fmu.description;
        let v = self.comps[c]
            .fmu
            .variable_index(var)
            .map(|k| &d.model_variables[k])
            .ok_or_else(|| {
                format!(
                    "component '{comp}' has no variable '{var}' (nearest: {})",
                    nearest(var, d.model_variables.iter().map(|v| v.name.as_str()))
                )
            })?;
        Ok((c, v))
    }

    pub(super) fn resolve(
        &self,
        what: &str,
        end: &str,
        want: Causality,
    ) -> Result<(Endpoint, VarType), String> {
        let (c, v) = self.lookup(what)?;
        if v.causality != want {
            return Err(format!(
                "the {end} '{what}' has causality {}, not {}",
                v.causality.as_str(),
                want.as_str()
            ));
        }
        Ok((
            Endpoint {
                comp: c,
                vr: v.value_reference,
                ty: VarType::of(v),
            },
            VarType::of(v),
        ))
    }

    pub(super) fn fed_by(&self, dst: Endpoint) -> Option<String> {
        self.fed.get(&dst).map(|f| match *f {
            Feeder::Connection(k) => format!("'{}'", self.names[k].0),
            Feeder::Input(i) => format!("the system input '{}'", self.inputs[i].name),
        })
    }

    /// Connects an output to an input (`"plant.q" -> "adc.q"`).
    pub fn connect(&mut self, from: &str, to: &str) -> Result<(), SystemError> {
        let err = |reason: String| SystemError::Connection {
            from: from.to_string(),
            to: to.to_string(),
            reason,
        };
        let (src, st) = self
            .resolve(from, "source", Causality::Output)
            .map_err(err)?;
        let (dst, dt) = self
            .resolve(to, "destination", Causality::Input)
            .map_err(err)?;
        if st != dt {
            return Err(err(format!(
                "type mismatch: '{from}' is {}, '{to}' is {}",
                st.name(),
                dt.name()
            )));
        }
        if let Some(by) = self.fed_by(dst) {
            return Err(err(format!(
                "the input '{to}' is already connected (from {by})"
            )));
        }
        self.fed.insert(dst, Feeder::Connection(self.conns.len()));
        self.conns.push((src, dst));
        self.names.push((from.to_string(), to.to_string()));
        self.plan = None;
        Ok(())
    }

    /// Declares a system input `name` feeding the Real inputs `targets`
    /// (`comp.var`); its value is given at every step by the driver of
    /// [`System::run`]. Returns its index among the system inputs.
    pub fn add_input(&mut self, name: &str, targets: &[&str]) -> Result<usize, SystemError> {
        if self.input_by_name.contains_key(name) {
            return Err(SystemError::Usage(format!(
                "system input '{name}' is declared twice"
            )));
        }
        let mut ends = Vec::new();
        for to in targets {
            let err = |reason: String| SystemError::Connection {
                from: name.to_string(),
                to: to.to_string(),
                reason,
            };
            let (dst, ty) = self
                .resolve(to, "destination", Causality::Input)
                .map_err(err)?;
            if ty != VarType::Real {
                return Err(err(format!(
                    "type mismatch: the system input is Real, '{to}' is {}",
                    ty.name()
                )));
            }
            if let Some(by) = self.fed_by(dst).or_else(|| {
                ends.contains(&dst)
                    .then(|| format!("the system input '{name}'"))
            }) {
                return Err(err(format!(
                    "the input '{to}' is already connected (from {by})"
                )));
            }
            ends.push(dst);
        }
        let index = self.inputs.len();
        for &dst in &ends {
            self.fed.insert(dst, Feeder::Input(index));
        }
        self.input_by_name.insert(name.to_string(), index);
        self.inputs.push(SystemInput {
            name: name.to_string(),
            targets: ends,
        });
        self.plan = None;
        Ok(index)
    }

    /// The index of the system input `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.input_by_name.get(name).copied()
    }

    /// The value a system input holds when nothing drives it: the start
    /// value of the first input it feeds (0 if that has none).
    pub fn input_start(&self, index: usize) -> f64 {
        let Some(t) = self.inputs.get(index).and_then(|i| i.targets.first()) else {
            return 0.0;
        };
        self.comps[t.comp]
            .fmu
            .description
            .model_variables
            .iter()
            .find(|v| {
                v.value_reference == t.vr
                    && v.causality == Causality::Input
                    && VarType::of(v) == VarType::Real
            })
            .and_then(|v| match v.kind {
                VariableKind::Real { start, .. } => start,
                _ => None,
            })
            .unwrap_or(0.0)
    }

    /// Names of the system inputs, in index order.
    pub fn input_names(&self) -> Vec<&str> {
        self.inputs.iter().map(|i| i.name.as_str()).collect()
    }

    /// Gives `comp.var` a value before initialisation (a parameter, a start
    /// value, or a constant input). Type and causality are checked now;
    /// the FMU checks the value when [`System::initialize`] applies it.
    pub fn set_start(&mut self, what: &str, value: Value) -> Result<(), SystemError> {
        let end = self.start_endpoint(what, &value)?;
        // The last value given wins when the starts are applied in order;
        // earlier ones stay, so that [`System::reset`] can go back to a mark.
        self.starts.push((end, value));
        Ok(())
    }

    /// Whether [`System::set_start`] would take `value` for `what`,
    /// without taking it.
    pub fn check_start(&self, what: &str, value: &Value) -> Result<(), SystemError> {
        self.start_endpoint(what, value).map(|_| ())
    }

    pub(super) fn start_endpoint(
        &self,
        what: &str,
        value: &Value,
    ) -> Result<Endpoint, SystemError> {
        let err = |reason: String| SystemError::Variable {
            what: what.to_string(),
            reason,
        };
        let (c, v) = self.lookup(what).map_err(err)?;
        let ty = VarType::of(v);
        let ok = matches!(
            (ty, value),
            (VarType::Real, Value::Real(_))
                | (VarType::Integer, Value::Integer(_))
                | (VarType::Boolean, Value::Boolean(_))
                | (VarType::String, Value::String(_))
        );
        if !ok {
            let (kind, shown) = match value {
                Value::Real(x) => ("a Real", format!("{x:?}")),
                Value::Integer(i) => ("an Integer", i.to_string()),
                Value::Boolean(b) => ("a Boolean", b.to_string()),
                Value::String(t) => ("a String", format!("{t:?}")),
            };
            return Err(err(format!(
                "is {}; the value given is {kind} ({shown})",
                ty.name()
            )));
        }
        if matches!(value, Value::String(t) if t.contains('\0')) {
            return Err(err(
                "is a String; the value given holds a NUL byte, which no FMI string can carry"
                    .to_string(),
            ));
        }
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            return Err(err(format!(
                "has causality {}; only parameters and inputs can be set",
                v.causality.as_str()
            )));
        }
        if v.variability == fmi2::description::Variability::Constant {
            return Err(err("is a constant".to_string()));
        }
        let end = Endpoint {
            comp: c,
            vr: v.value_reference,
            ty,
        };
        if v.causality == Causality::Input {
            if let Some(by) = self.fed_by(end) {
                return Err(err(format!(
                    "is an input already connected (from {by}); a value set now would be overwritten"
                )));
            }
        }
        Ok(end)
    }
}
