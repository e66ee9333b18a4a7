//! The master algorithm: components (imported FMUs), connections between
//! their Real variables, and a fixed-step run in Gauss-Seidel or Jacobi
//! order.
//!
//! Gauss-Seidel: at each communication point the components are visited in
//! the order of their direct feedthrough (a component whose outputs depend
//! on an input comes after the component feeding that input, as declared in
//! each FMU's ModelStructure); each gets its inputs from outputs already
//! resolved at this instant. A second pass then sets every input from the
//! final outputs, so that components whose outputs do not depend on their
//! inputs (the plant) receive this instant's values before stepping. A
//! zero-delay sampled loop therefore reproduces the synchronous
//! sampled-data model. A cycle of direct feedthrough is an algebraic loop
//! and is reported with its members. Jacobi: every input takes the outputs
//! of the previous communication point, as simple masters do (one step of
//! delay per connection).

use std::path::Path;

use fmi2::description::{Causality, VariableKind};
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
    /// Direct feedthrough forms a cycle.
    #[error("algebraic loop: the outputs of {members} depend directly on each other's inputs")]
    AlgebraicLoop {
        /// The components in the cycle, comma-separated.
        members: String,
    },
    /// An FMU returned a status other than OK.
    #[error("component '{component}' at t = {time}: {source}")]
    Call {
        /// The component.
        component: String,
        /// Communication point.
        time: f64,
        /// The failed call with its status and log lines.
        source: CallError,
    },
}

/// Order of input updates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Resolve direct feedthrough in dependency order at each point.
    GaussSeidel,
    /// Every input from the previous point's outputs.
    Jacobi,
}

struct Component {
    name: String,
    fmu: Fmu,
    inst: Instance,
}

#[derive(Debug, Clone, Copy)]
struct Connection {
    from: (usize, u32),
    to: (usize, u32),
}

/// A system of connected FMUs.
pub struct System {
    comps: Vec<Component>,
    conns: Vec<Connection>,
    names: Vec<(String, String)>,
}

