//! The Gauss-Seidel order of the components (or the algebraic loop that
//! prevents one) and the initialisation of every instance: start values,
//! initialisation mode, the plan the steps use.

use fmi2::description::{Causality, ModelDescription};

use super::{declared_start, Endpoint, Initial, Mode, System, SystemError, Value, VarType};
use crate::import::CallError;
use crate::me::Integrator;

impl System {
    /// The Gauss-Seidel order, or the algebraic loop that prevents one.
    pub fn order(&self) -> Result<Vec<usize>, SystemError> {
        // Edge s -> c when a connection from s feeds an input of c on which
        // one of c's outputs depends directly.
        let n = self.comps.len();
        let mut deps = vec![Vec::new(); n];
        for (from, to) in &self.conns {
            let d = &self.comps[to.comp].fmu.description;
            if !feeds_an_output(d, to.vr, to.ty) {
                continue;
            }
            if from.comp == to.comp {
                return Err(SystemError::AlgebraicLoop {
                    members: self.comps[to.comp].name.clone(),
                });
            }
            deps[to.comp].push(from.comp);
        }
        let mut state = vec![0u8; n]; // 0 new, 1 on stack, 2 done
        let mut order = Vec::with_capacity(n);
        fn visit(
            c: usize,
            deps: &[Vec<usize>],
            state: &mut [u8],
            order: &mut Vec<usize>,
            stack: &mut Vec<usize>,
        ) -> Result<(), Vec<usize>> {
            match state[c] {
                2 => return Ok(()),
                1 => {
                    let start = stack.iter().position(|&s| s == c).unwrap_or(0);
                    return Err(stack[start..].to_vec());
                }
                _ => {}
            }
            state[c] = 1;
            stack.push(c);
            for &d in &deps[c] {
                visit(d, deps, state, order, stack)?;
            }
            stack.pop();
            state[c] = 2;
            order.push(c);
            Ok(())
        }
        for c in 0..n {
            let mut stack = Vec::new();
            visit(c, &deps, &mut state, &mut order, &mut stack).map_err(|cycle| {
                SystemError::AlgebraicLoop {
                    members: cycle
                        .iter()
                        .map(|&i| self.comps[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                }
            })?;
        }
        Ok(order)
    }

    /// Every input that nothing feeds must declare a start value.
    pub(super) fn check_inputs(&self) -> Result<(), SystemError> {
        for (c, comp) in self.comps.iter().enumerate() {
            for v in &comp.fmu.description.model_variables {
                if v.causality != Causality::Input || declared_start(v).is_some() {
                    continue;
                }
                let end = Endpoint {
                    comp: c,
                    vr: v.value_reference,
                    ty: VarType::of(v),
                };
                if self.fed_by(end).is_none() && !self.starts.iter().any(|(e, _)| *e == end) {
                    return Err(SystemError::Unfed {
                        input: format!("{}.{}", comp.name, v.name),
                    });
                }
            }
        }
        Ok(())
    }

    pub(super) fn call<T>(
        &self,
        c: usize,
        time: f64,
        r: Result<T, CallError>,
    ) -> Result<T, SystemError> {
        r.map_err(|source| SystemError::Call {
            component: self.comps[c].name.clone(),
            time,
            source,
        })
    }

    /// Checks the system, applies the values given with
    /// [`System::set_start`], initialises every component with connected
    /// inputs propagated in Initialization Mode ([`Initial::Propagated`],
    /// system inputs at their start values) and returns the Gauss-Seidel
    /// order.
    pub fn initialize(&mut self, start: f64) -> Result<Vec<usize>, SystemError> {
        self.initialize_with(start, Initial::Propagated, None)
    }

    /// [`System::initialize`] with the choice of what connected inputs hold
    /// during Initialization Mode, and the system inputs' values at the
    /// start (`None`: their start values).
    pub fn initialize_with(
        &mut self,
        start: f64,
        initial: Initial,
        inputs: Option<&[f64]>,
    ) -> Result<Vec<usize>, SystemError> {
        self.check_inputs()?;
        let plan = self.plan()?;
        let order = plan.order.clone();
        self.plan = Some(plan);
        for c in 0..self.comps.len() {
            // The tolerance the FMU's DefaultExperiment suggests, if any.
            let tolerance = self.comps[c]
                .fmu
                .description
                .default_experiment
                .as_ref()
                .and_then(|e| e.tolerance)
                .filter(|t| t.is_finite() && *t > 0.0);
            // A Model Exchange component is told the stop time, which its
            // runner never passes (a Co-Simulation one steps only to it).
            let stop = self.comps[c].me.as_ref().and(self.horizon);
            let r = self.comps[c]
                .inst
                .setup_experiment_with(tolerance, start, stop);
            self.call(c, start, r)?;
            for k in 0..self.starts.len() {
                let (end, value) = &self.starts[k];
                if end.comp != c {
                    continue;
                }
                let inst = &mut self.comps[c].inst;
                let vr = [end.vr];
                let r = match value {
                    Value::Real(v) => inst.set_real(&vr, &[*v]),
                    Value::Integer(v) => inst.set_integer(&vr, &[*v]),
                    Value::Boolean(v) => inst.set_boolean(&vr, &[*v]),
                    Value::String(v) => inst.set_string(&vr, std::slice::from_ref(v)),
                };
                self.call(c, start, r)?;
            }
            let r = self.comps[c].inst.enter_initialization_mode();
            self.call(c, start, r)?;
        }
        for i in 0..self.inputs.len() {
            let v = inputs
                .and_then(|u| u.get(i).copied())
                .unwrap_or_else(|| self.input_start(i));
            self.set_input(i, v);
        }
        if initial == Initial::Propagated {
            // Every connected input takes its source's value at the start,
            // in dependency order, as at a communication point: an FMU that
            // initialises from its inputs sees the system's values.
            self.resolve_inputs(start, Mode::GaussSeidel)?;
        }
        for c in 0..self.comps.len() {
            let r = self.comps[c].inst.exit_initialization_mode();
            self.call(c, start, r)?;
        }
        // Model Exchange components: the event iteration, Continuous-Time
        // Mode, and a runner that knows whether anything sets their inputs
        // at communication points.
        for c in 0..self.comps.len() {
            if self.comps[c].me.is_none() {
                continue;
            }
            let held = self.fed.keys().any(|e| e.comp == c);
            let comp = &mut self.comps[c];
            let mut me = Integrator::new(&comp.fmu.description, self.solver, held);
            me.set_horizon(self.horizon);
            let r = me.initialize(&mut comp.inst, start);
            comp.me = Some(Box::new(me));
            self.me_call(c, start, r)?;
        }
        self.collect_warnings(start);
        Ok(order)
    }
}

/// Whether an input (by value reference and type) feeds any output directly.
pub(super) fn feeds_an_output(d: &ModelDescription, vr: u32, ty: VarType) -> bool {
    let Some(idx) = d.model_variables.iter().position(|v| {
        v.value_reference == vr && v.causality == Causality::Input && VarType::of(v) == ty
    }) else {
        return false;
    };
    d.model_structure.outputs.iter().any(|u| {
        u.dependencies
            .as_ref()
            .is_none_or(|deps| deps.contains(&(idx as u32 + 1)))
    })
}
