//! Which of its FMU's interfaces a component runs through: Co-Simulation
//! (the FMU steps itself) or Model Exchange (the master's runner,
//! [`crate::me`], integrates it), chosen when it is added and changeable
//! before initialisation; the runners' options and the reporting of their
//! failures.

use super::*;

/// Which of an FMU's interfaces a component uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interface {
    /// Co-Simulation when the FMU provides it, else Model Exchange.
    #[default]
    Auto,
    /// Co-Simulation: the FMU steps itself.
    CoSimulation,
    /// Model Exchange: this master's solver integrates it
    /// ([`crate::me`]).
    ModelExchange,
    /// FMI 3.0 Scheduled Execution: the FMU's clocks are model partitions
    /// this master activates at their ticks, in priority order, on the
    /// communication grid.
    ScheduledExecution,
}

impl Interface {
    /// The interface called `name`: `auto`, `cs`, `me` or `se`.
    pub fn from_name(name: &str) -> Option<Interface> {
        match name {
            "auto" => Some(Interface::Auto),
            "cs" => Some(Interface::CoSimulation),
            "me" => Some(Interface::ModelExchange),
            "se" => Some(Interface::ScheduledExecution),
            _ => None,
        }
    }

    /// The interface an FMU of this description runs through by this
    /// choice: `Auto` made Co-Simulation or Model Exchange.
    pub(super) fn resolve(self, d: &ModelDescription) -> Interface {
        match self {
            Interface::Auto if d.co_simulation.is_none() => Interface::ModelExchange,
            Interface::Auto => Interface::CoSimulation,
            other => other,
        }
    }
}

/// A component's instance and, for Model Exchange, its runner;
/// `interface` is resolved ([`Interface::resolve`]).
pub(super) fn instantiate(
    fmu: &Fmu,
    name: &str,
    interface: Interface,
    solver: SolverOptions,
) -> Result<(Instance, Option<Box<Integrator>>), SystemError> {
    let model_exchange = interface == Interface::ModelExchange;
    let inst = match interface {
        Interface::ModelExchange => fmu.instantiate_model_exchange(name, false),
        Interface::ScheduledExecution => fmu.instantiate_scheduled(name, false),
        _ => fmu.instantiate(name, false),
    }
    .map_err(|source| SystemError::Import {
        component: name.to_string(),
        source,
    })?;
    let runner = model_exchange.then(|| Box::new(Integrator::new(&fmu.description, solver, false)));
    Ok((inst, runner))
}

impl System {
    /// Runs component `name` through another interface (before the system
    /// is initialised): its instance is made again, as Model Exchange,
    /// Co-Simulation or Scheduled Execution; the start values given stay.
    pub fn set_interface(&mut self, name: &str, interface: Interface) -> Result<(), SystemError> {
        let Some(c) = self.comps.iter().position(|c| c.name == name) else {
            return Err(SystemError::Usage(format!(
                "unknown component '{name}' (nearest: {})",
                nearest(name, self.comps.iter().map(|c| c.name.as_str()))
            )));
        };
        let comp = &self.comps[c];
        let interface = interface.resolve(&comp.fmu.description);
        if interface == comp.interface {
            return Ok(());
        }
        let (inst, runner) = instantiate(&comp.fmu, name, interface, self.solver)?;
        let comp = &mut self.comps[c];
        comp.inst = inst;
        comp.me = runner;
        comp.interface = interface;
        self.plan = None;
        Ok(())
    }

    /// How Model Exchange components are integrated (the method, the
    /// tolerance): every Model Exchange component's runner is made with
    /// these when the system is initialised.
    pub fn set_solver(&mut self, options: SolverOptions) {
        self.solver = options;
    }

    /// The interface each component runs through: `(name, true)` for
    /// Model Exchange.
    pub fn interfaces(&self) -> Vec<(&str, bool)> {
        self.comps
            .iter()
            .map(|c| (c.name.as_str(), c.me.is_some()))
            .collect()
    }

    /// A Model Exchange runner's result as the system reports it.
    pub(super) fn me_call<T>(
        &self,
        c: usize,
        time: f64,
        r: Result<T, MeError>,
    ) -> Result<T, SystemError> {
        r.map_err(|e| match e {
            MeError::Call(source) => SystemError::Call {
                component: self.comps[c].name.clone(),
                time,
                source,
            },
            MeError::Failed(reason) => SystemError::ModelExchange {
                component: self.comps[c].name.clone(),
                reason,
            },
        })
    }
}
