//! The master algorithm: components (imported FMUs), connections between
//! their Real variables, system inputs driven from outside, and a
//! fixed-step run in Gauss-Seidel or Jacobi order on a grid that holds
//! every declared sample instant.
//!
//! Gauss-Seidel: at each communication point the components are visited in
//! the order of their direct feedthrough (a component whose outputs depend
//! on an input comes after the component feeding that input, as declared in
//! each FMU's ModelStructure); each gets the inputs whose sources come
//! earlier in the order, then its outputs are read. The inputs whose
//! sources come later (the plant's, fed by the DAC) cannot influence the
//! outputs already read — otherwise the source would come earlier — and are
//! set in a second pass, so every component steps with this instant's
//! inputs. A zero-delay sampled loop therefore reproduces the synchronous
//! sampled-data model. A cycle of direct feedthrough is an algebraic loop
//! and is reported with its members. Jacobi: every input takes the outputs
//! as they stand before any input of this instant is set, as simple masters
//! do (one step of delay per feedthrough connection).
//!
//! The step works on a plan made once at initialisation: value references
//! batched per component, one slot per connected output, and no name
//! lookup or allocation per step. A status other than OK is handled:
//! fmi2Warning is collected (with the FMU's log lines) and the run goes on;
//! Discard, Error and Fatal stop the run with the component, the time, the
//! status and the FMU's last log lines, after the rows recorded so far have
//! been flushed to the sink.

use std::path::Path;

use fmi2::description::{Causality, ModelDescription, ScalarVariable, VariableKind};
use fmi2::types::fmi2Status;
use thiserror::Error;

use crate::import::{CallError, Fmu, ImportError, Instance, LogRecord};

/// Why a system could not be built or run.
#[derive(Debug, Error)]
pub enum SystemError {
    /// An FMU could not be opened or instantiated.
    #[error("component '{component}': {source}")]
    Import {
        /// The component.
        component: String,
        /// Why.
        source: ImportError,
    },
    /// A connection names something that does not exist or does not fit.
    #[error("connection {from} -> {to}: {reason}")]
    Connection {
        /// Source `component.variable`.
        from: String,
        /// Destination `component.variable`.
        to: String,
        /// What is wrong.
        reason: String,
    },
    /// A variable named for a value, an input or a record does not fit.
    #[error("{what}: {reason}")]
    Variable {
        /// The name as given.
        what: String,
        /// What is wrong.
        reason: String,
    },
    /// An input that nothing feeds and that declares no start value.
    #[error("input '{input}' is not connected, not set and has no start value")]
    Unfed {
        /// `component.variable`.
        input: String,
    },
    /// Direct feedthrough forms a cycle.
    #[error("algebraic loop: the outputs of {members} depend directly on each other's inputs")]
    AlgebraicLoop {
        /// The components in the cycle, comma-separated.
        members: String,
    },
    /// The communication grid cannot hold what the FMUs declare.
    #[error("communication grid: {0}")]
    Grid(String),
    /// An FMU returned Discard, Error or Fatal.
    #[error("component '{component}' at t = {time}: {source}")]
    Call {
        /// The component.
        component: String,
        /// Communication point.
        time: f64,
        /// The failed call with its status and log lines.
        source: CallError,
    },
    /// The results could not be written.
    #[error("writing results: {0}")]
    Output(String),
    /// A call in the wrong phase (stepping before initialisation...).
    #[error("{0}")]
    Usage(String),
}

/// Order of input updates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Resolve direct feedthrough in dependency order at each point.
    GaussSeidel,
    /// Every input from the outputs as they stand before this point.
    Jacobi,
}

/// A value for a variable before initialisation (`--set`, SSP parameter
/// bindings).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// fmi2Real.
    Real(f64),
    /// fmi2Integer (and Enumeration).
    Integer(i32),
    /// fmi2Boolean.
    Boolean(bool),
}

/// The FMI type of a variable, as far as the master moves values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// Real.
    Real,
    /// Integer or Enumeration.
    Integer,
    /// Boolean.
    Boolean,
    /// String (not moved by this master).
    String,
}

impl VarType {
    fn of(v: &ScalarVariable) -> VarType {
        match v.kind {
            VariableKind::Real { .. } => VarType::Real,
            VariableKind::Integer { .. } | VariableKind::Enumeration { .. } => VarType::Integer,
            VariableKind::Boolean { .. } => VarType::Boolean,
            VariableKind::String { .. } => VarType::String,
        }
    }

    fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

fn has_start(v: &ScalarVariable) -> bool {
    match &v.kind {
        VariableKind::Real { start, .. } => start.is_some(),
        VariableKind::Integer { start, .. } | VariableKind::Enumeration { start, .. } => {
            start.is_some()
        }
        VariableKind::Boolean { start, .. } => start.is_some(),
        VariableKind::String { start, .. } => start.is_some(),
    }
}

struct Component {
    name: String,
    fmu: Fmu,
    inst: Instance,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Endpoint {
    comp: usize,
    vr: u32,
    /// Value references are unique per type only.
    ty: VarType,
}

/// A system-level input: one value fed to one or more component inputs.
struct SystemInput {
    name: String,
    targets: Vec<Endpoint>,
}

/// Inputs of one component set in one batch from slots.
#[derive(Default)]
struct Batch {
    vrs: Vec<u32>,
    src: Vec<usize>,
    vals: Vec<f64>,
}

/// What a step does, resolved once.
struct Plan {
    order: Vec<usize>,
    /// The connected outputs' values (grouped per component), then the
    /// system inputs' values.
    slots: Vec<f64>,
    /// Per component: the value references read into `slots[first..]`.
    outputs: Vec<(Vec<u32>, usize)>,
    /// Per component: inputs whose source comes earlier in the order (or
    /// from outside); then those whose source comes later.
    early: Vec<Batch>,
    late: Vec<Batch>,
    /// First system-input slot.
    input_slot: usize,
    /// Per component: its Integer and Boolean connections, apart so that
    /// the Real path (nearly every connection) stays one batch per call.
    discrete: Vec<Discrete>,
}

/// The Integer and Boolean connections of one component. Their values
/// travel through the same `f64` slots as Reals (an `i32` and a bool are
/// exact in an `f64`).
#[derive(Default)]
struct Discrete {
    /// [Integer, Boolean]: outputs read into `slots[first..]`.
    outputs: [(Vec<u32>, usize); 2],
    /// [Integer, Boolean]: inputs set early and late, as the Real ones.
    early: [Batch; 2],
    late: [Batch; 2],
    ints: Vec<i32>,
    bools: Vec<bool>,
    /// Whether the component has any: one test per step on the hot path.
    any: bool,
}

/// The index of a discrete type in [`Discrete`]'s arrays.
fn discrete_index(ty: VarType) -> Option<usize> {
    match ty {
        VarType::Integer => Some(0),
        VarType::Boolean => Some(1),
        _ => None,
    }
}

/// A system of connected FMUs.
pub struct System {
    comps: Vec<Component>,
    conns: Vec<(Endpoint, Endpoint)>,
    names: Vec<(String, String)>,
    inputs: Vec<SystemInput>,
    starts: Vec<(Endpoint, Value)>,
    plan: Option<Plan>,
    warnings: Vec<String>,
}

/// The three names nearest to `want` (Levenshtein distance), quoted, to
/// help with a typo.
pub fn nearest<'a>(want: &str, options: impl Iterator<Item = &'a str>) -> String {
    fn dist(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut prev = row[0];
            row[0] = i + 1;
            for (j, cb) in b.iter().enumerate() {
                let cur = row[j + 1];
                row[j + 1] = (row[j + 1] + 1)
                    .min(row[j] + 1)
                    .min(prev + usize::from(ca != *cb));
                prev = cur;
            }
        }
        row[b.len()]
    }
    let mut v: Vec<(usize, &str)> = options.map(|o| (dist(want, o), o)).collect();
    v.sort();
    v.iter()
        .take(3)
        .map(|(_, o)| format!("'{o}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Integer nanoseconds of a time, if it is one to 1e-12 relative; the
/// grid arithmetic is exact on them.
fn to_ns(v: f64) -> Option<u64> {
    let ns = (v * 1e9).round();
    ((ns * 1e-9 - v).abs() <= 1e-12 * v.abs().max(1e-9) && ns >= 0.0).then_some(ns as u64)
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Whether `v` is an integer multiple of `h` (to 1e-9 of a step).
fn is_multiple(v: f64, h: f64) -> bool {
    let r = v / h;
    (r - r.round()).abs() <= 1e-9 * r.abs().max(1.0)
}

impl System {
    /// An empty system.
    pub fn new() -> Self {
        System {
            comps: Vec::new(),
            conns: Vec::new(),
            names: Vec::new(),
            inputs: Vec::new(),
            starts: Vec::new(),
            plan: None,
            warnings: Vec::new(),
        }
    }

    /// Adds a component from an `.fmu` file.
    pub fn add(&mut self, name: &str, path: &Path) -> Result<(), SystemError> {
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
        let inst = fmu.instantiate(name, false).map_err(err)?;
        self.comps.push(Component {
            name: name.to_string(),
            fmu,
            inst,
        });
        self.plan = None;
        Ok(())
    }

    /// The variable `comp.var` names, or why there is none (unknown
    /// component or variable, with the nearest names).
    pub fn variable(&self, what: &str) -> Result<&ScalarVariable, String> {
        self.lookup(what).map(|(_, v)| v)
    }

    /// The component and variable `comp.var` names.
    fn lookup(&self, what: &str) -> Result<(usize, &ScalarVariable), String> {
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
        let v = d
            .model_variables
            .iter()
            .find(|v| v.name == var)
            .ok_or_else(|| {
                format!(
                    "component '{comp}' has no variable '{var}' (nearest: {})",
                    nearest(var, d.model_variables.iter().map(|v| v.name.as_str()))
                )
            })?;
        Ok((c, v))
    }

    fn resolve(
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

    fn fed_by(&self, dst: Endpoint) -> Option<String> {
        if let Some(k) = self.conns.iter().position(|c| c.1 == dst) {
            return Some(format!("'{}'", self.names[k].0));
        }
        self.inputs
            .iter()
            .find(|i| i.targets.contains(&dst))
            .map(|i| format!("the system input '{}'", i.name))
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
        if st == VarType::String {
            return Err(err(
                "String connections are not supported; this master connects Real, Integer and Boolean variables"
                    .to_string(),
            ));
        }
        if let Some(by) = self.fed_by(dst) {
            return Err(err(format!(
                "the input '{to}' is already connected (from {by})"
            )));
        }
        self.conns.push((src, dst));
        self.names.push((from.to_string(), to.to_string()));
        self.plan = None;
        Ok(())
    }

    /// Declares a system input `name` feeding the Real inputs `targets`
    /// (`comp.var`); its value is given at every step by the driver of
    /// [`System::run`]. Returns its index among the system inputs.
    pub fn add_input(&mut self, name: &str, targets: &[&str]) -> Result<usize, SystemError> {
        if self.inputs.iter().any(|i| i.name == name) {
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
        self.inputs.push(SystemInput {
            name: name.to_string(),
            targets: ends,
        });
        self.plan = None;
        Ok(self.inputs.len() - 1)
    }

    /// The index of the system input `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|i| i.name == name)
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
        );
        if !ok {
            return Err(err(format!(
                "is {}; the value given is {value:?}",
                ty.name()
            )));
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
        self.starts.retain(|(e, _)| *e != end);
        self.starts.push((end, value));
        Ok(())
    }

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
    fn check_inputs(&self) -> Result<(), SystemError> {
        for (c, comp) in self.comps.iter().enumerate() {
            for v in &comp.fmu.description.model_variables {
                if v.causality != Causality::Input || has_start(v) {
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

    fn plan(&self) -> Result<Plan, SystemError> {
        let order = self.order()?;
        let n = self.comps.len();
        let mut position = vec![0; n];
        for (i, &c) in order.iter().enumerate() {
            position[c] = i;
        }
        // One slot per distinct connected output, grouped per component and
        // type: the Reals of every component, then the Integers and
        // Booleans.
        let mut outputs: Vec<(Vec<u32>, usize)> = vec![(Vec::new(), 0); n];
        let mut discrete: Vec<Discrete> = (0..n).map(|_| Discrete::default()).collect();
        let mut slot_of = Vec::with_capacity(self.conns.len());
        let mut next = 0;
        let mut gather = |c: usize, ty: VarType, out: &mut (Vec<u32>, usize)| {
            out.1 = next;
            for (from, _) in self.conns.iter().filter(|(f, _)| f.comp == c && f.ty == ty) {
                if !out.0.contains(&from.vr) {
                    out.0.push(from.vr);
                    next += 1;
                }
            }
        };
        for (c, out) in outputs.iter_mut().enumerate() {
            gather(c, VarType::Real, out);
        }
        for (c, d) in discrete.iter_mut().enumerate() {
            gather(c, VarType::Integer, &mut d.outputs[0]);
            gather(c, VarType::Boolean, &mut d.outputs[1]);
        }
        for (from, _) in &self.conns {
            let (vrs, first) = match discrete_index(from.ty) {
                None => &outputs[from.comp],
                Some(t) => &discrete[from.comp].outputs[t],
            };
            let k = vrs.iter().position(|&v| v == from.vr).unwrap_or(0);
            slot_of.push(first + k);
        }
        let input_slot = next;
        let mut early: Vec<Batch> = (0..n).map(|_| Batch::default()).collect();
        let mut late: Vec<Batch> = (0..n).map(|_| Batch::default()).collect();
        for ((from, to), &slot) in self.conns.iter().zip(&slot_of) {
            let is_early = position[from.comp] < position[to.comp];
            let b = match (discrete_index(to.ty), is_early) {
                (None, true) => &mut early[to.comp],
                (None, false) => &mut late[to.comp],
                (Some(t), true) => &mut discrete[to.comp].early[t],
                (Some(t), false) => &mut discrete[to.comp].late[t],
            };
            b.vrs.push(to.vr);
            b.src.push(slot);
        }
        for d in &mut discrete {
            let most = d
                .outputs
                .iter()
                .map(|o| o.0.len())
                .chain(d.early.iter().chain(&d.late).map(|b| b.vrs.len()))
                .max()
                .unwrap_or(0);
            d.ints = vec![0; most];
            d.bools = vec![false; most];
            d.any = most > 0;
        }
        for (i, input) in self.inputs.iter().enumerate() {
            for t in &input.targets {
                early[t.comp].vrs.push(t.vr);
                early[t.comp].src.push(input_slot + i);
            }
        }
        for b in early.iter_mut().chain(late.iter_mut()) {
            b.vals = vec![0.0; b.vrs.len()];
        }
        Ok(Plan {
            order,
            slots: vec![0.0; input_slot + self.inputs.len()],
            outputs,
            early,
            late,
            input_slot,
            discrete,
        })
    }

    fn call<T>(&self, c: usize, time: f64, r: Result<T, CallError>) -> Result<T, SystemError> {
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
            let r = self.comps[c]
                .inst
                .setup_experiment_with(tolerance, start, None);
            self.call(c, start, r)?;
            for k in 0..self.starts.len() {
                let (end, value) = self.starts[k];
                if end.comp != c {
                    continue;
                }
                let inst = &mut self.comps[c].inst;
                let r = match value {
                    Value::Real(v) => inst.set_real(&[end.vr], &[v]),
                    Value::Integer(v) => inst.set_integer(&[end.vr], &[v]),
                    Value::Boolean(v) => inst.set_boolean(&[end.vr], &[v]),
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
        self.collect_warnings(start);
        Ok(order)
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

    /// Reads a variable of any causality (Integer and Boolean as numbers).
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

    fn read(&mut self, c: usize, vr: u32, ty: VarType, time: f64) -> Result<f64, SystemError> {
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
                return Err(SystemError::Usage(
                    "is a String; only numbers can be recorded".to_string(),
                ))
            }
        };
        self.call(c, time, r)
    }

    fn apply(&mut self, c: usize, late: bool, t: f64) -> Result<(), SystemError> {
        if self.plan.as_ref().is_some_and(|p| p.discrete[c].any) {
            self.apply_discrete(c, late, t)?;
        }
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let b = if late {
            &mut p.late[c]
        } else {
            &mut p.early[c]
        };
        if b.vrs.is_empty() {
            return Ok(());
        }
        for (v, &s) in b.vals.iter_mut().zip(&b.src) {
            *v = p.slots[s];
        }
        let r = self.comps[c].inst.set_real(&b.vrs, &b.vals);
        self.call(c, t, r)
    }

    /// Sets component `c`'s connected Integer and Boolean inputs.
    #[cold]
    fn apply_discrete(&mut self, c: usize, late: bool, t: f64) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let d = &mut p.discrete[c];
        let batches = if late { &d.late } else { &d.early };
        let inst = &mut self.comps[c].inst;
        let (ib, bb) = (&batches[0], &batches[1]);
        let mut r = Ok(());
        if !ib.vrs.is_empty() {
            for (v, &s) in d.ints.iter_mut().zip(&ib.src) {
                *v = p.slots[s] as i32;
            }
            r = inst.set_integer(&ib.vrs, &d.ints[..ib.vrs.len()]);
        }
        if r.is_ok() && !bb.vrs.is_empty() {
            for (v, &s) in d.bools.iter_mut().zip(&bb.src) {
                *v = p.slots[s] != 0.0;
            }
            r = inst.set_boolean(&bb.vrs, &d.bools[..bb.vrs.len()]);
        }
        self.call(c, t, r)
    }

    /// Reads component `c`'s connected Integer and Boolean outputs.
    #[cold]
    fn fetch_discrete(&mut self, c: usize, t: f64) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let d = &mut p.discrete[c];
        let inst = &mut self.comps[c].inst;
        let [(ivrs, ifirst), (bvrs, bfirst)] = &d.outputs;
        let mut r = Ok(());
        if !ivrs.is_empty() {
            r = inst.get_integer(ivrs, &mut d.ints[..ivrs.len()]);
            for (k, v) in d.ints[..ivrs.len()].iter().enumerate() {
                p.slots[ifirst + k] = f64::from(*v);
            }
        }
        if r.is_ok() && !bvrs.is_empty() {
            r = inst.get_boolean(bvrs, &mut d.bools[..bvrs.len()]);
            for (k, v) in d.bools[..bvrs.len()].iter().enumerate() {
                p.slots[bfirst + k] = f64::from(u8::from(*v));
            }
        }
        self.call(c, t, r)
    }

    fn fetch(&mut self, c: usize, t: f64) -> Result<(), SystemError> {
        if self.plan.as_ref().is_some_and(|p| p.discrete[c].any) {
            self.fetch_discrete(c, t)?;
        }
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let (vrs, first) = &p.outputs[c];
        if vrs.is_empty() {
            return Ok(());
        }
        let out = &mut p.slots[*first..first + vrs.len()];
        let r = self.comps[c].inst.get_real(vrs, out);
        self.call(c, t, r)
    }

    /// Sets every input at communication point `t` (without stepping).
    pub fn resolve_inputs(&mut self, t: f64, mode: Mode) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_ref() else {
            return Err(SystemError::Usage(
                "the system must be initialised before it is stepped".to_string(),
            ));
        };
        let n = p.order.len();
        match mode {
            Mode::GaussSeidel => {
                for i in 0..n {
                    let c = self.plan.as_ref().map_or(i, |p| p.order[i]);
                    self.apply(c, false, t)?;
                    self.fetch(c, t)?;
                }
                for c in 0..n {
                    self.apply(c, true, t)?;
                }
            }
            Mode::Jacobi => {
                for c in 0..n {
                    self.fetch(c, t)?;
                }
                for c in 0..n {
                    self.apply(c, false, t)?;
                    self.apply(c, true, t)?;
                }
            }
        }
        Ok(())
    }

    /// One communication step from `t` to `t + h`: inputs resolved at `t`,
    /// then every component stepped.
    pub fn step(&mut self, t: f64, h: f64, mode: Mode) -> Result<(), SystemError> {
        self.resolve_inputs(t, mode)?;
        self.step_components(t, h)
    }

    fn step_components(&mut self, t: f64, h: f64) -> Result<(), SystemError> {
        let mut warned = false;
        for c in 0..self.comps.len() {
            let r = self.comps[c].inst.do_step(t, h);
            self.call(c, t, r)?;
            warned |= self.comps[c].inst.has_warnings();
        }
        if warned {
            self.collect_warnings(t);
        }
        Ok(())
    }

    fn collect_warnings(&mut self, t: f64) {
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
                "component '{}' at t = {t}: warning{}",
                c.name,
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
                if var.causality == Causality::Output && VarType::of(var) != VarType::String {
                    v.push(format!("{}.{}", c.name, var.name));
                }
            }
        }
        v
    }

    /// The communication step: `requested` checked against every declared
    /// sample schedule, or, when none is requested, the largest step that
    /// holds every sample instant and is no longer than the shortest step
    /// an FMU without a schedule recommends (its DefaultExperiment).
    pub fn grid(&self, requested: Option<f64>) -> Result<f64, SystemError> {
        self.derive_step(requested)?.ok_or_else(|| {
            SystemError::Grid(
                "no FMU declares a sample schedule or a default step; give the step explicitly"
                    .to_string(),
            )
        })
    }

    /// [`System::grid`], with `None` where nothing constrains the step (no
    /// schedule, no DefaultExperiment stepSize, none requested).
    fn derive_step(&self, requested: Option<f64>) -> Result<Option<f64>, SystemError> {
        let mut schedules = Vec::new();
        let mut recommended = f64::INFINITY;
        for c in &self.comps {
            let d = &c.fmu.description;
            if d.sampling.is_empty() {
                if let Some(h) = d.default_experiment.as_ref().and_then(|e| e.step_size) {
                    if h > 0.0 && h.is_finite() {
                        recommended = recommended.min(h);
                    }
                }
            }
            for s in &d.sampling {
                schedules.push((c.name.as_str(), s.period, s.offset));
            }
        }
        if let Some(h) = requested {
            if !(h > 0.0 && h.is_finite()) {
                return Err(SystemError::Grid(format!(
                    "the step must be positive and finite (got {h})"
                )));
            }
            for (name, period, offset) in &schedules {
                if !is_multiple(*period, h) {
                    return Err(SystemError::Grid(format!(
                        "the step {h} s does not divide the sampling period {period} s of component '{name}'; use {period} s divided by a whole number"
                    )));
                }
                if !is_multiple(*offset, h) {
                    return Err(SystemError::Grid(format!(
                        "the step {h} s does not divide the sampling offset {offset} s of component '{name}'"
                    )));
                }
            }
            return Ok(Some(h));
        }
        let mut g = 0u64;
        for (name, period, offset) in &schedules {
            for v in [*period, *offset] {
                let ns = to_ns(v).ok_or_else(|| {
                    SystemError::Grid(format!(
                        "component '{name}' declares {v} s, not a whole number of nanoseconds; give the step explicitly"
                    ))
                })?;
                g = gcd(g, ns);
            }
        }
        if g == 0 {
            return Ok(recommended.is_finite().then_some(recommended));
        }
        let base = g as f64 * 1e-9;
        if recommended < base {
            let n = (base / recommended - 1e-9).ceil();
            Ok(Some(base / n))
        } else {
            Ok(Some(base))
        }
    }

    /// The step of a run of `span` seconds: [`System::grid`]'s, or where
    /// nothing gives one (no schedule, no DefaultExperiment stepSize, none
    /// requested) fmpy's rule, [`fmpy_step`] (then `true`).
    pub fn choose_step(
        &self,
        requested: Option<f64>,
        span: f64,
    ) -> Result<(f64, bool), SystemError> {
        Ok(match self.derive_step(requested)? {
            Some(h) => (h, false),
            None => (fmpy_step(span), true),
        })
    }

    /// Whether component `name` asks to stop (fmi2GetBooleanStatus with
    /// fmi2Terminated is true); an FMU that cannot say does not.
    fn asks_to_terminate(&mut self, name: &str) -> bool {
        self.comps
            .iter_mut()
            .find(|c| c.name == name)
            .is_some_and(|c| c.inst.terminated().unwrap_or(false))
    }

    /// Runs from `opts.start` to `opts.stop`: inputs from `drive` (called at
    /// every communication point with the time and the system inputs'
    /// values to fill), rows to `sink` at the output interval (and at the
    /// stop time). On failure the sink is finished (a file is flushed)
    /// before the error returns, so every row up to the failure is kept.
    pub fn run(
        &mut self,
        opts: &RunOptions,
        drive: &mut dyn FnMut(f64, &mut [f64]),
        sink: &mut dyn Sink,
    ) -> Result<RunReport, SystemError> {
        let span = opts.stop - opts.start;
        if !(span > 0.0 && span.is_finite()) {
            return Err(SystemError::Grid(format!(
                "the stop time {} must be after the start time {}",
                opts.stop, opts.start
            )));
        }
        let (h, default_rule) = self.choose_step(opts.step, span)?;
        let steps = (span / h).round();
        if !is_multiple(span, h) {
            return Err(SystemError::Grid(format!(
                "the run of {span} s is not a whole number of steps of {h} s"
            )));
        }
        let every = match opts.interval {
            None => 1,
            Some(i) if i > 0.0 && is_multiple(i, h) => ((i / h).round() as u64).max(1),
            Some(i) => {
                return Err(SystemError::Grid(format!(
                    "the output interval {i} s is not a whole number of steps of {h} s"
                )))
            }
        };
        let columns = if opts.record.is_empty() {
            self.output_names()
        } else {
            opts.record.clone()
        };
        let mut cols = Vec::with_capacity(columns.len());
        for name in &columns {
            let (c, v) = self.lookup(name).map_err(|reason| SystemError::Variable {
                what: name.clone(),
                reason,
            })?;
            let ty = VarType::of(v);
            if ty == VarType::String {
                return Err(SystemError::Variable {
                    what: name.clone(),
                    reason: "is a String; only numbers can be recorded".to_string(),
                });
            }
            cols.push((c, v.value_reference, ty));
        }
        let mut first = vec![0.0; self.inputs.len()];
        drive(opts.start, &mut first);
        self.initialize_with(opts.start, opts.initial, Some(&first))?;
        // In Gauss-Seidel the slots hold every connected output's value at
        // this instant (an output never depends on an input set after it
        // was read), so those columns are copied from there; the other
        // Real columns are read in one call per component.
        let slot_of = |c: usize, vr: u32| -> Option<usize> {
            let p = self.plan.as_ref()?;
            let (vrs, first) = &p.outputs[c];
            vrs.iter().position(|&v| v == vr).map(|k| first + k)
        };
        let mut from_slots = Vec::new();
        // Per component: value references, column positions, read buffer.
        type RealBatch = (usize, Vec<u32>, Vec<usize>, Vec<f64>);
        let mut reals: Vec<RealBatch> = Vec::new();
        let mut others = Vec::new();
        for (k, &(c, vr, ty)) in cols.iter().enumerate() {
            if ty == VarType::Real && opts.mode == Mode::GaussSeidel {
                if let Some(slot) = slot_of(c, vr) {
                    from_slots.push((slot, k + 1));
                    continue;
                }
            }
            if ty == VarType::Real {
                match reals.iter_mut().find(|r| r.0 == c) {
                    Some(r) => {
                        r.1.push(vr);
                        r.2.push(k + 1);
                        r.3.push(0.0);
                    }
                    None => reals.push((c, vec![vr], vec![k + 1], vec![0.0])),
                }
            } else {
                others.push((c, vr, ty, k + 1));
            }
        }
        let mut values = vec![0.0; self.inputs.len()];
        let mut row = vec![0.0; cols.len() + 1];
        let output = |e: std::io::Error| SystemError::Output(e.to_string());
        sink.header(&columns).map_err(output)?;
        let total = steps as u64;
        let mut rows = 0u64;
        let mut ended: Option<(String, f64)> = None;
        let mut taken = total;
        let result = (|| -> Result<(), SystemError> {
            for k in 0..=total {
                let t = opts.start + k as f64 * h;
                drive(t, &mut values);
                for (i, v) in values.iter().enumerate() {
                    self.set_input(i, *v);
                }
                // Gauss-Seidel records the resolved instant. A Jacobi master's
                // outputs at t are those it reads before setting any input
                // at t (what libcosim and fmpy record): with direct
                // feedthrough, reading after the inputs were set would show
                // values no Jacobi master sees.
                let jacobi = opts.mode == Mode::Jacobi;
                // With start values, the first step runs on them.
                let resolve = k > 0 || opts.initial == Initial::Propagated;
                if resolve && !jacobi {
                    self.resolve_inputs(t, opts.mode)?;
                }
                if k % every == 0 || k == total {
                    row[0] = t;
                    if let Some(p) = &self.plan {
                        for &(slot, j) in &from_slots {
                            row[j] = p.slots[slot];
                        }
                    }
                    for (c, vrs, at, buf) in reals.iter_mut() {
                        let r = self.comps[*c].inst.get_real(vrs, buf);
                        self.call(*c, t, r)?;
                        for (j, v) in at.iter().zip(buf.iter()) {
                            row[*j] = *v;
                        }
                    }
                    for &(c, vr, ty, j) in &others {
                        row[j] = self.read(c, vr, ty, t)?;
                    }
                    sink.row(&row).map_err(output)?;
                    rows += 1;
                }
                if resolve && jacobi {
                    self.resolve_inputs(t, opts.mode)?;
                }
                if k < total {
                    match self.step_components(t, h) {
                        // fmi2Discard with fmi2Terminated: the FMU ends the
                        // run at t, normally (the Reference FMUs' Stair).
                        Err(SystemError::Call {
                            component, source, ..
                        }) if source.status == fmi2Status::fmi2Discard
                            && self.asks_to_terminate(&component) =>
                        {
                            ended = Some((component, t));
                            taken = k;
                            return Ok(());
                        }
                        r => r?,
                    }
                    if k % 1024 == 0 {
                        sink.progress(k as f64 / total as f64);
                    }
                }
                for w in self.take_warnings() {
                    sink.warning(&w);
                }
            }
            Ok(())
        })();
        for w in self.take_warnings() {
            sink.warning(&w);
        }
        let finished = sink.finish().map_err(output);
        if result.is_err() {
            // A failed run still ends every instance it can (an FMU in the
            // error state accepts fmi2Terminate; a fatal one is never called
            // again, and is left to be abandoned on drop).
            for c in &mut self.comps {
                let _ = c.inst.terminate();
            }
        }
        result?;
        finished?;
        let end = ended.as_ref().map_or(opts.stop, |e| e.1);
        self.terminate(end)?;
        Ok(RunReport {
            step: h,
            steps: taken,
            rows,
            default_step_rule: default_rule,
            terminated_by: ended,
        })
    }
}

/// Whether an input (by value reference and type) feeds any output directly.
fn feeds_an_output(d: &ModelDescription, vr: u32, ty: VarType) -> bool {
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

impl Default for System {
    fn default() -> Self {
        Self::new()
    }
}

/// What [`System::run`] does.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Start time.
    pub start: f64,
    /// Stop time.
    pub stop: f64,
    /// Communication step; `None` derives it ([`System::grid`]).
    pub step: Option<f64>,
    /// Output interval (a multiple of the step); `None` records every step.
    pub interval: Option<f64>,
    /// Gauss-Seidel or Jacobi.
    pub mode: Mode,
    /// Columns `comp.var`; empty records every output.
    pub record: Vec<String>,
    /// What connected inputs hold during Initialization Mode.
    pub initial: Initial,
}

/// What connected inputs hold while the FMUs are in Initialization Mode.
/// Masters differ: libcosim and OMSimulator propagate connected values
/// before leaving it, fmpy's `simulate_ssp` leaves every input at its start
/// value through the first step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Initial {
    /// Each connected input takes its source's value in dependency order
    /// (system inputs their values at the start) before
    /// fmi2ExitInitializationMode.
    #[default]
    Propagated,
    /// Inputs keep their start values in Initialization Mode and through
    /// the first communication step; connections carry values from the end
    /// of the first step on (fmpy's `simulate_ssp`).
    StartValues,
}

/// What a finished run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// The communication step used.
    pub step: f64,
    /// Steps taken.
    pub steps: u64,
    /// Rows written.
    pub rows: u64,
    /// The step came from fmpy's rule ([`fmpy_step`]): nothing else gave one.
    pub default_step_rule: bool,
    /// The component that asked to terminate (fmi2Discard from
    /// fmi2DoStep, then fmi2Terminated true) and the time the run ended.
    pub terminated_by: Option<(String, f64)>,
}

/// fmpy's default communication step for a run of `span` seconds (its
/// `auto_interval`): `10^(round(log10 span) - 3)`, scaled so that the run
/// takes 500 to 1000 steps.
pub fn fmpy_step(span: f64) -> f64 {
    let h = 10f64.powf(span.log10().round() - 3.0);
    let n = span / h;
    if n >= 2500.0 {
        h * 5.0
    } else if n >= 2000.0 {
        h * 4.0
    } else if n >= 1000.0 {
        h * 2.0
    } else if n <= 200.0 {
        h / 5.0
    } else if n <= 250.0 {
        h / 4.0
    } else if n <= 500.0 {
        h / 2.0
    } else {
        h
    }
}

/// Where a run's rows go.
pub trait Sink {
    /// The column names (without `time`), once before any row.
    fn header(&mut self, columns: &[String]) -> std::io::Result<()>;
    /// One row: time, then one value per column.
    fn row(&mut self, row: &[f64]) -> std::io::Result<()>;
    /// After the last row, or after a failure.
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
    /// Fraction of the run done (called every 1024 steps).
    fn progress(&mut self, _done: f64) {}
    /// A warning from an FMU; the run goes on.
    fn warning(&mut self, _message: &str) {}
}

/// A record of selected variables at every output point.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Column names (`component.variable`).
    pub columns: Vec<String>,
    /// Rows: time then one value per column.
    pub rows: Vec<Vec<f64>>,
    /// Warnings the FMUs gave during the run.
    pub warnings: Vec<String>,
}

impl Recording {
    /// The recording as CSV text, header `time,component.variable,...`.
    pub fn to_csv(&self) -> String {
        let mut out = csv_header(&self.columns);
        for r in &self.rows {
            out.push_str(&csv_row(r));
        }
        out
    }

    /// The column of `name`, if recorded.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)? + 1;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

fn csv_header(columns: &[String]) -> String {
    let mut out = String::from("time");
    for c in columns {
        out.push(',');
        out.push_str(c);
    }
    out.push('\n');
    out
}

/// One CSV line; `{:?}` prints the shortest text that reads back to the
/// same f64.
fn csv_row(r: &[f64]) -> String {
    let cells: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
    let mut s = cells.join(",");
    s.push('\n');
    s
}

impl Sink for Recording {
    fn header(&mut self, columns: &[String]) -> std::io::Result<()> {
        self.columns = columns.to_vec();
        Ok(())
    }
    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.rows.push(row.to_vec());
        Ok(())
    }
    fn warning(&mut self, message: &str) {
        self.warnings.push(message.to_string());
    }
}

/// Rows streamed to a CSV file as they come (buffered; flushed on finish
/// and on drop).
pub struct CsvSink {
    out: std::io::BufWriter<std::fs::File>,
}

impl CsvSink {
    /// Creates (truncates) `path`.
    pub fn create(path: &Path) -> Result<CsvSink, SystemError> {
        let f = std::fs::File::create(path)
            .map_err(|e| SystemError::Output(format!("{}: {e}", path.display())))?;
        Ok(CsvSink {
            out: std::io::BufWriter::new(f),
        })
    }
}

impl Sink for CsvSink {
    fn header(&mut self, columns: &[String]) -> std::io::Result<()> {
        use std::io::Write;
        self.out.write_all(csv_header(columns).as_bytes())
    }
    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        use std::io::Write;
        self.out.write_all(csv_row(row).as_bytes())
    }
    fn finish(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        self.out.flush()
    }
}

/// A sink that keeps nothing but counts rows (for benchmarks).
#[derive(Debug, Default)]
pub struct NullSink {
    /// Rows seen.
    pub rows: u64,
}

impl Sink for NullSink {
    fn header(&mut self, _columns: &[String]) -> std::io::Result<()> {
        Ok(())
    }
    fn row(&mut self, _row: &[f64]) -> std::io::Result<()> {
        self.rows += 1;
        Ok(())
    }
}
