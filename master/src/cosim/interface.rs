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
}

impl Interface {
    /// The interface called `name`: `auto`, `cs` or `me`.
    pub fn from_name(name: &str) -> Option<Interface> {
        match name {
            "auto" => Some(Interface::Auto),
            "cs" => Some(Interface::CoSimulation),
            "me" => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// Whether an FMU of this description runs as Model Exchange through
    /// this choice.
    pub(super) fn is_model_exchange(self, d: &ModelDescription) -> bool {
        match self {
            Interface::Auto => d.co_simulation.is_none(),
            Interface::CoSimulation => false,
            Interface::ModelExchange => true,
        }
    }
}

/// A component's instance and, for Model Exchange, its runner.
pub(super) fn instantiate(
    fmu: &Fmu,
    name: &str,
    model_exchange: bool,
    solver: SolverOptions,
) -> Result<(Instance, Option<Box<Integrator>>), SystemError> {
    let inst = if model_exchange {
        fmu.instantiate_model_exchange(name, false)
    } else {
        fmu.instantiate(name, false)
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
    /// is initialised): its instance is made again, as Model Exchange or
    /// Co-Simulation; the start values given stay.
    pub fn set_interface(&mut self, name: &str, interface: Interface) -> Result<(), SystemError> {
        let Some(c) = self.comps.iter().position(|c| c.name == name) else {
            return Err(SystemError::Usage(format!(
                "unknown component '{name}' (nearest: {})",
                nearest(name, self.comps.iter().map(|c| c.name.as_str()))
            )));
        };
        let comp = &self.comps[c];
        let me = interface.is_model_exchange(&comp.fmu.description);
        if me == comp.me.is_some() {
            return Ok(());
        }
        let (inst, runner) = instantiate(&comp.fmu, name, me, self.solver)?;
        let comp = &mut self.comps[c];
        comp.inst = inst;
        comp.me = runner;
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