fn nearest<'a>(want: &str, options: impl Iterator<Item = &'a str>) -> String {
    // Levenshtein distance; the three closest names help a typo.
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

impl System {
    /// An empty system.
    pub fn new() -> Self {
        System {
            comps: Vec::new(),
            conns: Vec::new(),
            names: Vec::new(),
        }
    }

    /// Adds a component from an `.fmu` file.
    pub fn add(&mut self, name: &str, path: &Path) -> Result<(), SystemError> {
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
        Ok(())
    }

    fn resolve(&self, what: &str, end: &str, want: Causality) -> Result<(usize, u32), String> {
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
        if !matches!(v.kind, VariableKind::Real { .. }) {
            return Err(format!("'{what}' is not a Real variable"));
        }
        if v.causality != want {
            return Err(format!(
                "the {end} '{what}' has causality {}, not {}",
                v.causality.as_str(),
                want.as_str()
            ));
        }
        Ok((c, v.value_reference))
    }

    /// Connects an output to an input (`"plant.q" -> "adc.q"`).
    pub fn connect(&mut self, from: &str, to: &str) -> Result<(), SystemError> {
        let err = |reason: String| SystemError::Connection {
            from: from.to_string(),
            to: to.to_string(),
            reason,
        };
        let src = self
            .resolve(from, "source", Causality::Output)
            .map_err(err)?;
        let dst = self
            .resolve(to, "destination", Causality::Input)
            .map_err(err)?;
        if let Some(prev) = self.conns.iter().position(|c| c.to == dst) {
            return Err(err(format!(
                "the input '{to}' is already connected (from '{}')",
                self.names[prev].0
            )));
        }
        self.conns.push(Connection { from: src, to: dst });
        self.names.push((from.to_string(), to.to_string()));
        Ok(())
    }

    /// The Gauss-Seidel order, or the algebraic loop that prevents one.
    pub fn order(&self) -> Result<Vec<usize>, SystemError> {
        // Edge s -> c when a connection from s feeds an input of c on which
        // one of c's outputs depends directly.
        let n = self.comps.len();
        let mut deps = vec![Vec::new(); n];
        for conn in &self.conns {
            let (c, vr) = conn.to;
            let d = &self.comps[c].fmu.description;
            let Some(idx) = d
                .model_variables
                .iter()
                .position(|v| v.value_reference == vr && v.causality == Causality::Input)
            else {
                continue;
            };
            let feeds_output = d.model_structure.outputs.iter().any(|u| {
                u.dependencies
                    .as_ref()
                    .is_none_or(|deps| deps.contains(&(idx as u32 + 1)))
            });
            if feeds_output && conn.from.0 != c {
                deps[c].push(conn.from.0);
            } else if feeds_output {
                return Err(SystemError::AlgebraicLoop {
                    members: self.comps[c].name.clone(),
                });
            }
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

    fn call<T>(&self, c: usize, time: f64, r: Result<T, CallError>) -> Result<T, SystemError> {
        r.map_err(|source| SystemError::Call {
            component: self.comps[c].name.clone(),
            time,
            source,
        })
    }

    /// Sets up, initialises every component and returns the run order.
    pub fn initialize(&mut self, start: f64) -> Result<Vec<usize>, SystemError> {
        let order = self.order()?;
        for c in 0..self.comps.len() {
            let r = self.comps[c].inst.setup_experiment(start, None);
            self.call(c, start, r)?;
            let r = self.comps[c].inst.enter_initialization_mode();
            self.call(c, start, r)?;
            let r = self.comps[c].inst.exit_initialization_mode();
            self.call(c, start, r)?;
        }
        Ok(order)
    }

    /// Sets a Real variable (`"controller.eta_cmd"`).
    pub fn set(&mut self, what: &str, value: f64, time: f64) -> Result<(), SystemError> {
        let (c, vr) = self
            .resolve(what, "variable", Causality::Input)
            .map_err(|reason| SystemError::Connection {
                from: what.to_string(),
                to: "(set)".to_string(),
                reason,
            })?;
        let r = self.comps[c].inst.set_real(&[vr], &[value]);
        self.call(c, time, r)
    }

    /// Reads a Real variable of any causality.
    pub fn get(&mut self, what: &str, time: f64) -> Result<f64, SystemError> {
        let (comp, var) = what.split_once('.').unwrap_or((what, ""));
        let c = self
            .comps
            .iter()
            .position(|c| c.name == comp)
            .ok_or_else(|| SystemError::Connection {
                from: what.to_string(),
                to: "(get)".to_string(),
                reason: format!("unknown component '{comp}'"),
            })?;
        let vr = self.comps[c]
            .fmu
            .description
            .model_variables
            .iter()
            .find(|v| v.name == var)
            .map(|v| v.value_reference)
            .ok_or_else(|| SystemError::Connection {
                from: what.to_string(),
                to: "(get)".to_string(),
                reason: format!("component '{comp}' has no variable '{var}'"),
            })?;
        let mut out = [0.0];
        let r = self.comps[c].inst.get_real(&[vr], &mut out);
        self.call(c, time, r)?;
        Ok(out[0])
    }

    fn transfer(&mut self, k: usize, time: f64) -> Result<(), SystemError> {
        let conn = self.conns[k];
        let mut v = [0.0];
        let r = self.comps[conn.from.0]
            .inst
            .get_real(&[conn.from.1], &mut v);
        self.call(conn.from.0, time, r)?;
        let r = self.comps[conn.to.0].inst.set_real(&[conn.to.1], &v);
        self.call(conn.to.0, time, r)
    }

    /// One communication step from `t` to `t + h`.
    pub fn step(&mut self, order: &[usize], t: f64, h: f64, mode: Mode) -> Result<(), SystemError> {
        match mode {
            Mode::GaussSeidel => {
                for &c in order {
                    for k in 0..self.conns.len() {
                        if self.conns[k].to.0 == c {
                            self.transfer(k, t)?;
                        }
                    }
                }
                // Every input its final value (the components early in the
                // order, whose outputs do not depend on their inputs, get
                // this instant's values here).
                for k in 0..self.conns.len() {
                    self.transfer(k, t)?;
                }
            }
            Mode::Jacobi => {
                // All outputs read first, as they stand, then all inputs
                // set: independent of the order of the connections.
                let mut values = Vec::with_capacity(self.conns.len());
                for conn in self.conns.clone() {
                    let mut v = [0.0];
                    let r = self.comps[conn.from.0]
                        .inst
                        .get_real(&[conn.from.1], &mut v);
                    self.call(conn.from.0, t, r)?;
                    values.push(v[0]);
                }
                for (conn, v) in self.conns.clone().into_iter().zip(values) {
                    let r = self.comps[conn.to.0].inst.set_real(&[conn.to.1], &[v]);
                    self.call(conn.to.0, t, r)?;
                }
            }
        }
        for c in 0..self.comps.len() {
            let r = self.comps[c].inst.do_step(t, h);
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

    /// Names of the variables connected, `(from, to)`.
    pub fn connections(&self) -> &[(String, String)] {
        &self.names
    }
}

impl Default for System {
    fn default() -> Self {
        Self::new()
    }
}

/// A record of selected variables at every communication point.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Column names (`component.variable`).
    pub columns: Vec<String>,
    /// Rows: time then one value per column.
    pub rows: Vec<Vec<f64>>,
}

impl Recording {
    /// The recording as CSV text, header `time,component.variable,...`.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("time");
        for c in &self.columns {
            out.push(',');
            out.push_str(c);
        }
        out.push('\n');
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
}
